//! The split base (crate::base): the system at a design point, built from
//! the touched blocks only, is the system the plain way builds from the
//! whole base JSON — at points inside and outside the box, at points that
//! break a constraint or the model's types, for every study file.

use crate::common;

use common::study;

use serde_json::json;

use pancat_optimize::base::SplitBase;
use pancat_optimize::progress::NoProgress;
use pancat_optimize::{Objective, Study};

/// Points spread over (and beyond) the box: each variable at 9 fractions
/// of its range, from −0.5 to 1.5, the variables shifted against each other.
fn points(s: &Study) -> Vec<Vec<f64>> {
    (0..9)
        .map(|k| {
            s.space
                .variables
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let f = -0.5 + 0.25 * ((k + 2 * i) % 9) as f64;
                    v.lower + f * (v.upper - v.lower)
                })
                .collect()
        })
        .collect()
}

/// Every study file of `studies/optimize/`.
const STUDIES: [&str; 4] = [
    "passive-170.json",
    "robust-135-170-225.json",
    "active-170.json",
    "statistical-min-ideal.json",
];

#[test]
fn the_split_base_gives_the_plain_system_for_every_study() {
    for name in STUDIES {
        let s = study(name);
        assert!(s.objective.split.is_some(), "{name}: not split");
        let mut errors = 0;
        for x in points(&s) {
            let (fast, plain) = (s.objective.system_at(&x), s.objective.system_at_plain(&x));
            errors += usize::from(plain.is_err());
            assert_eq!(fast, plain, "{name} at {x:?}");
        }
        // The points beyond the box break the constraints of some studies.
        eprintln!("{name}: {errors} of 9 points rejected");
    }
}

#[test]
fn the_split_base_reports_the_plain_errors() {
    let mut s = study("passive-170.json");
    // A path into a number (set_path's error), a value of the wrong type
    // for the model (serde's error), a block the base lacks (created).
    for (path, expect_ok) in [
        ("pantographs[0].head_stiffness.deeper", false),
        ("pantographs[0].stops", false),
        ("window.end", true),
        ("statistics.window_length", false),
        ("pantographs[3].head_mass", false),
    ] {
        s.objective.fixed.push((path.to_string(), 2.5));
        let o = s.objective.clone().with_split();
        assert!(o.split.is_some(), "{path}");
        let x = s.space.initial();
        let (fast, plain) = (o.system_at(&x), o.system_at_plain(&x));
        assert_eq!(fast, plain, "{path}");
        assert_eq!(plain.is_ok(), expect_ok, "{path}: {plain:?}");
        s.objective.fixed.pop();
    }
}

#[test]
fn a_path_outside_the_system_fields_is_not_split() {
    let s = study("passive-170.json");
    let base = &s.objective.base;
    assert!(SplitBase::new(base, ["pantographs[0].head_mass"]).is_some());
    assert!(SplitBase::new(base, ["[0].head_mass"]).is_none());
    assert!(SplitBase::new(base, ["speed"]).is_none());
    assert!(SplitBase::new(&json!([1, 2]), ["name"]).is_none());
    // Not a valid system on its own: no split.
    assert!(SplitBase::new(&json!({"name": "x"}), ["name"]).is_none());
    // And a study with such a path still evaluates, the plain way.
    let mut o = s.objective.clone();
    o.fixed.push(("not_a_field".into(), 1.0));
    let o = o.with_split();
    assert!(o.split.is_none());
    let e = o.evaluate(&s.space.initial());
    assert!(e.is_failed());
    assert!(
        e.failure.as_deref().unwrap_or("").contains("not_a_field"),
        "{:?}",
        e.failure
    );
}

#[test]
fn the_split_study_reports_what_the_plain_one_does() {
    let s = study("statistical-min-ideal.json");
    let mut plain = study("statistical-min-ideal.json");
    plain.objective.split = None;
    let (a, b) = (s.run(&NoProgress).unwrap(), plain.run(&NoProgress).unwrap());
    assert_eq!(a.history, b.history);
    assert_eq!(a.best_system, b.best_system);
}

/// Points evaluated several at once (`Objective::evaluate_many`: the runs
/// in lanes) give each point's evaluation alone, every number to the bit,
/// for every study file: points inside and beyond the box, failed ones
/// among them, several speeds, a statistic constraint, an active
/// pantograph (which goes alone).
#[test]
fn points_evaluated_at_once_are_evaluated_as_alone() {
    for name in STUDIES {
        let s = study(name);
        let xs = points(&s);
        let together = s.objective.evaluate_many(&xs);
        assert_eq!(together.len(), xs.len());
        for (x, e) in xs.iter().zip(&together) {
            let alone = s.objective.evaluate(x);
            assert_eq!(format!("{alone:?}"), format!("{e:?}"), "{name} at {x:?}");
        }
    }
}
