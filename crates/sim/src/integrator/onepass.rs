//! The one-pass step for one or two pantographs without slack droppers
//! (the thesis's systems and most searches).
//!
//! For the uncoupled modal oscillators z̈ = a(z, ż) + Σ_p F_p φ_p, every
//! stage state of RK4 is a linear combination of the step's start (z, ż)
//! and the earlier stages' contact forces. So the wire displacement each
//! stage needs at each pantograph is a combination of a few dot products
//! over the modes taken at the step's start ([`Reduction`]), with the
//! stages' forces as coefficients:
//!
//! ```text
//! a0 = q − k z − c ż,  b0 = k ż + c a0,  a1 = a0 + Σ F1 φ1      (k = ω², c = 2ζω)
//! w1 = φ1·z
//! w2 = φm·z + h/2 φm·ż
//! w3 = w2 + h²/4 (φm·a0 + Σ_q F1q φm·φ1q)
//! w4 = φe·z + h φe·ż + h²/2 (φe·a0 − h/2 φe·b0 − h/2 Σ_q F1q φe·(c φ1q) + Σ_q F2q φe·φmq)
//! ```
//!
//! (φ1, φm, φe: the shapes at the step's start, middle and end). The
//! pantographs' stages are solved with these, and then **one** pass over the
//! modes takes each mode's RK4 step in closed form from its start and the
//! four stages' forcings G_s = Σ_p F_sp φ_sp (`super::propagator`: the
//! update `z + h ż + h²/6 (a1 + a2 + a3)`, `ż + h/6 (a1 + 2(a2 + a3) + a4)`
//! written as a fixed linear map), and, in the same pass, the next step's
//! dot products. It is textbook RK4 to rounding (the test
//! `fused_steps_match_textbook_rk4`), with no scratch per mode.

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use super::propagator::{Coefficients, C};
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
    m_z: [f64; 2],
    m_zd: [f64; 2],
    m_a: [f64; 2],
    m_1: [[f64; 2]; 2],
    e_z: [f64; 2],
    e_zd: [f64; 2],
    e_a: [f64; 2],
    e_b: [f64; 2],
    e_c1: [[f64; 2]; 2],
    e_m: [[f64; 2]; 2],
}

/// [`Reduction`] while it is summed: lane-wise partial sums.
#[derive(Clone, Copy)]
struct Sums<const NP: usize> {
    s1: [Block; NP],
    m_z: [Block; NP],
    m_zd: [Block; NP],
    m_a: [Block; NP],
    m_1: [[Block; NP]; NP],
    e_z: [Block; NP],
    e_zd: [Block; NP],
    e_a: [Block; NP],
    e_b: [Block; NP],
    e_c1: [[Block; NP]; NP],
    e_m: [[Block; NP]; NP],
}

const ZERO: Block = [0.0; LANES];

impl<const NP: usize> Sums<NP> {
    fn new() -> Self {
        Sums {
            s1: [ZERO; NP],
            m_z: [ZERO; NP],
            m_zd: [ZERO; NP],
            m_a: [ZERO; NP],
            m_1: [[ZERO; NP]; NP],
            e_z: [ZERO; NP],
            e_zd: [ZERO; NP],
            e_a: [ZERO; NP],
            e_b: [ZERO; NP],
            e_c1: [[ZERO; NP]; NP],
            e_m: [[ZERO; NP]; NP],
        }
    }

    /// Adds one block's terms: state (z, ż), its free acceleration `a0`, the
    /// modes' k and c, and the shapes at the three points.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn add<F: MulAdd>(
        &mut self,
        z: Block,
        zd: Block,
        a0: Block,
        k: Block,
        c: Block,
        p1: &[Block; NP],
        pm: &[Block; NP],
        pe: &[Block; NP],
    ) {
        let b0 = F::mul_add_block(k, zd, mul(c, a0));
        for p in 0..NP {
            self.s1[p] = F::mul_add_block(p1[p], z, self.s1[p]);
            self.m_z[p] = F::mul_add_block(pm[p], z, self.m_z[p]);
            self.m_zd[p] = F::mul_add_block(pm[p], zd, self.m_zd[p]);
            self.m_a[p] = F::mul_add_block(pm[p], a0, self.m_a[p]);
            self.e_z[p] = F::mul_add_block(pe[p], z, self.e_z[p]);
            self.e_zd[p] = F::mul_add_block(pe[p], zd, self.e_zd[p]);
            self.e_a[p] = F::mul_add_block(pe[p], a0, self.e_a[p]);
            self.e_b[p] = F::mul_add_block(pe[p], b0, self.e_b[p]);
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
            r.m_z[p] = h(self.m_z[p]);
            r.m_zd[p] = h(self.m_zd[p]);
            r.m_a[p] = h(self.m_a[p]);
            r.e_z[p] = h(self.e_z[p]);
            r.e_zd[p] = h(self.e_zd[p]);
            r.e_a[p] = h(self.e_a[p]);
            r.e_b[p] = h(self.e_b[p]);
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
        (r.s1[0], r.m_z[0], r.m_zd[0], r.m_a[0]) = (s.s1, s.m_z, s.m_zd, s.m_a);
        (r.e_z[0], r.e_zd[0], r.e_a[0], r.e_b[0]) = (s.e_z, s.e_zd, s.e_a, s.e_b);
        (r.m_1[0][0], r.e_c1[0][0], r.e_m[0][0]) = (s.m_1[0], s.e_c1[0], s.e_m[0]);
        r
    }

    /// Pantograph `p`'s sums.
    #[inline(always)]
    pub(crate) fn sums(&self, p: usize) -> WireSums<f64> {
        WireSums {
            s1: self.s1[p],
            m_z: self.m_z[p],
            m_zd: self.m_zd[p],
            m_a: self.m_a[p],
            m_1: self.m_1[p],
            e_z: self.e_z[p],
            e_zd: self.e_zd[p],
            e_a: self.e_a[p],
            e_b: self.e_b[p],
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
    m_z: T,
    m_zd: T,
    m_a: T,
    m_1: [T; 2],
    e_z: T,
    e_zd: T,
    e_a: T,
    e_b: T,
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
        let h2 = T::splat(0.5 * h);
        match s {
            0 => self.s1,
            1 => self.m_z + h2 * self.m_zd,
            2 => {
                let mut a = self.m_a;
                for q in 0..n_p {
                    a = a + f[0][q] * self.m_1[q];
                }
                self.m_z + h2 * self.m_zd + T::splat(0.25 * h * h) * a
            }
            _ => {
                let mut a = self.e_a - h2 * self.e_b;
                for q in 0..n_p {
                    a = a + (f[1][q] * self.e_m[q] - h2 * f[0][q] * self.e_c1[q]);
                }
                self.e_z + T::splat(h) * self.e_zd + T::splat(0.5 * h * h) * a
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
            m_z: self.m_z.0[c],
            m_zd: self.m_zd.0[c],
            m_a: self.m_a.0[c],
            m_1: [self.m_1[0].0[c], self.m_1[1].0[c]],
            e_z: self.e_z.0[c],
            e_zd: self.e_zd.0[c],
            e_a: self.e_a.0[c],
            e_b: self.e_b.0[c],
            e_c1: [self.e_c1[0].0[c], self.e_c1[1].0[c]],
            e_m: [self.e_m[0].0[c], self.e_m[1].0[c]],
        }
    }

    /// One pantograph's sums from its eight sums with the state (in the
    /// order of `avx2::Sums`: φ1·z, φm·z, φm·ż, φm·a0, φe·z, φe·ż, φe·a0,
    /// φe·b0) and its three products of shapes alone (φm·φ1, φe·(cφ1),
    /// φe·φm), the same for every lane.
    #[inline(always)]
    pub(crate) fn from_parts(s: [Lanes; 8], [m_1, e_c1, e_m]: [f64; 3]) -> Self {
        let zero = Lanes::splat(0.0);
        WireSums {
            s1: s[0],
            m_z: s[1],
            m_zd: s[2],
            m_a: s[3],
            m_1: [Lanes::splat(m_1), zero],
            e_z: s[4],
            e_zd: s[5],
            e_a: s[6],
            e_b: s[7],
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
            m_z: l!(m_z),
            m_zd: l!(m_zd),
            m_a: l!(m_a),
            m_1: [l!(m_1, 0), l!(m_1, 1)],
            e_z: l!(e_z),
            e_zd: l!(e_zd),
            e_a: l!(e_a),
            e_b: l!(e_b),
            e_c1: [l!(e_c1, 0), l!(e_c1, 1)],
            e_m: [l!(e_m, 0), l!(e_m, 1)],
        }
    }
}

#[inline(always)]
fn mul(a: Block, b: Block) -> Block {
    std::array::from_fn(|l| a[l] * b[l])
}

#[inline(always)]
fn neg(a: Block) -> Block {
    std::array::from_fn(|l| -a[l])
}

/// q − k z − c ż.
#[inline(always)]
fn free<F: MulAdd>(q: Block, k: Block, c: Block, z: Block, zd: Block) -> Block {
    F::mul_add_block(neg(c), zd, F::mul_add_block(neg(k), z, q))
}

/// The modes' data one pass reads: per block ω², 2ζω and the sag force,
/// and each pantograph's shapes (exactly `nb` blocks) at the points used.
pub(crate) struct Modal<'a, const NP: usize> {
    /// RK4's step in closed form, block by block, for the step `h` (s):
    /// the one pass takes steps of that length only.
    pub(crate) p: &'a [Coefficients],
    pub(crate) h: f64,
    /// The two coefficients the same for every mode (`Propagator::w3z`, `w4zd`).
    pub(crate) w3z: f64,
    pub(crate) w4zd: f64,
    pub(crate) k: &'a [Block],
    pub(crate) c: &'a [Block],
    pub(crate) q: &'a [Block],
    /// Shapes at a step's start, middle and end.
    pub(crate) p1: [&'a [Block]; NP],
    pub(crate) pm: [&'a [Block]; NP],
    pub(crate) pe: [&'a [Block]; NP],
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
    let nb = m.k.len();
    let (z, zd, c, q) = (&z[..nb], &zd[..nb], &m.c[..nb], &m.q[..nb]);
    let mut sums = Sums::<NP>::new();
    for b in 0..nb {
        let a0 = free::<F>(q[b], m.k[b], c[b], z[b], zd[b]);
        let p1 = std::array::from_fn(|p| m.p1[p][b]);
        let pm = std::array::from_fn(|p| m.pm[p][b]);
        let pe = std::array::from_fn(|p| m.pe[p][b]);
        sums.add::<F>(z[b], zd[b], a0, m.k[b], c[b], &p1, &pm, &pe);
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
    let nb = m.k.len();
    let (z, zd, k, c, q) = (
        &mut z[..nb],
        &mut zd[..nb],
        &m.k[..nb],
        &m.c[..nb],
        &m.q[..nb],
    );
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let f: [[f64; NP]; 4] = std::array::from_fn(|s| std::array::from_fn(|p| f[s][p]));
    let mut sums = Sums::<NP>::new();
    let (nm, ne) = match next {
        Some((a, b)) => (a, b),
        None => (m.pm, m.pe),
    };
    let with_next = next.is_some();
    for b in 0..nb {
        let (zb, zdb, kb, cb, qb) = (z[b], zd[b], k[b], c[b], q[b]);
        let p1: [Block; NP] = std::array::from_fn(|p| m.p1[p][b]);
        let pm: [Block; NP] = std::array::from_fn(|p| m.pm[p][b]);
        let pe: [Block; NP] = std::array::from_fn(|p| m.pe[p][b]);
        let co = (&m.p[b], m.w3z, m.w4zd);
        let (zn, zdn) = closed_form::<F, NP>(co, zb, zdb, &f, [&p1, &pm, &pm, &pe]);
        z[b] = zn;
        zd[b] = zdn;
        if with_next {
            let a0 = free::<F>(qb, kb, cb, zn, zdn);
            let npm = std::array::from_fn(|p| nm[p][b]);
            let npe = std::array::from_fn(|p| ne[p][b]);
            sums.add::<F>(zn, zdn, a0, kb, cb, &pe, &npm, &npe);
        }
    }
    with_next.then(|| sums.finish())
}

/// One block's RK4 step in closed form (`super::propagator`): the new
/// (z, ż) from the block's coefficients `co` with the two every mode
/// shares, its (z, ż) and the stage
/// forces `f` (stage s, pantograph p) on the stages' shapes `shapes[s][p]`.
/// Each stage's forcing is its pantographs' forces on their shapes,
/// pantograph 0 first; the terms are added from the sag load's up, in the
/// order of [`C`]. The AVX2 forms (`avx2::closed_form`) take the same
/// operations in the same order.
#[inline(always)]
fn closed_form<F: MulAdd, const NP: usize>(
    (co, w3z, w4zd): (&Coefficients, f64, f64),
    z: Block,
    zd: Block,
    f: &[[f64; NP]; 4],
    shapes: [&[Block; NP]; 4],
) -> (Block, Block) {
    let u: [Block; 4] = std::array::from_fn(|s| {
        let mut u: Block = std::array::from_fn(|l| f[s][0] * shapes[s][0][l]);
        for p in 1..NP {
            u = F::scale_add(f[s][p], shapes[s][p], u);
        }
        u
    });
    let ma = F::mul_add_block;
    let zn = ma(co[C::R11], z, co[C::QZ]);
    let zn = ma(co[C::R12], zd, zn);
    let zn = ma(co[C::W1Z], u[0], zn);
    let zn = ma(co[C::W2Z], u[1], zn);
    let zn = F::scale_add(w3z, u[2], zn);
    let zdn = ma(co[C::R21], z, co[C::QZD]);
    let zdn = ma(co[C::R22], zd, zdn);
    let zdn = ma(co[C::W1ZD], u[0], zdn);
    let zdn = ma(co[C::W2ZD], u[1], zdn);
    let zdn = ma(co[C::W3ZD], u[2], zdn);
    let zdn = F::scale_add(w4zd, u[3], zdn);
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
    shapes: Option<&[f64; 12]>,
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
    shapes: Option<[f64; 3]>,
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
        h: sys.propagator.h,
        w3z: sys.propagator.w3z,
        w4zd: sys.propagator.w4zd,
        k: &sys.stiffness[..nb],
        c: &sys.damping[..nb],
        q: &sys.sag_force[..nb],
        p1: std::array::from_fn(|p| view(points[0], p)),
        pm: std::array::from_fn(|p| view(points[1], p)),
        pe: std::array::from_fn(|p| view(points[2], p)),
    }
}

/// The one-pass step for one pantograph as AVX2 intrinsics (the same bits).
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
