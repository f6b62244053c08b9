//! Poles of a [`LinearModel`]: the eigenvalues of A, with natural frequency
//! and damping ratio.
//!
//! nalgebra's `Schur::new` iterates without a cap and can hang on a bad
//! matrix; here A is first balanced (Parlett–Reinsch, a similarity
//! transform that keeps the eigenvalues and evens out the very different
//! scales of K_s/M_h and B_f/M_f) and then decomposed with
//! `Schur::try_new` under an iteration cap. Failure is [`SimError::Numerical`].

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, Schur};
use serde::Serialize;

use super::LinearModel;
use crate::error::SimError;

/// Iteration cap of the Schur decomposition (a 5×5 matrix needs a few dozen).
pub const SCHUR_MAX_ITERATIONS: usize = 10_000;

/// One pole (eigenvalue of A).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pole {
    /// Real part σ, 1/s.
    pub re: f64,
    /// Imaginary part ω_d, rad/s.
    pub im: f64,
    /// Natural frequency |s|/2π, Hz.
    pub natural_frequency_hz: f64,
    /// Damped frequency |ω_d|/2π, Hz.
    pub damped_frequency_hz: f64,
    /// Damping ratio ζ = −σ/|s| (1 for a stable real pole, negative when
    /// unstable); `None` for a pole at s = 0 (a free rigid-body mode).
    pub damping_ratio: Option<f64>,
}

impl Pole {
    /// From an eigenvalue.
    pub fn from_eigenvalue(s: Complex<f64>) -> Self {
        let r = s.norm();
        let two_pi = 2.0 * std::f64::consts::PI;
        Pole {
            re: s.re,
            im: s.im,
            natural_frequency_hz: r / two_pi,
            damped_frequency_hz: s.im.abs() / two_pi,
            damping_ratio: (r > 0.0).then(|| -s.re / r),
        }
    }
}

/// The eigenvalues of a real square matrix, by balancing and a capped
/// Schur decomposition.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, SimError> {
    if !m.is_square() {
        return Err(SimError::Numerical(
            "eigenvalues of a non-square matrix".into(),
        ));
    }
    if !m.iter().all(|v| v.is_finite()) {
        return Err(SimError::Numerical("matrix has non-finite entries".into()));
    }
    let mut balanced = m.clone();
    balance_parlett_reinsch(&mut balanced);
    let schur = Schur::try_new(balanced, f64::EPSILON, SCHUR_MAX_ITERATIONS).ok_or_else(|| {
        SimError::Numerical(format!(
            "Schur decomposition did not converge in {SCHUR_MAX_ITERATIONS} iterations"
        ))
    })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

impl LinearModel {
    /// The poles, sorted by natural frequency (then by imaginary part).
    /// An eigenvalue within round-off of zero (|s| < 10³ ε ‖A‖, a free
    /// rigid-body mode) is reported as exactly 0.
    pub fn poles(&self) -> Result<Vec<Pole>, SimError> {
        let tol = 1e3 * f64::EPSILON * self.a.norm();
        let mut poles: Vec<Pole> = eigenvalues(&self.a)?
            .into_iter()
            .map(|s| {
                if s.norm() < tol {
                    Complex::new(0.0, 0.0)
                } else {
                    s
                }
            })
            .map(Pole::from_eigenvalue)
            .collect();
        poles.sort_by(|a, b| {
            a.natural_frequency_hz
                .total_cmp(&b.natural_frequency_hz)
                .then(a.im.total_cmp(&b.im))
        });
        Ok(poles)
    }

    /// True when every pole has a negative real part.
    pub fn is_stable(&self) -> Result<bool, SimError> {
        Ok(self.poles()?.iter().all(|p| p.re < 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotation_and_bad_matrices() {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -3.0, 3.0, 0.0]);
        let mut ev = eigenvalues(&m).unwrap();
        ev.sort_by(|a, b| a.im.total_cmp(&b.im));
        assert!((ev[0] - Complex::new(0.0, -3.0)).norm() < 1e-12);
        assert!((ev[1] - Complex::new(0.0, 3.0)).norm() < 1e-12);
        assert!(eigenvalues(&DMatrix::zeros(2, 3)).is_err());
        assert!(eigenvalues(&DMatrix::from_element(2, 2, f64::NAN)).is_err());
        let p = Pole::from_eigenvalue(Complex::new(-3.0, 4.0));
        assert!((p.damping_ratio.unwrap() - 0.6).abs() < 1e-15);
    }
}
