//! The catenary's eigen-solve (faer, crates/sim/src/catenary/eigen.rs)
//! against an independent solver and against its defining equations, at
//! the sizes the studies use (M = 20 to 400), for the diagonal mass matrix
//! of the thesis's catenaries (the symmetric problem) and the full one of
//! the modern catenary (clamp and steady-arm masses: the generalised
//! problem). The taut string's exact frequencies are in tests/physics.rs.

use crate::common;

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use pancat_sim::catenary::eigen::modal_eigen;
use pancat_sim::catenary::element::MassMatrix;
use pancat_sim::catenary::modes::energy_matrices;
use pancat_sim::{Catenary, Modes};

fn catenary(name: &str, m: usize) -> Catenary {
    let mut spec = common::system(name);
    spec.catenary.sine_terms = m;
    Catenary::from_spec(&spec.catenary, "catenary").unwrap()
}

fn full(mass: &MassMatrix) -> DMatrix<f64> {
    match mass {
        MassMatrix::Diagonal(d) => DMatrix::from_diagonal(d),
        MassMatrix::Full(m) => m.clone(),
    }
}

fn sorted(v: &DVector<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.iter().copied().collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The eigenvalues agree with nalgebra's unblocked QR solver (the one
/// pancat used before) on the whole mass-scaled matrix, unsplit, to a
/// backward-stable solver's bound 2M·ε·max|λ|.
#[test]
fn eigenvalues_match_an_independent_solver() {
    for (name, m) in [
        ("baseline", 20),
        ("baseline", 100),
        ("modern-high-speed", 60),
    ] {
        let cat = catenary(name, m);
        let (k, mass) = energy_matrices(&cat);
        let (values, _) = modal_eigen(&k, &mass, m).unwrap();
        // The reference: L⁻¹ K L⁻ᵀ with nalgebra's Cholesky (M = L Lᵀ; for
        // a diagonal M, L = M^{1/2}), solved whole by nalgebra.
        let l = nalgebra::Cholesky::new(full(&mass)).unwrap().unpack();
        let li = l.clone().try_inverse().unwrap();
        let a = &li * &k * li.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let reference = SymmetricEigen::new(a).eigenvalues;
        let (ours, theirs) = (sorted(&values), sorted(&reference));
        let tol = (2 * m) as f64 * f64::EPSILON * theirs[2 * m - 1];
        for (x, y) in ours.iter().zip(&theirs) {
            assert!(
                (x - y).abs() <= tol,
                "{name} M = {m}: {x} vs {y} (tolerance {tol:e})"
            );
        }
    }
}

/// At M = 400: ΓᵀMΓ = I and K Γ = M Γ Λ, both to 1e-10 relative: the
/// largest entry of ΓᵀMΓ − I, and per mode ‖Kγ − λMγ‖∞ / (‖K‖∞ ‖γ‖∞)
/// (the residual against the size of Kγ's terms; ‖K‖∞ the largest row sum).
#[test]
fn modes_at_m400_are_mass_normalised_eigenvectors() {
    for name in ["baseline", "modern-high-speed"] {
        let m = 400;
        let cat = catenary(name, m);
        let (k, mass) = energy_matrices(&cat);
        let (values, gamma) = modal_eigen(&k, &mass, m).unwrap();
        let mass = full(&mass);
        let mg = &mass * &gamma;
        let orth = (gamma.transpose() * &mg - DMatrix::<f64>::identity(2 * m, 2 * m)).amax();
        assert!(orth <= 1e-10, "{name}: ΓᵀMΓ − I = {orth:e}");
        let kg = &k * &gamma;
        let k_norm = k
            .row_iter()
            .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for j in 0..2 * m {
            let r = (kg.column(j) - mg.column(j) * values[j]).amax();
            worst = worst.max(r / (k_norm * gamma.column(j).amax()));
        }
        assert!(worst <= 1e-10, "{name}: residual {worst:e}");
        eprintln!("{name} M = {m}: ΓᵀMΓ − I {orth:.1e}, residual {worst:.1e}");
    }
}

/// The sign convention of the kept modes: the largest contact-wire term
/// of each is positive (deterministic whatever the solver's signs).
#[test]
fn mode_shapes_have_their_largest_contact_wire_term_positive() {
    for (name, m) in [("baseline", 20), ("modern-high-speed", 200)] {
        let modes = Modes::compute(&catenary(name, m)).unwrap();
        for i in 0..modes.n_modes() {
            let b = modes.amplitudes().column(i).rows(m, m).into_owned();
            let largest = b
                .iter()
                .copied()
                .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
            assert!(largest > 0.0, "{name}: mode {i}: {largest}");
        }
    }
}
