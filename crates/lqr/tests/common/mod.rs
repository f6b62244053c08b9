//! Shared helpers of the integration tests: a deterministic pseudo-random
//! generator and random-ish test problems.
#![allow(dead_code)]

use nalgebra::DMatrix;

/// A 64-bit linear congruential generator (Knuth's MMIX constants).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [-1, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// A rows×cols matrix of uniform entries in [-1, 1).
    pub fn matrix(&mut self, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| self.next())
    }
}

/// A well-conditioned random problem: A with entries of size 1/√n shifted
/// to have a few unstable modes, B n×m, Q = MᵀM/n + 0.1 I, R = I + SᵀS/m.
pub fn random_problem(
    seed: u64,
    n: usize,
    m: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut g = Lcg(seed);
    let a = g.matrix(n, n) * (1.0 / (n as f64).sqrt()) + DMatrix::identity(n, n) * 0.2;
    let b = g.matrix(n, m);
    let mq = g.matrix(n, n);
    let q = mq.transpose() * &mq / n as f64 + DMatrix::identity(n, n) * 0.1;
    let s = g.matrix(m, m);
    let r = DMatrix::identity(m, m) + s.transpose() * s / m as f64;
    (a, b, q, r)
}

/// ‖M‖ relative difference.
pub fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm().max(f64::MIN_POSITIVE)
}
