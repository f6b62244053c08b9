//! Optimisation of one pantograph of several: `pantograph` targets one
//! pantograph's metric (or, left out, the worst of all), and variables may
//! sit on any pantograph. Checked on the thesis's two-pantograph system
//! (shortened to 4.5 s at 170 km/h): every evaluation's cost is the
//! targeted pantograph's ΔF (or the larger of the two) of a direct
//! simulation of the same system, and ties carry a variable to the other
//! pantograph.

use std::path::Path;

use pancat_optimize::progress::NoProgress;
use pancat_optimize::Study;
use pancat_sim::{simulate, RunOptions, System, SystemSpec};
use serde_json::{json, Value};

fn systems() -> &'static Path {
    Path::new(pancat_sim::reference::SYSTEMS_DIR)
}

fn two() -> Value {
    let text = std::fs::read_to_string(systems().join("baseline-two-pantographs.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["duration"] = json!(4.5);
    v["speed_kmh"] = json!(170.0);
    v
}

/// ΔF of both pantographs of `system` with `path` set to `value` (and
/// `tied`, when given, too).
fn delta_f(system: &Value, sets: &[(&str, f64)]) -> [f64; 2] {
    let mut v = system.clone();
    for (path, value) in sets {
        pancat_sim::spec::set_path(&mut v, path, json!(value)).unwrap();
    }
    let spec = SystemSpec::from_json(&v.to_string()).unwrap();
    let r = simulate(&System::from_spec(&spec).unwrap(), &RunOptions::default()).unwrap();
    for m in &r.pantographs {
        assert_eq!(
            m.separations.count, 0,
            "a loss of contact would add a penalty"
        );
    }
    [r.pantographs[0].delta_f, r.pantographs[1].delta_f]
}

fn run(extra: Value) -> pancat_optimize::StudyOutcome {
    let mut spec = json!({
        "system": two(),
        "variables": [ { "path": "pantographs[1].head_damping", "lower": 60, "upper": 300 } ],
        "method": { "grid": { "points": 3 } }
    });
    for (k, v) in extra.as_object().unwrap() {
        spec[k] = v.clone();
    }
    Study::from_json(&spec.to_string(), systems(), Some("test".into()))
        .unwrap()
        .run(&NoProgress)
        .unwrap()
}

#[test]
fn targets_one_pantograph_or_the_worst() {
    let base = two();
    for (target, pick) in [
        (
            json!(1),
            Box::new(|d: [f64; 2]| d[1]) as Box<dyn Fn([f64; 2]) -> f64>,
        ),
        (json!(0), Box::new(|d: [f64; 2]| d[0])),
        (Value::Null, Box::new(|d: [f64; 2]| d[0].max(d[1]))),
    ] {
        let extra = if target.is_null() {
            json!({})
        } else {
            json!({ "pantograph": target })
        };
        let out = run(extra);
        assert_eq!(out.history.len(), 3);
        for rec in &out.history {
            let d = delta_f(&base, &[("pantographs[1].head_damping", rec.x[0])]);
            let want = pick(d);
            assert!(
                (rec.evaluation.cost - want).abs() <= 1e-9 * want,
                "target {target}: cost {} vs ΔF {d:?}",
                rec.evaluation.cost
            );
        }
        // The best system carries the best value on the trailing pantograph only.
        let best = out.report.variables[0].best;
        assert_eq!(out.best_system.pantographs[1].head_damping, best);
        assert_eq!(out.best_system.pantographs[0].head_damping, 130.0);
    }
}

#[test]
fn ties_carry_a_variable_to_the_other_pantograph() {
    let out = run(json!({
        "ties": [ { "path": "pantographs[0].head_damping", "of": "pantographs[1].head_damping" } ]
    }));
    let base = two();
    for rec in &out.history {
        let h = rec.x[0];
        let d = delta_f(
            &base,
            &[
                ("pantographs[0].head_damping", h),
                ("pantographs[1].head_damping", h),
            ],
        );
        let want = d[0].max(d[1]);
        assert!((rec.evaluation.cost - want).abs() <= 1e-9 * want);
    }
    let best = out.report.variables[0].best;
    assert_eq!(out.best_system.pantographs[0].head_damping, best);
    assert_eq!(out.best_system.pantographs[1].head_damping, best);
}
