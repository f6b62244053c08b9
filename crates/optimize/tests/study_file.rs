//! The optimisation file: defaults, and errors that name the field.

use std::path::Path;

use pancat_optimize::progress::NoProgress;
use pancat_optimize::{OptimizeError, Study};
use serde_json::{json, Value};

fn systems() -> &'static Path {
    Path::new(pancat_sim::reference::SYSTEMS_DIR)
}

fn base() -> Value {
    json!({
        "system": "baseline.json",
        "variables": [
            { "path": "pantographs[0].head_damping", "lower": 50, "upper": 300 },
            { "path": "pantographs[0].frame_damping", "lower": 0, "upper": 250, "initial": 30 }
        ],
        "method": { "nelder_mead": { "max_iters": 2 } }
    })
}

fn study(v: &Value) -> Result<Study, OptimizeError> {
    Study::from_json(&v.to_string(), systems(), Some("test".into()))
}

fn error(v: Value) -> String {
    study(&v).unwrap_err().to_string()
}

#[test]
fn defaults_and_a_short_run() {
    let s = study(&base()).unwrap();
    assert_eq!(s.objective.settings.speeds, vec![170.0]);
    assert_eq!(s.space.variables[0].initial, 175.0);
    let out = s.run(&NoProgress).unwrap();
    assert_eq!(
        out.report.search.termination,
        "Maximum number of iterations reached"
    );
    assert_eq!(out.report.search.simulations, out.history.len());
    assert_eq!(out.report.best.speeds.len(), 1);
    let csv = out.history_csv();
    let header = csv.lines().next().unwrap();
    assert!(header
        .starts_with("index,stage,pantographs[0].head_damping,pantographs[0].frame_damping,cost"));
    assert_eq!(csv.lines().count(), out.history.len() + 1);
    // The best system is the base with the best values.
    let best = &out.best_system.pantographs[0];
    assert_eq!(best.head_damping, out.report.variables[0].best);
    assert_eq!(best.frame_damping, out.report.variables[1].best);
}

#[test]
fn inline_system_and_unknown_fields() {
    let text = std::fs::read_to_string(systems().join("baseline.json")).unwrap();
    let mut v = base();
    v["system"] = serde_json::from_str(&text).unwrap();
    assert!(study(&v).is_ok());
    v["system"]["pantographs"][0]["head_dampin"] = json!(1.0);
    assert!(error(v).contains("inline system: unknown field `head_dampin`"));
    let mut v = base();
    v["metrik"] = json!("delta_f");
    assert!(error(v).contains("unknown field `metrik`"));
    let mut v = base();
    v["method"] = json!({ "nelder_mead": { "max_iter": 3 } });
    assert!(error(v).contains("unknown field `max_iter`"));
}

#[test]
fn errors_name_the_field() {
    let cases: Vec<(Value, &str)> = vec![
        (
            json!({"variables": [{"path": "pantographs[0].head_damping", "lower": 50, "upper": 300},
                              {"path": "pantographs[0].frame_damping", "lower": 300, "upper": 250}]}),
            "variables[1].lower: must be < upper",
        ),
        (
            json!({"variables": [{"path": "pantographs[0].head_damping", "lower": 50, "upper": 300, "initial": 400}]}),
            "variables[0].initial: must lie in [50, 300]",
        ),
        (
            json!({"variables": []}),
            "variables: must list at least one variable",
        ),
        (
            json!({"variables": [{"path": "pantographs[0].head_dampin", "lower": 0, "upper": 1}]}),
            "variables[0].path: `pantographs[0].head_dampin` is not a numeric parameter",
        ),
        (
            json!({"variables": [{"path": "pantographs[3].head_damping", "lower": 0, "upper": 1}]}),
            "variables[0].path: pantographs[3].head_damping: index 3 out of range",
        ),
        (
            json!({"variables": [{"path": "speed_kmh", "lower": 100, "upper": 200}]}),
            "variables[0].path: the speed is set by `speeds`",
        ),
        (
            json!({"ties": [{"path": "pantographs[0].feedback.c1", "of": "pantographs[0].feedback.c3"}]}),
            "ties[0].of: `pantographs[0].feedback.c3` is not the path of a variable",
        ),
        (
            json!({"fixed": [{"path": "pantographs[0].head_damping", "value": 1}]}),
            "fixed[0].path: `pantographs[0].head_damping` is already set by variables[0].path",
        ),
        (
            json!({"constraints": [{"path": "pantographs[0].frame_damping"}]}),
            "constraints[0].path: give a lower or an upper limit",
        ),
        (
            json!({"constraints": [{"path": "pantographs[0].frame_damping", "lower": 5, "upper": 1}]}),
            "constraints[0].lower: must be <= upper",
        ),
        (
            json!({"constraints": [{"path": "pantographs[0].nothing", "upper": 1}]}),
            "constraints[0].path: `pantographs[0].nothing` does not name a number",
        ),
        (
            json!({"speeds": [135, -1]}),
            "speeds[1]: must be finite and >= 0",
        ),
        (
            json!({"speeds": [135, 170], "aggregate": {"weighted_mean": [1]}}),
            "aggregate.weighted_mean: must give one weight per speed (2), got 1",
        ),
        (
            json!({"penalty": {"per_second": -1}}),
            "penalty.per_second: must be finite and >= 0",
        ),
        (
            json!({"pantograph": 1}),
            "pantograph: the system has 1 pantograph(s), got index 1",
        ),
        (
            json!({"compare": [{"name": "x", "system": "baseline.json", "published": [1, 2]}]}),
            "compare[0].published: must give one value per speed (1), got 2",
        ),
        (
            json!({"method": {"grid": {"points": [3]}}}),
            "method.grid.points: must list one count per variable (2), got 1",
        ),
        (json!({"system": "no-such-file.json"}), "no-such-file.json"),
    ];
    for (patch, expected) in cases {
        let mut v = base();
        for (k, val) in patch.as_object().unwrap() {
            v[k] = val.clone();
        }
        let err = match study(&v) {
            Err(e) => e.to_string(),
            // Method settings are checked when the method runs.
            Ok(s) => s.run(&NoProgress).unwrap_err().to_string(),
        };
        assert!(err.contains(expected), "expected `{expected}`, got `{err}`");
    }
}

#[test]
fn rejected_points_are_failed_evaluations() {
    // Negative head damping is rejected by the model: a failed evaluation
    // with a reason in the history, not an error.
    let mut v = base();
    v["variables"] =
        json!([{ "path": "pantographs[0].head_damping", "lower": -200, "upper": 300 }]);
    v["method"] = json!({ "grid": { "points": 5 } });
    v["constraints"] = json!([{ "path": "pantographs[0].head_damping", "upper": 200 }]);
    let out = study(&v).unwrap().run(&NoProgress).unwrap();
    assert_eq!(out.report.search.evaluations, 5);
    assert_eq!(out.report.search.failed_evaluations, 3);
    let reasons: Vec<_> = out
        .history
        .iter()
        .filter_map(|r| r.evaluation.failure.clone())
        .collect();
    assert!(reasons[0].contains("rejected by the model: pantographs[0].head_damping: must be >= 0"));
    assert!(reasons
        .iter()
        .any(|r| r.contains("violates the constraint")));
    assert!(!out.report.best.is_failed());
    assert!(out.history_csv().contains("rejected by the model"));
}

#[test]
fn ties_and_fixed_values_are_applied() {
    let v = json!({
        "system": "active.json",
        "variables": [{ "path": "pantographs[0].feedback.c3", "lower": 0, "upper": 100000 }],
        "ties": [{ "path": "pantographs[0].feedback.c1", "of": "pantographs[0].feedback.c3", "factor": -1, "offset": 5 }],
        "fixed": [{ "path": "pantographs[0].frame_damping", "value": 123 }],
        "method": { "nelder_mead": { "max_iters": 1 } }
    });
    let s = study(&v).unwrap();
    let sys = s.objective.system_at(&[40000.0]).unwrap();
    let fb = sys.pantographs[0].feedback.as_ref().unwrap();
    assert_eq!((fb.c1, fb.c3), (-39995.0, 40000.0));
    assert_eq!(sys.pantographs[0].frame_damping, 123.0);
}

#[test]
fn a_simulation_study_gives_the_same_answer_on_any_thread_count() {
    let v = json!({
        "system": "ideal.json",
        "variables": [
            { "path": "pantographs[0].head_stiffness", "lower": 1750, "upper": 15000 },
            { "path": "pantographs[0].series_suspension.damping", "lower": 10, "upper": 250 }
        ],
        "speeds": [135, 170],
        "aggregate": "mean",
        "method": { "grid_then_nelder_mead": { "grid": { "points": 3 }, "nelder_mead": { "max_iters": 8 } } }
    });
    let s = study(&v).unwrap();
    let one = s.run_with_threads(&NoProgress, Some(1)).unwrap();
    let two = s.run_with_threads(&NoProgress, Some(2)).unwrap();
    assert_eq!(one.history, two.history);
    assert_eq!(one.report.best, two.report.best);
    assert_eq!(one.report.parameters, two.report.parameters);
    assert_eq!(one.history_csv(), two.history_csv());
    let mean = (one.report.best.speeds[0].value + one.report.best.speeds[1].value) / 2.0;
    assert!((one.report.best.cost - mean).abs() < 1e-9);
}

#[test]
fn a_diverging_run_is_a_failed_evaluation() {
    // Negative frame-velocity feedback: -60000 N·s/m is past the RK4 limit
    // (rejected, no simulation: the unstable frame mode, near
    // +60000 / 17.2 1/s, asks for h < 0.8 ms), -30000 diverges (non-finite state).
    let v = json!({
        "system": "active.json",
        "variables": [{ "path": "pantographs[0].feedback.c4", "lower": -60000, "upper": 0 }],
        "method": { "grid": { "points": 3 } }
    });
    let out = study(&v).unwrap().run(&NoProgress).unwrap();
    let h = &out.history;
    assert!(h[0]
        .evaluation
        .failure
        .as_deref()
        .unwrap()
        .contains("RK4 stability limit"));
    assert_eq!(h[0].evaluation.simulations, 0);
    assert!(h[1]
        .evaluation
        .failure
        .as_deref()
        .unwrap()
        .starts_with("non-finite"));
    assert_eq!(h[1].evaluation.simulations, 1);
    assert!(!h[2].evaluation.is_failed());
    assert_eq!(out.report.search.simulations, 2);
    assert_eq!(out.report.search.failed_evaluations, 2);
    assert_eq!(out.report.variables[0].best, 0.0);
}
