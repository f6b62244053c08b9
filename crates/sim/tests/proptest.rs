//! Property: any physically plausible description is either rejected with
//! an error (a time step past the stability limit, a mode selection that
//! keeps nothing, ...) or runs without a panic to finite metrics — or to a
//! `NonFinite` outcome, never NaN in a completed report.
//!
//! Deterministic (fixed seed, no failure persistence) and small: 64 cases
//! of M = 4–12 sine terms and 0.3–1 s runs.

use pancat_sim::spec::{
    CatenarySpec, DropperPlacement, FeedbackSpec, LayoutSpec, ModeSelection, PantographSpec,
    PointSpringSpec, SeriesSuspensionSpec, StopsSpec, WindowSpec, WireSpec,
};
use pancat_sim::{simulate, RunOptions, RunStatus, SimError, System, SystemSpec};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

/// A value spread evenly in log scale over [lo, hi].
fn log_range(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn wire(tension: (f64, f64), density: (f64, f64)) -> impl Strategy<Value = WireSpec> {
    (
        log_range(tension.0, tension.1),
        log_range(density.0, density.1),
        prop_oneof![Just(0.0), 0.0..300.0],
    )
        .prop_map(|(tension, density, bending_stiffness)| WireSpec {
            tension,
            density,
            bending_stiffness,
        })
}

/// Point springs at fractions of the length strictly inside (0, 1).
fn springs(max: usize, stiffness: (f64, f64)) -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec(
        (0.01..0.99f64, log_range(stiffness.0, stiffness.1)),
        0..=max,
    )
}

fn catenary() -> impl Strategy<Value = CatenarySpec> {
    let layout = prop::option::of((
        1..=5usize,
        0..=8usize,
        log_range(1e4, 1e7),
        log_range(1e5, 5e7),
        prop_oneof![
            Just(DropperPlacement::Centred),
            Just(DropperPlacement::AtSpacingStart)
        ],
    ));
    let modes = prop_oneof![
        Just(ModeSelection::LowerHalf),
        Just(ModeSelection::All),
        (1.0..200.0f64).prop_map(ModeSelection::MaxFrequencyHz),
    ];
    (
        50.0..400.0f64,
        wire((5e3, 2e4), (0.1, 2.0)),
        wire((5e3, 3e4), (0.3, 2.0)),
        layout,
        springs(5, (1e3, 1e7)),
        springs(3, (1e5, 5e7)),
        4..=12usize,
        modes,
        (0.0..0.2f64, prop_oneof![Just(0.0), 0.0..0.1f64]),
    )
        .prop_map(
            |(
                length,
                messenger,
                contact_wire,
                layout,
                droppers,
                towers,
                sine_terms,
                modes,
                (damping_ratio, sag),
            )| {
                let at = |list: Vec<(f64, f64)>| {
                    list.into_iter()
                        .map(|(f, stiffness)| PointSpringSpec {
                            position: f * length,
                            stiffness,
                        })
                        .collect()
                };
                CatenarySpec {
                    name: None,
                    length,
                    messenger,
                    contact_wire,
                    layout: layout.map(
                        |(
                            spans,
                            droppers_per_span,
                            dropper_stiffness,
                            tower_stiffness,
                            dropper_placement,
                        )| {
                            LayoutSpec {
                                spans,
                                droppers_per_span,
                                dropper_stiffness,
                                tower_stiffness,
                                dropper_placement,
                                dropper_offsets: None,
                                dropper_mass: 0.0,
                                clamp_masses: None,
                                steady_arm: None,
                            }
                        },
                    ),
                    droppers: at(droppers),
                    towers: at(towers),
                    steady_arms: Vec::new(),
                    point_masses: Vec::new(),
                    sine_terms,
                    modes,
                    damping_ratio: Some(damping_ratio),
                    rayleigh_damping: None,
                    sag,
                    sag_reference: Default::default(),
                    pre_sag: None,
                    slack_droppers: None,
                }
            },
        )
}

/// A pantograph; `start` is its start position as a fraction of the length
/// (negative: behind the catenary).
fn pantograph() -> impl Strategy<Value = (PantographSpec, f64)> {
    let masses = (2.0..20.0f64, 5.0..40.0f64, log_range(1e4, 2e5));
    let springs = (
        0.0..2e4f64,
        0.0..500.0f64,
        0.0..1e4f64,
        0.0..500.0f64,
        30.0..200.0f64,
    );
    let one_way = prop::option::of((0.0..200.0f64, 0.0..200.0f64));
    let stops = prop::option::of((-0.2..-0.005f64, 0.005..0.3f64));
    let series = prop::option::of((log_range(100.0, 1e5), log_range(10.0, 5e3)));
    let feedback = prop::option::of((
        -1e4..1e4f64,
        -500.0..500.0f64,
        -1e4..1e4f64,
        -500.0..500.0f64,
    ));
    (
        masses,
        springs,
        one_way,
        stops,
        series,
        feedback,
        -0.25..0.5f64,
    )
        .prop_map(
            |((mh, mf, ks), (kh, bh, kf, bf, f0), one_way, stops, series, feedback, start)| {
                let (bh1, bf1) = one_way.unwrap_or((0.0, 0.0));
                let spec = PantographSpec {
                    name: None,
                    head_mass: Some(mh),
                    frame_mass: Some(mf),
                    shoe_stiffness: ks,
                    head_stiffness: Some(kh),
                    head_damping: bh,
                    frame_stiffness: kf,
                    frame_damping: bf,
                    uplift_force: f0,
                    head_one_way_damping: bh1,
                    frame_one_way_damping: bf1,
                    stops: stops.map(|(lower, upper)| StopsSpec {
                        lower,
                        upper,
                        link: 0,
                    }),
                    series_suspension: series.map(|(stiffness, damping)| SeriesSuspensionSpec {
                        stiffness,
                        damping,
                        mass: None,
                    }),
                    feedback: feedback.map(|(c1, c2, c3, c4)| FeedbackSpec {
                        c1,
                        c2,
                        c3,
                        c4,
                        ..Default::default()
                    }),
                    start_position: 0.0,
                    lumped: None,
                };
                (spec, start)
            },
        )
}

fn system() -> impl Strategy<Value = SystemSpec> {
    (
        catenary(),
        prop::collection::vec(pantograph(), 1..=2),
        prop_oneof![Just(0.0), 0.0..300.0f64],
        0.3..1.0f64,
        log_range(1e-4, 2e-3),
        (0.0..0.3f64, prop::option::of(0.05..1.0f64)),
    )
        .prop_map(
            |(catenary, pantographs, speed_kmh, duration, time_step, (start, end))| {
                let length = catenary.length;
                let pantographs = pantographs
                    .into_iter()
                    .map(|(mut p, at)| {
                        // A standing pantograph must be under the catenary.
                        let at = if speed_kmh == 0.0 { at.abs() } else { at };
                        p.start_position = at * length;
                        p
                    })
                    .collect();
                SystemSpec {
                    name: None,
                    catenary,
                    pantographs,
                    speed_kmh,
                    duration,
                    time_step,
                    window: WindowSpec {
                        start,
                        end: end.map(|e| start + e),
                    },
                    statistics: None,
                }
            },
        )
}

#[test]
fn valid_systems_are_rejected_cleanly_or_run_to_finite_metrics() {
    let config = Config {
        cases: 64,
        rng_seed: RngSeed::Fixed(0x5eed_7a17),
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let ran = std::cell::Cell::new(0usize);
    let rejected = std::cell::RefCell::new(Vec::new());
    runner
        .run(&system(), |spec| {
            let sys = match System::from_spec(&spec) {
                Err(e) => {
                    let message = e.to_string();
                    prop_assert!(!message.is_empty() && !message.contains("NaN"), "{message}");
                    if let SimError::Invalid { field, .. } = &e {
                        prop_assert!(!field.is_empty(), "{message}");
                    }
                    rejected.borrow_mut().push(message);
                    return Ok(());
                }
                Ok(sys) => sys,
            };
            let report = simulate(&sys, &RunOptions::default());
            prop_assert!(report.is_ok(), "{:?}", report.err());
            let report = report.unwrap();
            prop_assert_eq!(report.pantographs.len(), spec.pantographs.len());
            prop_assert!(report.steps <= sys.steps());
            match &report.status {
                RunStatus::Completed => {
                    prop_assert_eq!(report.steps, sys.steps());
                    for m in &report.pantographs {
                        prop_assert!(m.all_finite(), "non-finite metric: {:?}", m);
                        prop_assert!(m.min_force >= 0.0 && m.min_force <= m.max_force, "{:?}", m);
                        if let Some((lo, hi)) = m.actuator_force {
                            prop_assert!(lo.is_finite() && hi.is_finite(), "{:?}", m);
                        }
                    }
                }
                RunStatus::NonFinite { time, quantity } => {
                    prop_assert!(time.is_finite() && !quantity.is_empty());
                }
            }
            ran.set(ran.get() + 1);
            Ok(())
        })
        .unwrap();
    let rejected = rejected.into_inner();
    eprintln!(
        "{} of 64 ran; {} rejected: {:#?}",
        ran.get(),
        rejected.len(),
        rejected
    );
    // Not vacuous: most plausible systems run.
    assert!(
        ran.get() >= 32,
        "only {} of 64 ran; rejected: {rejected:#?}",
        ran.get()
    );
}
