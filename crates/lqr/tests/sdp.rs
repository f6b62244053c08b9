//! The SDP (LMI) route through clarabel against the Riccati solver
//! (feature `sdp`).
//!
//! The pantograph check uses k_ave = 5.45 kN/m: with k_ave → 0 the LQR
//! problem has no stabilising solution (the rigid-body mode is unobservable
//! at λ = 0), so the LMI's maximal solution is not attained by a strictly
//! feasible point and the SDP is only "almost solved"; that case is
//! reported, with a looser bound, but is not the acceptance check.
#![cfg(feature = "sdp")]

use crate::common;

use common::{random_problem, rel_diff};
use nalgebra::DMatrix;
use pancat_lqr::design::design_model;
use pancat_lqr::sdp::{lqr_sdp, SdpOptions};
use pancat_lqr::{care, care_unobservable_removed, LqrProblem};
use pancat_sim::{Pantograph, PantographSpec};

fn pantograph_problem(k_ave: f64) -> LqrProblem {
    let spec: PantographSpec = serde_json::from_value(serde_json::json!({
        "head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82.3e3,
        "head_stiffness": 7000.0, "head_damping": 130.0, "frame_stiffness": 0.0,
        "frame_damping": 30.0, "uplift_force": 90.0}))
    .unwrap();
    let p = Pantograph::from_spec(&spec, "").unwrap();
    let m = design_model(&p, k_ave).unwrap();
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
        0.0,
        1.0 / (0.13f64 * 0.13),
        0.0,
        1.0 / (0.14f64 * 0.14),
    ]));
    LqrProblem::new(m.a, m.b, q, DMatrix::from_element(1, 1, 1e-5), None).unwrap()
}

#[test]
fn sdp_agrees_with_riccati_on_the_pantograph_design() {
    let p = pantograph_problem(5450.0);
    let ric = care(&p).unwrap();
    let sdp = lqr_sdp(&p, &SdpOptions::default()).unwrap();
    let dk = rel_diff(&sdp.k, &ric.k);
    println!(
        "k_ave = 5450: SDP K = {:?} ({}, {} iterations), Riccati K = {:?}, relative difference {dk:.2e}",
        sdp.k.as_slice(),
        sdp.status,
        sdp.iterations,
        ric.k.as_slice()
    );
    assert!(dk < 1e-4, "{dk}");
    for (a, b) in sdp.k.iter().zip(ric.k.iter()) {
        assert!((a - b).abs() < 1e-4 * b.abs(), "{a} vs {b}");
    }
    assert!(rel_diff(&sdp.x, &ric.x) < 1e-4);
}

#[test]
fn sdp_near_the_k_ave_limit() {
    // Reported, not the acceptance check (see the module docs).
    let p = pantograph_problem(0.0);
    let lim = care_unobservable_removed(&p).unwrap().solution;
    let sdp = lqr_sdp(&p, &SdpOptions::default()).unwrap();
    let dk = rel_diff(&sdp.k, &lim.k);
    println!(
        "k_ave = 0: SDP {} after {} iterations, relative difference {dk:.2e}",
        sdp.status, sdp.iterations
    );
    assert!(dk < 1e-3, "{dk}");
}

#[test]
fn sdp_agrees_on_random_problems() {
    for (seed, n, m) in [(31, 3, 1), (32, 6, 2), (33, 10, 3)] {
        let (a, b, q, r) = random_problem(seed, n, m);
        let p = LqrProblem::new(a, b, q, r, None).unwrap();
        let ric = care(&p).unwrap();
        let sdp = lqr_sdp(&p, &SdpOptions::default()).unwrap();
        let dk = rel_diff(&sdp.k, &ric.k);
        assert!(dk < 1e-5, "n={n}: {dk}");
    }
}
