//! Bad input for the catenary's added elements (issue 12): each refused
//! with an error naming the field and the rule. The baseline system
//! (`studies/systems/baseline.json`, towers at 65.53 and 131.07 m) with one
//! change per case; the same cases through the binary are rows of
//! `tests/cli_errors.rs` and `docs/bad-inputs.md`.

use pancat_sim::spec::set_path;
use pancat_sim::{SimError, System, SystemSpec};
use serde_json::{json, Value};

fn build(sets: &[(&str, Value)]) -> Result<System, SimError> {
    let mut v = pancat_sim::reference::system_json("baseline").unwrap();
    for (p, value) in sets {
        set_path(&mut v, p, value.clone()).unwrap();
    }
    System::from_spec(&SystemSpec::from_json(&v.to_string())?)
}

fn refused(sets: &[(&str, Value)], field: &str, rule: &str) {
    match build(sets) {
        Err(SimError::Invalid { field: f, rule: r }) => {
            assert_eq!(f, field, "{sets:?}: {r}");
            assert!(r.contains(rule), "{r:?} lacks {rule:?}");
        }
        other => panic!("{sets:?}: expected Invalid on {field}, got {other:?}"),
    }
}

#[test]
fn elements_outside_the_catenary() {
    refused(
        &[(
            "catenary.point_masses",
            json!([{"position": 200.0, "mass": 1.0, "wire": "messenger"}]),
        )],
        "catenary.point_masses[0].position",
        "must lie inside the catenary (0 < position < length = 196.6 m), got 200",
    );
    refused(
        &[(
            "catenary.steady_arms",
            json!([{"position": 0.0, "stiffness": 1e4}]),
        )],
        "catenary.steady_arms[0].position",
        "must lie inside the catenary",
    );
    refused(
        &[(
            "catenary.layout.dropper_offsets",
            json!([1.0, 2.0, 3.0, 4.0, 5.0, 70.0]),
        )],
        "catenary.layout.dropper_offsets[5]",
        "must lie inside the span (0 < offset < 65.53",
    );
}

#[test]
fn two_supports_at_one_point() {
    refused(
        &[(
            "catenary.towers",
            json!([{"position": 30.0, "stiffness": 1e6}, {"position": 30.0, "stiffness": 2e6}]),
        )],
        "catenary.towers[1].position",
        "two supports of the messenger at one point: 30 m is also where catenary.towers[0] is",
    );
    // An explicit tower on a layout's tower.
    refused(
        &[(
            "catenary.towers",
            json!([{"position": 196.6 / 3.0, "stiffness": 1e6}]),
        )],
        "catenary.towers[0].position",
        "two supports of the messenger at one point",
    );
    // An explicit steady arm where the layout puts one.
    refused(
        &[
            (
                "catenary.layout.steady_arm",
                json!({"stiffness": 1e4, "mass": 1.0}),
            ),
            (
                "catenary.steady_arms",
                json!([{"position": 2.0 * 196.6 / 3.0, "stiffness": 1e4}]),
            ),
        ],
        "catenary.steady_arms[0].position",
        "two supports of the contact wire at one point",
    );
    // A tower and a steady arm at one point hold different wires: legal.
    assert!(build(&[("catenary.layout.steady_arm", json!({"stiffness": 1e4}))]).is_ok());
}

#[test]
fn pre_sags_that_cannot_be() {
    refused(
        &[(
            "catenary.pre_sag",
            json!({"depth": 2.0, "encumbrance": 1.5}),
        )],
        "catenary.pre_sag.depth",
        "must be less than the encumbrance (1.5 m), got 2",
    );
    // w L² / 8T = 0.955·9.81·65.5² / (8·12000) = 0.42 m: 1 m would need pushing droppers.
    refused(
        &[(
            "catenary.pre_sag",
            json!({"depth": 1.0, "encumbrance": 1.5}),
        )],
        "catenary.pre_sag.depth",
        "not reachable with tension-only droppers",
    );
    refused(
        &[
            ("catenary.sag", json!(0.05)),
            (
                "catenary.pre_sag",
                json!({"depth": 0.05, "encumbrance": 1.5}),
            ),
        ],
        "catenary.pre_sag",
        "give either sag",
    );
    refused(
        &[
            ("catenary.layout.droppers_per_span", json!(0)),
            (
                "catenary.pre_sag",
                json!({"depth": 0.05, "encumbrance": 1.5}),
            ),
        ],
        "catenary.pre_sag",
        "needs droppers",
    );
    // A legal pre-sag of the baseline builds.
    assert!(build(&[(
        "catenary.pre_sag",
        json!({"depth": 0.05, "encumbrance": 1.5})
    )])
    .is_ok());
}

#[test]
fn a_cut_off_that_keeps_no_mode() {
    refused(
        &[("catenary.modes", json!({"max_frequency_hz": 0.5}))],
        "catenary.modes.max_frequency_hz",
        "keeps no mode: the lowest natural frequency is 1.0061 Hz, got 0.5",
    );
}

#[test]
fn bad_masses_and_damping() {
    refused(
        &[(
            "catenary.point_masses",
            json!([{"position": 50.0, "mass": 0.0, "wire": "contact_wire"}]),
        )],
        "catenary.point_masses[0].mass",
        "must be > 0, got 0",
    );
    refused(
        &[("catenary.layout.dropper_mass", json!(-1.0))],
        "catenary.layout.dropper_mass",
        "must be >= 0, got -1",
    );
    refused(
        &[("catenary.layout.clamp_masses", json!({"messenger": -0.2}))],
        "catenary.layout.clamp_masses.messenger",
        "must be >= 0, got -0.2",
    );
    refused(
        &[("catenary.layout.dropper_offsets", json!([1.0, 2.0]))],
        "catenary.layout.dropper_offsets",
        "gives 2 positions for droppers_per_span = 6",
    );
    refused(
        &[(
            "catenary.rayleigh_damping",
            json!({"alpha": 0.1, "beta": 1e-4}),
        )],
        "catenary.rayleigh_damping",
        "give either damping_ratio (modal) or rayleigh_damping, not both",
    );
    refused(
        &[
            ("catenary.damping_ratio", Value::Null),
            (
                "catenary.rayleigh_damping",
                json!({"alpha": -0.1, "beta": 1e-4}),
            ),
        ],
        "catenary.rayleigh_damping.alpha",
        "must be >= 0, got -0.1",
    );
    // Unknown keys and wires are format errors.
    let e = build(&[(
        "catenary.point_masses",
        json!([{"position": 50.0, "mass": 1.0, "wire": "carrier"}]),
    )])
    .unwrap_err()
    .to_string();
    assert!(e.contains("unknown variant `carrier`"), "{e}");
}

#[test]
fn memory_estimate_refuses_huge_series() {
    refused(
        &[("catenary.sine_terms", json!(5000))],
        "catenary.sine_terms",
        "M = 5000 sine terms with up to 5000 modes tabulated needs about 16.4 GiB for the mode computation, more than the 4 GiB allowed (about M = 2468 fits",
    );
    // A 20-span 1.2 km section at M = 1500 (refused before: M ≤ 500) is accepted.
    let spec = pancat_sim::reference::system("long-section-1200m").unwrap();
    assert_eq!(spec.catenary.sine_terms, 1500);
    let cat = pancat_sim::Catenary::from_spec(&spec.catenary, "catenary").unwrap();
    assert_eq!(cat.towers().len(), 19);
    assert_eq!(cat.droppers().len(), 180);
}

/// The whole 1.2 km section at M = 1500: about 45 s for the modes and 1.2
/// GB on this project's machine, too long for the suite (`--ignored`).
#[test]
#[ignore]
fn long_section_at_m_1500_runs() {
    let spec = pancat_sim::reference::system("long-section-1200m").unwrap();
    let sys = System::from_spec(&spec).unwrap();
    let r = pancat_sim::simulate(&sys, &Default::default()).unwrap();
    assert_eq!(r.status, pancat_sim::RunStatus::Completed);
    assert!(r.pantographs[0].delta_f.is_finite());
}

#[test]
fn slack_droppers_need_a_pre_sag() {
    refused(
        &[("catenary.slack_droppers", json!({"within": 60.0}))],
        "catenary.slack_droppers",
        "needs pre_sag",
    );
    refused(
        &[
            (
                "catenary.pre_sag",
                json!({"depth": 0.05, "encumbrance": 1.5}),
            ),
            ("catenary.slack_droppers", json!({"within": 0.0})),
        ],
        "catenary.slack_droppers.within",
        "must be > 0, got 0",
    );
    assert!(build(&[
        (
            "catenary.pre_sag",
            json!({"depth": 0.05, "encumbrance": 1.5})
        ),
        ("catenary.slack_droppers", json!({"within": 60.0})),
    ])
    .is_ok());
}
