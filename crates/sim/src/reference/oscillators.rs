//! Closed forms of damped oscillators, for the modal decay, the linear
//! model and the lumped chains: a mode set free from a displacement
//! ([`free_decay`]), a mass on a spring and damper excited through the
//! spring ([`base_excited`]), and a chain of masses on the shoe spring
//! driven by the wire ([`chain_response`], written out from the mass,
//! damping and stiffness matrices, independently of
//! [`crate::linear::LinearModel`]).

use nalgebra::{Complex, DMatrix, DVector};

/// A mode of natural frequency `omega` (rad/s) and damping ratio `zeta`
/// (< 1) released at rest from `z0` (any unit): its displacement at `t`
/// (s), z0 e^(−ζωt) (cos ω_d t + ζ/√(1−ζ²) sin ω_d t), ω_d = ω√(1−ζ²).
pub fn free_decay(z0: f64, omega: f64, zeta: f64, t: f64) -> f64 {
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    z0 * (-zeta * omega * t).exp()
        * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
}

/// A mass `m` (kg) on a spring `k` (N/m) and damper `c` (N·s/m) to a base
/// moving y_b through the spring only: H(jω) = k / (k − mω² + jcω), the
/// mass's displacement per unit base displacement at `omega` (rad/s). Its
/// poles have |s| = √(k/m) and damping ratio c / (2√(km)).
pub fn base_excited(m: f64, k: f64, c: f64, omega: f64) -> Complex<f64> {
    Complex::new(k, 0.0) / Complex::new(k - m * omega * omega, c * omega)
}

/// A chain of masses `masses[i]` (kg; head = 0) joined by links of
/// stiffness `stiffnesses[i]` (N/m) and damping `dampings[i]` (N·s/m), link
/// i joining mass i to mass i + 1 and the last to the ground, the head on a
/// spring `k_eff` (N/m) to the wire: the masses' displacements per unit
/// wire displacement at `omega` (rad/s),
/// X = (−ω²M + jωC + K + k_eff e₁e₁ᵀ)⁻¹ k_eff e₁, and the contact force
/// per unit wire displacement, F = k_eff (X₁ − 1), N/m. `None` if the
/// lists' lengths differ or the dynamic stiffness is singular at `omega`.
pub fn chain_response(
    masses: &[f64],
    stiffnesses: &[f64],
    dampings: &[f64],
    k_eff: f64,
    omega: f64,
) -> Option<(Vec<Complex<f64>>, Complex<f64>)> {
    let n = masses.len();
    if n == 0 || stiffnesses.len() != n || dampings.len() != n {
        return None;
    }
    // Link i between masses i and i + 1 (the last to the ground): the
    // tridiagonal K and C.
    let tridiagonal = |v: &[f64]| {
        let mut a = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            a[(i, i)] += v[i];
            if i > 0 {
                a[(i, i)] += v[i - 1];
                a[(i, i - 1)] -= v[i - 1];
                a[(i - 1, i)] -= v[i - 1];
            }
        }
        a
    };
    let (kk, cc) = (tridiagonal(stiffnesses), tridiagonal(dampings));
    let dynamic = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let mut z = Complex::new(kk[(i, j)], omega * cc[(i, j)]);
        if i == j {
            z -= omega * omega * masses[i];
        }
        if i == 0 && j == 0 {
            z += k_eff;
        }
        z
    });
    let mut rhs = DVector::<Complex<f64>>::zeros(n);
    rhs[0] = Complex::new(k_eff, 0.0);
    let x = dynamic.lu().solve(&rhs)?;
    let force = (x[0] - 1.0) * k_eff;
    Some((x.iter().copied().collect(), force))
}

/// Two springs in series, N/m: k_a k_b / (k_a + k_b) (the shoe spring and
/// a catenary spring).
pub fn series(k_a: f64, k_b: f64) -> f64 {
    k_a * k_b / (k_a + k_b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One mass held by the shoe spring alone is the base-excited mass;
    /// free decay starts at z0 with zero slope.
    #[test]
    fn the_closed_forms_agree_with_each_other() {
        let (m, k, c) = (9.1, 8.23e4, 0.0);
        for w in [1.0, 30.0, 95.0, 400.0] {
            let (x, force) = chain_response(&[m], &[0.0], &[0.0], k, w).unwrap();
            let h = base_excited(m, k, c, w);
            assert!((x[0] - h).norm() <= 1e-12 * h.norm());
            assert!((force - (h - 1.0) * k).norm() <= 1e-12 * force.norm());
        }
        assert_eq!(free_decay(2.0, 10.0, 0.1, 0.0), 2.0);
        let slope = (free_decay(2.0, 10.0, 0.1, 1e-7) - 2.0) / 1e-7;
        assert!(slope.abs() < 1e-4, "{slope}");
        assert_eq!(chain_response(&[1.0], &[1.0, 2.0], &[0.0], 1.0, 1.0), None);
    }
}
