//! The model apart from its run settings: a built system's run settings and
//! pantographs change only through checked methods, which refuse what
//! `System::from_spec` refuses (naming the field), leave the system as it
//! was on an error, and otherwise give the system the description would.

use crate::common;

use pancat_sim::system::RunSettings;
use pancat_sim::{simulate, Pantograph, RunOptions, SimError, System};

fn report(sys: &System) -> String {
    serde_json::to_string(&simulate(sys, &RunOptions::default()).unwrap()).unwrap()
}

fn field_of(e: SimError) -> String {
    match e {
        SimError::Invalid { field, .. } => field,
        other => panic!("expected an invalid field, got {other}"),
    }
}

#[test]
fn run_settings_are_those_of_the_description() {
    let spec = common::system("baseline");
    let sys = System::from_spec(&spec).unwrap();
    let run = sys.run_settings();
    assert_eq!(*run, RunSettings::from_spec(&spec));
    assert_eq!(run.speed_kmh(), spec.speed_kmh);
    assert_eq!(sys.speed(), spec.speed_kmh / 3.6);
    assert_eq!(sys.time_step(), spec.time_step);
    assert_eq!(sys.duration(), spec.duration);
    assert_eq!(sys.window(), (spec.window.start, spec.window.end));
    assert_eq!(
        sys.steps(),
        (spec.duration / spec.time_step).round() as usize
    );
    let mut back = spec.clone();
    back.speed_kmh = 1.0;
    back.duration = 1.0;
    run.write_to(&mut back);
    assert_eq!(back, spec);
}

#[test]
fn a_time_step_past_the_stability_limit_is_refused_and_the_system_kept() {
    let spec = common::system("baseline");
    let mut sys = System::from_spec(&spec).unwrap();
    let (limit, cause) = sys.stability_limit();
    let before = report(&sys);
    let too_long = sys.run_settings().clone().with_time_step(1.01 * limit);
    match sys.set_run_settings(too_long) {
        Err(e @ SimError::TimeStep { .. }) => {
            let SimError::TimeStep {
                time_step,
                max_step,
                cause: why,
            } = &e
            else {
                unreachable!()
            };
            assert_eq!(*time_step, 1.01 * limit);
            assert_eq!(*max_step, limit);
            assert_eq!(*why, cause);
            assert!(e.to_string().starts_with("time_step: "), "{e}");
        }
        other => panic!("expected a time-step error, got {other:?}"),
    }
    assert_eq!(sys.time_step(), spec.time_step);
    assert_eq!(report(&sys), before);
    // The same step through the description is refused the same way.
    let mut s = spec.clone();
    s.time_step = 1.01 * limit;
    assert!(matches!(
        System::from_spec(&s),
        Err(SimError::TimeStep { max_step, .. }) if max_step == limit
    ));
}

#[test]
fn each_run_setting_is_checked_naming_its_field() {
    let spec = common::system("baseline");
    let mut sys = System::from_spec(&spec).unwrap();
    let run = sys.run_settings().clone();
    let cases = [
        (run.clone().with_speed_kmh(-1.0), "speed_kmh"),
        (run.clone().with_speed_kmh(1001.0), "speed_kmh"),
        (run.clone().with_time_step(0.0), "time_step"),
        (run.clone().with_duration(f64::NAN), "duration"),
        (run.clone().with_time_step(2.0 * spec.duration), "time_step"),
        (run.clone().with_window(-0.1, None), "window.start"),
        (run.clone().with_window(0.5, Some(0.5)), "window.end"),
        // The pantograph leaves the catenary before the window opens.
        (run.clone().with_window(100.0, None), "window.start"),
        (
            run.clone()
                .with_statistics(Some(pancat_sim::StatisticsSpec {
                    lowpass_hz: 1e6,
                    ..Default::default()
                })),
            "statistics.lowpass_hz",
        ),
    ];
    for (bad, field) in cases {
        let e = sys.set_run_settings(bad.clone()).unwrap_err();
        assert_eq!(field_of(e), field, "{bad:?}");
        assert_eq!(*sys.run_settings(), run);
    }
    // Too many steps is a resource limit.
    let e = sys
        .set_run_settings(run.clone().with_duration(1e6).with_time_step(1e-4))
        .unwrap_err();
    assert!(matches!(e, SimError::Resource(_)), "{e}");
    // A pantograph behind the catenary that would arrive after a shorter run.
    let mut behind = spec.clone();
    behind.pantographs[0].start_position = -100.0;
    let mut sys = System::from_spec(&behind).unwrap();
    let e = sys.set_run_settings(run.with_duration(2.0)).unwrap_err();
    assert_eq!(field_of(e), "pantographs[0].start_position");
    // A standing pantograph behind the catenary.
    let e = sys.set_speed_kmh(0.0).unwrap_err();
    assert_eq!(field_of(e), "pantographs[0].start_position");
}

#[test]
fn a_new_speed_runs_as_the_description_at_that_speed() {
    let mut spec = common::system("baseline");
    let mut sys = System::from_spec(&spec).unwrap();
    sys.set_speed_kmh(180.0).unwrap();
    spec.speed_kmh = 180.0;
    let fresh = System::from_spec(&spec).unwrap();
    assert_eq!(sys.speed(), fresh.speed());
    assert_eq!(sys.warnings(), fresh.warnings());
    assert_eq!(report(&sys), report(&fresh));
}

#[test]
fn new_pantographs_are_checked_and_run_as_the_description() {
    let base = common::system("baseline");
    let mut sys = System::from_spec(&base).unwrap();
    let mut other = base.clone();
    other.pantographs[0].uplift_force *= 1.2;
    let mut second = other.pantographs[0].clone();
    second.start_position = -20.0;
    other.pantographs.push(second);
    let pantographs: Vec<Pantograph> = other
        .pantographs
        .iter()
        .enumerate()
        .map(|(i, p)| Pantograph::from_spec(p, &format!("pantographs[{i}]")).unwrap())
        .collect();
    sys.set_pantographs(pantographs.clone()).unwrap();
    let fresh = System::from_spec(&other).unwrap();
    assert_eq!(sys.pantographs(), fresh.pantographs());
    assert_eq!(sys.state_len(), fresh.state_len());
    assert_eq!(sys.stability_limit(), fresh.stability_limit());
    assert_eq!(report(&sys), report(&fresh));

    // None, or one past the catenary's end, is refused; the system is kept.
    let e = sys.set_pantographs(Vec::new()).unwrap_err();
    assert_eq!(field_of(e), "pantographs");
    let mut far = base.pantographs[0].clone();
    far.start_position = 1e4;
    let far = Pantograph::from_spec(&far, "pantographs[0]").unwrap();
    let e = sys.set_pantographs(vec![far]).unwrap_err();
    assert_eq!(field_of(e), "pantographs[0].start_position");
    assert_eq!(sys.pantographs(), &pantographs[..]);

    // A shoe so stiff that the run's time step is past the new limit.
    let mut stiff = base.pantographs[0].clone();
    stiff.shoe_stiffness = 1e9;
    let stiff = Pantograph::from_spec(&stiff, "pantographs[0]").unwrap();
    match sys.set_pantographs(vec![stiff]) {
        Err(SimError::TimeStep { cause, .. }) => {
            assert!(cause.starts_with("pantographs[0]"), "{cause}")
        }
        other => panic!("expected a time-step error, got {other:?}"),
    }
    assert_eq!(sys.pantographs(), &pantographs[..]);
    assert_eq!(report(&sys), report(&fresh));
}
