//! Variants of the shipped systems that make every branch of the
//! integrator run: a second pantograph arriving later with stops (two
//! contacts, the stops' end-of-step update), sag, and a number of modes
//! that is not a multiple of the block ([`crate::catenary::basis::LANES`]).
//! Their answers are the other integrators' (the textbook RK4 of the
//! tests, the golden digest), not closed forms.

use crate::spec::{StopsSpec, SystemSpec};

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
