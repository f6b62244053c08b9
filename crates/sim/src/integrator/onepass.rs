//! The one-pass step for one or two pantographs without slack droppers
//! (the thesis's systems and most searches).
//!
//! For the uncoupled modal oscillators z̈ = a(z, ż) + Σ_p F_p φ_p, every
//! stage state of RK4 is a linear combination of the step's start (z, ż)
//! and the earlier stages' contact forces (`super::propagator`). So the
//! wire displacement each stage needs at each pantograph is one dot
//! product over the modes taken at the step's start ([`Reduction`]), plus
//! the earlier stages' forces on products of shapes alone:
//!
//! ```text
//! w1 = φ1·z
//! w2 = φm·(z + h/2 ż)
//! w3 = φm·(S3z z + S3ż ż) + φm·s3 + h²/4 Σ_q F1q φm·φ1q
//! w4 = φe·(S4z z + S4ż ż) + φe·s4 + h²/2 Σ_q (F2q φe·φmq − h/2 F1q φe·(c φ1q))
//! ```
//!
//! (φ1, φm, φe: the shapes at the step's start, middle and end; S3z, S3ż,
//! S4z, S4ż the stages' displacements' coefficients per mode and s3, s4
//! their sag terms, `super::propagator::W`; c = 2ζω). The products of
//! shapes alone and with the sag terms are the path's, once per run
//! (`crate::path::PathShapes`). The pantographs' stages are solved with
//! these, and then **one** pass over the modes takes each mode's RK4 step
//! in closed form from its start and the four stages' forcings
//! G_s = Σ_p F_sp φ_sp (`super::propagator`: the update
//! `z + h ż + h²/6 (a1 + a2 + a3)`, `ż + h/6 (a1 + 2(a2 + a3) + a4)`
//! written as a fixed linear map), and the next step's four dot products
//! per pantograph. It is textbook RK4 to rounding (the test
//! `fused_steps_match_textbook_rk4`), with no scratch per mode.

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use super::propagator::{Coefficients, ForceScales, WireCoefficients, C, F as S, W};
use crate::arith::MulAdd;
use crate::catenary::basis::{Block, LANES};
use crate::lanes::{Lanes, Real, WIDTH};
use crate::system::System;

#[cfg(target_arch = "x86_64")]
mod pair;
#[cfg(target_arch = "x86_64")]
pub(crate) use avx2::shape_products as one_shape_products;
#[cfg(target_arch = "x86_64")]
pub(crate) use pair::shape_products as two_shape_products;

/// The dot products over the modes at a step's start that give every
/// stage's wire displacement at each of up to two pantographs (see the
/// module docs for what each is).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Reduction {
    s1: [f64; 2],
    w2: [f64; 2],
    w3: [f64; 2],
    w4: [f64; 2],
    g3: [f64; 2],
    g4: [f64; 2],
    m_1: [[f64; 2]; 2],
    e_c1: [[f64; 2]; 2],
    e_m: [[f64; 2]; 2],
}

/// [`Reduction`] while it is summed: lane-wise partial sums.
#[derive(Clone, Copy)]
struct Sums<const NP: usize> {
    s1: [Block; NP],
    w2: [Block; NP],
    w3: [Block; NP],
    w4: [Block; NP],
    g3: [Block; NP],
    g4: [Block; NP],
    m_1: [[Block; NP]; NP],
    e_c1: [[Block; NP]; NP],
    e_m: [[Block; NP]; NP],
}

const ZERO: Block = [0.0; LANES];

/// One block's combinations of (z, ż) whose dot products with the shapes
/// are the stages' wire displacements: stage 2's z + h/2 ż (`h2` = h/2),
/// stage 3's and stage 4's from their coefficients `wc` ([`W`]).
#[inline(always)]
fn displacements<F: MulAdd>(z: Block, zd: Block, wc: &WireCoefficients, h2: f64) -> [Block; 3] {
    [
        F::scale_add(h2, zd, z),
        F::mul_add_block(wc[W::S3ZD], zd, mul(wc[W::S3Z], z)),
        F::mul_add_block(wc[W::S4ZD], zd, mul(wc[W::S4Z], z)),
    ]
}

impl<const NP: usize> Sums<NP> {
    fn new() -> Self {
        Sums {
            s1: [ZERO; NP],
            w2: [ZERO; NP],
            w3: [ZERO; NP],
            w4: [ZERO; NP],
            g3: [ZERO; NP],
            g4: [ZERO; NP],
            m_1: [[ZERO; NP]; NP],
            e_c1: [[ZERO; NP]; NP],
            e_m: [[ZERO; NP]; NP],
        }
    }

    /// Adds one block's terms: the state z and its stages' displacements
    /// `d` ([`displacements`]), the modes' c and sag terms `sag`, and the
    /// shapes at the three points.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add<F: MulAdd>(
        &mut self,
        z: Block,
        d: &[Block; 3],
        c: Block,
        sag: &[Block; 2],
        p1: &[Block; NP],
        pm: &[Block; NP],
        pe: &[Block; NP],
    ) {
        for p in 0..NP {
            self.s1[p] = F::mul_add_block(p1[p], z, self.s1[p]);
            self.w2[p] = F::mul_add_block(pm[p], d[0], self.w2[p]);
            self.w3[p] = F::mul_add_block(pm[p], d[1], self.w3[p]);
            self.w4[p] = F::mul_add_block(pe[p], d[2], self.w4[p]);
            self.g3[p] = F::mul_add_block(pm[p], sag[0], self.g3[p]);
            self.g4[p] = F::mul_add_block(pe[p], sag[1], self.g4[p]);
            for q in 0..NP {
                self.m_1[p][q] = F::mul_add_block(pm[p], p1[q], self.m_1[p][q]);
                self.e_c1[p][q] = F::mul_add_block(pe[p], mul(c, p1[q]), self.e_c1[p][q]);
                self.e_m[p][q] = F::mul_add_block(pe[p], pm[q], self.e_m[p][q]);
            }
        }
    }

    #[inline(always)]
    fn finish(&self) -> Reduction {
        let h = |b: Block| (b[0] + b[1]) + (b[2] + b[3]);
        let mut r = Reduction::default();
        for p in 0..NP {
            r.s1[p] = h(self.s1[p]);
            r.w2[p] = h(self.w2[p]);
            r.w3[p] = h(self.w3[p]);
            r.w4[p] = h(self.w4[p]);
            r.g3[p] = h(self.g3[p]);
            r.g4[p] = h(self.g4[p]);
            for q in 0..NP {
                r.m_1[p][q] = h(self.m_1[p][q]);
                r.e_c1[p][q] = h(self.e_c1[p][q]);
                r.e_m[p][q] = h(self.e_m[p][q]);
            }
        }
        r
    }
}

impl Reduction {
    /// The modal part of pantograph `p`'s wire displacement at stage `s`
    /// (0..4) of a step of `h`, with the stage forces so far `f` (N; `f[0]`
    /// for stages 3 and 4, `f[1]` for stage 4).
    #[inline(always)]
    pub(crate) fn wire(&self, p: usize, s: usize, h: f64, f: &[[f64; 2]; 4], n_p: usize) -> f64 {
        self.sums(p).wire(s, h, f, n_p)
    }

    /// The sums of one pantograph (the second's zero).
    #[inline(always)]
    pub(crate) fn one(s: WireSums<f64>) -> Reduction {
        let mut r = Reduction::default();
        (r.s1[0], r.w2[0], r.w3[0], r.w4[0]) = (s.s1, s.w2, s.w3, s.w4);
        (r.g3[0], r.g4[0]) = (s.g3, s.g4);
        (r.m_1[0][0], r.e_c1[0][0], r.e_m[0][0]) = (s.m_1[0], s.e_c1[0], s.e_m[0]);
        r
    }

    /// One pantograph's dot products from its four sums with the state
    /// (φ1·z, then those with the stages' displacements) and its
    /// [`Products`].
    #[inline(always)]
    pub(crate) fn one_from([s1, w2, w3, w4]: [f64; 4], given: Products) -> Reduction {
        let [m_1, e_c1, e_m, g3, g4] = given;
        let mut r = Reduction::default();
        (r.s1[0], r.w2[0], r.w3[0], r.w4[0]) = (s1, w2, w3, w4);
        (r.g3[0], r.g4[0]) = (g3, g4);
        (r.m_1[0][0], r.e_c1[0][0], r.e_m[0][0]) = (m_1, e_c1, e_m);
        r
    }

    /// Pantograph `p`'s sums.
    #[inline(always)]
    pub(crate) fn sums(&self, p: usize) -> WireSums<f64> {
        WireSums {
            s1: self.s1[p],
            w2: self.w2[p],
            w3: self.w3[p],
            w4: self.w4[p],
            g3: self.g3[p],
            g4: self.g4[p],
            m_1: self.m_1[p],
            e_c1: self.e_c1[p],
            e_m: self.e_m[p],
        }
    }

    /// The wire displacement's modal part at pantograph `p` at the step's start.
    #[inline(always)]
    pub(crate) fn start(&self, p: usize) -> f64 {
        self.s1[p]
    }
}

/// One pantograph's part of a [`Reduction`] over any [`Real`] (a batch's
/// runs lane by lane, [`crate::lanes`]): the one home of the stages' wire
/// heights.
#[derive(Clone, Copy)]
pub(crate) struct WireSums<T> {
    s1: T,
    w2: T,
    w3: T,
    w4: T,
    g3: T,
    g4: T,
    m_1: [T; 2],
    e_c1: [T; 2],
    e_m: [T; 2],
}

impl<T: Real> WireSums<T> {
    /// The wire displacement's modal part at the step's start.
    #[inline(always)]
    pub(crate) fn start(&self) -> T {
        self.s1
    }

    /// [`Reduction::wire`] for these sums.
    #[inline(always)]
    pub(crate) fn wire(&self, s: usize, h: f64, f: &[[T; 2]; 4], n_p: usize) -> T {
        match s {
            0 => self.s1,
            1 => self.w2,
            2 => {
                let mut a = f[0][0] * self.m_1[0];
                for q in 1..n_p {
                    a = a + f[0][q] * self.m_1[q];
                }
                (self.w3 + self.g3) + T::splat(0.25 * h * h) * a
            }
            _ => {
                let h2 = T::splat(0.5 * h);
                let mut a = f[1][0] * self.e_m[0] - h2 * f[0][0] * self.e_c1[0];
                for q in 1..n_p {
                    a = a + (f[1][q] * self.e_m[q] - h2 * f[0][q] * self.e_c1[q]);
                }
                (self.w4 + self.g4) + T::splat(0.5 * h * h) * a
            }
        }
    }
}

impl WireSums<Lanes> {
    /// Lane `c`.
    #[inline(always)]
    pub(crate) fn lane(&self, c: usize) -> WireSums<f64> {
        WireSums {
            s1: self.s1.0[c],
            w2: self.w2.0[c],
            w3: self.w3.0[c],
            w4: self.w4.0[c],
            g3: self.g3.0[c],
            g4: self.g4.0[c],
            m_1: [self.m_1[0].0[c], self.m_1[1].0[c]],
            e_c1: [self.e_c1[0].0[c], self.e_c1[1].0[c]],
            e_m: [self.e_m[0].0[c], self.e_m[1].0[c]],
        }
    }

    /// One pantograph's sums from its four sums with the state (in the
    /// order of `avx2::Sums`: φ1·z, then φm, φm and φe with the stages'
    /// displacements) and its products of shapes alone and with the sag
    /// terms ([`Products`]), the same for every lane.
    #[inline(always)]
    pub(crate) fn from_parts(s: [Lanes; 4], given: Products) -> Self {
        let zero = Lanes::splat(0.0);
        let [m_1, e_c1, e_m, g3, g4] = given;
        WireSums {
            s1: s[0],
            w2: s[1],
            w3: s[2],
            w4: s[3],
            g3: Lanes::splat(g3),
            g4: Lanes::splat(g4),
            m_1: [Lanes::splat(m_1), zero],
            e_c1: [Lanes::splat(e_c1), zero],
            e_m: [Lanes::splat(e_m), zero],
        }
    }

    /// Lane `c` is `sums[c]`.
    #[inline(always)]
    pub(crate) fn gather(sums: [WireSums<f64>; WIDTH]) -> Self {
        macro_rules! l {
            ($f:ident) => {
                Lanes::from_fn(|c| sums[c].$f)
            };
            ($f:ident, $q:expr) => {
                Lanes::from_fn(|c| sums[c].$f[$q])
            };
        }
        WireSums {
            s1: l!(s1),
            w2: l!(w2),
            w3: l!(w3),
            w4: l!(w4),
            g3: l!(g3),
            g4: l!(g4),
            m_1: [l!(m_1, 0), l!(m_1, 1)],
            e_c1: [l!(e_c1, 0), l!(e_c1, 1)],
            e_m: [l!(e_m, 0), l!(e_m, 1)],
        }
    }
}

/// One pantograph's products of its shapes alone and with the sag terms
/// at a step: φm·φ1, φe·(c φ1), φe·φm, φm·s3, φe·s4 (the path's,
/// `crate::path::PathShapes::cross`).
pub(crate) type Products = [f64; 5];

#[inline(always)]
fn mul(a: Block, b: Block) -> Block {
    std::array::from_fn(|l| a[l] * b[l])
}

/// The modes' data one pass reads: RK4's step and the stages'
/// displacements in closed form, 2ζω per block, and each pantograph's
/// shapes (exactly `nb` blocks) at the points used.
pub(crate) struct Modal<'a, const NP: usize> {
    /// RK4's step in closed form, block by block, for the step `h` (s):
    /// the one pass takes steps of that length only.
    pub(crate) p: &'a [Coefficients],
    /// The stages' displacements' coefficients and sag terms, block by block.
    pub(crate) wc: &'a [WireCoefficients],
    pub(crate) sag: &'a [[Block; 2]],
    pub(crate) h: f64,
    /// The stage forces' scales for that step.
    pub(crate) scales: ForceScales,
    pub(crate) c: &'a [Block],
    /// Shapes at a step's start, middle and end.
    pub(crate) p1: [&'a [Block]; NP],
    pub(crate) pm: [&'a [Block]; NP],
    pub(crate) pe: [&'a [Block]; NP],
}

impl<const NP: usize> Modal<'_, NP> {
    /// Blocks of modes.
    #[inline(always)]
    pub(crate) fn nb(&self) -> usize {
        self.c.len()
    }
}

/// The next step's middle and end shapes of each pantograph, if the path
/// has them.
pub(crate) type NextShapes<'a, const NP: usize> = Option<([&'a [Block]; NP], [&'a [Block]; NP])>;

/// The dot products of the step starting at (z, ż) with shapes `m`.
#[inline(always)]
pub(crate) fn reduce<F: MulAdd, const NP: usize>(
    m: &Modal<NP>,
    z: &[Block],
    zd: &[Block],
) -> Reduction {
    let nb = m.nb();
    let (z, zd, c, wc, sag) = (&z[..nb], &zd[..nb], &m.c[..nb], &m.wc[..nb], &m.sag[..nb]);
    let h2 = 0.5 * m.h;
    let mut sums = Sums::<NP>::new();
    for b in 0..nb {
        let d = displacements::<F>(z[b], zd[b], &wc[b], h2);
        let p1 = std::array::from_fn(|p| m.p1[p][b]);
        let pm = std::array::from_fn(|p| m.pm[p][b]);
        let pe = std::array::from_fn(|p| m.pe[p][b]);
        sums.add::<F>(z[b], &d, c[b], &sag[b], &p1, &pm, &pe);
    }
    sums.finish()
}

/// The step's one pass: the update of (z, ż) by `h` with the stage forces
/// `f` (stage s, pantograph p: `f[s][p]`, N) on this step's shapes `m`,
/// and, if `next` has the next step's middle and end shapes (its start is
/// this step's end), the next step's dot products.
#[inline(always)]
pub(crate) fn update<F: MulAdd, const NP: usize>(
    m: &Modal<NP>,
    next: NextShapes<NP>,
    z: &mut [Block],
    zd: &mut [Block],
    h: f64,
    f: &[[f64; 2]; 4],
) -> Option<Reduction> {
    let nb = m.nb();
    let (z, zd, c, wc, sag) = (
        &mut z[..nb],
        &mut zd[..nb],
        &m.c[..nb],
        &m.wc[..nb],
        &m.sag[..nb],
    );
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let f = m.scales.scale(f, NP);
    let f: [[f64; NP]; 5] = std::array::from_fn(|s| std::array::from_fn(|p| f[s][p]));
    let mut sums = Sums::<NP>::new();
    let (nm, ne) = match next {
        Some((a, b)) => (a, b),
        None => (m.pm, m.pe),
    };
    let with_next = next.is_some();
    let h2 = 0.5 * h;
    for b in 0..nb {
        let (zb, zdb) = (z[b], zd[b]);
        let p1: [Block; NP] = std::array::from_fn(|p| m.p1[p][b]);
        let pm: [Block; NP] = std::array::from_fn(|p| m.pm[p][b]);
        let pe: [Block; NP] = std::array::from_fn(|p| m.pe[p][b]);
        let (zn, zdn) = closed_form::<F, NP>((&m.p[b], &wc[b]), zb, zdb, &f, [&p1, &pm, &pe]);
        z[b] = zn;
        zd[b] = zdn;
        if with_next {
            let d = displacements::<F>(zn, zdn, &wc[b], h2);
            let npm = std::array::from_fn(|p| nm[p][b]);
            let npe = std::array::from_fn(|p| ne[p][b]);
            sums.add::<F>(zn, &d, c[b], &sag[b], &pe, &npm, &npe);
        }
    }
    with_next.then(|| sums.finish())
}

/// One block's RK4 step in closed form (`super::propagator`): the new
/// (z, ż) from the block's coefficients and wire coefficients `co`, its
/// (z, ż) and the scaled stage forces `f` (`super::propagator::F`, stage
/// s, pantograph p) on the shapes at the step's start, middle and end
/// (`shapes[i][p]`): the propagator's module docs' sums, term by term in
/// their order, each pantograph's in turn. The AVX2 form
/// (`avx2::rk4_values`) takes the same operations in the same order.
#[inline(always)]
fn closed_form<F: MulAdd, const NP: usize>(
    (co, wc): (&Coefficients, &WireCoefficients),
    z: Block,
    zd: Block,
    f: &[[f64; NP]; 5],
    [p1, pm, pe]: [&[Block; NP]; 3],
) -> (Block, Block) {
    let ma = F::mul_add_block;
    let splat = |v: f64| [v; LANES];
    let (s3zd, s4zd) = (wc[W::S3ZD], wc[W::S4ZD]);
    let mut u1: Block = std::array::from_fn(|l| f[S::F1][0] * p1[0][l]);
    for p in 1..NP {
        u1 = F::scale_add(f[S::F1][p], p1[p], u1);
    }
    let mut zn = ma(co[C::R11], z, co[C::QZ]);
    zn = ma(co[C::R12], zd, zn);
    zn = ma(s4zd, u1, zn);
    for p in 0..NP {
        let weight = ma(s3zd, splat(f[S::F2][p]), splat(f[S::F3Z][p]));
        zn = ma(weight, pm[p], zn);
    }
    let mut zdn = ma(co[C::R21], z, co[C::QZD]);
    zdn = ma(co[C::R22], zd, zdn);
    zdn = ma(co[C::T4ZD], u1, zdn);
    for p in 0..NP {
        let weight = ma(
            co[C::T3ZD],
            splat(f[S::F2][p]),
            mul(s3zd, splat(f[S::F3ZD][p])),
        );
        zdn = ma(weight, pm[p], zdn);
    }
    for p in 0..NP {
        zdn = F::scale_add(f[S::F4][p], pe[p], zdn);
    }
    (zn, zdn)
}

/// [`update`] for two pantographs (its AVX2 form where `F` is fused, which
/// takes the next step's products of shapes alone, `shapes`, where the
/// path has them), the next step's dot products into `out`; whether there
/// were next shapes; `ahead` as for [`update_one`]. Inlined into its
/// caller, as [`update_one`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn update_two<F: MulAdd>(
    m: &Modal<2>,
    next: NextShapes<2>,
    z: &mut [Block],
    zd: &mut [Block],
    h: f64,
    f: &[[f64; 2]; 4],
    shapes: Option<&[f64; 16]>,
    ahead: usize,
    out: &mut Reduction,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if F::FUSED {
        // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
        return unsafe { pair::update(m, next, z, zd, h, f, shapes, ahead, out) };
    }
    let _ = (shapes, ahead);
    match update::<F, 2>(m, next, z, zd, h, f) {
        Some(r) => {
            *out = r;
            true
        }
        None => false,
    }
}

/// [`reduce`] for one pantograph (its AVX2 form where `F` is fused).
#[inline(always)]
pub(super) fn reduce_one<F: MulAdd>(m: &Modal<1>, z: &[Block], zd: &[Block]) -> Reduction {
    #[cfg(target_arch = "x86_64")]
    if F::FUSED {
        // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
        return unsafe { avx2::reduce(m, z, zd) };
    }
    reduce::<F, 1>(m, z, zd)
}

/// [`update`] for one pantograph (its AVX2 form where `F` is
/// fused, which takes the next step's products of shapes alone, `shapes`,
/// where the path has them), the next step's dot products into `out`;
/// whether there were next shapes. `ahead`: how many blocks past each
/// next shape the step after the next reads its own (the lean step's two
/// path points; 0 where not known), for the AVX2 form to prefetch them.
/// Inlined into its caller: every caller
/// with `F` fused is compiled for AVX2 and FMA (the driver,
/// [`super::Rk4::step`] and its halves), so the pass is no call and the
/// caller's values stay in registers.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn update_one<F: MulAdd>(
    m: &Modal<1>,
    next: NextShapes<1>,
    z: &mut [Block],
    zd: &mut [Block],
    h: f64,
    f: &[[f64; 2]; 4],
    shapes: Option<Products>,
    ahead: usize,
    out: &mut Reduction,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if F::FUSED {
        // SAFETY: `Fused` runs only where the processor has AVX2 and FMA.
        return unsafe { avx2::update(m, next, z, zd, h, f, shapes, ahead, out) };
    }
    let _ = (shapes, ahead);
    match update::<F, 1>(m, next, z, zd, h, f) {
        Some(r) => {
            *out = r;
            true
        }
        None => false,
    }
}

/// The modes' data of a one-pass step: `view(i, p)` gives pantograph `p`'s
/// shapes at path point i of the step; `points` are the step's start,
/// middle and end.
#[inline(always)]
pub(super) fn modal_view<'a, const NP: usize>(
    sys: &'a System,
    nb: usize,
    view: impl Fn(usize, usize) -> &'a [Block],
    points: [usize; 3],
) -> Modal<'a, NP> {
    Modal {
        p: &sys.propagator.blocks[..nb],
        wc: &sys.propagator.wire[..nb],
        sag: &sys.propagator.sag[..nb],
        h: sys.propagator.h,
        scales: sys.propagator.scales,
        c: &sys.damping[..nb],
        p1: std::array::from_fn(|p| view(points[0], p)),
        pm: std::array::from_fn(|p| view(points[1], p)),
        pe: std::array::from_fn(|p| view(points[2], p)),
    }
}

/// The one-pass step for one pantograph as AVX2 intrinsics (the same bits).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
