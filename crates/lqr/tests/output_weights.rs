//! Output-weighted LQR (`output_weights` of a design file) and designs with
//! an actuator lag: the design equals the Riccati problem built by hand
//! (Q + CᵀQ_yC, R + DᵀQ_yD with C, D written out from the pantograph's
//! numbers); a lagged design tends to the unlagged one as τ → 0; bad
//! weights are errors naming the field; the report carries the solver's
//! condition estimate.

use approx::assert_relative_eq;
use pancat_lqr::design::{run_design, DesignSpec};
use pancat_lqr::nalgebra::DMatrix;
use pancat_lqr::{care, LqrProblem};
use serde_json::{json, Value};

const KS: f64 = 82300.0;
const KA: f64 = 5450.0;

fn baseline() -> Value {
    let v = pancat_sim::reference::system_json("baseline").unwrap();
    v["pantographs"][0].clone()
}

fn design(v: Value) -> pancat_lqr::DesignReport {
    let spec: DesignSpec = serde_json::from_value(v).unwrap();
    run_design(&spec, None).unwrap()
}

/// A, b of the baseline pantograph (Table 3.1) with the shoe in series with
/// a 5450 N/m catenary spring, written out from the masses, springs and
/// dampers (states y_h, ẏ_h, y_f, ẏ_f; u on the frame).
fn hand_model() -> (DMatrix<f64>, DMatrix<f64>, f64) {
    let (mh, mf, kh, bh, bf) = (9.1, 17.2, 7000.0, 130.0, 30.0);
    let ke = KS * KA / (KS + KA);
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        -(ke + kh) / mh, -bh / mh, kh / mh, bh / mh,
        0.0, 0.0, 0.0, 1.0,
        kh / mf, bh / mf, -kh / mf, -(bh + bf) / mf,
    ]);
    let b = DMatrix::from_column_slice(4, 1, &[0.0, 0.0, 0.0, 1.0 / mf]);
    (a, b, ke)
}

#[test]
fn output_weights_are_the_hand_built_riccati_problem() {
    let (wf, wu, wt) = (1e-3, 2e-6, 5e4);
    let q0 = [0.0, 59.17, 0.0, 51.02];
    let r0 = 1e-5;
    let r = design(json!({
        "pantograph": baseline(), "k_ave": KA, "q": q0, "r": r0,
        "output_weights": { "contact_force": wf, "actuator_force": wu, "travel": wt }
    }));
    let (a, b, ke) = hand_model();
    // y = [k_e y_h, u, y_h − y_f]: Q = Q0 + wf k_e² e1e1ᵀ + wt (e1 − e3)(e1 − e3)ᵀ, R = R0 + wu.
    let mut q = DMatrix::from_diagonal(&pancat_lqr::nalgebra::DVector::from_row_slice(&q0));
    q[(0, 0)] += wf * ke * ke + wt;
    q[(2, 2)] += wt;
    q[(0, 2)] -= wt;
    q[(2, 0)] -= wt;
    let p = LqrProblem::new(a, b, q, DMatrix::from_element(1, 1, r0 + wu), None).unwrap();
    let s = care(&p).unwrap();
    for (g, h) in r.full_state.gains.iter().zip(s.k.iter()) {
        assert_relative_eq!(*g, *h, max_relative = 1e-9);
    }
    assert!(r.full_state.relative_residual < 1e-12);
    assert!(r.full_state.condition_estimate.is_finite() && r.full_state.condition_estimate >= 1.0);
    assert!(
        r.full_state.warnings.is_empty(),
        "{:?}",
        r.full_state.warnings
    );

    // `q` may be left out: output weights alone.
    let only = design(json!({
        "pantograph": baseline(), "k_ave": KA, "r": r0,
        "output_weights": { "contact_force": wf }
    }));
    let (a, b, ke) = hand_model();
    let mut q = DMatrix::zeros(4, 4);
    q[(0, 0)] = wf * ke * ke;
    let s =
        care(&LqrProblem::new(a, b, q, DMatrix::from_element(1, 1, r0), None).unwrap()).unwrap();
    for (g, h) in only.full_state.gains.iter().zip(s.k.iter()) {
        assert_relative_eq!(*g, *h, max_relative = 1e-9);
    }
}

/// With a lag the design has a fifth gain, on f_act; the effective gain on
/// the masses, K_x / (1 + k_F) (the command's fixed point F = −K_x x − k_F F),
/// tends to the unlagged design's as τ → 0, to first order in τ.
#[test]
fn lagged_designs_tend_to_the_unlagged_one() {
    let q0 = json!([0.0, 59.17, 0.0, 51.02]);
    let base = design(
        json!({ "pantograph": baseline(), "k_ave": KA, "q": q0, "r": 1e-5,
        "output_weights": { "contact_force": 1e-3 } }),
    );
    let mut last = f64::INFINITY;
    for tau in [1e-2, 1e-3, 1e-4, 1e-5] {
        let mut p = baseline();
        p["feedback"] = json!({ "lag": tau });
        let r = design(json!({ "pantograph": p, "k_ave": KA, "q": q0, "r": 1e-5,
            "output_weights": { "contact_force": 1e-3 } }));
        assert_eq!(r.states, ["y_h", "v_h", "y_f", "v_f", "f_act"]);
        assert_eq!(r.actuator_lag, tau);
        let g = &r.full_state.gains;
        let err = (0..4)
            .map(|i| {
                ((g[i] / (1.0 + g[4]) - base.full_state.gains[i]) / base.full_state.gains[i]).abs()
            })
            .fold(0.0, f64::max);
        assert!(err < last, "τ = {tau}: {err} not below {last}");
        // First order in τ (measured: 0.14 at 1 ms, 0.0017 at 10 µs).
        if tau <= 1e-3 {
            assert!(err < 200.0 * tau, "τ = {tau}: {err}");
        }
        last = err;
    }
}

#[test]
fn bad_output_weights_are_errors_naming_the_field() {
    let spec = |w: Value| -> String {
        let spec: Result<DesignSpec, _> = serde_json::from_value(
            json!({ "pantograph": baseline(), "k_ave": KA, "r": 1e-5, "output_weights": w }),
        );
        match spec {
            Err(e) => e.to_string(),
            Ok(s) => run_design(&s, None).unwrap_err().to_string(),
        }
    };
    let e = spec(json!({ "contact_force": -1.0 }));
    assert!(
        e.contains("output_weights.contact_force") && e.contains(">= 0"),
        "{e}"
    );
    let e = spec(json!({ "contact_forces": 1.0 }));
    assert!(e.contains("unknown field `contact_forces`"), "{e}");
    let s: DesignSpec =
        serde_json::from_value(json!({ "pantograph": baseline(), "k_ave": KA, "r": 1e-5 }))
            .unwrap();
    let e = run_design(&s, None).unwrap_err().to_string();
    assert!(e.contains("q") && e.contains("output_weights"), "{e}");
}
