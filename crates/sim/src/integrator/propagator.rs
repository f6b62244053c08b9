//! RK4 on the modal oscillators in closed form: for the uncoupled modes
//! z̈ = q − k z − c ż + G(t), one classical RK4 step of length h is a fixed
//! linear map of the step's start (z, ż) and of the four stages' forcings
//! G_1..G_4 (each the pantographs' stage forces on their shapes):
//!
//! (z, ż)⁺ = R (z, ż) + Σ_s W_s e₂ (q + G_s),
//!
//! with Z = hA, A = [[0, 1], [−k, −c]], R = I + Z + Z²/2 + Z³/6 + Z⁴/24,
//! W_1 = h/6 T₄, W_2 = h/3 T₃, W_3 = h/3 (I + Z/2), W_4 = h/6 I (expand
//! k_1..k_4 of the stages in the forcings), where T₃ = I + Z/2 + Z²/4 and
//! T₄ = I + Z + Z²/2 + Z³/4 are the maps of (z, ż) to stage 3's and stage
//! 4's states. It is the same method as the stage-by-stage RK4, so the two
//! agree to rounding.
//!
//! The stages' own displacements are the first rows of T₃ and T₄ applied
//! to the same quantities:
//!
//! ```text
//! z₂ = z + h/2 ż
//! z₃ = (1 − h²k/4) z + (h/2 − h²c/4) ż + h²q/4 + h²/4 G_1
//! z₄ = (1 − h²k/2 + h³ck/4) z + (h − h²c/2 + h³(c² − k)/4) ż
//!      + h²q/2 (1 − hc/2) + h²/2 (G_2 − h/2 c G_1)
//! ```
//!
//! So the wire height each stage needs is one dot product of the shapes
//! with a combination of (z, ż) per mode, whose coefficients
//! ([`WireCoefficients`], [`W`]: S3Z, S3ZD, S4Z, S4ZD) and sag terms are
//! set with the step too. The same numbers weight the forcings: W_1 e₂'s
//! first entry is h/6 S4ZD, W_2 e₂'s h/3 S3ZD and W_3 e₂'s second
//! 2/3 S3ZD (W_3 e₂'s first entry h²/6 and W_4 e₂'s second h/6 are every
//! mode's, W_4 e₂'s first 0). With the stage forces scaled once per step
//! ([`ForceScales`]), a mode's step reads eight coefficients of its own
//! ([`C`]) and two of its wire coefficients, and takes 13 multiply–adds
//! for one pantograph:
//!
//! ```text
//! u₁ = (h/6 F₁) φ₁
//! z⁺ = R11 z + R12 ż + QZ + S4ZD u₁ + (S3ZD (h/3 F₂) + h²/6 F₃) φm
//! ż⁺ = R21 z + R22 ż + QZD + T4ZD u₁ + (T3ZD (h/3 F₂) + S3ZD (2/3 F₃)) φm
//!      + (h/6 F₄) φe
//! ```
//!
//! (T4ZD, T3ZD: T₄'s and T₃'s second diagonal entries; each pantograph's
//! term in turn, pantograph 0's first, where there are two.)
//!
//! [`Propagator`] holds the per-mode coefficients of one time step, in
//! blocks of [`LANES`] modes, for the one-pass steps (`super::onepass`, its
//! AVX2 form and the runs in lanes): a new one-pass form reads its block's
//! [`Coefficients`] in the order of [`C`] and its [`WireCoefficients`] in
//! the order of [`W`], and takes the forces as [`ForceScales::scale`]
//! gives them.

use crate::catenary::basis::{aligned, Aligned, Block, LANES};
use crate::lanes::Real;

/// The coefficients of one block of modes, `[j][l]`: coefficient j
/// ([`C`]) of the block's mode l.
pub(crate) type Coefficients = [Block; 8];

/// Where each coefficient sits in [`Coefficients`]: R's four entries, the
/// sag load's terms in z and ż, and T₄'s and T₃'s second diagonal entries
/// (the forcings' other weights are the wire coefficients' or every
/// mode's: module docs).
pub(crate) struct C;

impl C {
    pub(crate) const R11: usize = 0;
    pub(crate) const R12: usize = 1;
    pub(crate) const R21: usize = 2;
    pub(crate) const R22: usize = 3;
    pub(crate) const QZ: usize = 4;
    pub(crate) const QZD: usize = 5;
    pub(crate) const T4ZD: usize = 6;
    pub(crate) const T3ZD: usize = 7;
}

/// Stage forces scaled as the closed form takes them, per step
/// ([`ForceScales::scale`]): `[s][p]` for pantograph p.
pub(crate) struct F;

impl F {
    /// h/6 F₁, on φ₁ (weighted by S4ZD and T4ZD).
    pub(crate) const F1: usize = 0;
    /// h/3 F₂, on φm (weighted by S3ZD and T3ZD).
    pub(crate) const F2: usize = 1;
    /// h²/6 F₃, on φm (z's weight, every mode's).
    pub(crate) const F3Z: usize = 2;
    /// 2/3 F₃, on φm (ż's weight S3ZD).
    pub(crate) const F3ZD: usize = 3;
    /// h/6 F₄, on φe (ż's weight, every mode's).
    pub(crate) const F4: usize = 4;
    /// The stage each scaled force is of, in this order.
    pub(crate) const STAGE: [usize; 5] = [0, 1, 2, 2, 3];
}

/// The scales of the stage forces for step h ([`F`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct ForceScales([f64; 5]);

impl ForceScales {
    /// For step `h` (s).
    pub(crate) fn new(h: f64) -> Self {
        let h6 = h / 6.0;
        ForceScales([h6, h / 3.0, h6 * h, 2.0 / 3.0, h6])
    }

    /// The scales in the order of [`F`], each of stage [`F::STAGE`].
    #[inline(always)]
    pub(crate) fn factors(&self) -> [f64; 5] {
        self.0
    }

    /// The stage forces `f` (stage s, pantograph p: `f[s][p]`, N) of the
    /// first `n_p` pantographs scaled in the order of [`F`] (the others 0).
    #[inline(always)]
    pub(crate) fn scale<T: Real>(&self, f: &[[T; 2]; 4], n_p: usize) -> [[T; 2]; 5] {
        let zero = T::splat(0.0);
        let mut out = [[zero; 2]; 5];
        for p in 0..n_p {
            for (s, stage) in F::STAGE.into_iter().enumerate() {
                out[s][p] = T::splat(self.0[s]) * f[stage][p];
            }
        }
        out
    }
}

/// The coefficients of the stages' displacements of one block of modes,
/// `[j][l]`: coefficient j ([`W`]) of the block's mode l.
pub(crate) type WireCoefficients = [Block; 4];

/// Where each coefficient sits in [`WireCoefficients`]: stage 3's
/// displacement's terms in z and ż, then stage 4's.
pub(crate) struct W;

impl W {
    pub(crate) const S3Z: usize = 0;
    pub(crate) const S3ZD: usize = 1;
    pub(crate) const S4Z: usize = 2;
    pub(crate) const S4ZD: usize = 3;
}

/// One mode's coefficients: its table ([`C`]), its stages' displacements'
/// terms ([`W`]) and their sag terms (stage 3's, stage 4's), and (for the
/// tests) W_s e₂ for each stage s as [`mode`] expands them.
pub(crate) struct ModeCoefficients {
    pub(crate) table: [f64; 8],
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) forcing: [[f64; 2]; 4],
    pub(crate) wire: [f64; 4],
    pub(crate) sag: [f64; 2],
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
    let t3 = series(&p, [1.0, 0.5, 0.25, 0.0, 0.0]);
    let t4 = series(&p, [1.0, 1.0, 0.5, 0.25, 0.0]);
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
    let mut out = [0.0; 8];
    out[C::R11] = r[0][0];
    out[C::R12] = r[0][1];
    out[C::R21] = r[1][0];
    out[C::R22] = r[1][1];
    out[C::QZ] = wz * q;
    out[C::QZD] = wzd * q;
    out[C::T4ZD] = t4[1][1];
    out[C::T3ZD] = t3[1][1];
    let (h2, h3) = (h * h, h * h * h);
    let mut wire = [0.0; 4];
    wire[W::S3Z] = 1.0 - 0.25 * h2 * k;
    wire[W::S3ZD] = 0.5 * h - 0.25 * h2 * c;
    wire[W::S4Z] = 1.0 - 0.5 * h2 * k + 0.25 * h3 * c * k;
    wire[W::S4ZD] = h - 0.5 * h2 * c + 0.25 * h3 * (c * c - k);
    ModeCoefficients {
        table: out,
        forcing: std::array::from_fn(|s| [w[s][0][1], w[s][1][1]]),
        wire,
        sag: [0.25 * h2 * q, 0.5 * h2 * q * (1.0 - 0.5 * h * c)],
    }
}

/// The coefficients of every mode for one time step, block by block (the
/// padding modes' are 0).
#[derive(Debug, Clone)]
pub(crate) struct Propagator {
    pub(crate) blocks: Aligned<Coefficients>,
    /// The stages' displacements' coefficients, block by block.
    pub(crate) wire: Aligned<WireCoefficients>,
    /// Their sag terms, block by block: stage 3's, stage 4's.
    pub(crate) sag: Aligned<[Block; 2]>,
    /// The time step they are for, s.
    pub(crate) h: f64,
    /// The stage forces' scales for that step.
    pub(crate) scales: ForceScales,
}

impl Default for Propagator {
    /// No modes, for no time step (h = 0).
    fn default() -> Self {
        Propagator::new(&[], &[], &[], 0.0)
    }
}

impl Propagator {
    /// The coefficients for the blocks of `k`, `c`, `q` (as the system
    /// holds them) and step `h`.
    pub(crate) fn new(k: &[Block], c: &[Block], q: &[Block], h: f64) -> Self {
        let zero = [0.0; LANES];
        let n = k.len();
        let (mut blocks, mut wire, mut sag) = (
            aligned([zero; 8], n),
            aligned([zero; 4], n),
            aligned([zero; 2], n),
        );
        for b in 0..n {
            for l in 0..LANES {
                // (The padding modes' coefficients stay 0.)
                if k[b][l] == 0.0 && c[b][l] == 0.0 && q[b][l] == 0.0 {
                    continue;
                }
                let m = mode(k[b][l], c[b][l], q[b][l], h);
                for (j, v) in m.table.into_iter().enumerate() {
                    blocks[b][j][l] = v;
                }
                for (j, v) in m.wire.into_iter().enumerate() {
                    wire[b][j][l] = v;
                }
                for (j, v) in m.sag.into_iter().enumerate() {
                    sag[b][j][l] = v;
                }
            }
        }
        Propagator {
            blocks,
            wire,
            sag,
            h,
            scales: ForceScales::new(h),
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

    /// The closed form's weights of the forcings are the wire coefficients
    /// and T₃'s and T₄'s second diagonal entries, scaled (module docs), to
    /// rounding; the ones every mode shares are exact.
    #[test]
    fn the_forcing_weights_are_the_wire_coefficients() {
        for h in [1e-4, 1e-3, 2.5e-3, 0.01] {
            for w in [0.5, 10.0, 300.0, 2000.0] {
                for zeta in [0.0, 0.05, 0.9, 1.5] {
                    let m = mode(w * w, 2.0 * zeta * w, 0.3 * w * w, h);
                    let (f, wc, t) = (m.forcing, m.wire, m.table);
                    let close = |a: f64, b: f64, what: &str| {
                        let scale = a.abs().max(b.abs()).max(1e-300);
                        assert!(
                            (a - b).abs() <= 1e-14 * scale,
                            "{what}: {a} against {b} (h {h}, ω {w}, ζ {zeta})"
                        );
                    };
                    close(f[0][0], h / 6.0 * wc[W::S4ZD], "W_1 e₂ in z");
                    close(f[0][1], h / 6.0 * t[C::T4ZD], "W_1 e₂ in ż");
                    close(f[1][0], h / 3.0 * wc[W::S3ZD], "W_2 e₂ in z");
                    close(f[1][1], h / 3.0 * t[C::T3ZD], "W_2 e₂ in ż");
                    close(f[2][1], 2.0 / 3.0 * wc[W::S3ZD], "W_3 e₂ in ż");
                    let s = ForceScales::new(h);
                    let k = s.factors();
                    assert_eq!((f[2][0], f[3][0], f[3][1]), (k[F::F3Z], 0.0, k[F::F4]));
                }
            }
        }
    }

    /// Stage 3's and stage 4's displacements of a textbook RK4 step (as
    /// [`stages`] takes it).
    fn stage_displacements(
        k: f64,
        c: f64,
        q: f64,
        h: f64,
        (z, zd): (f64, f64),
        g: [f64; 4],
    ) -> (f64, f64) {
        let acc = |z: f64, zd: f64, g: f64| q - k * z - c * zd + g;
        let k1v = acc(z, zd, g[0]);
        let (z2, zd2) = (z + 0.5 * h * zd, zd + 0.5 * h * k1v);
        let k2v = acc(z2, zd2, g[1]);
        let (z3, zd3) = (z + 0.5 * h * zd2, zd + 0.5 * h * k2v);
        (z3, z + h * zd3)
    }

    #[test]
    fn the_wire_coefficients_are_the_stages_displacements() {
        for (w, zeta) in [
            (1.0, 0.0),
            (10.0, 0.01),
            (300.0, 0.05),
            (2000.0, 0.3),
            (0.01, 1.5),
        ] {
            let (k, c, q, h) = (w * w, 2.0 * zeta * w, 0.3 * w * w, 1e-3);
            let m = mode(k, c, q, h);
            let (z, zd, g) = (0.02, -0.7, [1.5, -2.0, 0.25, 3.0]);
            let (w, s) = (m.wire, m.sag);
            let z3 = w[W::S3Z] * z + w[W::S3ZD] * zd + s[0] + 0.25 * h * h * g[0];
            let z4 =
                w[W::S4Z] * z + w[W::S4ZD] * zd + s[1] + 0.5 * h * h * (g[1] - 0.5 * h * c * g[0]);
            let (e3, e4) = stage_displacements(k, c, q, h, (z, zd), g);
            approx::assert_relative_eq!(z3, e3, max_relative = 1e-14, epsilon = 1e-16);
            approx::assert_relative_eq!(z4, e4, max_relative = 1e-14, epsilon = 1e-16);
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
            let (m, wc) = (mc.table, mc.wire);
            let (z, zd, g) = (0.02, -0.7, [1.5, -2.0, 0.25, 3.0]);
            // One pantograph on shapes 1: the forcings are its forces.
            let f = ForceScales::new(h).scale(&g.map(|g| [g, 0.0]), 1);
            let f = f.map(|f| f[0]);
            let zn = m[C::QZ]
                + m[C::R11] * z
                + m[C::R12] * zd
                + wc[W::S4ZD] * f[F::F1]
                + (wc[W::S3ZD] * f[F::F2] + f[F::F3Z]);
            let zdn = m[C::QZD]
                + m[C::R21] * z
                + m[C::R22] * zd
                + m[C::T4ZD] * f[F::F1]
                + (m[C::T3ZD] * f[F::F2] + wc[W::S3ZD] * f[F::F3ZD])
                + f[F::F4];
            let (ez, ezd) = stages(k, c, q, h, (z, zd), g);
            let scale = 1.0 + w * h;
            approx::assert_relative_eq!(zn, ez, max_relative = 1e-13 * scale, epsilon = 1e-15);
            approx::assert_relative_eq!(zdn, ezd, max_relative = 1e-13 * scale, epsilon = 1e-13);
        }
    }
}
