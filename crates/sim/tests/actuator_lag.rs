//! The actuator lag τ (`feedback.lag`): the actuator force is a state that
//! follows the gains' command, τ Ḟ_act = F_cmd − F_act. Checked: the
//! simulator's right-hand side is the linear model's A to round-off; with
//! zero gains the lag is a pole at exactly −1/τ; τ = 0 is the pantograph
//! without a lag to the bit; a short lag tends to no lag in a run; bad
//! values are errors naming the field.

use approx::assert_relative_eq;
use nalgebra::DVector;
use pancat_sim::linear::LinearModel;
use pancat_sim::pantograph::assembly::Damping;
use pancat_sim::pantograph::Stop;
use pancat_sim::{simulate, Pantograph, PantographSpec, RunOptions, System, SystemSpec};
use serde_json::{json, Value};

fn lqr_system() -> Value {
    pancat_sim::reference::system_json("lqr-full-state").unwrap()
}

fn pantograph(feedback: Value, series: bool) -> Pantograph {
    let mut v = lqr_system()["pantographs"][0].clone();
    v["feedback"] = feedback;
    if series {
        v["series_suspension"] = json!({ "stiffness": 5000.0, "damping": 800.0 });
    }
    let spec: PantographSpec = serde_json::from_value(v).unwrap();
    Pantograph::from_spec(&spec, "pantographs[0]").unwrap()
}

fn gains(lag: f64, lag_gain: f64) -> Value {
    json!({ "c1": -27500.0, "c2": 897.0, "c3": 27500.0, "c4": 2392.0, "lag": lag, "lag_gain": lag_gain })
}

/// The right-hand side the integrator steps equals A x of the linear model
/// (feedback folded in, the shoe as the head's spring to a still wire) for
/// any state, the lag's row included, with and without an air cylinder.
#[test]
fn simulator_right_hand_side_is_the_linear_model() {
    for series in [false, true] {
        let p = pantograph(gains(0.01, 0.3), series);
        assert!(p.has_lag());
        assert_eq!(p.n_states(), 6);
        let ns = p.n_states();
        // Arbitrary state: displacements in mm, velocities in dm/s, force in N.
        let mut s: Vec<f64> = (0..ns)
            .map(|i| match i {
                5 => 37.0,
                _ => 1e-3 * (1.0 + i as f64) * if i % 2 == 0 { 1.0 } else { -70.0 },
            })
            .collect();
        if !series {
            s[4] = 0.0; // y_s stays 0 without a series suspension
        }
        let contact = p.uplift_force() + p.shoe_stiffness() * s[0];
        let mut out = vec![0.0; ns];
        p.derivatives(&s, contact, Stop::Free, &mut out);

        let a = p.state_matrix(p.shoe_stiffness(), Damping::Linear, true);
        // The linear model has no y_s without a series suspension.
        let keep: Vec<usize> = (0..ns).filter(|&i| series || i != 4).collect();
        assert_eq!(a.nrows(), keep.len());
        let x = DVector::from_iterator(keep.len(), keep.iter().map(|&i| s[i]));
        let ax = &a * x;
        for (row, &i) in keep.iter().enumerate() {
            assert_relative_eq!(out[i], ax[row], max_relative = 1e-12, epsilon = 1e-9);
        }
        // The lag row by hand: (−Σ g x − g_F F − F)/τ.
        let g = [-27500.0, 897.0, 27500.0, 2392.0];
        let cmd = -(g[0] * s[0] + g[1] * s[1] + g[2] * s[2] + g[3] * s[3]) - 0.3 * s[5];
        assert_relative_eq!(out[5], (cmd - s[5]) / 0.01, max_relative = 1e-12);
        assert_eq!(p.actuator_force(&s), s[5]);
    }
}

/// With every gain 0 the lag is decoupled from the masses' feedback: A's
/// eigenvalues are the passive pantograph's and −1/τ.
#[test]
fn lag_alone_is_a_pole_at_minus_one_over_tau() {
    let tau = 0.03;
    let p = pantograph(json!({ "lag": tau }), false);
    let m = LinearModel::from_pantograph(&p, Some(5450.0), true).unwrap();
    assert_eq!(m.state_names, ["y_h", "v_h", "y_f", "v_f", "f_act"]);
    // The actuator command enters the lag state only.
    assert_eq!(m.b[(4, 1)], 1.0 / tau);
    assert_eq!(m.b[(3, 1)], 0.0);
    assert_eq!(m.a[(3, 4)], 1.0 / 17.2);
    let poles = m.poles().unwrap();
    let lag = poles
        .iter()
        .filter(|l| l.im == 0.0)
        .map(|l| l.re)
        .min_by(|a, b| (a + 1.0 / tau).abs().total_cmp(&(b + 1.0 / tau).abs()))
        .unwrap();
    assert_relative_eq!(lag, -1.0 / tau, max_relative = 1e-12);
    let passive = pantograph(json!({}), false);
    let mp = LinearModel::from_pantograph(&passive, Some(5450.0), true).unwrap();
    assert_eq!(mp.poles().unwrap().len() + 1, poles.len());
}

fn run(v: &Value) -> pancat_sim::RunReport {
    let spec = SystemSpec::from_json(&v.to_string()).unwrap();
    let sys = System::from_spec(&spec).unwrap();
    simulate(
        &sys,
        &RunOptions {
            history_every: Some(1),
            ..Default::default()
        },
    )
    .unwrap()
}

fn bits(r: &pancat_sim::RunReport) -> Vec<u64> {
    r.history
        .as_ref()
        .unwrap()
        .samples
        .iter()
        .flat_map(|s| [s.y_cat, s.y_head, s.y_frame, s.f_contact, s.f_actuator])
        .map(f64::to_bits)
        .collect()
}

/// τ = 0 written out is the pantograph without a lag, to the bit; a 1 ms
/// lag moves ΔF by less than a fifth of what a 30 ms lag does, and the
/// recorded actuator force is the lagged state.
#[test]
fn zero_lag_is_no_lag_and_short_lags_tend_to_it() {
    let base = lqr_system();
    let with = |lag: f64| {
        let mut v = base.clone();
        v["pantographs"][0]["feedback"]["lag"] = json!(lag);
        v
    };
    let r0 = run(&base);
    let r00 = run(&with(0.0));
    assert_eq!(bits(&r0), bits(&r00));
    let df = |r: &pancat_sim::RunReport| r.pantographs[0].delta_f;
    let (d0, d1, d30) = (df(&r0), df(&run(&with(0.001))), df(&run(&with(0.03))));
    assert!(
        (d1 - d0).abs() < 0.2 * (d30 - d0).abs(),
        "ΔF {d0} (no lag), {d1} (1 ms), {d30} (30 ms)"
    );
    assert!((d1 - d0).abs() < 0.02 * d0, "ΔF {d0} (no lag), {d1} (1 ms)");
    // The first recorded actuator force of a lagged run starts from 0 (the
    // state), while the unlagged one is the command at once.
    let h = run(&with(0.03));
    let first = &h.history.as_ref().unwrap().samples[0];
    assert_eq!(first.f_actuator, 0.0);
}

fn refused(feedback: Value, field: &str, rule: &str) {
    let mut v = lqr_system()["pantographs"][0].clone();
    v["feedback"] = feedback;
    let spec: PantographSpec = serde_json::from_value(v).unwrap();
    let e = Pantograph::from_spec(&spec, "pantographs[0]")
        .unwrap_err()
        .to_string();
    assert!(e.contains(field) && e.contains(rule), "{e}");
}

#[test]
fn bad_lags_are_errors_naming_the_field() {
    refused(
        json!({ "c1": 1.0, "lag": -0.01 }),
        "pantographs[0].feedback.lag",
        "must be >= 0",
    );
    refused(
        json!({ "c1": 1.0, "lag_gain": 0.5 }),
        "pantographs[0].feedback.lag_gain",
        "needs `feedback.lag` > 0",
    );
    // A lag far shorter than the time step is refused by the RK4 limit.
    let mut v = lqr_system();
    v["pantographs"][0]["feedback"]["lag"] = json!(1e-5);
    let spec = SystemSpec::from_json(&v.to_string()).unwrap();
    let e = System::from_spec(&spec).unwrap_err().to_string();
    assert!(e.contains("time_step"), "{e}");
}
