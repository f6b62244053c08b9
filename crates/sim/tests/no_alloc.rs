//! The integrator's step does not allocate: counted by a global allocator.

mod common;
mod counting;

use pancat_sim::integrator::Rk4;
use pancat_sim::System;

use counting::{allocations, count_this_thread};

#[test]
fn rk4_steps_allocate_nothing() {
    count_this_thread();
    // Two pantographs, one with stops, so every branch of the step runs.
    let mut spec =
        pancat_sim::reference::variants::with_second_pantograph(common::system("baseline"));
    spec.speed_kmh = 185.0;
    let sys = System::from_spec(&spec).unwrap();
    let mut rk4 = Rk4::new(&sys);
    let mut y = sys.initial_state();
    let mut stops = vec![Default::default(); 2];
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
    assert_eq!(
        after - before,
        0,
        "{} allocations in {} steps",
        after - before,
        sys.steps()
    );
}
