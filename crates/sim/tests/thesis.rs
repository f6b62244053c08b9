//! The thesis's baseline runs (Section 3.1, Table 3.3; Section 3.2) at the
//! thesis's settings (docs/thesis.md: M = 20, centred droppers, window from 0.5 s).

use crate::common;

use pancat_sim::reference::thesis::{
    within, ALUMINIUM_170_DELTA_F, LOSS_OF_CONTACT_BAND, LOSS_OF_CONTACT_KMH, TABLE_3_3,
    TABLE_3_3_TOLERANCE,
};
use pancat_sim::{simulate, ContactMetrics, RunOptions, RunStatus, System, SystemSpec};

fn run(spec: &SystemSpec) -> ContactMetrics {
    let sys = System::from_spec(spec).unwrap();
    let r = simulate(&sys, &RunOptions::default()).unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    r.pantographs[0].clone()
}

#[test]
fn table_3_3_baseline_versus_speed() {
    let mut spec = common::system("baseline");
    let tol = TABLE_3_3_TOLERANCE;
    for row in TABLE_3_3 {
        let speed = row.speed_kmh;
        spec.speed_kmh = speed;
        let m = run(&spec);
        let p = m.peak_uplift;
        assert!(
            within(m.delta_f, row.delta_f, tol.delta_f),
            "{speed} km/h: ΔF {} vs {}",
            m.delta_f,
            row.delta_f
        );
        assert!(
            within(p.time, row.time, tol.time),
            "{speed} km/h: time {} vs {}",
            p.time,
            row.time
        );
        assert!(
            within(p.position, row.position, tol.position),
            "{speed} km/h: x {} vs {}",
            p.position,
            row.position
        );
        assert!(
            within(p.displacement, row.displacement, tol.displacement),
            "{speed} km/h: uplift {} vs {}",
            p.displacement,
            row.displacement
        );
        assert_eq!(m.separations.count, 0, "{speed} km/h keeps contact");
    }
}

#[test]
fn baseline_loses_contact_between_172_and_180_kmh() {
    let mut spec = common::system("baseline");
    let lost = |spec: &mut SystemSpec, v: f64| {
        spec.speed_kmh = v;
        run(spec).lost_contact()
    };
    let (kept, gone) = LOSS_OF_CONTACT_BAND;
    assert!(!lost(&mut spec, 170.0));
    assert!(lost(&mut spec, gone));
    let (mut lo, mut hi) = (170.0, gone);
    while hi - lo > 0.25 {
        let mid = 0.5 * (lo + hi);
        if lost(&mut spec, mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    assert!(
        (kept..=gone).contains(&hi),
        "onset at {hi} km/h (thesis: {LOSS_OF_CONTACT_KMH})"
    );
}

#[test]
fn aluminium_catenary_at_170_kmh() {
    let m = run(&common::system("aluminium"));
    let (thesis, tolerance) = ALUMINIUM_170_DELTA_F;
    assert!(
        within(m.delta_f, thesis, tolerance),
        "ΔF {} vs {thesis} N",
        m.delta_f
    );
    assert_eq!(m.separations.count, 0);
}

#[test]
fn contact_force_converges_with_step() {
    // docs/thesis.md: at M = 20, RK4 at 1 ms is converged for ΔF to 0.1 N; also past
    // the loss-of-contact speed, where the contact law switches.
    for speed in [170.0, 185.0] {
        let mut spec = common::system("baseline");
        spec.speed_kmh = speed;
        let coarse = run(&spec);
        spec.time_step /= 2.0;
        let fine = run(&spec);
        assert!(
            (coarse.delta_f - fine.delta_f).abs() < 0.1,
            "{speed} km/h: ΔF {} at 1 ms vs {} at 0.5 ms",
            coarse.delta_f,
            fine.delta_f
        );
        let dt_sep = (coarse.separations.total_time - fine.separations.total_time).abs();
        assert!(
            dt_sep < 1e-3,
            "{speed} km/h: separation time differs by {dt_sep} s"
        );
    }
}

#[test]
fn histories_and_metrics_agree() {
    let spec = common::system("baseline");
    let sys = System::from_spec(&spec).unwrap();
    let opts = RunOptions {
        history_every: Some(1),
        snapshot_times: vec![0.5, 1.0],
        snapshot_points: 100,
        ..Default::default()
    };
    let r = simulate(&sys, &opts).unwrap();
    let h = r.history.as_ref().unwrap();
    let m = &r.pantographs[0];
    let in_window: Vec<f64> = h
        .of(0)
        .filter(|s| s.t >= 0.5 - 1e-9)
        .map(|s| s.f_contact)
        .collect();
    let max = in_window.iter().cloned().fold(f64::MIN, f64::max);
    let min = in_window.iter().cloned().fold(f64::MAX, f64::min);
    assert_eq!(m.samples, in_window.len());
    assert!((m.delta_f - (max - min)).abs() < 1e-9);
    assert_eq!(r.snapshots.len(), 2);
    assert_eq!(r.snapshots[1].contact_wire.len(), 101);
    // The snapshot at 1.0 s sees the pantograph at x = V·t.
    assert!((r.snapshots[1].pantographs[0] - 170.0 / 3.6).abs() < 1e-9);
    assert!(h
        .to_csv()
        .starts_with("t_s,pantograph,x_m,y_cat_m,y_head_m,y_frame_m,f_contact_N,f_actuator_N\n"));
}

#[test]
fn a_second_pantograph_takes_no_part_until_it_arrives() {
    let mut spec = common::system("baseline");
    spec.speed_kmh = 150.0;
    spec.duration = 4.0;
    let opts = RunOptions {
        history_every: Some(1),
        ..Default::default()
    };
    let single = simulate(&System::from_spec(&spec).unwrap(), &opts).unwrap();
    let mut second = spec.pantographs[0].clone();
    second.start_position = -130.0;
    spec.pantographs.push(second);
    let double = simulate(&System::from_spec(&spec).unwrap(), &opts).unwrap();
    // 130 m behind at 150 km/h it reaches the catenary at 3.12 s.
    let arrival = 130.0 / (150.0 / 3.6);
    let before = |r: &pancat_sim::RunReport| -> Vec<f64> {
        let h = r.history.as_ref().unwrap();
        h.of(0)
            .filter(|s| s.t < arrival)
            .map(|s| s.f_contact)
            .collect()
    };
    assert_eq!(before(&single), before(&double));
    let h = double.history.as_ref().unwrap();
    let first_sample = h.of(1).next().unwrap();
    assert!(first_sample.t >= arrival - 1e-9 && first_sample.t < arrival + 2e-3);
    assert!(double.pantographs[1].samples > 0);
}
