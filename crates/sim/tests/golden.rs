//! The golden digest as a test: the histories and ΔF of the thesis's
//! systems, and of variants that exercise every element of the two-mass
//! pantograph (one-way dampers on both links, a frame spring, stops, an
//! air-cylinder suspension and feedback together), must stay what they were
//! when the digest below was recorded, to a stated tolerance. A change that
//! moves any of these numbers by more than rounding fails here, and must say
//! so in its commit (regenerate the digest with `PANCAT_WRITE_GOLDEN=1` and
//! results/ with `pancat run --all`).
//!
//! The digest (tests/golden/thesis-histories.json) holds every pantograph's
//! ΔF and every [`EVERY`]-th sample of t, x, y_cat, y_head, y_frame,
//! f_contact and f_actuator. A value must agree to [`TOLERANCE`] of the
//! largest magnitude its column has in that case (ΔF: of itself). The
//! tolerance admits what is rounding: fused or unfused multiply–adds
//! (processors with and without FMA), another eigen-solver's last bits, the
//! order of the RK4 update's sums — about 1e-13 to 1e-11 here — and refuses
//! a change of the model: evaluating the mode shapes exactly instead of
//! interpolating them moved these numbers by 3e-8 to 2e-7 (issue 15).
//! Recorded with exact mode shapes (commit "sim: exact mode shapes along the
//! path…").

use crate::common;

use pancat_sim::{simulate, RunOptions, System, SystemSpec};
use serde_json::{json, Value};

/// Agreement asked, relative to each column's largest magnitude.
const TOLERANCE: f64 = 1e-9;

/// Every this many samples are kept in the digest.
const EVERY: usize = 50;

const COLUMNS: [&str; 7] = [
    "t",
    "x",
    "y_cat",
    "y_head",
    "y_frame",
    "f_contact",
    "f_actuator",
];

/// The cases: every system file (baseline and aluminium at three speeds),
/// two pantographs with stops and sag, and an everything-at-once variant.
fn cases() -> Vec<(String, SystemSpec)> {
    let mut cases: Vec<(String, SystemSpec)> = Vec::new();
    for f in ["baseline", "aluminium"] {
        for v in [135.0, 170.0, 185.0] {
            let mut s = common::system(f);
            s.speed_kmh = v;
            cases.push((format!("{f} {v}"), s));
        }
    }
    for f in [
        "active-improved",
        "active",
        "baseline-two-pantographs",
        "ideal",
        "lqr-full-state",
    ] {
        cases.push((f.to_string(), common::system(f)));
    }
    // Two pantographs, one with stops, sagged, M = 23 (not a multiple of 4).
    let s = pancat_sim::reference::variants::two_pantographs_sagged(common::system("baseline"));
    cases.push(("two pantographs".into(), s));
    // Every element of the two-mass model at once, with the stops engaging.
    let s = pancat_sim::reference::variants::every_element(common::system("baseline"));
    cases.push(("all elements".into(), s));
    cases
}

/// One case's digest: ΔF per pantograph and the kept samples' columns.
fn digest(spec: &SystemSpec) -> Value {
    let sys = System::from_spec(spec).unwrap();
    let r = simulate(
        &sys,
        &RunOptions {
            history_every: Some(1),
            ..Default::default()
        },
    )
    .unwrap();
    let samples = &r.history.as_ref().unwrap().samples;
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); COLUMNS.len()];
    for s in samples.iter().step_by(EVERY) {
        let v = [
            s.t,
            s.x,
            s.y_cat,
            s.y_head,
            s.y_frame,
            s.f_contact,
            s.f_actuator,
        ];
        for (c, x) in columns.iter_mut().zip(v) {
            c.push(x);
        }
    }
    json!({
        "delta_f_N": r.pantographs.iter().map(|m| m.delta_f).collect::<Vec<_>>(),
        "samples": samples.len(),
        "columns": COLUMNS.iter().zip(columns).map(|(n, c)| (n.to_string(), json!(c))).collect::<serde_json::Map<_, _>>(),
    })
}

fn path() -> String {
    format!(
        "{}/tests/golden/thesis-histories.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .map(|a| a.iter().filter_map(Value::as_f64).collect())
        .unwrap_or_default()
}

/// Where `now` differs from `then` by more than the tolerance.
fn differences(name: &str, then: &Value, now: &Value) -> Vec<String> {
    let mut out = Vec::new();
    let (a, b) = (numbers(&then["delta_f_N"]), numbers(&now["delta_f_N"]));
    if a.len() != b.len()
        || a.iter()
            .zip(&b)
            .any(|(x, y)| (x - y).abs() > TOLERANCE * x.abs())
    {
        out.push(format!("{name}: ΔF {b:?}, recorded {a:?}"));
    }
    if then["samples"] != now["samples"] {
        out.push(format!(
            "{name}: {} samples, recorded {}",
            now["samples"], then["samples"]
        ));
    }
    for c in COLUMNS {
        let (a, b) = (numbers(&then["columns"][c]), numbers(&now["columns"][c]));
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max);
        if a.len() != b.len() || worst > TOLERANCE * scale {
            out.push(format!(
                "{name}: {c} differs by {worst:e} (scale {scale:e}, tolerance {:e})",
                TOLERANCE * scale
            ));
        }
    }
    out
}

#[test]
fn thesis_systems_unchanged_to_the_tolerance() {
    let now: serde_json::Map<String, Value> =
        cases().into_iter().map(|(n, s)| (n, digest(&s))).collect();
    if std::env::var_os("PANCAT_WRITE_GOLDEN").is_some() {
        let text = serde_json::to_string_pretty(&Value::Object(now)).unwrap() + "\n";
        std::fs::write(path(), text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(path()).expect("the recorded digest");
    let then: serde_json::Map<String, Value> = serde_json::from_str(&text).unwrap();
    let mut failures = Vec::new();
    for (name, d) in &now {
        match then.get(name) {
            Some(t) => failures.extend(differences(name, t, d)),
            None => failures.push(format!("{name}: no recorded digest")),
        }
    }
    assert_eq!(then.len(), now.len(), "cases recorded and now");
    assert!(failures.is_empty(), "histories changed: {failures:#?}");
}

/// The comparison itself: a change of one part in 1e8 (the size of the
/// interpolation error that exact shapes removed) is caught, one of 1e-12
/// is not.
#[test]
fn the_tolerance_refuses_a_model_change_and_admits_rounding() {
    let then = digest(&common::system("baseline"));
    let scaled = |f: f64| {
        let mut v = then.clone();
        for c in COLUMNS {
            let col: Vec<f64> = numbers(&v["columns"][c]).iter().map(|x| x * f).collect();
            v["columns"][c] = json!(col);
        }
        v
    };
    assert!(differences("b", &then, &scaled(1.0 + 1e-12)).is_empty());
    assert!(!differences("b", &then, &scaled(1.0 + 1e-8)).is_empty());
}
