//! Observers ([`pancat_sim::observe`]): a new metric is one type. Here the
//! RMS contact force and a sample count, checked against the recorded
//! history; and a run with observers reports what one without them does.

use crate::common;

use pancat_sim::observe::{simulate_observed, ContactSample, Observer};
use pancat_sim::{simulate, RunOptions, System};

/// A metric a user might add: the RMS contact force over every sample.
#[derive(Default)]
struct RmsContactForce {
    sum_sq: f64,
    samples: usize,
    modal_calls: usize,
}

impl Observer for RmsContactForce {
    fn contact(&mut self, s: &ContactSample) {
        let f = s.compression.max(0.0);
        self.sum_sq += f * f;
        self.samples += 1;
    }

    fn modal(&mut self, _t: f64, z: &[f64]) {
        assert!(!z.is_empty());
        self.modal_calls += 1;
    }
}

#[test]
fn an_observer_sees_every_sample_the_history_records() {
    let sys = System::from_spec(&common::system("baseline")).unwrap();
    let opts = RunOptions {
        history_every: Some(1),
        ..Default::default()
    };
    let mut rms = RmsContactForce::default();
    let observed = simulate_observed(&sys, &opts, &mut [&mut rms]).unwrap();
    let plain = simulate(&sys, &opts).unwrap();
    // The report is the same with and without observers.
    assert_eq!(observed.pantographs, plain.pantographs);
    let samples = &plain.history.as_ref().unwrap().samples;
    assert_eq!(rms.samples, samples.len());
    assert_eq!(rms.modal_calls, sys.steps() + 1);
    let want: f64 = samples.iter().map(|s| s.f_contact * s.f_contact).sum();
    assert_eq!(rms.sum_sq, want);
    let rms_force = (rms.sum_sq / rms.samples as f64).sqrt();
    // The RMS lies between the smallest and the largest contact force.
    let (lo, hi) = samples.iter().fold((f64::MAX, 0.0f64), |(a, b), s| {
        (a.min(s.f_contact), b.max(s.f_contact))
    });
    assert!(
        lo < rms_force && rms_force < hi,
        "{lo} < {rms_force} < {hi}"
    );
}
