//! Rejected input at the library level: every bad description gives an
//! error naming the field and the rule (never a panic), and legal but
//! suspicious ones give warnings.
//!
//! Each case is `studies/systems/baseline.json` with one change.
//! The same inputs through the binary: `tests/cli_errors.rs` at the
//! workspace root; the messages: `docs/bad-inputs.md`.

use pancat_sim::spec::set_path;
use pancat_sim::{simulate, RunOptions, RunStatus, SimError, System, SystemSpec};
use serde_json::{json, Value};

fn baseline() -> Value {
    pancat_sim::reference::system_json("baseline").unwrap()
}

/// The baseline with `sets` applied, as JSON text.
fn text(sets: &[(&str, Value)]) -> String {
    let mut v = baseline();
    for (path, value) in sets {
        set_path(&mut v, path, value.clone()).unwrap();
    }
    v.to_string()
}

/// Parses and builds the baseline with `sets` applied.
fn build(sets: &[(&str, Value)]) -> Result<System, SimError> {
    System::from_spec(&SystemSpec::from_json(&text(sets))?)
}

/// `sets` must be rejected as `SimError::Invalid` on `field`, with a rule
/// containing `rule`, and the message must read `field: rule`.
fn expect_invalid(sets: &[(&str, Value)], field: &str, rule: &str) {
    match build(sets) {
        Err(SimError::Invalid { field: f, rule: r }) => {
            assert_eq!(f, field, "wrong field for {sets:?} (rule: {r})");
            assert!(r.contains(rule), "rule {r:?} lacks {rule:?} for {sets:?}");
            let message = SimError::Invalid { field: f, rule: r }.to_string();
            assert!(message.starts_with(&format!("{field}: ")), "{message}");
        }
        Err(e) => panic!("{sets:?}: expected Invalid on {field}, got {e:?}: {e}"),
        Ok(_) => panic!("{sets:?}: accepted, expected Invalid on {field}"),
    }
}

/// `text` must be rejected as `SimError::Json` with a message containing `part`.
fn expect_json_error(text: &str, part: &str) {
    match SystemSpec::from_json(text) {
        Err(e @ SimError::Json(_)) => {
            let message = e.to_string();
            assert!(message.contains(part), "{message:?} lacks {part:?}");
        }
        Err(e) => panic!("expected a JSON error, got {e:?}"),
        Ok(_) => panic!("accepted, expected a JSON error containing {part:?}"),
    }
}

/// One `#[test]` per rejected input: `name: [(path, value), ...] => field, rule;`.
macro_rules! rejects {
    ($( $(#[$attr:meta])* $name:ident: [$(($path:expr, $value:tt)),* $(,)?] => $field:expr, $rule:expr; )*) => {
        $(
            #[test]
            $(#[$attr])*
            fn $name() {
                expect_invalid(&[$(($path, json!($value))),*], $field, $rule);
            }
        )*
    };
}

rejects! {
    // pantograph parameters
    head_mass_negative: [("pantographs[0].head_mass", (-2))] => "pantographs[0].head_mass", "must be > 0, got -2";
    head_mass_zero: [("pantographs[0].head_mass", 0)] => "pantographs[0].head_mass", "must be > 0, got 0";
    frame_mass_negative: [("pantographs[0].frame_mass", (-17.2))] => "pantographs[0].frame_mass", "must be > 0, got -17.2";
    frame_mass_zero: [("pantographs[0].frame_mass", 0.0)] => "pantographs[0].frame_mass", "must be > 0, got 0";
    shoe_stiffness_negative: [("pantographs[0].shoe_stiffness", (-1.0))] => "pantographs[0].shoe_stiffness", "must be > 0, got -1";
    shoe_stiffness_zero: [("pantographs[0].shoe_stiffness", 0.0)] => "pantographs[0].shoe_stiffness", "must be > 0, got 0";
    head_stiffness_negative: [("pantographs[0].head_stiffness", (-7000.0))] => "pantographs[0].head_stiffness", "must be >= 0, got -7000";
    frame_stiffness_negative: [("pantographs[0].frame_stiffness", (-1.0))] => "pantographs[0].frame_stiffness", "must be >= 0, got -1";
    head_damping_negative: [("pantographs[0].head_damping", (-130.0))] => "pantographs[0].head_damping", "must be >= 0, got -130";
    frame_damping_negative: [("pantographs[0].frame_damping", (-30.0))] => "pantographs[0].frame_damping", "must be >= 0, got -30";
    head_one_way_damping_negative: [("pantographs[0].head_one_way_damping", (-5.0))] => "pantographs[0].head_one_way_damping", "must be >= 0, got -5";
    frame_one_way_damping_negative: [("pantographs[0].frame_one_way_damping", (-5.0))] => "pantographs[0].frame_one_way_damping", "must be >= 0, got -5";
    uplift_force_zero: [("pantographs[0].uplift_force", 0.0)] => "pantographs[0].uplift_force", "must be > 0, got 0";
    uplift_force_negative: [("pantographs[0].uplift_force", (-90.0))] => "pantographs[0].uplift_force", "must be > 0, got -90";
    series_suspension_zero_damping: [("pantographs[0].series_suspension", {"stiffness": 1000.0, "damping": 0.0})]
        => "pantographs[0].series_suspension.damping", "must be > 0, got 0";
    series_suspension_zero_stiffness: [("pantographs[0].series_suspension", {"stiffness": 0.0, "damping": 300.0})]
        => "pantographs[0].series_suspension.stiffness", "must be > 0, got 0";
    stops_lower_zero: [("pantographs[0].stops", {"lower": 0.0, "upper": 0.05})] => "pantographs[0].stops.lower", "must be < 0, got 0";
    stops_lower_positive: [("pantographs[0].stops", {"lower": 0.01, "upper": 0.05})] => "pantographs[0].stops.lower", "must be < 0, got 0.01";
    stops_upper_zero: [("pantographs[0].stops", {"lower": -0.05, "upper": 0.0})] => "pantographs[0].stops.upper", "must be > 0, got 0";
    start_position_at_end: [("pantographs[0].start_position", 196.6)] => "pantographs[0].start_position", "must be before the catenary's end (196.6 m), got 196.6";
    standing_pantograph_off_catenary: [("speed_kmh", 0.0), ("pantographs[0].start_position", (-1.0))]
        => "pantographs[0].start_position", "a standing pantograph (speed_kmh = 0) must be under the catenary (0 to 196.6 m), got -1";
    empty_pantographs: [("pantographs", [])] => "pantographs", "must list at least one pantograph";
    second_pantograph_is_named: [("pantographs", [
        {"head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82300.0, "head_stiffness": 7000.0, "uplift_force": 90.0},
        {"head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": (-1.0), "head_stiffness": 7000.0, "uplift_force": 90.0}
    ])] => "pantographs[1].shoe_stiffness", "must be > 0, got -1";

    // catenary
    layout_dropper_stiffness_negative: [("catenary.layout.dropper_stiffness", (-1.75e6))] => "catenary.layout.dropper_stiffness", "must be > 0, got -1750000";
    layout_dropper_stiffness_zero: [("catenary.layout.dropper_stiffness", 0.0)] => "catenary.layout.dropper_stiffness", "must be > 0, got 0";
    layout_tower_stiffness_negative: [("catenary.layout.tower_stiffness", (-1.0))] => "catenary.layout.tower_stiffness", "must be > 0, got -1";
    layout_spans_zero: [("catenary.layout.spans", 0)] => "catenary.layout.spans", "must be >= 1, got 0";
    dropper_stiffness_negative: [("catenary.droppers", [{"position": 50.0, "stiffness": (-1.0)}])] => "catenary.droppers[0].stiffness", "must be > 0, got -1";
    tower_stiffness_negative: [("catenary.towers", [{"position": 50.0, "stiffness": (-1.0)}])] => "catenary.towers[0].stiffness", "must be > 0, got -1";
    dropper_at_start: [("catenary.droppers", [{"position": 0.0, "stiffness": 1e5}])]
        => "catenary.droppers[0].position", "must lie inside the catenary (0 < position < length = 196.6 m), got 0";
    dropper_before_start: [("catenary.droppers", [{"position": (-5.0), "stiffness": 1e5}])] => "catenary.droppers[0].position", "got -5";
    dropper_at_end: [("catenary.droppers", [{"position": 10.0, "stiffness": 1e5}, {"position": 196.6, "stiffness": 1e5}])]
        => "catenary.droppers[1].position", "got 196.6";
    dropper_past_end: [("catenary.droppers", [{"position": 1e308, "stiffness": 1e5}])] => "catenary.droppers[0].position", "must lie inside the catenary";
    tower_at_start: [("catenary.towers", [{"position": 0.0, "stiffness": 1e7}])] => "catenary.towers[0].position", "must lie inside the catenary";
    tower_at_end: [("catenary.towers", [{"position": 196.6, "stiffness": 1e7}])] => "catenary.towers[0].position", "got 196.6";
    tower_past_end: [("catenary.towers", [{"position": 250.0, "stiffness": 1e7}])] => "catenary.towers[0].position", "got 250";
    sine_terms_zero: [("catenary.sine_terms", 0)] => "catenary.sine_terms", "must be >= 1, got 0";
    sine_terms_too_many: [("catenary.sine_terms", 5000)] => "catenary.sine_terms", "M = 5000 sine terms with up to 5000 modes tabulated needs about 16.4 GiB for the mode computation, more than the 4 GiB allowed";
    length_zero: [("catenary.length", 0.0)] => "catenary.length", "must be > 0, got 0";
    length_negative: [("catenary.length", (-196.6))] => "catenary.length", "must be > 0, got -196.6";
    messenger_tension_negative: [("catenary.messenger.tension", (-9340.0))] => "catenary.messenger.tension", "must be > 0, got -9340";
    contact_wire_tension_zero: [("catenary.contact_wire.tension", 0.0)] => "catenary.contact_wire.tension", "must be > 0, got 0";
    contact_wire_density_zero: [("catenary.contact_wire.density", 0.0)] => "catenary.contact_wire.density", "must be > 0, got 0";
    bending_stiffness_negative: [("catenary.messenger.bending_stiffness", (-1.0))] => "catenary.messenger.bending_stiffness", "must be >= 0, got -1";
    sag_negative: [("catenary.sag", (-0.05))] => "catenary.sag", "must be >= 0, got -0.05";
    damping_ratio_one: [("catenary.damping_ratio", 1.0)] => "catenary.damping_ratio", "must be in [0, 1), got 1";
    damping_ratio_above_one: [("catenary.damping_ratio", 1.5)] => "catenary.damping_ratio", "must be in [0, 1), got 1.5";
    damping_ratio_negative: [("catenary.damping_ratio", (-0.1))] => "catenary.damping_ratio", "must be in [0, 1), got -0.1";
    max_frequency_negative: [("catenary.modes", {"max_frequency_hz": (-5.0)})] => "catenary.modes.max_frequency_hz", "must be > 0, got -5";
    max_frequency_keeps_no_mode: [("catenary.modes", {"max_frequency_hz": 0.1})]
        => "catenary.modes.max_frequency_hz", "keeps no mode: the lowest natural frequency is 1.0061 Hz, got 0.1";

    // run settings
    speed_negative: [("speed_kmh", (-170.0))] => "speed_kmh", "must be >= 0, got -170";
    duration_zero: [("duration", 0.0)] => "duration", "must be > 0, got 0";
    duration_negative: [("duration", (-3.0))] => "duration", "must be > 0, got -3";
    time_step_zero: [("time_step", 0.0)] => "time_step", "must be > 0, got 0";
    time_step_negative: [("time_step", (-0.001))] => "time_step", "must be > 0, got -0.001";
    time_step_past_duration: [("time_step", 5.0)] => "time_step", "must not exceed the duration (3 s), got 5";
    window_start_at_duration: [("window.start", 3.0)]
        => "window.start", "the window starts at 3.0000 s, after the end (3.0000 s) of pantographs[0]'s time under the catenary";
    window_start_past_duration: [("window.start", 10.0)] => "window.start", "the window starts at 10.0000 s";
    window_start_after_pantograph_leaves: [("speed_kmh", 300.0), ("window.start", 2.5)]
        => "window.start", "(it is there from 0.0000 s to 2.3592 s)";
    window_start_negative: [("window.start", (-1.0))] => "window.start", "must be >= 0, got -1";
    window_end_before_start: [("window.end", 0.2)] => "window.end", "must be greater than window.start (0.5 s), got 0.2";
    window_end_at_start: [("window.end", 0.5)] => "window.end", "must be greater than window.start (0.5 s), got 0.5";

    // huge numbers: JSON cannot hold NaN or infinity, but 1e308 is legal JSON
    huge_head_mass: [("pantographs[0].head_mass", 1e308)] => "pantographs[0].head_mass", "must be at most 1e12 in magnitude, got 1e308";
    huge_negative_head_mass: [("pantographs[0].head_mass", (-1e308))] => "pantographs[0].head_mass", "must be > 0, got -1e308";
    huge_uplift_force: [("pantographs[0].uplift_force", 1e308)] => "pantographs[0].uplift_force", "must be at most 1e12 in magnitude, got 1e308";
    huge_feedback_gain: [("pantographs[0].feedback", {"c2": 1e308})] => "pantographs[0].feedback.c2", "must be at most 1e12 in magnitude, got 1e308";
    huge_series_damping: [("pantographs[0].series_suspension", {"stiffness": 1e3, "damping": 1e308})]
        => "pantographs[0].series_suspension.damping", "must be at most 1e12 in magnitude, got 1e308";
    huge_speed: [("speed_kmh", 1e308)] => "speed_kmh", "must be at most 1e12 in magnitude, got 1e308";
    speed_past_limit: [("speed_kmh", 1001.0)] => "speed_kmh", "must be at most 1000 km/h, got 1001";
    huge_tension: [("catenary.contact_wire.tension", 1e308)] => "catenary.contact_wire.tension", "must be at most 1e12 in magnitude, got 1e308";
    huge_length: [("catenary.length", 1e308)] => "catenary.length", "must be at most 1e12 in magnitude, got 1e308";
    length_past_limit: [("catenary.length", 2e5)] => "catenary.length", "must be at most";
    huge_dropper_stiffness: [("catenary.layout.dropper_stiffness", 1e308)] => "catenary.layout.dropper_stiffness", "must be at most 1e12 in magnitude, got 1e308";
    tiny_density: [("catenary.contact_wire.density", 1e-308)] => "catenary.contact_wire.density", "must be at least 1e-6 kg/m, got 1e-308";
    huge_sag: [("catenary.sag", 1e308)] => "catenary.sag", "must be at most 1e12 in magnitude, got 1e308";
    sag_past_a_tenth_of_the_length: [("catenary.sag", 20.0)] => "catenary.sag", "must be at most 19.66 m (a tenth of the length), got 20";
    huge_max_frequency: [("catenary.modes", {"max_frequency_hz": 1e308})] => "catenary.modes.max_frequency_hz", "must be at most 1e12 in magnitude";
    huge_span_count: [("catenary.layout.spans", 1_000_000_000_000_000_000_usize)] => "catenary.layout.spans", "must be at most 10000, got 1000000000000000000";
    huge_dropper_count: [("catenary.layout.droppers_per_span", 1_000_000_000_000_usize)]
        => "catenary.layout.droppers_per_span", "3 spans of 1000000000000 droppers exceed the 10000 droppers accepted";
    too_many_point_springs: [("catenary.layout.spans", 6000), ("catenary.layout.droppers_per_span", 1)]
        => "catenary.droppers", "droppers and towers exceed the 10000 accepted";
    huge_negative_start_position: [("pantographs[0].start_position", (-1e308))] => "pantographs[0].start_position", "must be at most 1e12 in magnitude, got -1e308";
    pantograph_arriving_after_the_run: [("pantographs[0].start_position", (-200.0))]
        => "pantographs[0].start_position", "200 m behind the catenary, it arrives at 4.2353 s, after the run ends (3 s)";
    huge_duration: [("duration", 1e308)] => "duration", "must be at most 1e12 in magnitude, got 1e308";
}

#[test]
fn time_step_past_the_fastest_mode_names_the_largest_step() {
    let sets = [
        ("catenary.modes", json!("all")),
        ("time_step", json!(0.002)),
    ];
    let Err(e @ SimError::TimeStep { .. }) = build(&sets) else {
        panic!("expected a TimeStep error");
    };
    let message = e.to_string();
    let SimError::TimeStep {
        time_step,
        max_step,
        cause,
    } = e
    else {
        unreachable!()
    };
    assert_eq!(time_step, 0.002);
    assert!(max_step > 0.0 && max_step < time_step, "{max_step}");
    assert!(
        cause.starts_with("the fastest kept mode (mode 40,"),
        "{cause}"
    );
    assert!(
        message.starts_with(
            "time_step: 2e-3 s is past the RK4 stability limit of the fastest kept mode"
        ) && message.contains(&format!("the largest step allowed is {max_step:.4e} s")),
        "{message}"
    );
    // The step named is allowed.
    let at_limit = [
        ("catenary.modes", json!("all")),
        ("time_step", json!(max_step * 0.999)),
        ("duration", json!(1.0)),
        ("window.start", json!(0.2)),
    ];
    build(&at_limit).unwrap();
}

#[test]
fn time_step_past_the_contact_limit_names_the_pantograph() {
    match build(&[("time_step", json!(0.05))]) {
        Err(SimError::TimeStep {
            max_step, cause, ..
        }) => {
            assert!(max_step < 0.05);
            assert!(
                cause.starts_with(
                    "pantographs[0]'s contact spring and suspension (its fastest mode at "
                ),
                "{cause}"
            );
            assert!(
                cause.ends_with("its lightest mass, head, is 9.1e0 kg)"),
                "{cause}"
            );
            let ok = [("time_step", json!(max_step)), ("window.start", json!(0.2))];
            build(&ok).unwrap();
        }
        other => panic!("expected a TimeStep error, got {other:?}"),
    }
}

/// A very light mass sets the limit: the message names it.
#[test]
fn time_step_past_a_light_mass_limit_names_the_mass() {
    match build(&[("pantographs[0].frame_mass", json!(1e-6))]) {
        Err(SimError::TimeStep { cause, .. }) => {
            assert!(
                cause.ends_with("its lightest mass, frame, is 1e-6 kg)"),
                "{cause}"
            );
        }
        other => panic!("expected a TimeStep error, got {other:?}"),
    }
}

/// A lag far shorter than the step sets the limit: the message names the
/// lag, not the contact spring.
#[test]
fn time_step_past_an_actuator_lag_limit_names_the_lag() {
    let sets = [(
        "pantographs[0].feedback",
        json!({"c1": -1000.0, "c3": 1000.0, "lag": 1e-5}),
    )];
    match build(&sets) {
        Err(SimError::TimeStep {
            max_step, cause, ..
        }) => {
            assert_eq!(
                cause,
                "pantographs[0]'s actuator lag (τ = 1e-5 s: its pole at −1/τ)"
            );
            // RK4 on a real pole −1/τ: the limit is about 2.785 τ.
            assert!((max_step / 1e-5 - 2.785).abs() < 0.01, "{max_step}");
        }
        other => panic!("expected a TimeStep error, got {other:?}"),
    }
}

#[test]
fn time_step_past_the_series_joint_limit_names_it() {
    // A stiff spring on a weak damper: the joint's rate K/B is fast.
    let sets = [(
        "pantographs[0].series_suspension",
        json!({"stiffness": 1e7, "damping": 100.0}),
    )];
    match build(&sets) {
        Err(SimError::TimeStep {
            max_step, cause, ..
        }) => {
            assert!(max_step < 1e-3);
            assert_eq!(cause, "pantographs[0]'s series suspension joint");
        }
        other => panic!("expected a TimeStep error, got {other:?}"),
    }
}

#[test]
fn tiny_time_step_is_a_resource_error() {
    match build(&[("time_step", json!(1e-300))]) {
        Err(e @ SimError::Resource(_)) => assert_eq!(
            e.to_string(),
            "resource limit: duration / time_step = 3e300 steps, more than the 1e8 a run may take"
        ),
        other => panic!("expected a Resource error, got {other:?}"),
    }
}

#[test]
fn unknown_top_level_field() {
    let mut v = baseline();
    v["speed"] = json!(170.0);
    expect_json_error(&v.to_string(), "unknown field `speed`, expected one of");
}

#[test]
fn unknown_nested_field() {
    let mut v = baseline();
    v["pantographs"][0]["head_mas"] = json!(9.1);
    expect_json_error(
        &v.to_string(),
        "unknown field `head_mas`, expected one of `name`, `head_mass`",
    );
}

#[test]
fn unknown_deeply_nested_field() {
    let mut v = baseline();
    v["catenary"]["messenger"]["tensoin"] = json!(9340.0);
    expect_json_error(
        &v.to_string(),
        "unknown field `tensoin`, expected one of `tension`",
    );
}

#[test]
fn missing_required_fields() {
    for (parent, key) in [
        ("", "catenary"),
        ("", "pantographs"),
        ("", "speed_kmh"),
        ("catenary", "sine_terms"),
        ("catenary", "length"),
        ("catenary.messenger", "density"),
        ("pantographs[0]", "uplift_force"),
    ] {
        let mut v = baseline();
        let node = if parent.is_empty() {
            &mut v
        } else {
            let mut node = &mut v;
            for part in parent.split('.') {
                node = match part.strip_suffix("[0]") {
                    Some(k) => &mut node[k][0],
                    None => &mut node[part],
                };
            }
            node
        };
        node.as_object_mut().unwrap().remove(key).unwrap();
        expect_json_error(&v.to_string(), &format!("missing field `{key}`"));
    }
}

/// The two-mass keys are optional in the file (a `lumped` chain replaces
/// them), so a missing one is caught when the model is built, by name.
#[test]
fn missing_two_mass_keys_are_named() {
    for key in ["head_mass", "frame_mass", "head_stiffness"] {
        let mut v = baseline();
        v["pantographs"][0].as_object_mut().unwrap().remove(key);
        match System::from_spec(&SystemSpec::from_json(&v.to_string()).unwrap()) {
            Err(SimError::Invalid { field, rule }) => {
                assert_eq!(field, format!("pantographs[0].{key}"));
                assert!(rule.contains(&format!("missing field `{key}`")), "{rule}");
            }
            other => panic!("{key}: expected Invalid, got {other:?}"),
        }
    }
}

#[test]
fn malformed_json() {
    expect_json_error(
        "{\"speed_kmh\": 170.0",
        "EOF while parsing an object at line 1 column 19",
    );
    expect_json_error(
        "{\"speed_kmh\": 170.0,}",
        "trailing comma at line 1 column 21",
    );
    expect_json_error("", "EOF while parsing a value at line 1 column 0");
    expect_json_error("{\"speed_kmh\": NaN}", "expected value at line 1 column 15");
    expect_json_error(
        "{\"speed_kmh\": Infinity}",
        "expected value at line 1 column 15",
    );
    expect_json_error(
        "{\"speed_kmh\": 1e400}",
        "number out of range at line 1 column 19",
    );
    let mut v = baseline();
    v["pantographs"][0]["head_mass"] = json!("9.1");
    expect_json_error(&v.to_string(), "invalid type: string \"9.1\", expected f64");
    v = baseline();
    v["catenary"]["sine_terms"] = json!(-1);
    expect_json_error(
        &v.to_string(),
        "invalid value: integer `-1`, expected usize",
    );
    v = baseline();
    v["catenary"]["modes"] = json!("everything");
    expect_json_error(&v.to_string(), "unknown variant `everything`");
}

#[test]
fn stand_alone_catenary_and_pantograph_errors_have_no_prefix() {
    use pancat_sim::{Catenary, CatenarySpec, Pantograph, PantographSpec};
    let mut cat = baseline()["catenary"].clone();
    cat["sine_terms"] = json!(0);
    let spec = CatenarySpec::from_json(&cat.to_string()).unwrap();
    let e = Catenary::from_spec(&spec, "").unwrap_err();
    assert_eq!(e.to_string(), "sine_terms: must be >= 1, got 0");
    let mut pant = baseline()["pantographs"][0].clone();
    pant["head_mass"] = json!(-2.0);
    let spec = PantographSpec::from_json(&pant.to_string()).unwrap();
    let e = Pantograph::from_spec(&spec, "").unwrap_err();
    assert_eq!(e.to_string(), "head_mass: must be > 0, got -2");
    pant["head_mas"] = json!(1.0);
    let e = PantographSpec::from_json(&pant.to_string()).unwrap_err();
    assert!(e.to_string().contains("unknown field `head_mas`"), "{e}");
}

#[test]
fn modes_of_another_catenary_are_refused() {
    let a = SystemSpec::from_json(&text(&[])).unwrap();
    let b = SystemSpec::from_json(&text(&[("catenary.sag", json!(0.05))])).unwrap();
    let modes = System::from_spec(&a).unwrap().modes().clone();
    match System::with_modes(&b, modes) {
        Err(SimError::Invalid { field, rule }) => {
            assert_eq!(field, "catenary");
            assert!(rule.contains("different catenary"), "{rule}");
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
    // Modes read from a description compare a system's catenary block
    // with it first; modes computed from a model have none and compare the
    // models. Either way the same catenary is taken and another refused.
    use pancat_sim::{Catenary, Modes};
    use std::sync::Arc;
    let read = Arc::new(Modes::from_spec(&a.catenary, "catenary").unwrap());
    let cat = Catenary::from_spec(&a.catenary, "catenary").unwrap();
    let computed = Arc::new(Modes::compute(&cat).unwrap());
    for modes in [read, computed] {
        assert!(System::with_modes(&a, modes.clone()).is_ok());
        let e = System::with_modes(&b, modes).unwrap_err();
        assert!(e.to_string().contains("different catenary"), "{e}");
    }
}

/// A huge but finite value that the model can carry must give a finite
/// result or a `NonFinite` outcome — never NaN in a completed report.
fn run_outcome(sets: &[(&str, Value)]) -> pancat_sim::RunReport {
    let mut all = vec![("duration", json!(1.0)), ("window.start", json!(0.2))];
    all.extend(sets.iter().cloned());
    let sys = build(&all).unwrap();
    simulate(&sys, &RunOptions::default()).unwrap()
}

fn assert_finite_metrics(r: &pancat_sim::RunReport) {
    for m in &r.pantographs {
        assert!(m.all_finite(), "{:?}: {m:?}", r.status);
    }
}

/// Values at the bounds the validation allows (1e12 in magnitude).
#[test]
fn values_at_the_bounds_run_to_finite_metrics() {
    let cases: [&[(&str, Value)]; 6] = [
        &[
            ("pantographs[0].head_mass", json!(1e12)),
            ("pantographs[0].frame_mass", json!(1e12)),
        ],
        &[("pantographs[0].uplift_force", json!(1e12))],
        &[
            ("catenary.layout.dropper_stiffness", json!(1e12)),
            ("catenary.layout.tower_stiffness", json!(1e12)),
        ],
        &[("catenary.contact_wire.bending_stiffness", json!(1e12))],
        &[("catenary.length", json!(1e5))],
        &[("catenary.sag", json!(19.66))],
    ];
    for sets in cases {
        let r = run_outcome(sets);
        assert_eq!(r.status, RunStatus::Completed, "{sets:?}");
        assert_finite_metrics(&r);
    }
}

#[test]
fn tension_and_density_at_the_bounds_need_a_smaller_step() {
    for sets in [
        [
            ("catenary.contact_wire.tension", json!(1e12)),
            ("catenary.messenger.tension", json!(1e12)),
        ],
        [
            ("catenary.contact_wire.density", json!(1e-6)),
            ("catenary.messenger.density", json!(1e-6)),
        ],
    ] {
        assert!(
            matches!(build(&sets), Err(SimError::TimeStep { .. })),
            "{sets:?}"
        );
    }
}

/// Unstable feedback is legal: the run ends in a `NonFinite` outcome.
/// Diverging before the window opens, no metric is touched.
#[test]
fn unstable_feedback_before_the_window_is_a_clean_non_finite_outcome() {
    let r = run_outcome(&[
        ("pantographs[0].feedback", json!({"c4": -1e5})),
        ("time_step", json!(1e-4)),
        ("window.start", json!(0.5)),
    ]);
    match &r.status {
        RunStatus::NonFinite { time, quantity } => {
            assert!(*time < 0.5, "{time}");
            assert!(quantity.starts_with("pantographs[0]."), "{quantity}");
        }
        s => panic!("expected NonFinite, got {s:?}"),
    }
    assert_finite_metrics(&r);
}

/// Diverging inside the window, the run stops as `NonFinite` before a
/// diverged sample reaches the metrics, which stay finite.
#[test]
fn unstable_feedback_in_the_window_gives_finite_metrics() {
    let r = run_outcome(&[
        ("pantographs[0].feedback", json!({"c4": -1e4})),
        ("duration", json!(3.0)),
    ]);
    assert!(
        matches!(r.status, RunStatus::NonFinite { .. }),
        "{:?}",
        r.status
    );
    assert_finite_metrics(&r);
}

/// The baseline with one dropper per span (M = 20 resolves it) and a 1 s run.
fn clean(sets: &[(&str, Value)]) -> System {
    let mut all = vec![
        ("catenary.layout.droppers_per_span", json!(1)),
        ("duration", json!(1.0)),
        ("window.start", json!(0.2)),
    ];
    all.extend(sets.iter().cloned());
    build(&all).unwrap()
}

#[test]
fn clean_system_has_no_warning() {
    assert_eq!(clean(&[]).warnings(), Vec::<String>::new());
}

#[test]
fn warns_speed_above_70_percent_of_the_wave_speed() {
    let sys = clean(&[("speed_kmh", json!(400.0))]);
    assert_eq!(sys.warnings().len(), 1, "{:?}", sys.warnings());
    assert!(
        sys.warnings()[0].starts_with("speed_kmh: 400.0 km/h is 84% of the wave speed"),
        "{:?}",
        sys.warnings()
    );
    // 70% exactly is not warned about.
    let wave_kmh = sys.modes().catenary().wave_speed() * 3.6;
    assert!(clean(&[("speed_kmh", json!(0.69 * wave_kmh))])
        .warnings()
        .is_empty());
    let r = simulate(&sys, &RunOptions::default()).unwrap();
    assert_eq!(r.warnings, sys.warnings());
}

#[test]
fn warns_stops_beyond_the_model_range() {
    let upper = clean(&[(
        "pantographs[0].stops",
        json!({"lower": -0.05, "upper": 0.3}),
    )]);
    let lower = clean(&[(
        "pantographs[0].stops",
        json!({"lower": -0.25, "upper": 0.05}),
    )]);
    for sys in [upper, lower] {
        assert_eq!(sys.warnings().len(), 1, "{:?}", sys.warnings());
        assert!(sys.warnings()[0].starts_with("pantographs[0].stops: a travel beyond 0.2 m"));
    }
    assert!(
        clean(&[("pantographs[0].stops", json!({"lower": -0.2, "upper": 0.2}))])
            .warnings()
            .is_empty()
    );
}

#[test]
fn warns_sine_terms_too_few_for_the_dropper_spacing() {
    let sys = build(&[("duration", json!(1.0)), ("window.start", json!(0.2))]).unwrap();
    assert_eq!(sys.warnings().len(), 1, "{:?}", sys.warnings());
    assert!(
        sys.warnings()[0].starts_with("catenary.sine_terms: M = 20 resolves half-waves of 9.83 m, not much finer than the 5.46 m dropper spacing"),
        "{:?}",
        sys.warnings()
    );
}
