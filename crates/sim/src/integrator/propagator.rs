//! RK4 on the modal oscillators in closed form: for the uncoupled modes
//! z̈ = q − k z − c ż + G(t), one classical RK4 step of length h is a fixed
//! linear map of the step's start (z, ż) and of the four stages' forcings
//! G_1..G_4 (each the pantographs' stage forces on their shapes):
//!
//! (z, ż)⁺ = R (z, ż) + Σ_s W_s e₂ (q + G_s),
//!
//! with Z = hA, A = [[0, 1], [−k, −c]], R = I + Z + Z²/2 + Z³/6 + Z⁴/24,
//! W_1 = h/6 (I + Z + Z²/2 + Z³/4), W_2 = h/6 (2I + Z + Z²/2),
//! W_3 = h/6 (2I + Z), W_4 = h/6 I (expand k_1..k_4 of the stages in the
//! forcings). It is the same method as the stage-by-stage RK4, so the two
//! agree to rounding; per mode and step it takes 15 multiply–adds where
//! the stages take 25, and no chain of dependent stages. Two of the
//! coefficients are the same for every mode (W_3 e₂'s and W_4 e₂'s first
//! entries h²/6 and 0, W_4 e₂'s second h/6), so a mode's table holds
//! eleven.
//!
//! [`Propagator`] holds the per-mode coefficients of one time step, in
//! blocks of [`LANES`] modes, for the one-pass steps (`super::onepass`, its
//! AVX2 form and the runs in lanes): a new one-pass form reads its block's
//! [`Coefficients`] in the order of [`C`].

use crate::catenary::basis::{Block, LANES};

/// The coefficients of one block of modes, `[j][l]`: coefficient j
/// ([`C`]) of the block's mode l.
pub(crate) type Coefficients = [Block; 11];

/// Where each coefficient sits in [`Coefficients`]: R's four entries, the
/// sag load's terms in z and ż, and W_s e₂'s entries (`W1Z`: stage 1's in
/// z) but those the same for every mode ([`Propagator::w3z`],
/// [`Propagator::w4zd`]; stage 4's in z is 0).
pub(crate) struct C;

impl C {
    pub(crate) const R11: usize = 0;
    pub(crate) const R12: usize = 1;
    pub(crate) const R21: usize = 2;
    pub(crate) const R22: usize = 3;
    pub(crate) const QZ: usize = 4;
    pub(crate) const QZD: usize = 5;
    pub(crate) const W1Z: usize = 6;
    pub(crate) const W2Z: usize = 7;
    pub(crate) const W1ZD: usize = 8;
    pub(crate) const W2ZD: usize = 9;
    pub(crate) const W3ZD: usize = 10;
}

/// One mode's coefficients: its table ([`C`]) and the two that are the
/// same for every mode.
pub(crate) struct ModeCoefficients {
    pub(crate) table: [f64; 11],
    pub(crate) w3z: f64,
    pub(crate) w4zd: f64,
}

/// A 2 × 2 matrix, row by row.
type M2 = [[f64; 2]; 2];

fn mul(a: &M2, b: &M2) -> M2 {
    let mut out = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    out
}

/// Σ_n c_n Zⁿ (Z⁰ = I) for `c` = [c_0, c_1, c_2, c_3, c_4].
fn series(powers: &[M2; 5], c: [f64; 5]) -> M2 {
    let mut out = [[0.0; 2]; 2];
    for (p, cn) in powers.iter().zip(c) {
        for i in 0..2 {
            for j in 0..2 {
                out[i][j] += cn * p[i][j];
            }
        }
    }
    out
}

/// One mode's coefficients for stiffness `k` (ω², 1/s²), damping `c` (2ζω
/// or Rayleigh's, 1/s), sag load `q` (ω² z_sag, m/s²) and step `h` (s).
pub(crate) fn mode(k: f64, c: f64, q: f64, h: f64) -> ModeCoefficients {
    let z: M2 = [[0.0, h], [-k * h, -c * h]];
    let z2 = mul(&z, &z);
    let z3 = mul(&z2, &z);
    let z4 = mul(&z3, &z);
    let p = [[[1.0, 0.0], [0.0, 1.0]], z, z2, z3, z4];
    let r = series(&p, [1.0, 1.0, 0.5, 1.0 / 6.0, 1.0 / 24.0]);
    let h6 = h / 6.0;
    let w = [
        series(&p, [h6, h6, 0.5 * h6, 0.25 * h6, 0.0]),
        series(&p, [2.0 * h6, h6, 0.5 * h6, 0.0, 0.0]),
        series(&p, [2.0 * h6, h6, 0.0, 0.0, 0.0]),
        series(&p, [h6, 0.0, 0.0, 0.0, 0.0]),
    ];
    // The forcings enter ż only: each W_s's second column.
    let wz: f64 = w.iter().map(|m| m[0][1]).sum();
    let wzd: f64 = w.iter().map(|m| m[1][1]).sum();
    let mut out = [0.0; 11];
    out[C::R11] = r[0][0];
    out[C::R12] = r[0][1];
    out[C::R21] = r[1][0];
    out[C::R22] = r[1][1];
    out[C::QZ] = wz * q;
    out[C::QZD] = wzd * q;
    out[C::W1Z] = w[0][0][1];
    out[C::W2Z] = w[1][0][1];
    out[C::W1ZD] = w[0][1][1];
    out[C::W2ZD] = w[1][1][1];
    out[C::W3ZD] = w[2][1][1];
    ModeCoefficients {
        table: out,
        w3z: w[2][0][1],
        w4zd: w[3][1][1],
    }
}

/// The coefficients the same for every mode at step `h` (s): W_3 e₂'s
/// first entry h/6 · h and W_4 e₂'s second h/6, as [`mode`] computes them
/// (the test `the_common_coefficients_are_every_modes`).
pub(crate) fn common(h: f64) -> (f64, f64) {
    let h6 = h / 6.0;
    (h6 * h, h6)
}

/// The coefficients of every mode for one time step, block by block (the
/// padding modes' are 0).
#[derive(Debug, Clone, Default)]
pub(crate) struct Propagator {
    pub(crate) blocks: Vec<Coefficients>,
    /// The time step they are for, s.
    pub(crate) h: f64,
    /// W_3 e₂'s first entry, the same for every mode ([`common`]).
    pub(crate) w3z: f64,
    /// W_4 e₂'s second entry, the same for every mode ([`common`]).
    pub(crate) w4zd: f64,
}

impl Propagator {
    /// The coefficients for the blocks of `k`, `c`, `q` (as the system
    /// holds them) and step `h`.
    pub(crate) fn new(k: &[Block], c: &[Block], q: &[Block], h: f64) -> Self {
        let blocks = (0..k.len())
            .map(|b| {
                let mut out = [[0.0; LANES]; 11];
                for l in 0..LANES {
                    if k[b][l] == 0.0 && c[b][l] == 0.0 && q[b][l] == 0.0 {
                        continue;
                    }
                    let m = mode(k[b][l], c[b][l], q[b][l], h);
                    debug_assert_eq!((m.w3z, m.w4zd), common(h));
                    for (j, v) in m.table.into_iter().enumerate() {
                        out[j][l] = v;
                    }
                }
                out
            })
            .collect();
        let (w3z, w4zd) = common(h);
        Propagator {
            blocks,
            h,
            w3z,
            w4zd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One textbook RK4 step of z̈ = q − k z − c ż + G(t) with stage
    /// forcings `g`.
    fn stages(k: f64, c: f64, q: f64, h: f64, (z, zd): (f64, f64), g: [f64; 4]) -> (f64, f64) {
        let acc = |z: f64, zd: f64, g: f64| q - k * z - c * zd + g;
        let (k1z, k1v) = (zd, acc(z, zd, g[0]));
        let (k2z, k2v) = (
            zd + 0.5 * h * k1v,
            acc(z + 0.5 * h * k1z, zd + 0.5 * h * k1v, g[1]),
        );
        let (k3z, k3v) = (
            zd + 0.5 * h * k2v,
            acc(z + 0.5 * h * k2z, zd + 0.5 * h * k2v, g[2]),
        );
        let (k4z, k4v) = (zd + h * k3v, acc(z + h * k3z, zd + h * k3v, g[3]));
        (
            z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z),
            zd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    }

    #[test]
    fn the_common_coefficients_are_every_modes() {
        for h in [1e-4, 1e-3, 2.5e-3, 0.01] {
            for w in [0.5, 10.0, 300.0, 2000.0] {
                for zeta in [0.0, 0.05, 0.9, 1.5] {
                    let m = mode(w * w, 2.0 * zeta * w, 0.3 * w * w, h);
                    assert_eq!((m.w3z, m.w4zd), common(h), "h {h}, ω {w}, ζ {zeta}");
                }
            }
        }
    }

    #[test]
    fn the_closed_form_is_the_stages_to_rounding() {
        for (w, zeta) in [
            (1.0, 0.0),
            (10.0, 0.01),
            (300.0, 0.05),
            (2000.0, 0.3),
            (0.01, 1.5),
        ] {
            let (k, c, q, h) = (w * w, 2.0 * zeta * w, 0.3 * w * w, 1e-3);
            let mc = mode(k, c, q, h);
            let m = mc.table;
            let (z, zd, g) = (0.02, -0.7, [1.5, -2.0, 0.25, 3.0]);
            let zn = m[C::QZ]
                + m[C::R11] * z
                + m[C::R12] * zd
                + m[C::W1Z] * g[0]
                + m[C::W2Z] * g[1]
                + mc.w3z * g[2];
            let zdn = m[C::QZD]
                + m[C::R21] * z
                + m[C::R22] * zd
                + m[C::W1ZD] * g[0]
                + m[C::W2ZD] * g[1]
                + m[C::W3ZD] * g[2]
                + mc.w4zd * g[3];
            let (ez, ezd) = stages(k, c, q, h, (z, zd), g);
            let scale = 1.0 + w * h;
            approx::assert_relative_eq!(zn, ez, max_relative = 1e-13 * scale, epsilon = 1e-15);
            approx::assert_relative_eq!(zdn, ezd, max_relative = 1e-13 * scale, epsilon = 1e-13);
        }
    }
}
