//! The fused RK4 ([`pancat_sim::integrator::Rk4`]) against textbook RK4 on
//! the plain right-hand side ([`System::derivatives`]): the same states to
//! rounding, in every configuration the step has a branch for. The fused
//! step accumulates the update stage by stage and fuses its multiply–adds
//! where the processor has FMA, so it is not the textbook's bits; every
//! state and contact value must agree to [`TOLERANCE`] of the largest
//! magnitude that entry has had so far, and the stops exactly, over 3000
//! steps (3 s, losses of contact included).

use crate::common;

use pancat_sim::integrator::Rk4;
use pancat_sim::spec::{SeriesSuspensionSpec, StopsSpec};
use pancat_sim::System;

/// Agreement asked of the fused step, relative to each entry's scale.
const TOLERANCE: f64 = 1e-10;

/// Whether `a` agrees with `b` to [`TOLERANCE`] of `scale` (updated with `b`).
fn close(a: &[f64], b: &[f64], scale: &mut [f64]) -> Option<usize> {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        scale[i] = scale[i].max(y.abs());
        if (x - y).abs() > TOLERANCE * scale[i] + 1e-300 {
            return Some(i);
        }
    }
    None
}

fn compare(name: &str, spec: &pancat_sim::SystemSpec, steps: usize) {
    let sys = System::from_spec(spec).unwrap();
    let mut fused = Rk4::new(&sys);
    let mut textbook = common::TextbookRk4::new(&sys);
    let (mut y1, mut y2) = (sys.initial_state(), sys.initial_state());
    let n_p = sys.pantographs().len();
    let (mut s1, mut s2) = (vec![Default::default(); n_p], vec![Default::default(); n_p]);
    let dt = sys.time_step();
    let mut contacts = 0;
    let mut scale = vec![0.0; y1.len()];
    let mut contact_scale = vec![0.0; 2 * n_p];
    for k in 0..steps.min(sys.steps()) {
        let t = k as f64 * dt;
        let c1 = fused.begin(&sys, t, &y1, &s1).to_vec();
        fused.complete(&sys, t, dt, &mut y1, &mut s1);
        let c2 = textbook.step(&sys, t, dt, &mut y2, &mut s2);
        if let Some(i) = close(&y1, &y2, &mut scale) {
            panic!(
                "{name}: state {i} differs after step {k}: {} against {} (scale {})",
                y1[i], y2[i], scale[i]
            );
        }
        let flat = |c: &[Option<(f64, f64)>]| -> Vec<f64> {
            c.iter()
                .flat_map(|c| c.map_or([0.0, 0.0], |(a, b)| [a, b]))
                .collect()
        };
        let same_kind = c1.iter().zip(&c2).all(|(a, b)| a.is_some() == b.is_some());
        assert!(
            same_kind,
            "{name}: contacts differ at step {k}: {c1:?} / {c2:?}"
        );
        if let Some(i) = close(&flat(&c1), &flat(&c2), &mut contact_scale) {
            panic!("{name}: contact value {i} differs at step {k}: {c1:?} / {c2:?}");
        }
        assert_eq!(s1, s2, "{name}: stops differ after step {k}");
        contacts += c1.iter().filter(|c| c.is_some()).count();
    }
    assert!(
        contacts > 0,
        "{name}: no pantograph ever reached the catenary"
    );
}

#[test]
fn fused_steps_match_textbook_rk4() {
    let base = common::system("baseline");
    compare("baseline", &base, 3000);
    // Losses of contact.
    let mut fast = base.clone();
    fast.speed_kmh = 185.0;
    compare("baseline at 185 km/h", &fast, 3000);
    // Air-cylinder suspension; active; one-way dampers.
    compare("ideal", &common::system("ideal"), 3000);
    compare("lqr", &common::system("lqr-full-state"), 3000);
    // Two pantographs, one arriving late with stops, one-way dampers,
    // a series suspension, sag, and N = 11 modes (not a multiple of the block).
    let mut two = fast.clone();
    two.catenary.sine_terms = 22;
    two.catenary.sag = 0.05;
    two.pantographs[0].head_one_way_damping = 40.0;
    two.pantographs[0].frame_one_way_damping = 60.0;
    let mut second = two.pantographs[0].clone();
    second.start_position = -20.0;
    second.stops = Some(StopsSpec {
        lower: -0.01,
        upper: 0.01,
        ..Default::default()
    });
    second.series_suspension = Some(SeriesSuspensionSpec {
        stiffness: 800.0,
        damping: 120.0,
        ..Default::default()
    });
    two.pantographs.push(second);
    compare("two pantographs", &two, 3000);
    // Three pantographs (the general path of the pass over the modes).
    let mut three = two.clone();
    let mut third = three.pantographs[0].clone();
    third.start_position = -40.0;
    three.pantographs.push(third);
    compare("three pantographs", &three, 3000);
    // Three-mass chains: one (specialised), two (specialised), and one
    // beside a two-mass pantograph (the general path), with a stop on the
    // lower link, and the actuator and series suspension on the middle mass.
    let chain: pancat_sim::PantographSpec = serde_json::from_value(serde_json::json!({
        "lumped": { "masses": [6.0, 9.0, 7.5], "stiffnesses": [7000.0, 15500.0, 160.0],
                    "dampings": [0.0, 5.0, 100.0], "one_way_dampings": [20.0, 0.0, 30.0],
                    "actuator_mass": 1 },
        "shoe_stiffness": 50000.0, "uplift_force": 100.0,
        "stops": {"lower": -0.002, "upper": 0.002, "link": 1},
        "series_suspension": {"stiffness": 1000.0, "damping": 250.0, "mass": 1},
        "feedback": {"gains": [0.0, 0.0, 100.0, 200.0, 0.0, 0.0]}
    }))
    .unwrap();
    let mut one = fast.clone();
    one.pantographs = vec![chain.clone()];
    compare("one three-mass pantograph", &one, 3000);
    let mut later = chain.clone();
    later.start_position = -20.0;
    let mut pair = one.clone();
    pair.pantographs.push(later.clone());
    compare("two three-mass pantographs", &pair, 3000);
    let mut mixed = fast.clone();
    mixed.pantographs.push(later);
    compare("a two-mass and a three-mass pantograph", &mixed, 3000);
    // A pre-sagged catenary with point masses and steady arms: the static
    // shape is added to the wire's displacement at the contact (issue 12),
    // with stops engaging (the end-of-step contact).
    let mut modern = common::system("modern-high-speed");
    modern.catenary.sine_terms = 200;
    compare("modern, pre-sag", &modern, 3000);
    modern.pantographs[0].stops = Some(StopsSpec {
        lower: -0.002,
        upper: 0.002,
        ..Default::default()
    });
    compare("modern, pre-sag, stops", &modern, 3000);
    // Slack droppers near the pantograph (issue 12).
    modern.catenary.slack_droppers = Some(pancat_sim::spec::SlackDroppersSpec {
        within: 30.0,
        enabled: true,
    });
    compare("modern, slack droppers", &modern, 3000);
}

/// A run's report as JSON (every number written to its shortest
/// round-trip form, so equal text is equal bits).
fn report_json(sys: &System, opts: &pancat_sim::RunOptions) -> String {
    serde_json::to_string(&pancat_sim::simulate(sys, opts).unwrap()).unwrap()
}

/// The driver's lean steps (one or two pantographs, only metrics and
/// statistics recorded: `integrator/lean.rs`) give what the general step gives (taken
/// when a history is recorded) to the bit, with and without the statistics, in every branch the lean step has:
/// losses of contact, stops engaging, a pre-sag, a pantograph arriving late
/// or leaving early, feedback, an air-cylinder suspension, a series
/// suspension, a three-mass chain, two pantographs, and a run that diverges.
#[test]
fn lean_and_general_steps_agree_to_the_bit() {
    let lean = pancat_sim::RunOptions::default();
    let general = pancat_sim::RunOptions {
        history_every: Some(usize::MAX),
        ..Default::default()
    };
    let mut cases: Vec<(String, pancat_sim::SystemSpec)> = Vec::new();
    for v in [135.0, 170.0, 185.0] {
        let mut s = common::system("baseline");
        s.speed_kmh = v;
        cases.push((format!("baseline {v}"), s));
    }
    for f in [
        "aluminium",
        "ideal",
        "active",
        "active-improved",
        "lqr-full-state",
        "three-mass",
    ] {
        cases.push((f.to_string(), common::system(f)));
    }
    let mut modern = common::system("modern-high-speed");
    modern.catenary.sine_terms = 200;
    modern.pantographs[0].stops = Some(StopsSpec {
        lower: -0.002,
        upper: 0.002,
        ..Default::default()
    });
    cases.push(("modern, pre-sag, stops".into(), modern));
    let mut late = common::system("baseline");
    late.speed_kmh = 185.0;
    late.pantographs[0].start_position = -20.0;
    late.pantographs[0].series_suspension = Some(SeriesSuspensionSpec {
        stiffness: 800.0,
        damping: 120.0,
        ..Default::default()
    });
    cases.push(("late, series suspension".into(), late.clone()));
    let mut early = late.clone();
    early.pantographs[0].start_position = 60.0;
    cases.push(("leaving early".into(), early));
    // A plain two-mass pantograph with every element it may have, its
    // stops engaging (the stop branch of the stages as values).
    let mut all = pancat_sim::reference::variants::every_element(common::system("baseline"));
    cases.push(("all elements, stops engaging".into(), all.clone()));
    all.pantographs[0].series_suspension = None;
    all.pantographs[0].feedback = None;
    cases.push(("stops engaging".into(), all));
    // Two pantographs: plain two-mass ones (one with stops, on a sagged
    // catenary, M = 23), a pair of three-mass ones with pre-sag, and a
    // two-mass beside a three-mass one (the general step).
    cases.push((
        "two pantographs".into(),
        common::system("baseline-two-pantographs"),
    ));
    // A path of 39 MB, which the two-pantograph pass prefetches a step
    // ahead (one pantograph: "modern, pre-sag, stops", 23 MB).
    let mut long = common::system("baseline-two-pantographs");
    long.catenary.sine_terms = 200;
    cases.push(("two pantographs, M = 200".into(), long));
    cases.push((
        "two pantographs, sagged, stops".into(),
        pancat_sim::reference::variants::two_pantographs_sagged(common::system("baseline")),
    ));
    cases.push((
        "two three-mass pantographs, pre-sag".into(),
        common::system("modern-high-speed-two-pantographs"),
    ));
    let mut mixed = common::system("baseline");
    let mut second = common::system("three-mass").pantographs[0].clone();
    second.start_position = -20.0;
    mixed.pantographs.push(second);
    cases.push(("a two-mass and a three-mass pantograph".into(), mixed));
    let mut diverging = common::system("active");
    if let Some(fb) = diverging.pantographs[0].feedback.as_mut() {
        (fb.c1, fb.c2, fb.c3, fb.c4) = (-40.0 * fb.c1, 5e3, -40.0 * fb.c3, 5e3);
    }
    cases.push(("diverging".into(), diverging));
    let mut statuses = Vec::new();
    let (with_stats, general_stats) = (
        pancat_sim::RunOptions {
            statistics: true,
            ..lean.clone()
        },
        pancat_sim::RunOptions {
            statistics: true,
            ..general.clone()
        },
    );
    for (name, spec) in &cases {
        let sys = System::from_spec(spec).unwrap();
        let (a, b) = (report_json(&sys, &lean), report_json(&sys, &general));
        assert_eq!(a, b, "{name}: the lean and general runs differ");
        let (c, d) = (
            report_json(&sys, &with_stats),
            report_json(&sys, &general_stats),
        );
        assert_eq!(
            c, d,
            "{name}: with statistics, the lean and general runs differ"
        );
        statuses.push(serde_json::from_str::<serde_json::Value>(&a).unwrap()["status"].clone());
    }
    assert!(
        statuses.iter().any(|s| s == "non_finite"),
        "no case diverged: {statuses:?}"
    );
}
