//! The kept modes' contact-wire shapes as sine series ([`ContactBasis`]),
//! evaluated exactly wherever the integrator needs them, and the block
//! layout of modal arrays in the hot loop.
//!
//! Modal arrays are processed [`LANES`] modes at a time, in [`Block`]s
//! padded with zeros past the last kept mode. A mode's contact-wire shape is
//! φ_i(x) = Σ_m B_mi sin(mπx/L) (M terms); [`ContactBasis`] evaluates all N
//! of them at a group of points in M·N multiply–adds per point, with the
//! sines from a rotation recurrence (re-seeded every [`RESEED`] terms), so
//! the values are those of the series to rounding (about 1e-15 of a mode's
//! amplitude) — no interpolation. The integrator evaluates them once per
//! point of a run's path ([`crate::path`]).

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use crate::arith::{MulAdd, Plain};

/// Modes are processed this many at a time (one vector register of f64 with AVX2).
pub const LANES: usize = 4;

/// `LANES` consecutive modes' values; modal arrays in the hot loop are
/// slices of blocks, padded with zeros past the last kept mode.
pub type Block = [f64; LANES];

/// Number of blocks that hold `n` modes.
pub fn blocks_for(n: usize) -> usize {
    n.div_ceil(LANES)
}

/// Points evaluated together by [`ContactBasis::eval_group`] (each point's
/// sums are its own, so a point's values do not depend on its group).
pub const GROUP: usize = 8;

/// The sine recurrence restarts from `sin_cos` every this many terms.
pub const RESEED: usize = 64;

/// The kept modes' contact-wire sine coefficients, laid out for evaluating
/// all their shapes at a point at once; with a pre-sag, the static
/// contact-wire shape as one more column (the last block's first lane).
#[derive(Debug, Clone)]
pub struct ContactBasis {
    m_terms: usize,
    length: f64,
    modes: usize,
    /// Blocks per point: the kept modes', plus one with the static shape.
    width: usize,
    with_rest: bool,
    /// Block column b, term m at `cols[b * m_terms + m]`.
    cols: Vec<Block>,
}

impl ContactBasis {
    /// From the mass-normalised amplitudes (column i: the messenger's M
    /// terms, then the contact wire's) and, with a pre-sag, the static
    /// contact-wire terms.
    pub(crate) fn new(
        amplitudes: &DMatrix<f64>,
        m_terms: usize,
        length: f64,
        rest: Option<&[f64]>,
    ) -> Self {
        let modes = amplitudes.ncols();
        let nb = blocks_for(modes);
        let width = nb + usize::from(rest.is_some());
        let mut cols = vec![[0.0; LANES]; width * m_terms];
        for i in 0..modes {
            for m in 0..m_terms {
                cols[(i / LANES) * m_terms + m][i % LANES] = amplitudes[(m_terms + m, i)];
            }
        }
        if let Some(r) = rest {
            for m in 0..m_terms {
                cols[nb * m_terms + m][0] = r[m];
            }
        }
        ContactBasis {
            m_terms,
            length,
            modes,
            width,
            with_rest: rest.is_some(),
            cols,
        }
    }

    /// Blocks per evaluated point: the kept modes' shapes, then (with a
    /// pre-sag) one block whose first lane is the static displacement.
    #[inline(always)]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Blocks holding the kept modes' shapes (the static block after them).
    #[inline(always)]
    pub fn mode_blocks(&self) -> usize {
        blocks_for(self.modes)
    }

    /// Whether each point's last block holds the static shape.
    #[inline(always)]
    pub fn with_rest(&self) -> bool {
        self.with_rest
    }

    /// Scratch length [`ContactBasis::eval_group`] needs.
    pub fn scratch_len(&self) -> usize {
        self.m_terms * GROUP
    }

    /// The shapes at up to [`GROUP`] points `xs` (m, in [0, L]): point j's
    /// [`ContactBasis::width`] blocks at `out[j * width..]`; `sines` is
    /// scratch of [`ContactBasis::scratch_len`]. M·N multiply–adds per
    /// point; allocation-free.
    #[inline(always)]
    pub fn eval_group<F: MulAdd>(&self, xs: &[f64], sines: &mut [f64], out: &mut [Block]) {
        let (mt, w) = (self.m_terms, self.width);
        let np = xs.len().min(GROUP);
        let sines = &mut sines[..mt * GROUP];
        // The points' recurrences side by side (independent chains, so they
        // pipeline); each point's arithmetic is its own.
        // Points past `np` (a group's padding) get θ = 0: their sines stay
        // exactly 0 through the recurrence and the re-seeds, so every
        // copy below is a whole group's (fixed length, no call to memcpy).
        let mut theta = [0.0; GROUP];
        let (mut s1, mut c1) = ([0.0; GROUP], [1.0; GROUP]);
        for (p, &x) in xs[..np].iter().enumerate() {
            theta[p] = std::f64::consts::PI * x / self.length;
            (s1[p], c1[p]) = theta[p].sin_cos();
        }
        let (mut s, mut c) = ([0.0; GROUP], [0.0; GROUP]);
        for m in 0..mt {
            if m == 0 {
                (s, c) = (s1, c1);
            } else if m % RESEED == 0 {
                for p in 0..np {
                    (s[p], c[p]) = ((m + 1) as f64 * theta[p]).sin_cos();
                }
            } else {
                for p in 0..GROUP {
                    let next = s[p] * c1[p] + c[p] * s1[p];
                    c[p] = c[p] * c1[p] - s[p] * s1[p];
                    s[p] = next;
                }
            }
            sines[m * GROUP..(m + 1) * GROUP].copy_from_slice(&s);
        }
        let out = &mut out[..np * w];
        for b in 0..w {
            let col = &self.cols[b * mt..(b + 1) * mt];
            let mut acc = [[0.0; LANES]; GROUP];
            #[cfg(target_arch = "x86_64")]
            if F::FUSED {
                // SAFETY: `Fused` runs only where the processor has AVX2 and
                // FMA (crate::arith); the slices are `mt` blocks and
                // `mt·GROUP` values.
                unsafe { column_avx2(col, sines, &mut acc) };
            } else {
                column::<F>(col, sines, &mut acc);
            }
            #[cfg(not(target_arch = "x86_64"))]
            column::<F>(col, sines, &mut acc);
            for p in 0..np {
                out[p * w + b] = acc[p];
            }
        }
    }

    /// [`ContactBasis::eval_group`] over any number of points.
    #[inline(always)]
    pub fn eval_points<F: MulAdd>(&self, xs: &[f64], sines: &mut [f64], out: &mut [Block]) {
        let w = self.width;
        for (g, chunk) in xs.chunks(GROUP).enumerate() {
            self.eval_group::<F>(chunk, sines, &mut out[g * GROUP * w..]);
        }
    }

    /// [`ContactBasis::eval_group`] at the single point `x`, fused where the
    /// processor has FMA ([`crate::arith`]): the values the integrator uses
    /// on this processor. Allocation-free.
    pub fn eval_at(&self, x: f64, sines: &mut [f64], out: &mut [Block]) {
        if crate::arith::has_fma() {
            // SAFETY: the processor has what `eval_fused` is compiled for.
            unsafe { eval_fused(self, x, sines, out) };
        } else {
            self.eval_group::<Plain>(&[x], sines, out);
        }
    }

    /// Every kept mode's shape at `x` (m per unit modal displacement) and,
    /// with a pre-sag, the static displacement there (m; else 0): the
    /// values the integrator uses, on this processor. Allocates; not for
    /// the hot loop.
    pub fn at(&self, x: f64) -> (Vec<f64>, f64) {
        let mut sines = vec![0.0; self.scratch_len()];
        let mut out = vec![[0.0; LANES]; self.width];
        self.eval_at(x, &mut sines, &mut out);
        let phi = out.as_flattened()[..self.modes].to_vec();
        let rest = if self.with_rest {
            out[self.width - 1][0]
        } else {
            0.0
        };
        (phi, rest)
    }

    /// max over x of Σφ_i(x)² (1/kg: the wire's largest inverse effective
    /// mass at a point), over the grid x_j = jL/(32M), j = 0..=32M.
    ///
    /// Σ_i φ_i² = sᵀGs with G = BBᵀ (M × M) and s_m = sin(mθ), θ = πx/L,
    /// which is the cosine series Σ_k a_k cos(kθ), k = 0..2M; it is
    /// evaluated at the grid's nodes from one period of cos(πr/cells).
    pub fn max_sum_of_squares(&self, amplitudes: &DMatrix<f64>) -> f64 {
        let mt = self.m_terms;
        let b = amplitudes.rows(mt, mt);
        let g = b * b.transpose();
        let mut a = vec![0.0; 2 * mt + 1];
        for m in 0..mt {
            for n in 0..mt {
                // sin(m'θ) sin(n'θ) = ½(cos((m'−n')θ) − cos((m'+n')θ)), m' = m + 1.
                let v = 0.5 * g[(m, n)];
                a[m.abs_diff(n)] += v;
                a[m + n + 2] -= v;
            }
        }
        let cells = 32 * mt.max(4);
        let period = 2 * cells;
        let wave: Vec<f64> = (0..period)
            .map(|r| (std::f64::consts::PI * r as f64 / cells as f64).cos())
            .collect();
        let mut best = 0.0f64;
        for j in 0..=cells {
            let mut r = 0usize;
            let mut f = 0.0;
            for ak in &a {
                f += ak * wave[r];
                r += j;
                if r >= period {
                    r %= period;
                }
            }
            best = best.max(f);
        }
        best
    }
}

/// One block column of the basis at [`GROUP`] points: `acc[p] = Σ_m
/// col[m]·sines[m·GROUP + p]`, m ascending.
#[inline(always)]
fn column<F: MulAdd>(col: &[Block], sines: &[f64], acc: &mut [Block; GROUP]) {
    for (m, c) in col.iter().enumerate() {
        let s: &[f64; GROUP] = sines[m * GROUP..(m + 1) * GROUP].try_into().unwrap();
        for p in 0..GROUP {
            acc[p] = F::scale_add(s[p], *c, acc[p]);
        }
    }
}

/// [`column`] with fused multiply–adds written as AVX2 intrinsics (the
/// compiler's own vectorisation of the loop shuffles lanes): the same
/// operations in the same order, so the same bits.
///
/// # Safety
/// The processor must have AVX2 and FMA; `sines` holds `col.len()·GROUP` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn column_avx2(col: &[Block], sines: &[f64], acc: &mut [Block; GROUP]) {
    use std::arch::x86_64::*;
    assert!(sines.len() >= col.len() * GROUP);
    let mut a = [_mm256_setzero_pd(); GROUP];
    let s = sines.as_ptr();
    for (m, c) in col.iter().enumerate() {
        // SAFETY: in bounds (checked above); unaligned loads.
        let c = unsafe { _mm256_loadu_pd(c.as_ptr()) };
        for p in 0..GROUP {
            let sp = unsafe { _mm256_broadcast_sd(&*s.add(m * GROUP + p)) };
            a[p] = _mm256_fmadd_pd(sp, c, a[p]);
        }
    }
    for p in 0..GROUP {
        // SAFETY: a block is 4 f64.
        unsafe { _mm256_storeu_pd(acc[p].as_mut_ptr(), a[p]) };
    }
}

/// [`ContactBasis::eval_group`] at one point, fused.
///
/// # Safety
/// The processor must have what [`crate::arith::has_fma`] checks.
#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
unsafe fn eval_fused(basis: &ContactBasis, x: f64, sines: &mut [f64], out: &mut [Block]) {
    basis.eval_group::<crate::arith::Fused>(&[x], sines, out);
}

/// Σ a_i b_i over blocks, lane by lane, then the lanes in a fixed order:
/// the same operations, in the same order, as [`dot`] on the unpadded
/// slices (the padding adds exact zeros).
#[inline(always)]
pub fn dot_blocks(a: &[Block], b: &[Block]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; LANES];
    for i in 0..n {
        for k in 0..LANES {
            acc[k] += a[i][k] * b[i][k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// Σ a_i b_i with four partial sums (breaks the dependency chain of the
/// additions; the order is fixed, so results are reproducible).
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    for k in 0..ra.len() {
        acc[k] += ra[k] * rb[k];
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

/// An `rows` × `cols` matrix of zeros (from zeroed memory: nalgebra's
/// `zeros` fills element by element, several times slower).
pub(crate) fn zeros(rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_vec(rows, cols, vec![0.0; rows * cols])
}
