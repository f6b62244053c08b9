//! The one-pass step for one pantograph with fused multiply–adds, written
//! as AVX2 intrinsics: the compiler's own vectorisation of the generic
//! [`crate::integrator::onepass::reduce`] and
//! [`crate::integrator::onepass::update`] splits the blocks and spills its
//! eleven sums.
//! The same operations in the same order as the generic code with
//! [`crate::arith::Fused`], so the same bits.

use std::arch::x86_64::*;

use super::{Modal, Reduction};
use crate::catenary::basis::{Block, LANES};
use crate::integrator::propagator::{Coefficients, C};

#[inline(always)]
pub(super) unsafe fn ld(b: &Block) -> __m256d {
    // SAFETY: a block is four f64; unaligned load.
    unsafe { _mm256_loadu_pd(b.as_ptr()) }
}

/// Asks for the cache line of the block `ahead` blocks past `b` (the same
/// block of a path point a step later), so that it is in the cache when
/// the step after this one reads it: at M = 400 a run's path is 19 MB,
/// more than this processor's caches keep, and the hardware's own
/// prefetching left the step waiting for it. A prefetch reads nothing and
/// never faults, so the address may lie past the path's end (it is made
/// with `wrapping_add` and never dereferenced).
#[inline(always)]
unsafe fn prefetch(b: &Block, ahead: usize) {
    // SAFETY: a prefetch does not access memory.
    unsafe {
        _mm_prefetch::<_MM_HINT_T0>(b.as_ptr().wrapping_add(ahead * LANES).cast::<i8>());
    }
}

/// The lane sums (x0 + x1) + (x2 + x3) and (y0 + y1) + (y2 + y3) of two
/// vectors, in registers: the same additions in the same order as the
/// generic code's, so the same bits.
///
/// # Safety
/// The processor must have AVX2.
#[inline(always)]
unsafe fn hsum2(x: __m256d, y: __m256d) -> (f64, f64) {
    // [x0 + x1, y0 + y1, x2 + x3, y2 + y3], then the halves added.
    let h = _mm256_hadd_pd(x, y);
    let s = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd(h, 1));
    (_mm_cvtsd_f64(s), _mm_cvtsd_f64(_mm_unpackhi_pd(s, s)))
}

/// The eleven sums of [`Reduction`] for one pantograph (lane-wise; the
/// four-run step in lanes sums each run's with them too).
pub(crate) struct Sums(pub(crate) [__m256d; 11]);

impl Sums {
    #[inline(always)]
    pub(crate) unsafe fn new() -> Self {
        Sums([_mm256_setzero_pd(); 11])
    }

    /// As `super::Sums::add` for one pantograph; without the three
    /// products of shapes alone where `SHAPES` is false (they are the
    /// path's: `crate::path::PathShapes::cross`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) unsafe fn add<const SHAPES: bool>(
        &mut self,
        z: __m256d,
        zd: __m256d,
        a0: __m256d,
        k: __m256d,
        c: __m256d,
        p1: __m256d,
        pm: __m256d,
        pe: __m256d,
    ) {
        let s = &mut self.0;
        let b0 = _mm256_fmadd_pd(k, zd, _mm256_mul_pd(c, a0));
        s[0] = _mm256_fmadd_pd(p1, z, s[0]);
        s[1] = _mm256_fmadd_pd(pm, z, s[1]);
        s[2] = _mm256_fmadd_pd(pm, zd, s[2]);
        s[3] = _mm256_fmadd_pd(pm, a0, s[3]);
        s[4] = _mm256_fmadd_pd(pe, z, s[4]);
        s[5] = _mm256_fmadd_pd(pe, zd, s[5]);
        s[6] = _mm256_fmadd_pd(pe, a0, s[6]);
        s[7] = _mm256_fmadd_pd(pe, b0, s[7]);
        if SHAPES {
            s[8] = _mm256_fmadd_pd(pm, p1, s[8]);
            s[9] = _mm256_fmadd_pd(pe, _mm256_mul_pd(c, p1), s[9]);
            s[10] = _mm256_fmadd_pd(pe, pm, s[10]);
        }
    }

    /// # Safety
    /// The processor must have AVX2.
    #[inline(always)]
    unsafe fn finish(&self) -> Reduction {
        let s = &self.0;
        let mut r = Reduction::default();
        (r.s1[0], r.m_z[0]) = hsum2(s[0], s[1]);
        (r.m_zd[0], r.m_a[0]) = hsum2(s[2], s[3]);
        (r.e_z[0], r.e_zd[0]) = hsum2(s[4], s[5]);
        (r.e_a[0], r.e_b[0]) = hsum2(s[6], s[7]);
        (r.m_1[0][0], r.e_c1[0][0]) = hsum2(s[8], s[9]);
        (r.e_m[0][0], _) = hsum2(s[10], s[10]);
        r
    }

    /// [`Sums::finish`] with the products of shapes alone given.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[inline(always)]
    unsafe fn finish_with(&self, [m_1, e_c1, e_m]: [f64; 3]) -> Reduction {
        let s = &self.0;
        let mut r = Reduction::default();
        (r.s1[0], r.m_z[0]) = hsum2(s[0], s[1]);
        (r.m_zd[0], r.m_a[0]) = hsum2(s[2], s[3]);
        (r.e_z[0], r.e_zd[0]) = hsum2(s[4], s[5]);
        (r.e_a[0], r.e_b[0]) = hsum2(s[6], s[7]);
        (r.m_1[0][0], r.e_c1[0][0], r.e_m[0][0]) = (m_1, e_c1, e_m);
        r
    }
}

/// The stage forces of `NP` pantographs in registers: stage s,
/// pantograph p at `[s][p]`.
///
/// # Safety
/// The processor must have AVX.
#[inline(always)]
pub(super) unsafe fn forces<const NP: usize>(f: &[[f64; 2]; 4]) -> [[__m256d; NP]; 4] {
    // (No closures or array maps over intrinsics: those may be compiled
    // without AVX2.)
    let mut v = [[_mm256_setzero_pd(); NP]; 4];
    for s in 0..4 {
        for p in 0..NP {
            v[s][p] = _mm256_set1_pd(f[s][p]);
        }
    }
    v
}

/// One block's RK4 step in closed form (the new z and ż) from its
/// coefficients `co` and its z and ż, with the stage forces `fv` of `NP`
/// pantographs on their shapes at the step's start, middle and end
/// (`shapes[0..3][p]`): `super::closed_form`'s operations in its order.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn rk4_block<const NP: usize>(
    co: &Coefficients,
    common: &[__m256d; 2],
    fv: &[[__m256d; NP]; 4],
    shapes: [[__m256d; NP]; 3],
    [z, zd]: [&Block; 2],
) -> (__m256d, __m256d) {
    // (A loop, not an array map: see [`forces`].)
    let mut c = [_mm256_setzero_pd(); 11];
    for j in 0..11 {
        c[j] = ld(&co[j]);
    }
    rk4_values(&c, common, fv, shapes, [ld(z), ld(zd)])
}

/// [`rk4_block`] on values in registers (`c`: the coefficients in the
/// order of [`C`]): four modes of one run, or (the four-run step in
/// lanes) one mode of four runs.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn rk4_values<const NP: usize>(
    c: &[__m256d; 11],
    [w3z, w4zd]: &[__m256d; 2],
    fv: &[[__m256d; NP]; 4],
    shapes: [[__m256d; NP]; 3],
    [z, zd]: [__m256d; 2],
) -> (__m256d, __m256d) {
    let [v1, vm, ve] = shapes;
    let u1 = forcing(&fv[0], &v1);
    let u2 = forcing(&fv[1], &vm);
    let u3 = forcing(&fv[2], &vm);
    let u4 = forcing(&fv[3], &ve);
    let zn = _mm256_fmadd_pd(c[C::R11], z, c[C::QZ]);
    let zn = _mm256_fmadd_pd(c[C::R12], zd, zn);
    let zn = _mm256_fmadd_pd(c[C::W1Z], u1, zn);
    let zn = _mm256_fmadd_pd(c[C::W2Z], u2, zn);
    let zn = _mm256_fmadd_pd(*w3z, u3, zn);
    let zdn = _mm256_fmadd_pd(c[C::R21], z, c[C::QZD]);
    let zdn = _mm256_fmadd_pd(c[C::R22], zd, zdn);
    let zdn = _mm256_fmadd_pd(c[C::W1ZD], u1, zdn);
    let zdn = _mm256_fmadd_pd(c[C::W2ZD], u2, zdn);
    let zdn = _mm256_fmadd_pd(c[C::W3ZD], u3, zdn);
    let zdn = _mm256_fmadd_pd(*w4zd, u4, zdn);
    (zn, zdn)
}

/// A stage's forcing: each pantograph's force `f[p]` on its shape `v[p]`,
/// pantograph 0's product first (a function, not a closure: see
/// [`forces`]).
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
unsafe fn forcing<const NP: usize>(f: &[__m256d; NP], v: &[__m256d; NP]) -> __m256d {
    let mut u = _mm256_mul_pd(f[0], v[0]);
    for p in 1..NP {
        u = _mm256_fmadd_pd(f[p], v[p], u);
    }
    u
}

/// q − k z − c ż.
#[inline(always)]
pub(crate) unsafe fn free(q: __m256d, k: __m256d, c: __m256d, z: __m256d, zd: __m256d) -> __m256d {
    _mm256_fnmadd_pd(c, zd, _mm256_fnmadd_pd(k, z, q))
}

/// [`super::reduce`] for one pantograph.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn reduce(m: &Modal<1>, z: &[Block], zd: &[Block]) -> Reduction {
    let nb = m.k.len();
    let (z, zd, c, q) = (&z[..nb], &zd[..nb], &m.c[..nb], &m.q[..nb]);
    let (p1, pm, pe) = (&m.p1[0][..nb], &m.pm[0][..nb], &m.pe[0][..nb]);
    let mut s = Sums::new();
    for b in 0..nb {
        let (zb, zdb, kb, cb) = (ld(&z[b]), ld(&zd[b]), ld(&m.k[b]), ld(&c[b]));
        let a0 = free(ld(&q[b]), kb, cb, zb, zdb);
        s.add::<true>(zb, zdb, a0, kb, cb, ld(&p1[b]), ld(&pm[b]), ld(&pe[b]));
    }
    // SAFETY: this function runs with AVX2.
    unsafe { s.finish() }
}

/// [`super::update`] for one pantograph, the next step's dot products
/// into `out` (returns whether there were next shapes); `shapes`: the
/// next step's products of shapes alone, if the path has them (else
/// they are summed here, to the same bits); `ahead`: how many blocks
/// past each next shape the step after reads its own (0: not known, no
/// [`prefetch`]).
///
/// # Safety
/// The processor must have AVX2 and FMA. Inlined: a caller compiled
/// for them gets the intrinsics inline (elsewhere they are calls).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn update(
    m: &Modal<1>,
    next: super::NextShapes<1>,
    z: &mut [Block],
    zd: &mut [Block],
    h: f64,
    f: &[[f64; 2]; 4],
    shapes: Option<[f64; 3]>,
    ahead: usize,
    out: &mut Reduction,
) -> bool {
    let nb = m.k.len();
    let (z, zd, k, c, q) = (
        &mut z[..nb],
        &mut zd[..nb],
        &m.k[..nb],
        &m.c[..nb],
        &m.q[..nb],
    );
    let (p1, pm, pe) = (&m.p1[0][..nb], &m.pm[0][..nb], &m.pe[0][..nb]);
    let (nm, ne) = match next {
        Some((a, b)) => (&a[0][..nb], &b[0][..nb]),
        None => (pm, pe),
    };
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let fv = forces::<1>(f);
    let common = [_mm256_set1_pd(m.w3z), _mm256_set1_pd(m.w4zd)];
    for b in 0..nb {
        // SAFETY: b < nb of every slice.
        unsafe {
            let shapes = [[ld(&p1[b])], [ld(&pm[b])], [ld(&pe[b])]];
            let (zn, zdn) = rk4_block(&m.p[b], &common, &fv, shapes, [&z[b], &zd[b]]);
            _mm256_storeu_pd(z[b].as_mut_ptr(), zn);
            _mm256_storeu_pd(zd[b].as_mut_ptr(), zdn);
        }
    }
    if next.is_none() {
        return false;
    }
    // The next step's sums in a second pass over the new state (still
    // in the L1 cache): apart, each loop's values fit the sixteen
    // vector registers, where together they spilled eight sums to the
    // stack in every block. The same operations in the same order.
    let state = [&z[..], &zd[..], k, c, q, pe, nm, ne];
    // Written in place: a caller's wide copy of a returned value would
    // wait for its narrow stores to reach the cache.
    // SAFETY (both): this function runs with AVX2 and FMA.
    *out = match shapes {
        // (The test of `ahead` outside the loops: inside, it cost a step at
        // M = 20 3 %.)
        Some(given) if ahead == 0 => unsafe {
            next_sums::<false, false>(state, 0).finish_with(given)
        },
        Some(given) => unsafe { next_sums::<false, true>(state, ahead).finish_with(given) },
        None if ahead == 0 => unsafe { next_sums::<true, false>(state, 0).finish() },
        None => unsafe { next_sums::<true, true>(state, ahead).finish() },
    };
    true
}

/// The next step's sums over the new state: `[z, ż, k, c, q, φ1, φm,
/// φe]` (the next step's shapes), with the products of shapes alone
/// where `SHAPES`; the step after's φm and φe, `ahead` blocks on, are
/// prefetched where `PREFETCH`.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
unsafe fn next_sums<const SHAPES: bool, const PREFETCH: bool>(
    [z, zd, k, c, q, p1, pm, pe]: [&[Block]; 8],
    ahead: usize,
) -> Sums {
    let nb = z.len();
    let (zd, k, c, q, p1, pm, pe) = (
        &zd[..nb],
        &k[..nb],
        &c[..nb],
        &q[..nb],
        &p1[..nb],
        &pm[..nb],
        &pe[..nb],
    );
    let mut s = Sums::new();
    for b in 0..nb {
        // One prefetch per cache line (two blocks) of each shape.
        if PREFETCH && b % 2 == 0 {
            prefetch(&pm[b], ahead);
            prefetch(&pe[b], ahead);
        }
        let (zn, zdn, kb, cb) = (ld(&z[b]), ld(&zd[b]), ld(&k[b]), ld(&c[b]));
        let a0 = free(ld(&q[b]), kb, cb, zn, zdn);
        s.add::<SHAPES>(zn, zdn, a0, kb, cb, ld(&p1[b]), ld(&pm[b]), ld(&pe[b]));
    }
    s
}

/// One pantograph's first eight sums of [`next_sums`] (those with the
/// state; for two pantographs: `super::pair`), lane-wise.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn eight_sums<const PREFETCH: bool>(
    state: [&[Block]; 8],
    ahead: usize,
) -> [__m256d; 8] {
    let s = next_sums::<false, PREFETCH>(state, ahead).0;
    [s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]]
}

/// (v0 + v1) + (v2 + v3), as the generic code adds a sum's lanes.
///
/// # Safety
/// The processor must have AVX.
#[inline(always)]
pub(super) unsafe fn lanes(v: __m256d) -> f64 {
    // [v0 + v1, v0 + v1, v2 + v3, v2 + v3]
    let h = _mm256_hadd_pd(v, v);
    _mm_cvtsd_f64(_mm_add_sd(
        _mm256_castpd256_pd128(h),
        _mm256_extractf128_pd::<1>(h),
    ))
}

/// The three products of one pantograph's shapes alone for a step whose
/// shapes are `p1`, `pm`, `pe` at its start, middle and end (`c`: the
/// modes' 2ζω): φm·φ1, φe·(c φ1), φe·φm, summed as [`Sums::add`] sums
/// them, so the same bits. The path computes them once per run
/// ([`crate::path::PathShapes`]); the twin for two pantographs is
/// `super::pair::shape_products`.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn shape_products(
    c: &[Block],
    p1: &[Block],
    pm: &[Block],
    pe: &[Block],
) -> [f64; 3] {
    let nb = c.len();
    let (p1, pm, pe) = (&p1[..nb], &pm[..nb], &pe[..nb]);
    let mut s = [_mm256_setzero_pd(); 3];
    for b in 0..nb {
        let (v1, vm, ve) = (ld(&p1[b]), ld(&pm[b]), ld(&pe[b]));
        let cp1 = _mm256_mul_pd(ld(&c[b]), v1);
        s[0] = _mm256_fmadd_pd(vm, v1, s[0]);
        s[1] = _mm256_fmadd_pd(ve, cp1, s[1]);
        s[2] = _mm256_fmadd_pd(ve, vm, s[2]);
    }
    [lanes(s[0]), lanes(s[1]), lanes(s[2])]
}
