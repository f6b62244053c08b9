//! Objectives and constraints on the filtered contact-force statistics:
//! σ, Fm − 3σ (maximised), the statistical range and the loss-of-contact
//! percentage, checked against a direct run of the same system.

use std::path::Path;

use pancat_optimize::progress::NoProgress;
use pancat_optimize::Study;
use pancat_sim::{simulate, RunOptions, System, SystemSpec};
use serde_json::{json, Value};

fn systems() -> &'static Path {
    Path::new(pancat_sim::reference::SYSTEMS_DIR)
}

fn study(v: &Value) -> Result<Study, pancat_optimize::OptimizeError> {
    Study::from_json(&v.to_string(), systems(), Some("test".into()))
}

/// The baseline's statistics at `speed` from a direct run.
fn direct(speed: f64) -> pancat_sim::ContactStatistics {
    let text = std::fs::read_to_string(systems().join("baseline.json")).unwrap();
    let mut spec = SystemSpec::from_json(&text).unwrap();
    spec.speed_kmh = speed;
    let sys = System::from_spec(&spec).unwrap();
    let opts = RunOptions {
        statistics: true,
        ..Default::default()
    };
    simulate(&sys, &opts).unwrap().pantographs[0]
        .statistics
        .clone()
        .unwrap()
}

fn compare_baseline(metric: Value, constraints: Value) -> pancat_optimize::problem::Evaluation {
    let v = json!({
        "system": "baseline.json",
        "variables": [{ "path": "pantographs[0].head_damping", "lower": 50, "upper": 300 }],
        "speeds": [150, 170],
        "metric": metric,
        "statistic_constraints": constraints,
        "penalty": { "per_second": 0, "per_separation": 0 },
        "compare": [{ "name": "baseline", "system": "baseline.json" }]
    });
    let s = study(&v).unwrap();
    s.comparisons().unwrap().remove(0).evaluation
}

#[test]
fn statistics_metrics_are_the_statistics_of_the_run() {
    let (s150, s170) = (direct(150.0), direct(170.0));
    let cases: [(Value, [f64; 2]); 4] = [
        (json!("filtered_std"), [s150.std, s170.std]),
        (
            json!("statistical_min"),
            [-s150.statistical_min, -s170.statistical_min],
        ),
        (
            json!("statistical_range"),
            [
                s150.statistical_max - s150.statistical_min,
                s170.statistical_max - s170.statistical_min,
            ],
        ),
        (
            json!({"weighted": {"statistical_max": 1.0, "loss_of_contact_percent": 10.0}}),
            [
                s150.statistical_max + 10.0 * s150.loss_of_contact_percent,
                s170.statistical_max + 10.0 * s170.loss_of_contact_percent,
            ],
        ),
    ];
    for (metric, want) in cases {
        let e = compare_baseline(metric.clone(), json!([]));
        assert!(e.failure.is_none(), "{metric}: {:?}", e.failure);
        for (o, w) in e.speeds.iter().zip(want) {
            assert_eq!(o.metric, w, "{metric} at {} km/h", o.speed_kmh);
        }
        // Worst case over the speeds.
        assert_eq!(e.cost, want[0].max(want[1]));
    }
    // Fm − 3σ maximised: the worst speed is 170 km/h, where it is negative.
    assert!(s170.statistical_min < 0.0 && s150.statistical_min > 0.0);
}

#[test]
fn loss_of_contact_percent_is_an_objective() {
    let e = compare_baseline(json!("loss_of_contact_percent"), json!([]));
    assert_eq!(e.speeds[1].metric, direct(170.0).loss_of_contact_percent);
}

#[test]
fn a_broken_statistic_constraint_fails_the_point() {
    // The baseline's Fm − 3σ is below 0 at 170 km/h: infeasible.
    let e = compare_baseline(
        json!("delta_f"),
        json!([{ "statistic": "statistical_min", "lower": 0 }]),
    );
    let why = e.failure.expect("infeasible");
    assert!(
        why.contains("statistical_min") && why.contains("170 km/h"),
        "{why}"
    );
    // A constraint that holds leaves ΔF as it was.
    let e = compare_baseline(
        json!("delta_f"),
        json!([{ "statistic": "loss_of_contact_percent", "upper": 0 }]),
    );
    assert!(e.failure.is_none(), "{:?}", e.failure);
}

#[test]
fn bad_statistic_constraints_are_refused() {
    let base = |c: Value| {
        json!({
            "system": "baseline.json",
            "variables": [{ "path": "pantographs[0].head_damping", "lower": 50, "upper": 300 }],
            "statistic_constraints": c
        })
    };
    let cases = [
        (
            json!([{ "statistic": "statistical_min" }]),
            "statistic_constraints[0]: needs `lower`, `upper` or both",
        ),
        (
            json!([{ "statistic": "std", "lower": 30, "upper": 20 }]),
            "statistic_constraints[0]: lower (30) must not exceed upper (20)",
        ),
        (
            json!([{ "statistic": "sigma", "lower": 0 }]),
            "unknown variant `sigma`",
        ),
    ];
    for (c, want) in cases {
        let err = study(&base(c.clone())).unwrap_err().to_string();
        assert!(err.contains(want), "{c}: `{err}`");
    }
}

#[test]
fn a_search_can_maximise_the_statistical_minimum() {
    let v = json!({
        "system": "baseline.json",
        "variables": [{ "path": "pantographs[0].head_damping", "lower": 50, "upper": 600, "initial": 130 }],
        "speeds": [170],
        "metric": "statistical_min",
        "method": { "nelder_mead": { "max_iters": 15 } }
    });
    let out = study(&v).unwrap().run(&NoProgress).unwrap();
    let best = &out.report.best.speeds[0];
    let st = best.statistics.as_ref().unwrap();
    assert_eq!(best.metric, -st.statistical_min);
    // Better than the baseline's own head damping (130 N·s/m).
    assert!(st.statistical_min > direct(170.0).statistical_min);
}
