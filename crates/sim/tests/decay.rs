//! Long runs after the catenary's vibration has decayed: the modal states
//! must be flushed to zero (`pancat_sim::run::DECAYED`) rather than sink
//! into the subnormal numbers, where each step costs tens of times more.
//! (The cost itself is measured by the criterion benchmark
//! `benches/decay.rs`, never in a test; the golden digest shows that runs
//! whose values stay above the threshold are unchanged bit for bit.)

use pancat_sim::{simulate, RunOptions, RunStatus, System, SystemSpec};

fn baseline() -> SystemSpec {
    pancat_sim::reference::system("baseline").unwrap()
}

/// A strongly damped catenary run long after the pantograph has left it:
/// without the flush its wire shape ends in subnormal numbers (about
/// 1e-310 m); with it, every value is a normal number or exactly zero.
#[test]
fn decayed_states_are_flushed_to_zero_not_subnormal() {
    let mut spec = baseline();
    spec.catenary.damping_ratio = Some(0.9);
    spec.duration = 600.0;
    spec.time_step = 1e-3;
    let sys = System::from_spec(&spec).unwrap();
    let r = simulate(
        &sys,
        &RunOptions {
            snapshot_times: vec![5.0, 600.0],
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    assert_eq!(r.snapshots.len(), 2);
    // Shortly after the pantograph leaves, the wire still moves visibly.
    let early = &r.snapshots[0];
    assert!(early.contact_wire.iter().any(|v| v.abs() > 1e-6));
    // Long after, every displacement is zero or a normal number far above
    // the subnormals.
    let late = &r.snapshots[1];
    for v in late.contact_wire.iter().chain(&late.messenger) {
        assert!(
            *v == 0.0 || (v.is_normal() && v.abs() >= 1e-300),
            "a decayed wire displacement {v:e} m is not flushed"
        );
    }
    assert!(late.contact_wire.iter().all(|v| *v == 0.0));
}
