//! The active-pantograph design of thesis Section 3.6: full-state gains
//! (k_ave → 0 and k_ave = 5.45 kN/m), the reduced law C1 = −C3, C2 = C4 = 0,
//! the thesis's hand-tuned law under the same cost, the example design
//! files, and the designed gains in the time simulation.

use std::path::Path;

use pancat_lqr::design::{run_design, DesignReport, DesignSpec};
use pancat_lqr::{LqrError, StructuredStatus};
use serde_json::json;

const THESIS: [f64; 4] = [-27_500.0, 897.0, 27_500.0, 2_392.0];

fn baseline(frame_damping: f64) -> serde_json::Value {
    json!({"name": "baseline", "head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82.3e3,
           "head_stiffness": 7000.0, "head_damping": 130.0, "frame_stiffness": 0.0,
           "frame_damping": frame_damping, "uplift_force": 90.0})
}

fn q_thesis() -> serde_json::Value {
    json!([0.0, 1.0 / (0.13f64 * 0.13), 0.0, 1.0 / (0.14f64 * 0.14)])
}

fn design(k_ave: f64, frame_damping: f64, extra: serde_json::Value) -> DesignReport {
    let mut v =
        json!({"pantograph": baseline(frame_damping), "k_ave": k_ave, "q": q_thesis(), "r": 1e-5});
    for (k, x) in extra.as_object().unwrap() {
        v[k] = x.clone();
    }
    let spec: DesignSpec = serde_json::from_value(v).unwrap();
    run_design(&spec, None).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn full_state_gains_match_the_thesis_for_k_ave_to_zero() {
    let r = design(0.0, 30.0, json!({}));
    let g = &r.full_state.gains;
    println!("k_ave → 0: C = {g:?} (thesis {THESIS:?})");
    for (i, (ours, thesis)) in g.iter().zip(THESIS).enumerate() {
        assert!(rel(*ours, thesis) < 0.01, "C{}: {ours} vs {thesis}", i + 1);
    }
    // Exactly equal and opposite position gains: no static stiffness to ground.
    assert!(rel(-g[0], g[2]) < 1e-12);
    assert!(r.full_state.relative_residual < 1e-12);
    // The rigid-body mode is set aside at λ = 0; everything else is stable.
    assert_eq!(r.full_state.unobservable_poles.len(), 1);
    assert!(r.full_state.unobservable_poles[0][0].abs() < 1e-9);
    let stable = r
        .full_state
        .closed_loop_poles
        .iter()
        .filter(|p| p[0] < -1e-3)
        .count();
    assert_eq!(stable, 3);
}

#[test]
fn k_ave_limit_is_continuous() {
    // The stabilising solutions for small k_ave tend to the k_ave = 0 gains.
    let g0 = design(0.0, 30.0, json!({})).full_state.gains;
    for (k_ave, tol) in [(0.1, 1e-4), (1.0, 1e-3)] {
        let r = design(k_ave, 30.0, json!({}));
        assert!(r.full_state.unobservable_poles.is_empty());
        assert!(r.full_state.closed_loop_poles.iter().all(|p| p[0] < 0.0));
        for (a, b) in r.full_state.gains.iter().zip(&g0) {
            assert!(rel(*a, *b) < tol, "k_ave={k_ave}: {a} vs {b}");
        }
    }
}

#[test]
fn gains_with_the_average_catenary_stiffness() {
    // k_ave = 5.45 kN/m: the design the frequency-response tables point to.
    let r = design(5450.0, 30.0, json!({}));
    let g = &r.full_state.gains;
    println!("k_ave = 5.45e3 N/m: C = {g:?}");
    let expected = [-37_494.54, 794.3217, 21_670.44, 2_342.690];
    for (a, b) in g.iter().zip(expected) {
        assert!(rel(*a, b) < 1e-5, "{a} vs {b}");
    }
    assert!(r.full_state.relative_residual < 1e-12);
    assert!(r.full_state.closed_loop_poles.iter().all(|p| p[0] < -0.5));
}

#[test]
fn reduced_law_and_the_hand_tuned_gain() {
    let r = design(
        5450.0,
        250.0,
        json!({"structure": {"gains": ["-k", 0, "k", 0]},
               "evaluate": [{"name": "hand-tuned", "gains": [-70000.0, 0.0, 70000.0, 0.0]}]}),
    );
    let s = r.structured.as_ref().unwrap();
    println!(
        "reduced law: {:?}, {:?}, cost {:?} ratio {:?}; hand-tuned ratio {:?}",
        s.status, s.parameters, s.cost, s.cost_ratio, r.evaluated[0].cost_ratio
    );
    assert_eq!(s.status, StructuredStatus::Converged);
    let k = s.parameters[0].1;
    assert_eq!(s.gains, vec![-k, 0.0, k, 0.0]);
    assert!(s.closed_loop_poles.iter().all(|p| p[0] < 0.0));
    let cost = s.cost.unwrap();
    assert!(cost >= r.full_state.cost, "{cost} < {}", r.full_state.cost);
    assert!(s.cost_ratio.unwrap() >= 1.0);
    // A local minimum along k: neighbours cost more.
    let near = design(
        5450.0,
        250.0,
        json!({"evaluate": [{"name": "k-", "gains": [-0.99 * k, 0.0, 0.99 * k, 0.0]},
                            {"name": "k+", "gains": [-1.01 * k, 0.0, 1.01 * k, 0.0]}]}),
    );
    for e in &near.evaluated {
        assert!(e.cost.unwrap() > cost, "{}: {:?} vs {cost}", e.name, e.cost);
    }
    // The hand-tuned law is stable but far costlier under this (velocity) cost.
    let hand = &r.evaluated[0];
    assert!(hand.stable);
    assert!(hand.cost_ratio.unwrap() > s.cost_ratio.unwrap());
}

#[test]
fn all_free_structure_recovers_the_full_state_optimum() {
    let r = design(
        5450.0,
        30.0,
        json!({"structure": {"gains": ["a", "b", "c", "d"]}}),
    );
    let s = r.structured.as_ref().unwrap();
    assert_eq!(s.status, StructuredStatus::Converged);
    assert!(
        (s.cost_ratio.unwrap() - 1.0).abs() < 1e-9,
        "{:?}",
        s.cost_ratio
    );
    for (a, b) in s.gains.iter().zip(&r.full_state.gains) {
        assert!(rel(*a, *b) < 1e-4, "{a} vs {b}");
    }
}

#[test]
fn no_stabilising_structured_gain_is_an_outcome() {
    // With k_ave = 0 the law C1 = −C3 leaves the rigid-body mode at λ = 0.
    let r = design(
        0.0,
        250.0,
        json!({"structure": {"gains": ["-k", 0, "k", 0]}}),
    );
    let s = r.structured.unwrap();
    assert_eq!(s.status, StructuredStatus::NoStabilisingStart);
    assert!(s.cost.is_none());
}

#[test]
fn design_file_errors() {
    let bad = |v: serde_json::Value| {
        serde_json::from_value::<DesignSpec>(v.clone())
            .map_err(LqrError::from)
            .and_then(|s| run_design(&s, None))
            .unwrap_err()
    };
    let ok = json!({"pantograph": baseline(30.0), "k_ave": 0.0, "q": q_thesis(), "r": 1e-5});
    let mut v = ok.clone();
    v["unknown"] = json!(1);
    assert!(matches!(bad(v), LqrError::Json(_)));
    let mut v = ok.clone();
    v["q"] = json!([1.0, 2.0]);
    assert!(matches!(bad(v), LqrError::Invalid { .. }));
    let mut v = ok.clone();
    v["k_ave"] = json!(-1.0);
    assert!(matches!(bad(v), LqrError::Invalid { .. }));
    let mut v = ok.clone();
    v["r"] = json!(0.0);
    assert!(matches!(bad(v), LqrError::RNotPositiveDefinite { .. }));
    let mut v = ok.clone();
    v["system"] = json!("x.json");
    assert!(matches!(bad(v), LqrError::Invalid { .. }));
    let mut v = ok.clone();
    v["structure"] = json!({"gains": ["-k", 0, "k"]});
    assert!(matches!(bad(v), LqrError::Invalid { .. }));
    let mut v = ok;
    v["pantograph"]["head_mass"] = json!(-1.0);
    assert!(matches!(bad(v), LqrError::Sim(_)));
}

fn designs_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies/designs")
}

#[test]
fn example_design_files_run() {
    let mut n = 0;
    for e in std::fs::read_dir(designs_dir()).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|x| x.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if v.get("a").is_some() {
            continue; // a general Riccati problem (see the CLI)
        }
        let spec = DesignSpec::from_json(&text).unwrap();
        let r =
            run_design(&spec, path.parent()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(r.full_state.relative_residual < 1e-12, "{}", path.display());
        n += 1;
    }
    assert!(n >= 3);
}

#[test]
fn designed_gains_in_the_time_simulation() {
    use pancat_sim::{simulate, RunOptions, RunStatus, System, SystemSpec};
    let systems = designs_dir().join("../systems");
    let run = |file: &str, gains: [f64; 4], bf: Option<f64>| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(systems.join(file)).unwrap()).unwrap();
        v["pantographs"][0]["feedback"] =
            json!({"c1": gains[0], "c2": gains[1], "c3": gains[2], "c4": gains[3]});
        if let Some(bf) = bf {
            v["pantographs"][0]["frame_damping"] = json!(bf);
        }
        let spec: SystemSpec = serde_json::from_value(v).unwrap();
        let rep = simulate(&System::from_spec(&spec).unwrap(), &RunOptions::default()).unwrap();
        assert_eq!(rep.status, RunStatus::Completed);
        rep.pantographs[0].clone()
    };
    let full = design(0.0, 30.0, json!({})).full_state.gains;
    let reduced = design(
        5450.0,
        250.0,
        json!({"structure": {"gains": ["-k", 0, "k", 0]}}),
    )
    .structured
    .unwrap()
    .gains;
    let as4 = |g: &[f64]| [g[0], g[1], g[2], g[3]];
    let thesis_full = run("lqr-full-state.json", THESIS, None);
    let ours_full = run("lqr-full-state.json", as4(&full), None);
    let hand = run("active.json", [-70_000.0, 0.0, 70_000.0, 0.0], None);
    let ours_reduced = run("active.json", as4(&reduced), None);
    let passive = run("active.json", [0.0; 4], Some(30.0));
    for (name, m) in [
        ("thesis full-state gains", &thesis_full),
        ("our full-state gains (k_ave → 0)", &ours_full),
        ("thesis hand-tuned k = 70,000, B_f = 250", &hand),
        ("our reduced law, B_f = 250", &ours_reduced),
        ("passive baseline", &passive),
    ] {
        println!(
            "170 km/h {name:<42} ΔF = {:8.2} N, contact lost: {}, actuator {:?}",
            m.delta_f,
            m.lost_contact(),
            m.actuator_force
        );
        assert!(m.delta_f.is_finite());
    }
    // Gains within 1% of the thesis's give nearly the same ΔF.
    assert!(rel(ours_full.delta_f, thesis_full.delta_f) < 0.03);
}
