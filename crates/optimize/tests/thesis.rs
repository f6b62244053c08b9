//! The thesis's design problems (Sections 3.4.5, 3.5, 3.6) solved by search,
//! from the study files in `studies/optimize/`, with smaller iteration caps
//! than the recorded runs (`results/optimize/`) so each test stays short.
//! The bounds checked are the thesis's published figures, unchanged.

use crate::common;

use common::study_file;

use pancat_optimize::method::{GridPoints, GridThenNelderMeadSettings};
use pancat_optimize::progress::NoProgress;
use pancat_optimize::report::StudyReport;
use pancat_optimize::{GridSettings, Method, NelderMeadSettings, Study};

/// Runs a study file with a smaller grid and iteration cap.
fn run(name: &str, points: GridPoints, max_iters: u64) -> StudyReport {
    let mut study = Study::from_file(&study_file(name)).unwrap();
    study.spec.method = Method::GridThenNelderMead(GridThenNelderMeadSettings {
        grid: GridSettings { points },
        nelder_mead: NelderMeadSettings {
            max_iters,
            tolerance: 0.01,
            initial_step: None,
            restarts: 0,
        },
    });
    let report = study.run(&NoProgress).unwrap().report;
    eprintln!("{}", report.to_text());
    report
}

fn param(r: &StudyReport, path: &str) -> f64 {
    r.parameters
        .iter()
        .find(|p| p.path == path)
        .map(|p| p.value)
        .unwrap_or_else(|| panic!("no parameter {path}"))
}

#[test]
fn optimum_passive_pantograph_beats_the_ideal_one_at_170() {
    let r = run("passive-170.json", GridPoints::Uniform(4), 120);
    let best = &r.best;
    assert!(!best.is_failed());
    let df = best.speeds[0].delta_f;
    assert_eq!(best.speeds[0].separations, 0);
    // Table 3.19: the thesis's ideal pantograph, 72.6 N.
    assert!(df <= 72.6, "ΔF {df} N");
    // The same objective on the thesis's ideal pantograph (our model).
    let ideal = &r.comparisons[0];
    assert!(ideal.name.starts_with("ideal"));
    assert!(
        df < ideal.evaluation.cost,
        "{df} vs ideal {}",
        ideal.evaluation.cost
    );
    // Within the thesis's ranges, B_f = 0, no stiffness to ground.
    assert!((1750.0..=15000.0).contains(&param(&r, "pantographs[0].head_stiffness")));
    assert!((50.0..=1000.0).contains(&param(&r, "pantographs[0].head_damping")));
    assert!(param(&r, "pantographs[0].series_suspension.stiffness") <= 2500.0);
    assert!(param(&r, "pantographs[0].series_suspension.damping") <= 250.0);
    assert_eq!(param(&r, "pantographs[0].frame_damping"), 0.0);
    assert_eq!(param(&r, "pantographs[0].frame_stiffness"), 0.0);
}

#[test]
fn robust_passive_pantograph_over_three_speeds() {
    let r = run("robust-135-170-225.json", GridPoints::Uniform(3), 80);
    let best = &r.best;
    assert!(!best.is_failed());
    assert_eq!(r.speeds, vec![135.0, 170.0, 225.0]);
    assert!(best.speeds.iter().all(|s| s.separations == 0));
    let worst = best.speeds.iter().map(|s| s.delta_f).fold(0.0, f64::max);
    assert_eq!(worst, best.cost);
    // Table 3.19: the ideal pantograph's worst case is 119 N (225 km/h).
    assert!(worst <= 119.0, "worst ΔF {worst} N");
    // And the thesis's ideal pantograph through the same objective is worse.
    let ideal = &r.comparisons[0];
    assert!(worst < ideal.evaluation.cost);
    // At 170 and 225 km/h the robust optimum is below the thesis's figures too.
    assert!(best.speeds[1].delta_f <= 72.6 && best.speeds[2].delta_f <= 119.0);
}

#[test]
fn reduced_active_law_beats_the_thesis_gain() {
    let r = run("active-170.json", GridPoints::PerVariable(vec![16, 3]), 60);
    let best = &r.best;
    assert!(!best.is_failed());
    let df = best.speeds[0].delta_f;
    // Table 3.21: k = 70,000 N/m, B_f = 250 N·s/m give 54.7 N.
    assert!(df <= 54.7, "ΔF {df} N");
    let thesis = &r.comparisons[0];
    assert!(df < thesis.evaluation.cost);
    let k = param(&r, "pantographs[0].feedback.c3");
    assert_eq!(param(&r, "pantographs[0].feedback.c1"), -k);
    assert_eq!(param(&r, "pantographs[0].feedback.c2"), 0.0);
    assert_eq!(param(&r, "pantographs[0].feedback.c4"), 0.0);
    assert!(param(&r, "pantographs[0].frame_damping") <= 250.0);
    assert!(best.speeds[0].actuator_force.is_some());
}
