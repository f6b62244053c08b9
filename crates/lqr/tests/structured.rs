//! Structured (reduced, tied) feedback on generic problems: optimality,
//! the bound by the full-state optimum, parsing, and outcomes that are not
//! errors.

use crate::common;

use common::random_problem;
use nalgebra::DMatrix;
use pancat_lqr::{
    gain_cost, structured_lqr, GainEntry, GainStructure, LqrProblem, StructuredOptions,
    StructuredStatus,
};

/// A random problem whose open loop is stable (so K = 0 is a start).
fn stable_problem(seed: u64, n: usize, m: usize) -> LqrProblem {
    let (a, b, q, r) = random_problem(seed, n, m);
    let a = a - DMatrix::identity(n, n) * 2.0;
    LqrProblem::new(a, b, q, r, None).unwrap()
}

#[test]
fn reduced_output_feedback_is_a_stationary_point() {
    let p = stable_problem(41, 6, 2);
    // Only states 0, 2, 3 measured; the two inputs share a tied gain on state 3.
    let items: Vec<String> = [
        "a", "0", "b", "t", "0", "0", //
        "c", "0", "0", "-2*t", "0", "0",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let s = GainStructure::parse(2, 6, &items).unwrap();
    assert_eq!(s.names(), &["a", "b", "t", "c"]);
    let x0 = DMatrix::identity(6, 6);
    let d = structured_lqr(&p, &s, &x0, &StructuredOptions::default()).unwrap();
    assert_eq!(
        d.status,
        StructuredStatus::Converged,
        "{:?}",
        d.relative_gradient
    );
    assert!(d.cost >= d.optimal_cost && d.cost_ratio >= 1.0);
    assert!(d.closed_loop_poles.iter().all(|l| l.re < 0.0));
    // Pattern kept.
    assert_eq!(d.k[(0, 1)], 0.0);
    assert!((d.k[(1, 3)] + 2.0 * d.k[(0, 3)]).abs() < 1e-12 * d.k[(0, 3)].abs().max(1.0));
    // Central differences of the cost along each parameter vanish.
    let theta: Vec<f64> = d.params.iter().map(|(_, v)| *v).collect();
    for j in 0..theta.len() {
        let h = 1e-4 * theta[j].abs().max(1e-2);
        let mut tp = theta.clone();
        tp[j] += h;
        let mut tm = theta.clone();
        tm[j] -= h;
        let jp = gain_cost(&p, &s.gain(&tp), &x0).unwrap().cost;
        let jm = gain_cost(&p, &s.gain(&tm), &x0).unwrap().cost;
        let slope = (jp - jm) / (2.0 * h) * theta[j].abs().max(1e-2) / d.cost;
        assert!(slope.abs() < 1e-6, "parameter {j}: relative slope {slope}");
        assert!(jp >= d.cost && jm >= d.cost);
    }
}

#[test]
fn unstable_plant_starts_from_the_projected_optimum() {
    // Open loop unstable: K = 0 is not a start, the projection of K* is.
    let (a, b, q, r) = random_problem(42, 5, 2);
    let p = LqrProblem::new(a, b, q, r, None).unwrap();
    let items: Vec<String> = (0..10)
        .map(|i| {
            if i % 5 == 4 {
                "0".into()
            } else {
                format!("k{i}")
            }
        })
        .collect();
    let s = GainStructure::parse(2, 5, &items).unwrap();
    let d = structured_lqr(
        &p,
        &s,
        &DMatrix::identity(5, 5),
        &StructuredOptions::default(),
    )
    .unwrap();
    assert!(d.cost.is_finite(), "{:?}", d.status);
    assert!(d.cost_ratio >= 1.0);
    assert!(matches!(
        d.status,
        StructuredStatus::Converged | StructuredStatus::LineSearchStalled
    ));
}

#[test]
fn iteration_limit_is_an_outcome() {
    let p = stable_problem(43, 4, 1);
    let s = GainStructure::new(
        1,
        4,
        vec![
            GainEntry::Tied {
                param: 0,
                coefficient: 1.0,
            },
            GainEntry::Fixed(0.0),
            GainEntry::Tied {
                param: 0,
                coefficient: -1.0,
            },
            GainEntry::Tied {
                param: 1,
                coefficient: 1.0,
            },
        ],
        vec!["k".into(), "d".into()],
    )
    .unwrap();
    let opts = StructuredOptions {
        max_iterations: 1,
        gradient_tolerance: 1e-14,
        initial: Some(vec![0.0, 0.0]),
    };
    let d = structured_lqr(&p, &s, &DMatrix::identity(4, 4), &opts).unwrap();
    assert_eq!(d.status, StructuredStatus::IterationLimit);
    assert!(d.cost.is_finite() && d.iterations == 1);
}

#[test]
fn no_stabilising_start_is_an_outcome() {
    // ẋ = x + u with the gain fixed to 0: nothing stabilises it.
    let p = LqrProblem::new(
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        None,
    )
    .unwrap();
    let s = GainStructure::parse(1, 1, &["0".to_string()]).unwrap();
    let d = structured_lqr(
        &p,
        &s,
        &DMatrix::identity(1, 1),
        &StructuredOptions::default(),
    )
    .unwrap();
    assert_eq!(d.status, StructuredStatus::NoStabilisingStart);
    assert!(d.cost.is_infinite());
}

#[test]
fn structure_parsing() {
    let s = GainStructure::parse(
        1,
        5,
        &["-k", "2.5*k", "-0.5 k", "1e3", "gain_2"].map(String::from),
    )
    .unwrap();
    assert_eq!(s.names(), &["k", "gain_2"]);
    let k = s.gain(&[2.0, 3.0]);
    assert_eq!(k.as_slice(), &[-2.0, 5.0, -1.0, 1000.0, 3.0]);
    assert!(GainStructure::parse(1, 2, &["k", "*"].map(String::from)).is_err());
    assert!(GainStructure::parse(1, 2, &["k"].map(String::from)).is_err());
    assert!(GainStructure::parse(1, 1, &["0*k"].map(String::from)).is_err());
}
