//! Runs in lanes ([`pancat_sim::simulate_batch`]) give each run's report
//! exactly as alone: every metric to the bit (the reports' debug forms,
//! which print each `f64` so that it reads back to the same bits, are
//! equal), in every branch of the lane step — contact lost and regained,
//! the monitors in lanes or (windows that differ) one by one,
//! a pre-sag, stops, a series suspension, active pantographs, a start off
//! the catenary and a run leaving it — and in groups that cannot go in
//! lanes. (Runs that end
//! early in a batch, which a passive pantograph's cannot with valid input,
//! are tested in `run/batch.rs`.)

use std::sync::Arc;

use pancat_sim::run::groups_in_lanes;
use pancat_sim::spec::{SeriesSuspensionSpec, StopsSpec};
use pancat_sim::{simulate, simulate_batch, Catenary, Modes, RunOptions, System, SystemSpec};

use crate::common;

/// Runs `specs` (one catenary) alone and as a batch, and checks the
/// reports are the same and that `lanes` groups went in lanes.
fn check(name: &str, specs: &[SystemSpec], lanes: usize) {
    check_with(name, specs, lanes, &RunOptions::default());
}

/// [`check`] with the options `opts`.
fn check_with(name: &str, specs: &[SystemSpec], lanes: usize, opts: &RunOptions) {
    let catenary = Catenary::from_spec(&specs[0].catenary, "catenary").unwrap();
    let modes = Arc::new(Modes::compute(&catenary).unwrap());
    let systems: Vec<System> = specs
        .iter()
        .map(|s| System::with_modes(s, modes.clone()).unwrap())
        .collect();
    let refs: Vec<&System> = systems.iter().collect();
    let before = groups_in_lanes();
    let batch = simulate_batch(&refs, opts);
    assert_eq!(groups_in_lanes() - before, lanes, "{name}: groups in lanes");
    assert_eq!(batch.len(), systems.len());
    for (i, (sys, b)) in systems.iter().zip(&batch).enumerate() {
        let report = simulate(sys, opts).unwrap();
        if opts.statistics {
            // (Statistics there to compare, with a support in the window.)
            let st = report.pantographs[0].statistics.as_ref();
            let uplift = st.and_then(|st| st.support_uplift_max);
            assert!(uplift.is_some(), "{name}: run {i} has no support uplift");
        }
        let alone = format!("{report:?}");
        let together = format!("{:?}", b.as_ref().unwrap());
        assert_eq!(alone, together, "{name}: run {i}");
    }
}

/// `base` with its pantograph changed by `vary(i, spec)` for i in 0..n.
fn variants(base: &SystemSpec, n: usize, vary: impl Fn(usize, &mut SystemSpec)) -> Vec<SystemSpec> {
    (0..n)
        .map(|i| {
            let mut s = base.clone();
            vary(i, &mut s);
            s
        })
        .collect()
}

#[test]
fn batched_runs_match_single_runs() {
    // A search's candidates: two groups and one left over.
    let ideal = common::system("ideal");
    let specs = variants(&ideal, 9, |i, s| {
        let p = &mut s.pantographs[0];
        p.head_stiffness = Some(2000.0 + 1500.0 * i as f64);
        p.head_damping = 50.0 + 100.0 * i as f64;
        p.series_suspension.as_mut().unwrap().damping = 20.0 + 25.0 * i as f64;
    });
    check("ideal, candidates", &specs, 2);

    // Losses of contact, the uplift and the shoe varied.
    let mut fast = common::system("baseline");
    fast.speed_kmh = 185.0;
    let specs = variants(&fast, 4, |i, s| {
        s.pantographs[0].uplift_force = 70.0 + 10.0 * i as f64;
        s.pantographs[0].shoe_stiffness = 60000.0 + 10000.0 * i as f64;
    });
    check("baseline 185 km/h", &specs, 1);

    // A pre-sag and stops, which engage in some runs and not others.
    let mut modern = common::system("modern-high-speed");
    modern.catenary.sine_terms = 200;
    // (Modes up to 6 Hz: fewer than the lanes' most.)
    modern.catenary.modes = pancat_sim::spec::ModeSelection::MaxFrequencyHz(6.0);
    modern.pantographs = common::system("baseline").pantographs;
    let specs = variants(&modern, 4, |i, s| {
        s.pantographs[0].stops = Some(StopsSpec {
            lower: -0.001 - 0.002 * i as f64,
            upper: 0.001 + 0.002 * i as f64,
            ..Default::default()
        });
    });
    check("modern, pre-sag, stops", &specs, 1);

    // Windows that differ (the monitors then go one by one).
    let specs = variants(&fast, 4, |i, s| s.window.start = 0.3 + 0.2 * i as f64);
    check("windows", &specs, 1);

    // Active pantographs, their gains varied (the actuator force in every
    // stage and in the monitors).
    let active = common::system("active");
    let specs = variants(&active, 4, |i, s| {
        let fb = s.pantographs[0].feedback.as_mut().unwrap();
        fb.c1 = -40000.0 - 20000.0 * i as f64;
        fb.c3 = 40000.0 + 20000.0 * i as f64;
        fb.c2 = 50.0 * i as f64;
        fb.c4 = -30.0 * i as f64;
    });
    check("active, gains", &specs, 1);

    // The statistics (EN 50317's samples and the uplift at the watched
    // supports), with contact lost, with a pre-sag and stops, and with
    // active pantographs.
    let with_statistics = RunOptions {
        statistics: true,
        ..RunOptions::default()
    };
    let specs = variants(&fast, 4, |i, s| {
        s.pantographs[0].uplift_force = 70.0 + 10.0 * i as f64;
    });
    check_with("statistics, 185 km/h", &specs, 1, &with_statistics);
    let specs = variants(&modern, 4, |i, s| {
        s.pantographs[0].stops = Some(StopsSpec {
            lower: -0.001 - 0.002 * i as f64,
            upper: 0.001 + 0.002 * i as f64,
            ..Default::default()
        });
    });
    check_with("statistics, modern", &specs, 1, &with_statistics);
    let specs = variants(&active, 4, |i, s| {
        s.pantographs[0].feedback.as_mut().unwrap().c3 = 40000.0 + 20000.0 * i as f64;
    });
    check_with("statistics, active", &specs, 1, &with_statistics);

    // Starting off the catenary, and leaving it before the end.
    for start in [-20.0, 60.0] {
        let mut late = common::system("baseline");
        late.speed_kmh = 185.0;
        late.pantographs[0].start_position = start;
        let specs = variants(&late, 4, |i, s| {
            s.pantographs[0].series_suspension = Some(SeriesSuspensionSpec {
                stiffness: 500.0 + 200.0 * i as f64,
                damping: 120.0,
                ..Default::default()
            });
        });
        check(&format!("start at {start} m"), &specs, 1);
    }
}

#[test]
fn groups_that_cannot_go_in_lanes_run_alone() {
    // An active pantograph among passive ones; one with an actuator lag
    // among active ones; a different speed.
    let base = common::system("baseline");
    let mut specs = variants(&base, 4, |_, _| {});
    specs[1] = common::system("active");
    check("one active", &specs, 0);
    let mut specs = variants(&common::system("active"), 4, |_, _| {});
    specs[2].pantographs[0].feedback.as_mut().unwrap().lag = 0.01;
    check("one lagging", &specs, 0);
    let specs = variants(&base, 4, |i, s| s.speed_kmh = 150.0 + i as f64);
    check("speeds", &specs, 0);
    // More modes than the lanes gain at.
    let mut fine = base.clone();
    fine.catenary.sine_terms = 520;
    let specs = variants(&fine, 4, |i, s| {
        s.pantographs[0].uplift_force = 80.0 + i as f64
    });
    check("M = 520", &specs, 0);
}
