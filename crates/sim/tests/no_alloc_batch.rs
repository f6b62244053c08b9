//! A batch of runs in lanes ([`pancat_sim::simulate_batch`]) allocates
//! per run, never per step: counted by a global allocator (a binary of its
//! own, as each allocation count: the count is the process's).

mod common;
mod counting;

use pancat_sim::System;

use counting::{allocations, count_this_thread};

/// A batch's runs in lanes allocate per run, never per step: a batch of
/// runs twice as long allocates as often.
#[test]
fn batched_steps_allocate_nothing() {
    use std::sync::Arc;
    count_this_thread();
    let count = |duration: f64| {
        let mut spec = common::system("ideal");
        spec.duration = duration;
        let modes = Arc::new((**System::from_spec(&spec).unwrap().modes()).clone());
        let systems: Vec<System> = (0..4)
            .map(|i| {
                let mut s = spec.clone();
                s.pantographs[0].head_damping = 50.0 + 100.0 * i as f64;
                System::with_modes(&s, modes.clone()).unwrap()
            })
            .collect();
        let refs: Vec<&System> = systems.iter().collect();
        let opts = pancat_sim::RunOptions::default();
        // The path's shapes are evaluated at the first run and kept.
        pancat_sim::simulate(&systems[0], &opts).unwrap();
        let lanes = pancat_sim::run::groups_in_lanes();
        let before = allocations();
        let reports = pancat_sim::simulate_batch(&refs, &opts);
        let after = allocations();
        assert_eq!(pancat_sim::run::groups_in_lanes(), lanes + 1);
        assert!(reports.iter().all(|r| r.is_ok()));
        after - before
    };
    let (short, long) = (count(2.0), count(4.0));
    assert_eq!(short, long, "{short} allocations in 2 s, {long} in 4 s");
}
