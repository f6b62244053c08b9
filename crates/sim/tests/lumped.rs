//! Lumped pantographs (`lumped`: a chain of masses, head first): the
//! two-mass baseline written as a chain gives the same runs; a three-mass
//! chain's frequency response is the closed form; the stops' impact keeps
//! momentum; bad chains are errors naming their field.

use crate::common;

use approx::assert_relative_eq;
use pancat_sim::linear::LinearModel;
use pancat_sim::pantograph::Stop;
use pancat_sim::reference::oscillators;
use pancat_sim::spec::set_path;
use pancat_sim::{simulate, Pantograph, PantographSpec, RunOptions, SimError, System, SystemSpec};
use serde_json::{json, Value};

fn baseline_json() -> Value {
    serde_json::to_value(common::system("baseline")).unwrap()
}

/// The baseline system with its pantograph replaced by `pantograph`.
fn with_pantograph(pantograph: Value) -> Value {
    let mut v = baseline_json();
    v["pantographs"] = json!([pantograph]);
    v
}

/// The baseline pantograph of Table 3.1 written as a chain of two.
fn baseline_lumped() -> Value {
    json!({
        "name": "baseline pantograph (Table 3.1)",
        "lumped": { "masses": [9.1, 17.2], "stiffnesses": [7000.0, 0.0], "dampings": [130.0, 30.0] },
        "shoe_stiffness": 82300.0, "uplift_force": 90.0
    })
}

fn run(v: &Value) -> pancat_sim::RunReport {
    let spec = SystemSpec::from_json(&v.to_string()).unwrap();
    let sys = System::from_spec(&spec).unwrap();
    simulate(
        &sys,
        &RunOptions {
            history_every: Some(1),
            ..Default::default()
        },
    )
    .unwrap()
}

fn history_bits(r: &pancat_sim::RunReport) -> Vec<u64> {
    r.history
        .as_ref()
        .unwrap()
        .samples
        .iter()
        .flat_map(|s| [s.y_cat, s.y_head, s.y_frame, s.f_contact, s.f_actuator])
        .map(f64::to_bits)
        .collect()
}

/// Acceptance: the two-mass baseline in the `lumped` form gives the ΔF of
/// `studies/systems/baseline.json` to 1e-12 relative (in fact to the bit:
/// the same chain is built from either form).
#[test]
fn two_mass_baseline_as_a_chain_gives_the_same_runs() {
    for speed in [135.0, 170.0, 185.0] {
        let mut two = baseline_json();
        two["speed_kmh"] = json!(speed);
        let mut chain = with_pantograph(baseline_lumped());
        chain["speed_kmh"] = json!(speed);
        let (a, b) = (run(&two), run(&chain));
        assert_relative_eq!(
            a.pantographs[0].delta_f,
            b.pantographs[0].delta_f,
            max_relative = 1e-12
        );
        assert_eq!(history_bits(&a), history_bits(&b), "{speed} km/h");
    }
}

/// The same with every attachment: one-way dampers on both links, a frame
/// spring, stops, an air-cylinder suspension and feedback.
#[test]
fn every_element_maps_from_the_two_mass_keys_to_the_chain() {
    let extras = json!({
        "stops": {"lower": -0.004, "upper": 0.004},
        "series_suspension": {"stiffness": 800.0, "damping": 120.0}
    });
    let mut two = baseline_json();
    let p = &mut two["pantographs"][0];
    for (k, v) in [
        ("head_one_way_damping", json!(40.0)),
        ("frame_one_way_damping", json!(60.0)),
        ("frame_stiffness", json!(500.0)),
        ("stops", extras["stops"].clone()),
        ("series_suspension", extras["series_suspension"].clone()),
        (
            "feedback",
            json!({"c1": -2000.0, "c2": 50.0, "c3": 2000.0, "c4": 300.0}),
        ),
    ] {
        p[k] = v;
    }
    two["speed_kmh"] = json!(185.0);
    let mut chain = with_pantograph(json!({
        "lumped": { "masses": [9.1, 17.2], "stiffnesses": [7000.0, 500.0],
                    "dampings": [130.0, 30.0], "one_way_dampings": [40.0, 60.0] },
        "shoe_stiffness": 82300.0, "uplift_force": 90.0,
        "stops": extras["stops"], "series_suspension": extras["series_suspension"],
        "feedback": {"gains": [-2000.0, 50.0, 2000.0, 300.0]}
    }));
    chain["speed_kmh"] = json!(185.0);
    let (a, b) = (run(&two), run(&chain));
    assert_eq!(history_bits(&a), history_bits(&b));
    assert_eq!(a.pantographs[0].delta_f, b.pantographs[0].delta_f);
}

/// A three-mass chain (the example of the issue, with a series suspension
/// left out): masses, links head first.
fn three_mass() -> Pantograph {
    let spec: PantographSpec = serde_json::from_value(json!({
        "lumped": { "masses": [6.0, 9.0, 7.5], "stiffnesses": [7000.0, 15500.0, 160.0],
                    "dampings": [10.0, 20.0, 100.0] },
        "shoe_stiffness": 50000.0, "uplift_force": 100.0
    }))
    .unwrap();
    Pantograph::from_spec(&spec, "").unwrap()
}

/// Acceptance: the response of a three-mass chain is the closed form
/// X = (−ω²M + jωC + K + k_eff e₁e₁ᵀ)⁻¹ k_eff e₁ per unit catenary height,
/// F = k_eff (X₁ − 1), with M, C, K written out by hand
/// (`pancat_sim::reference::oscillators::chain_response`), to 1e-9
/// relative, with and without a catenary spring in series with the shoe.
#[test]
fn three_mass_frequency_response_is_the_closed_form() {
    let p = three_mass();
    let (m, k, c) = (
        [6.0, 9.0, 7.5],
        [7000.0, 15500.0, 160.0],
        [10.0, 20.0, 100.0],
    );
    for catenary_spring in [None, Some(5450.0)] {
        let model = LinearModel::from_pantograph(&p, catenary_spring, false).unwrap();
        let k_eff = catenary_spring.map_or(50000.0, |kc| oscillators::series(50000.0, kc));
        assert_relative_eq!(model.effective_stiffness(), k_eff, max_relative = 1e-15);
        assert_eq!(model.n_states(), 6);
        for f in [0.3, 1.0, 2.0, 3.7, 8.0, 25.0] {
            let w = 2.0 * std::f64::consts::PI * f;
            let (x, force) = oscillators::chain_response(&m, &k, &c, k_eff, w).unwrap();
            let g = model.transfer_at(f).unwrap();
            assert_eq!(g.nrows(), 4);
            for i in 0..3 {
                assert!(
                    (g[(i, 0)] - x[i]).norm() <= 1e-9 * x[i].norm(),
                    "mass {i} at {f} Hz: {} vs {}",
                    g[(i, 0)],
                    x[i]
                );
            }
            assert!(
                (g[(3, 0)] - force).norm() <= 1e-9 * force.norm(),
                "contact force at {f} Hz: {} vs {force}",
                g[(3, 0)]
            );
            let row = &model
                .frequency_response(&pancat_sim::linear::Frequencies::List(vec![f]))
                .unwrap()
                .rows[0];
            assert_eq!(row.masses.len(), 3);
            assert_relative_eq!(
                row.contact_force.magnitude,
                force.norm(),
                max_relative = 1e-9
            );
            assert_relative_eq!(row.masses[2].magnitude, x[2].norm(), max_relative = 1e-9);
        }
    }
}

/// The linear model of the two-mass form is the chain's, entry for entry.
#[test]
fn two_mass_form_and_chain_have_the_same_linear_model() {
    let two = Pantograph::from_spec(&common::system("ideal").pantographs[0], "").unwrap();
    let chain: PantographSpec = serde_json::from_value(json!({
        "lumped": { "masses": [9.1, 17.2], "stiffnesses": [3500.0, 0.0], "dampings": [100.0, 0.0] },
        "shoe_stiffness": 82300.0, "uplift_force": 90.0,
        "series_suspension": {"stiffness": 1000.0, "damping": 250.0}
    }))
    .unwrap();
    let chain = Pantograph::from_spec(&chain, "").unwrap();
    let (a, b) = (
        LinearModel::from_pantograph(&two, Some(5450.0), true).unwrap(),
        LinearModel::from_pantograph(&chain, Some(5450.0), true).unwrap(),
    );
    assert_eq!((&a.a, &a.b, &a.c, &a.d), (&b.a, &b.b, &b.c, &b.d));
    assert_eq!(a.state_names, ["y_h", "v_h", "y_f", "v_f", "y_s"]);
    assert_eq!(b.state_names, ["y_1", "v_1", "y_2", "v_2", "y_s"]);
}

/// A stop on the lower link of a three-mass chain: the plastic impact sets
/// the travel to the limit and keeps the two masses' momentum.
#[test]
fn stop_impact_on_a_lower_link_keeps_momentum() {
    let spec: PantographSpec = serde_json::from_value(json!({
        "lumped": { "masses": [6.0, 9.0, 7.5], "stiffnesses": [7000.0, 15500.0, 160.0] },
        "shoe_stiffness": 50000.0, "uplift_force": 100.0,
        "stops": {"lower": -0.01, "upper": 0.02, "link": 1}
    }))
    .unwrap();
    let p = Pantograph::from_spec(&spec, "").unwrap();
    let mut s = [0.001, 0.2, 0.05, 0.7, 0.01, -0.3, 0.0];
    let momentum = |s: &[f64]| 9.0 * s[3] + 7.5 * s[5];
    let before = momentum(&s);
    let head = (s[0], s[1]);
    assert_eq!(p.update_stops(&mut s, 100.0, Stop::Free), Stop::Upper);
    assert_relative_eq!(s[2] - s[4], 0.02, max_relative = 1e-14);
    assert_eq!(s[3], s[5]);
    assert_relative_eq!(momentum(&s), before, max_relative = 1e-14);
    assert_eq!(
        (s[0], s[1]),
        head,
        "the head is not part of the stopped link"
    );
    // Engaged, the two masses share one acceleration.
    let mut d = [0.0; 7];
    p.derivatives(&s, 100.0, Stop::Upper, &mut d);
    assert_eq!(d[3], d[5]);
}

/// A three-mass pantograph runs under the thesis catenary, with every
/// attachment on an upper mass (actuator, series suspension, stops).
#[test]
fn three_mass_runs_with_attachments_anywhere() {
    let v = with_pantograph(json!({
        "lumped": { "masses": [6.0, 9.0, 7.5], "stiffnesses": [7000.0, 15500.0, 160.0],
                    "dampings": [0.0, 0.0, 100.0], "one_way_dampings": [20.0, 0.0, 30.0],
                    "actuator_mass": 1 },
        "shoe_stiffness": 50000.0, "uplift_force": 100.0,
        "stops": {"lower": -0.01, "upper": 0.01, "link": 1},
        "series_suspension": {"stiffness": 1000.0, "damping": 250.0, "mass": 1},
        "feedback": {"gains": [0.0, 0.0, 0.0, 200.0, 0.0, 0.0]}
    }));
    let r = run(&v);
    assert_eq!(r.status, pancat_sim::RunStatus::Completed);
    assert!(r.pantographs[0].all_finite());
    assert!(
        r.pantographs[0].delta_f > 10.0,
        "{}",
        r.pantographs[0].delta_f
    );
}

/// `v` with `sets` applied must be rejected naming `field`, with `rule` in the rule.
fn rejects(pantograph: Value, sets: &[(&str, Value)], field: &str, rule: &str) {
    let mut v = with_pantograph(pantograph);
    for (path, value) in sets {
        set_path(&mut v, path, value.clone()).unwrap();
    }
    let spec = SystemSpec::from_json(&v.to_string()).unwrap();
    match System::from_spec(&spec) {
        Err(SimError::Invalid { field: f, rule: r }) => {
            assert_eq!(f, field, "{sets:?}: {r}");
            assert!(r.contains(rule), "{sets:?}: rule {r:?} lacks {rule:?}");
        }
        other => panic!("{sets:?}: expected Invalid on {field}, got {other:?}"),
    }
}

#[test]
fn bad_chains_are_errors_naming_the_field() {
    let l = "pantographs[0].lumped";
    let p = baseline_lumped;
    rejects(
        p(),
        &[("pantographs[0].lumped.masses", json!([]))],
        &format!("{l}.masses"),
        "needs 2 to 6 masses (head first), got 0",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.masses", json!(vec![1.0; 7]))],
        &format!("{l}.masses"),
        "got 7",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.masses", json!([9.1, 0.0]))],
        &format!("{l}.masses[1]"),
        "must be > 0, got 0",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.masses", json!([-9.1, 17.2]))],
        &format!("{l}.masses[0]"),
        "must be > 0, got -9.1",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.stiffnesses", json!([7000.0]))],
        &format!("{l}.stiffnesses"),
        "needs one entry per mass (2",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.dampings", json!([1.0, 2.0, 3.0]))],
        &format!("{l}.dampings"),
        "got 3",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.one_way_dampings", json!([]))],
        &format!("{l}.one_way_dampings"),
        "got 0",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.stiffnesses", json!([7000.0, -1.0]))],
        &format!("{l}.stiffnesses[1]"),
        "must be >= 0, got -1",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.dampings", json!([-130.0, 30.0]))],
        &format!("{l}.dampings[0]"),
        "must be >= 0, got -130",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.one_way_dampings", json!([0.0, -5.0]))],
        &format!("{l}.one_way_dampings[1]"),
        "must be >= 0, got -5",
    );
    rejects(
        p(),
        &[("pantographs[0].lumped.actuator_mass", json!(2))],
        &format!("{l}.actuator_mass"),
        "must name a mass of the chain (0 to 1), got 2",
    );
    rejects(
        p(),
        &[(
            "pantographs[0].stops",
            json!({"lower": -0.01, "upper": 0.01, "link": 1}),
        )],
        "pantographs[0].stops.link",
        "must name a link between two masses (0 to 0",
    );
    rejects(
        p(),
        &[(
            "pantographs[0].stops",
            json!({"lower": -0.01, "upper": 0.01, "link": 7}),
        )],
        "pantographs[0].stops.link",
        "got 7",
    );
    rejects(
        p(),
        &[(
            "pantographs[0].series_suspension",
            json!({"stiffness": 1.0, "damping": 1.0, "mass": 2}),
        )],
        "pantographs[0].series_suspension.mass",
        "must name a mass of the chain (0 to 1), got 2",
    );
    rejects(
        p(),
        &[("pantographs[0].feedback", json!({"gains": [1.0, 2.0, 3.0]}))],
        "pantographs[0].feedback.gains",
        "needs 4 gains",
    );
    rejects(
        p(),
        &[("pantographs[0].feedback", json!({"c1": 1.0}))],
        "pantographs[0].feedback.gains",
        "c1…c4 are for the two-mass form",
    );
    rejects(
        p(),
        &[("pantographs[0].head_mass", json!(9.1))],
        "pantographs[0].head_mass",
        "belongs to the two-mass form",
    );
    rejects(
        p(),
        &[("pantographs[0].frame_damping", json!(30.0))],
        "pantographs[0].frame_damping",
        "belongs to the two-mass form",
    );
    // Both feedback forms at once, in the two-mass form.
    let two = baseline_json()["pantographs"][0].clone();
    rejects(
        two,
        &[(
            "pantographs[0].feedback",
            json!({"c1": 1.0, "gains": [1.0, 0.0, 0.0, 0.0]}),
        )],
        "pantographs[0].feedback.c1",
        "give either c1…c4 or `gains`, not both",
    );
}

/// The names the chain gives its parts.
#[test]
fn names_come_from_the_chain() {
    let p = three_mass();
    assert_eq!(p.n_states(), 7);
    assert_eq!(p.mass_names(), ["head", "mass 2", "mass 3"]);
    assert_eq!(
        p.state_names(),
        ["y_1", "v_1", "y_2", "v_2", "y_3", "v_3", "y_s"]
    );
    assert_eq!(p.gain_names().len(), 6);
    let two = Pantograph::from_spec(&common::system("lqr-full-state").pantographs[0], "").unwrap();
    assert_eq!(two.gain_names(), ["c1", "c2", "c3", "c4"]);
    assert_eq!(two.gains().unwrap(), [-27500.0, 897.0, 27500.0, 2392.0]);
}

/// A chain's masses below the second are in the history (`y_mass_3_m`, …):
/// with a near-rigid link between masses 2 and 3 the third mass follows the
/// second; a two-mass pantograph of the same run records zeros there, and
/// histories of two-mass systems keep the thesis's eight columns.
#[test]
fn history_records_every_mass_of_a_chain() {
    let chain = json!({
        "name": "three masses, masses 2 and 3 joined by a near-rigid link",
        "lumped": { "masses": [7.0, 6.0, 6.0], "stiffnesses": [9000.0, 1.0e6, 50.0],
                    "dampings": [0.0, 0.0, 80.0] },
        "shoe_stiffness": 82300.0, "uplift_force": 90.0
    });
    let mut v = with_pantograph(chain);
    let mut second = baseline_lumped();
    second["start_position"] = json!(-20.0);
    v["pantographs"].as_array_mut().unwrap().push(second);
    let r = run(&v);
    let h = r.history.as_ref().unwrap();
    let names = h.column_names();
    assert_eq!(names.len(), 9);
    assert_eq!(names.last().map(String::as_str), Some("y_mass_3_m"));
    let csv = h.to_csv();
    let header = csv.lines().next().unwrap();
    assert_eq!(header, names.join(","));
    assert!(csv.lines().nth(1).unwrap().split(',').count() == 9);
    let chain: Vec<_> = h.of(0).collect();
    let peak = chain.iter().map(|s| s.y_frame.abs()).fold(0.0, f64::max);
    assert!(peak > 1e-4, "the frame should move: {peak}");
    for s in &chain {
        assert!(
            (s.y_lower[0] - s.y_frame).abs() <= 1e-3 * peak,
            "t = {}: y_mass_3 {} against y_frame {}",
            s.t,
            s.y_lower[0],
            s.y_frame
        );
    }
    assert!(h.of(1).all(|s| s.y_lower == [0.0; 4]));
    let cols = h.columns(0);
    assert_eq!(cols.last().unwrap().0, "y_mass_3_m");
    assert_eq!(cols.last().unwrap().1.len(), chain.len());
    let two_mass = run(&baseline_json());
    assert_eq!(
        two_mass.history.as_ref().unwrap().column_names(),
        pancat_sim::trace::History::COLUMNS
            .map(String::from)
            .to_vec()
    );
}
