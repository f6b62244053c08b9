//! The integrator's step does not allocate with slack droppers (a test binary
//! of its own: the allocation counter is global, so no other test may run
//! beside it).

mod common;
mod counting;

use pancat_sim::integrator::Rk4;
use pancat_sim::System;

use counting::{allocations, count_this_thread};

/// The same with a pre-sag, point masses, steady arms and slack droppers
/// (issue 12): the candidate list and the droppers' forces live in scratch
/// sized once.
#[test]
fn rk4_steps_with_slack_droppers_allocate_nothing() {
    count_this_thread();
    let mut spec = common::system("modern-high-speed");
    spec.catenary.sine_terms = 150;
    spec.catenary.slack_droppers = Some(pancat_sim::spec::SlackDroppersSpec {
        within: 30.0,
        enabled: true,
    });
    spec.duration = 2.0;
    let sys = System::from_spec(&spec).unwrap();
    let mut rk4 = Rk4::new(&sys);
    let mut y = sys.initial_state();
    let mut stops = vec![Default::default(); 1];
    let before = allocations();
    for k in 0..sys.steps() {
        rk4.step(
            &sys,
            k as f64 * sys.time_step(),
            sys.time_step(),
            &mut y,
            &mut stops,
        );
    }
    let after = allocations();
    assert!(y.iter().all(|v| v.is_finite()));
    assert_eq!(after - before, 0, "{} allocations", after - before);
}
