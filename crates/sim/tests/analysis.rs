//! `pancat_sim::analysis`: the speed scan and bisection against exact
//! answers of synthetic tests, and the loss-of-contact search on the
//! thesis's baseline system.

use crate::common;

use std::sync::Arc;

use pancat_sim::analysis::{bracket_onset, SpeedScan};
use pancat_sim::{
    loss_of_contact_speed, simulate, LossOfContactSearch, Modes, OnsetStatus, RunOptions, SimError,
    System, SystemSpec,
};

fn scan(from_kmh: f64, to_kmh: f64, step_kmh: f64, tolerance_kmh: f64) -> SpeedScan {
    SpeedScan {
        from_kmh,
        to_kmh,
        step_kmh,
        tolerance_kmh,
    }
}

#[test]
fn the_scan_lands_on_its_end() {
    let v: Vec<f64> = scan(0.0, 1.0, 0.3, 0.1).speeds().collect();
    assert_eq!(v.len(), 5);
    approx::assert_abs_diff_eq!(v[3], 0.9, epsilon = 1e-12);
    assert_eq!(v[4], 1.0);
    let v: Vec<f64> = scan(150.0, 320.0, 5.0, 0.25).speeds().collect();
    assert_eq!(v.len(), 35);
    assert_eq!((v[0], v[34]), (150.0, 320.0));
}

#[test]
fn bisection_brackets_a_threshold_within_the_tolerance() {
    // Monotone tests with a known threshold: the bracket holds it, is at
    // most the tolerance wide, and costs the scan plus ⌈log2(step/tol)⌉.
    for &threshold in &[100.0, 123.4, 150.0, 171.25, 199.99] {
        let s = scan(100.0, 200.0, 10.0, 0.1);
        let b = bracket_onset(&s, |v| Ok::<_, ()>(v >= threshold)).unwrap();
        let yes = b.first_yes.unwrap();
        assert!(yes >= threshold, "{threshold}: {b:?}");
        match b.last_no {
            None => assert_eq!((threshold, yes, b.evaluations), (100.0, 100.0, 1)),
            Some(no) => {
                assert!(no < threshold && yes - no <= 0.1, "{threshold}: {b:?}");
                let scanned = ((threshold - 100.0) / 10.0).ceil() as usize + 1;
                assert_eq!(b.evaluations, scanned + 7, "{threshold}: {b:?}"); // 10/2^7 < 0.1
            }
        }
    }
}

#[test]
fn a_test_that_never_says_yes_scans_every_speed() {
    let s = scan(50.0, 100.0, 20.0, 0.5);
    let mut seen = Vec::new();
    let b = bracket_onset(&s, |v| {
        seen.push(v);
        Ok::<_, ()>(false)
    })
    .unwrap();
    assert_eq!(seen, vec![50.0, 70.0, 90.0, 100.0]);
    assert_eq!(
        (b.first_yes, b.last_no, b.evaluations),
        (None, Some(100.0), 4)
    );
}

#[test]
fn an_error_of_the_test_stops_the_search() {
    let s = scan(0.0, 100.0, 10.0, 1.0);
    let mut calls = 0;
    let r = bracket_onset(&s, |v| {
        calls += 1;
        if v >= 30.0 {
            Err(format!("failed at {v}"))
        } else {
            Ok(false)
        }
    });
    assert_eq!(r.unwrap_err(), "failed at 30");
    assert_eq!(calls, 4);
}

#[test]
fn a_tolerance_below_the_resolution_of_f64_ends() {
    let s = scan(0.0, 1.0, 0.5, 1e-300);
    let b = bracket_onset(&s, |v| Ok::<_, ()>(v >= 0.3)).unwrap();
    let (no, yes) = (b.last_no.unwrap(), b.first_yes.unwrap());
    assert!(no < 0.3 && yes >= 0.3);
    assert_eq!(no.next_up(), yes);
}

fn baseline() -> (SystemSpec, Arc<Modes>) {
    let spec = common::system("baseline");
    let modes = Arc::new(Modes::from_spec(&spec.catenary, "catenary").unwrap());
    (spec, modes)
}

fn lost_at(spec: &SystemSpec, modes: &Arc<Modes>, speed: f64) -> bool {
    let mut s = spec.clone();
    s.speed_kmh = speed;
    let sys = System::with_modes(&s, modes.clone()).unwrap();
    simulate(&sys, &RunOptions::default()).unwrap().pantographs[0].lost_contact()
}

#[test]
fn the_baseline_loses_contact_near_the_thesis_speed() {
    // Thesis Section 3.1: contact is lost at 175 km/h. The bracket found
    // is checked by running its two ends again.
    let (spec, modes) = baseline();
    let search = LossOfContactSearch {
        scan: scan(160.0, 180.0, 10.0, 1.0),
        pantograph: 0,
        min_separation_s: 0.0,
    };
    let r = loss_of_contact_speed(&spec, &modes, &search).unwrap();
    let OnsetStatus::Found {
        onset_kmh,
        kept_kmh: Some(kept),
    } = r.status
    else {
        panic!("expected a bracket, got {r:?}")
    };
    assert!(onset_kmh - kept <= 1.0 && kept < onset_kmh, "{r:?}");
    assert!(lost_at(&spec, &modes, onset_kmh) && !lost_at(&spec, &modes, kept));
    approx::assert_relative_eq!(onset_kmh, 175.0, max_relative = 0.03);
    assert_eq!(r.runs, 3 + 4, "{r:?}"); // 160, 170, 180; 10 km/h to 1 km/h: 4 halvings
}

#[test]
fn contact_kept_up_to_the_end_is_an_outcome() {
    let (spec, modes) = baseline();
    let search = LossOfContactSearch {
        scan: scan(50.0, 100.0, 25.0, 1.0),
        pantograph: 0,
        min_separation_s: 0.0,
    };
    let r = loss_of_contact_speed(&spec, &modes, &search).unwrap();
    assert_eq!(
        r.status,
        OnsetStatus::NoLossUpTo {
            to_kmh: 100.0,
            kept_kmh: 100.0
        }
    );
    assert_eq!(r.runs, 3);
}

#[test]
fn counting_only_long_separations_moves_the_onset_up() {
    // Monotone in the criterion: a separation longer than 20 ms is a
    // separation, so the onset can only rise.
    let (spec, modes) = baseline();
    let mut search = LossOfContactSearch {
        scan: scan(160.0, 200.0, 10.0, 2.0),
        pantograph: 0,
        min_separation_s: 0.0,
    };
    let onset =
        |s: &LossOfContactSearch| match loss_of_contact_speed(&spec, &modes, s).unwrap().status {
            OnsetStatus::Found { onset_kmh, .. } => onset_kmh,
            OnsetStatus::NoLossUpTo { .. } => f64::INFINITY,
            other => panic!("{other:?}"),
        };
    let any = onset(&search);
    search.min_separation_s = 0.02;
    assert!(onset(&search) >= any);
}

#[test]
fn bad_settings_name_their_field() {
    let (spec, modes) = baseline();
    let cases = [
        (scan(-1.0, 10.0, 1.0, 0.1), 0, 0.0, "from_kmh"),
        (scan(10.0, 10.0, 1.0, 0.1), 0, 0.0, "to_kmh"),
        (scan(0.0, 10.0, 0.0, 0.1), 0, 0.0, "step_kmh"),
        (scan(0.0, 10.0, 1.0, f64::NAN), 0, 0.0, "tolerance_kmh"),
        (scan(0.0, 10.0, 1.0, 0.1), 1, 0.0, "pantograph"),
        (scan(0.0, 10.0, 1.0, 0.1), 0, -1.0, "min_separation_s"),
    ];
    for (scan, pantograph, min_separation_s, want) in cases {
        let search = LossOfContactSearch {
            scan,
            pantograph,
            min_separation_s,
        };
        match loss_of_contact_speed(&spec, &modes, &search) {
            Err(SimError::Invalid { field, .. }) => assert_eq!(field, want),
            other => panic!("{want}: {other:?}"),
        }
    }
}
