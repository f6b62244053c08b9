//! End-to-end, through the real binary: Bode figures (`pancat freq --plot`
//! and a study's `bode` figure) are drawn by the one figure layer —
//! magnitudes in dB, unwrapped phases in degrees, axes with units — and a
//! contact-force history marks the pantograph's passages under supports.

use std::path::{Path, PathBuf};

use crate::common;
use common::pancat_status as pancat;

fn scratch(name: &str) -> PathBuf {
    common::scratch("figures", name)
}

/// The texts of an SVG's `<text>` elements.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// The numbers among an SVG's texts (tick labels).
fn numbers(svg: &str) -> Vec<f64> {
    texts(svg).iter().filter_map(|t| t.parse().ok()).collect()
}

fn count(texts: &[String], s: &str) -> usize {
    texts.iter().filter(|t| t.contains(s)).count()
}

#[test]
fn freq_plot_is_a_bode_figure_in_db_and_degrees() {
    let dir = scratch("freq");
    let svg_path = dir.join("bode.svg");
    let svg_arg = svg_path.to_str().unwrap();
    let args = [
        "freq",
        "studies/systems/baseline.json",
        "--from",
        "0.3",
        "--to",
        "20",
        "--points",
        "80",
    ];
    let (code, out, err) = pancat(&[&args[..], &["--json", "--plot", svg_arg]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(&format!("wrote {svg_arg}")), "{err}");
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    let t = texts(&svg);
    // Two magnitude panels and the phase panel, each with its axes.
    assert_eq!(count(&t, "|F/y_cat| (dB re 1 N/m)"), 1, "{t:?}");
    assert_eq!(count(&t, "|y/y_cat| (dB re 1 m/m)"), 1, "{t:?}");
    assert_eq!(count(&t, "phase (deg)"), 1, "{t:?}");
    assert_eq!(count(&t, "frequency (Hz)"), 3, "{t:?}");
    for legend in ["contact force", "head", "frame"] {
        assert_eq!(t.iter().filter(|x| *x == legend).count(), 2, "{legend}");
    }
    // Frequency ticks below 1 Hz are labelled, as plain numbers.
    assert!(t.iter().any(|x| x == "0.5"), "{t:?}");
    assert!(!t.iter().any(|x| x.ends_with(".0")), "{t:?}");
    // The phases are unwrapped: the response's phases (in (−180, 180])
    // wrap between 0.3 and 20 Hz, the figure's axis goes below −180°.
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = report["response"]["rows"].as_array().unwrap();
    let phases: Vec<f64> = rows
        .iter()
        .map(|r| r["frame"]["phase_deg"].as_f64().unwrap())
        .collect();
    assert!(phases.iter().all(|p| (-180.0..=180.0).contains(p)));
    assert!(
        phases.windows(2).any(|w| (w[1] - w[0]).abs() > 180.0),
        "the frame's phase should wrap in this range: {phases:?}"
    );
    let lowest = numbers(&svg).into_iter().fold(f64::INFINITY, f64::min);
    assert!(lowest < -180.0, "lowest tick {lowest}");
    // The magnitudes are in dB: the highest |F/y_cat| is above 10⁵ N/m
    // (100 dB); no tick label is that large.
    let peak = rows
        .iter()
        .map(|r| r["contact_force"]["magnitude"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(peak > 1e5, "{peak}");
    let highest = numbers(&svg).into_iter().fold(f64::NEG_INFINITY, f64::max);
    assert!(highest < 200.0, "highest tick {highest}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn freq_plot_needs_two_frequencies() {
    let dir = scratch("one");
    let svg = dir.join("one.svg");
    let (code, _, err) = pancat(&[
        "freq",
        "studies/systems/baseline.json",
        "--at",
        "2",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("--plot needs at least two frequencies"),
        "{err}"
    );
    assert!(!svg.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

fn run_study(study: &str, results: &Path) {
    let (code, _, err) = pancat(&["-q", "run", study, "--results", results.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_study_bode_figure_has_db_magnitude_and_phase_panels() {
    let dir = scratch("study-bode");
    run_study("studies/05-mass-frequency.json", &dir);
    let svg = std::fs::read_to_string(dir.join("05-mass-frequency/bode-mass.svg")).unwrap();
    let t = texts(&svg);
    assert_eq!(count(&t, "|F/y_cat| (dB re 1 N/m)"), 1, "{t:?}");
    assert_eq!(count(&t, "phase (deg)"), 1, "{t:?}");
    assert_eq!(count(&t, "frequency (Hz)"), 2, "{t:?}");
    // The thesis's values as dots in the magnitude panel's legend only.
    assert!(count(&t, "thesis, ") >= 1, "{t:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_contact_force_history_marks_the_supports() {
    // Study 28's history: the baseline catenary (196.6 m in 3 spans: towers
    // at 65.53 and 131.07 m), 170 km/h from 0: passages at 1.388 s and
    // 2.776 s of the 3 s run.
    let dir = scratch("history");
    run_study("studies/28-convergence.json", &dir);
    let svg = std::fs::read_to_string(dir.join("28-convergence/contact-force-vs-sine-terms.svg"))
        .unwrap();
    let t = texts(&svg);
    assert_eq!(
        count(
            &t,
            "grey lines: the pantograph under a support, ticks: under a dropper"
        ),
        1,
        "{t:?}"
    );
    // Support lines: dark grey, two of them in the 3 s window.
    let supports = svg.matches(r##"stroke="#6E6E6E""##).count();
    assert_eq!(supports, 2, "support lines");
    // Markers on the convergence sweep's points: open circles.
    let sweep =
        std::fs::read_to_string(dir.join("28-convergence/delta-f-vs-sine-terms.svg")).unwrap();
    assert!(
        sweep.matches("<circle").count() >= 8,
        "markers on the sweep"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
