//! End-to-end: the real `pancat` binary on hostile and careless inputs
//! (issue 14; `docs/bad-inputs.md`, "Hostile and careless input"), section 2 (bounded work and memory).
//! One `#[test]` per case.
//!
//! Each test works in its own temporary folder (`tests/hostile/mod.rs`):
//! `work/` (the current folder of the run, holding the inputs and the
//! results) beside `outside/` (files a bad input might try to reach). Every
//! test checks that nothing outside `work/` changed, and the file tests also
//! that nothing in `work/` changed but what they name.

use crate::hostile;

use hostile::*;
use serde_json::{json, Value};

// ---- 2. Bounded work and memory ----------------------------------------

#[test]
fn endless_input_is_refused() {
    let s = Sandbox::new("devzero");
    refused(
        &s.run(&["simulate", "/dev/zero"]),
        "larger than the 64 MiB an input file may have",
    );
    s.check_outside();
}

#[test]
fn modes_points_are_bounded() {
    let s = Sandbox::new("modes-points");
    refused(
        &s.run(&[
            "modes",
            "systems/baseline.json",
            "--shapes",
            "m.csv",
            "--points",
            "1000000000",
        ]),
        "--points: 1000000000 positions is more than the 100000 allowed",
    );
    assert!(!s.work().join("m.csv").exists());
    s.check_outside();
}

#[test]
fn stiffness_points_are_bounded() {
    let s = Sandbox::new("stiff-points");
    refused(
        &s.run(&[
            "stiffness",
            "systems/baseline.json",
            "--points",
            "1000000000",
        ]),
        "--points: 1000000000 positions is more than the 1000000 allowed",
    );
    s.check_outside();
}

#[test]
fn freq_points_are_bounded() {
    let s = Sandbox::new("freq-points");
    refused(
        &s.run(&["freq", "systems/baseline.json", "--points", "1000000000"]),
        "--points: 1000000000 frequencies is more than the 100000 allowed",
    );
    s.check_outside();
}

#[test]
fn shape_times_are_bounded() {
    let s = Sandbox::new("shapes-at");
    let times: Vec<String> = (0..1001).map(|i| format!("{}", i as f64 * 1e-3)).collect();
    refused(
        &s.run(&[
            "simulate",
            "systems/baseline.json",
            "--shapes",
            "s.csv",
            "--shapes-at",
            &times.join(","),
        ]),
        "--shapes-at: 1001 times is more than the 1000 allowed",
    );
    s.check_outside();
}

#[test]
fn pantograph_count_is_bounded() {
    let s = Sandbox::new("pantographs");
    let mut v = baseline();
    let p = v["pantographs"][0].clone();
    v["pantographs"] = Value::Array(vec![p; 101]);
    s.write("many.json", &v);
    refused(
        &s.run(&["simulate", "many.json"]),
        "pantographs: at most 100 pantographs, got 101",
    );
    s.check_outside();
}

#[test]
fn riccati_size_is_bounded() {
    let s = Sandbox::new("riccati");
    let n = 201;
    let eye: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    let b: Vec<Vec<f64>> = (0..n).map(|_| vec![1.0]).collect();
    s.write(
        "big.json",
        &json!({ "a": eye, "b": b, "q": eye, "r": [[1.0]] }),
    );
    refused(&s.run(&["lqr", "big.json"]), "at most 200 states");
    s.check_outside();
}

#[test]
fn optimisation_work_is_bounded() {
    let s = Sandbox::new("opt-work");
    let mut o = optimisation(&s);
    o["method"] = json!({ "grid": { "points": 1000000 } });
    o["speeds"] = json!((0..100).map(|i| 100.0 + i as f64).collect::<Vec<f64>>());
    s.write("opt.json", &o);
    refused(
        &s.run(&["optimize", "-q", "opt.json"]),
        "integration steps, more than the 2e10 allowed",
    );
    s.check_outside();
}

#[test]
fn study_points_are_bounded_before_any_work() {
    let s = Sandbox::new("study-points");
    let mut st = stiffness_study();
    let values: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-4).collect();
    st["axes"] = json!([
        { "name": "sag", "path": "catenary.sag", "values": values },
        { "name": "speed", "path": "speed_kmh", "values": values }
    ]);
    st["figures"] = json!([]);
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json"]),
        "1000 × 1000 = 1000000 points",
    );
    s.check_outside();
}

#[test]
fn thread_count_is_bounded() {
    let s = Sandbox::new("threads");
    s.write("study.json", &stiffness_study());
    let o = s.run(&["run", "study.json", "--threads", "50000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("must be between 1 and 1024"),
        "{}",
        stderr(&o)
    );
    s.check_outside();
}
