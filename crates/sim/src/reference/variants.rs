//! Variants of the shipped systems that make every branch of the
//! integrator run: a second pantograph arriving later with stops (two
//! contacts, the stops' end-of-step update), sag, and a number of modes
//! that is not a multiple of the block ([`crate::catenary::basis::LANES`]).
//! Every element of the two-mass model at once ([`every_element`]). Their
//! answers are the other integrators' (the textbook RK4 of the
//! tests, the golden digest), not closed forms.

use crate::spec::{FeedbackSpec, SeriesSuspensionSpec, StopsSpec, SystemSpec};

/// `spec` with a second pantograph, a copy of its first, starting 20 m
/// behind the catenary with stops at ±0.01 m on its head link.
pub fn with_second_pantograph(mut spec: SystemSpec) -> SystemSpec {
    let mut second = spec.pantographs[0].clone();
    second.start_position = -20.0;
    second.stops = Some(StopsSpec {
        lower: -0.01,
        upper: 0.01,
        ..Default::default()
    });
    spec.pantographs.push(second);
    spec
}

/// The golden digest's two-pantograph case: `baseline` (the thesis's
/// baseline) [`with_second_pantograph`], at 185 km/h (past the loss of
/// contact), with M = 23 sine terms and a 0.05 m sag.
pub fn two_pantographs_sagged(baseline: SystemSpec) -> SystemSpec {
    let mut s = with_second_pantograph(baseline);
    s.speed_kmh = 185.0;
    s.catenary.sine_terms = 23;
    s.catenary.sag = 0.05;
    s
}

/// Every element of the two-mass model at once on `baseline` (the
/// thesis's baseline) at 185 km/h, with the stops engaging: one-way
/// dampers on both links, a frame spring, stops at ±0.004 m, a series
/// suspension and feedback (the golden digest's "all elements" case).
pub fn every_element(mut baseline: SystemSpec) -> SystemSpec {
    baseline.speed_kmh = 185.0;
    let p = &mut baseline.pantographs[0];
    p.head_one_way_damping = 40.0;
    p.frame_one_way_damping = 60.0;
    p.frame_stiffness = 500.0;
    p.stops = Some(StopsSpec {
        lower: -0.004,
        upper: 0.004,
        ..Default::default()
    });
    p.series_suspension = Some(SeriesSuspensionSpec {
        stiffness: 800.0,
        damping: 120.0,
        ..Default::default()
    });
    p.feedback = Some(FeedbackSpec {
        c1: -2000.0,
        c2: 50.0,
        c3: 2000.0,
        c4: 300.0,
        ..Default::default()
    });
    baseline
}
