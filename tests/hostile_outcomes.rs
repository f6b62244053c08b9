//! End-to-end: the real `pancat` binary on hostile and careless inputs
//! (issue 14; `docs/bad-inputs.md`, "Hostile and careless input"), sections 3 (honest outcomes) and 4 (messages that name the cause).
//! One `#[test]` per case.
//!
//! Each test works in its own temporary folder (`tests/hostile/mod.rs`):
//! `work/` (the current folder of the run, holding the inputs and the
//! results) beside `outside/` (files a bad input might try to reach). Every
//! test checks that nothing outside `work/` changed, and the file tests also
//! that nothing in `work/` changed but what they name.

use crate::hostile;

use hostile::*;
use serde_json::json;

// ---- 3. Honest outcomes ------------------------------------------------

#[test]
fn optimisation_with_every_evaluation_failing_exits_non_zero() {
    let s = Sandbox::new("opt-all-fail");
    let mut o = optimisation(&s);
    // Every value of the variable is past the RK4 stability limit.
    o["variables"] = json!([ { "path": "time_step", "lower": 0.05, "upper": 0.1 } ]);
    s.write("opt.json", &o);
    let out = s.run(&["optimize", "-q", "opt.json"]);
    refused(&out, "no evaluation succeeded: all 3 failed");
    assert!(!String::from_utf8_lossy(&out.stdout).contains("Solver converged"));
    s.check_outside();
}

#[test]
fn optimisation_speed_past_the_model_is_refused() {
    let s = Sandbox::new("opt-speed");
    let mut o = optimisation(&s);
    o["speeds"] = json!([1e308]);
    s.write("opt.json", &o);
    refused(
        &s.run(&["optimize", "-q", "opt.json"]),
        "speeds[0]: must be at most 1000 km/h, got 1e308",
    );
    s.check_outside();
}

#[test]
fn weighted_metric_of_zero_weights_is_refused() {
    let s = Sandbox::new("opt-weights");
    let mut o = optimisation(&s);
    o["metric"] = json!({ "weighted": { "delta_f": 0 } });
    s.write("opt.json", &o);
    refused(
        &s.run(&["optimize", "-q", "opt.json"]),
        "metric.weighted: the weights must not all be 0",
    );
    s.check_outside();
}

#[test]
fn zero_threads_are_refused_everywhere() {
    let s = Sandbox::new("threads0");
    s.write("study.json", &stiffness_study());
    s.write("opt.json", &optimisation(&s));
    for args in [
        &["run", "study.json", "--threads", "0"][..],
        &["optimize", "-q", "opt.json", "--threads", "0"][..],
    ] {
        let o = s.run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains("must be between 1 and 1024"),
            "{}",
            stderr(&o)
        );
    }
    s.check_outside();
}

#[test]
fn column_of_an_unknown_output_is_refused_at_load() {
    let s = Sandbox::new("col-output");
    let mut st = stiffness_study();
    st["columns"][0]["output"] = json!("k_average");
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json"]),
        "columns[0].output: the `stiffness` analysis has no output `k_average`",
    );
    assert!(!s.work().join("results/study").exists());
    s.check_outside();
}

#[test]
fn column_of_a_missing_pantograph_is_refused_at_load() {
    let s = Sandbox::new("col-pantograph");
    let _ = short_system(&s);
    let st = json!({
        "title": "t", "source": "none", "base": "short.json",
        "analysis": { "kind": "time" },
        "columns": [ { "label": "ΔF", "output": "delta_f", "pantograph": 1 } ]
    });
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json"]),
        "columns[0].pantograph: a point's system has 1 pantograph(s)",
    );
    s.check_outside();
}

#[test]
fn study_with_every_point_failing_exits_non_zero() {
    let s = Sandbox::new("study-all-fail");
    let _ = short_system(&s);
    let st = json!({
        "title": "t", "source": "none", "base": "short.json",
        "axes": [ { "name": "dt", "path": "time_step", "values": [0.05, 0.1] } ],
        "analysis": { "kind": "time" },
        "columns": [ { "label": "ΔF", "output": "delta_f" } ]
    });
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json"]),
        "study: every one of its 2 points failed",
    );
    s.check_outside();
}

#[test]
fn unstable_closed_loop_response_warns() {
    let s = Sandbox::new("freq-unstable");
    let mut v = baseline();
    v["pantographs"][0]["feedback"] = json!({ "c4": -1e4 });
    s.write("unstable.json", &v);
    let o = s.run(&["freq", "unstable.json"]);
    ok(&o);
    assert!(
        stderr(&o).contains("warning: the closed loop is unstable"),
        "{}",
        stderr(&o)
    );
    s.check_outside();
}

#[test]
fn history_every_zero_is_refused() {
    let s = Sandbox::new("every0");
    let sys = short_system(&s);
    refused(
        &s.run(&[
            "simulate",
            sys.to_str().unwrap(),
            "--history",
            "h.csv",
            "--history-every",
            "0",
        ]),
        "--history-every: must be at least 1",
    );
    assert!(!s.work().join("h.csv").exists());
    s.check_outside();
}

#[test]
fn shapes_at_without_shapes_is_refused() {
    let s = Sandbox::new("shapes-at-alone");
    let o = s.run(&["simulate", "systems/baseline.json", "--shapes-at", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--shapes <FILE.csv>"), "{}", stderr(&o));
    s.check_outside();
}

// ---- 4. Messages that name the cause -------------------------------------

#[test]
fn indefinite_stiffness_names_its_inputs() {
    let s = Sandbox::new("indefinite");
    let mut v = baseline();
    for wire in ["messenger", "contact_wire"] {
        v["catenary"][wire]["tension"] = json!(1e-9);
        v["catenary"][wire]["bending_stiffness"] = json!(0);
    }
    v["catenary"]["layout"]["dropper_stiffness"] = json!(1e12);
    v["catenary"]["layout"]["tower_stiffness"] = json!(1e12);
    s.write("indefinite.json", &v);
    let o = s.run(&["simulate", "indefinite.json"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("the stiffest tower (1e12 N/m) is 4.0e22 times the messenger's own stiffness"),
        "{e}"
    );
    assert!(e.contains("messenger.tension = 1e-9 N"), "{e}");
    s.check_outside();
}

#[test]
fn optimisation_parse_error_is_printed_once() {
    let s = Sandbox::new("opt-parse");
    std::fs::write(s.work().join("opt.json"), "{\"system\":").unwrap();
    let o = s.run(&["optimize", "opt.json"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(e.matches("EOF while parsing").count(), 1, "{e}");
    let o = s.run(&["optimize", "missing.json"]);
    assert_eq!(
        stderr(&o).matches("No such file or directory").count(),
        1,
        "{}",
        stderr(&o)
    );
    s.check_outside();
}

#[test]
fn huge_frequency_names_the_option() {
    let s = Sandbox::new("freq-at");
    refused(
        &s.run(&["freq", "systems/baseline.json", "--at", "1e308"]),
        "--at: must be at most 1e9 Hz",
    );
    s.check_outside();
}
