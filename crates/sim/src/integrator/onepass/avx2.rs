//! The one-pass step for one pantograph with fused multiply–adds, written
//! as AVX2 intrinsics: the compiler's own vectorisation of the generic
//! [`crate::integrator::onepass::reduce`] and
//! [`crate::integrator::onepass::update`] splits the blocks and spills its
//! sums.
//! The same operations in the same order as the generic code with
//! [`crate::arith::Fused`], so the same bits.

use std::arch::x86_64::*;

use super::{Modal, Products, Reduction};
use crate::catenary::basis::{Block, LANES};
use crate::integrator::propagator::{Coefficients, ForceScales, WireCoefficients, C, F, W};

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
pub(super) unsafe fn prefetch(b: &Block, ahead: usize) {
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

/// One pantograph's sums of [`Reduction`], lane-wise (the four-run step
/// in lanes sums each run's with them too): φ1·z, φm·d2, φm·d3, φe·d4
/// with the stages' displacements ([`displacements`]), then, where the pass
/// sums them itself, the five [`super::Products`] in their order.
pub(crate) struct Sums(pub(crate) [__m256d; 9]);

impl Sums {
    #[inline(always)]
    pub(crate) unsafe fn new() -> Self {
        Sums([_mm256_setzero_pd(); 9])
    }

    /// As `super::Sums::add`'s sums with the state, for one pantograph:
    /// the state `z` and its stages' displacements `d` on the shapes at
    /// the step's three points.
    #[inline(always)]
    pub(crate) unsafe fn add(
        &mut self,
        z: __m256d,
        d: &[__m256d; 3],
        p1: __m256d,
        pm: __m256d,
        pe: __m256d,
    ) {
        let s = &mut self.0;
        s[0] = _mm256_fmadd_pd(p1, z, s[0]);
        s[1] = _mm256_fmadd_pd(pm, d[0], s[1]);
        s[2] = _mm256_fmadd_pd(pm, d[1], s[2]);
        s[3] = _mm256_fmadd_pd(pe, d[2], s[3]);
    }

    /// As `super::Sums::add`'s products of shapes alone and with the sag
    /// terms `sag`, for one pantograph (`c`: the block's 2ζω); they are
    /// the path's where it has them (`crate::path::PathShapes::cross`).
    #[inline(always)]
    pub(crate) unsafe fn add_products(
        &mut self,
        c: __m256d,
        sag: &[__m256d; 2],
        p1: __m256d,
        pm: __m256d,
        pe: __m256d,
    ) {
        let s = &mut self.0;
        s[4] = _mm256_fmadd_pd(pm, p1, s[4]);
        s[5] = _mm256_fmadd_pd(pe, _mm256_mul_pd(c, p1), s[5]);
        s[6] = _mm256_fmadd_pd(pe, pm, s[6]);
        s[7] = _mm256_fmadd_pd(pm, sag[0], s[7]);
        s[8] = _mm256_fmadd_pd(pe, sag[1], s[8]);
    }

    /// # Safety
    /// The processor must have AVX2.
    #[inline(always)]
    unsafe fn finish(&self) -> Reduction {
        let s = &self.0;
        let (m_1, e_c1) = hsum2(s[4], s[5]);
        let (e_m, g3) = hsum2(s[6], s[7]);
        let (g4, _) = hsum2(s[8], s[8]);
        self.finish_with([m_1, e_c1, e_m, g3, g4])
    }

    /// [`Sums::finish`] with the products given.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[inline(always)]
    unsafe fn finish_with(&self, given: Products) -> Reduction {
        let s = &self.0;
        let (s1, w2) = hsum2(s[0], s[1]);
        let (w3, w4) = hsum2(s[2], s[3]);
        Reduction::one_from([s1, w2, w3, w4], given)
    }
}

/// A block's stages' displacements (`super::displacements`, the same
/// operations): stage 2's z + h/2 ż (`h2` = h/2 in every lane), stage 3's
/// and stage 4's from their coefficients `wc` ([`W`]).
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn displacements(
    z: __m256d,
    zd: __m256d,
    wc: &[__m256d; 4],
    h2: __m256d,
) -> [__m256d; 3] {
    [
        _mm256_fmadd_pd(h2, zd, z),
        _mm256_fmadd_pd(wc[W::S3ZD], zd, _mm256_mul_pd(wc[W::S3Z], z)),
        _mm256_fmadd_pd(wc[W::S4ZD], zd, _mm256_mul_pd(wc[W::S4Z], z)),
    ]
}

/// A block's [`WireCoefficients`] in registers.
///
/// # Safety
/// The processor must have AVX.
#[inline(always)]
pub(super) unsafe fn ld_wire(wc: &WireCoefficients) -> [__m256d; 4] {
    // (A loop, not an array map: see [`forces`].)
    let mut v = [_mm256_setzero_pd(); 4];
    for j in 0..4 {
        v[j] = ld(&wc[j]);
    }
    v
}

/// The stage forces `f` (N) of `NP` pantographs scaled
/// (`crate::integrator::propagator::ForceScales::scale`, the same
/// products) in registers: `[s][p]`, each force broadcast from memory and
/// multiplied in the register.
///
/// # Safety
/// The processor must have AVX.
#[inline(always)]
pub(crate) unsafe fn forces<const NP: usize>(
    scales: &ForceScales,
    f: &[[f64; 2]; 4],
) -> [[__m256d; NP]; 5] {
    // (No closures or array maps over intrinsics: those may be compiled
    // without AVX2.)
    let k = scales.factors();
    let mut v = [[_mm256_setzero_pd(); NP]; 5];
    for (s, stage) in F::STAGE.into_iter().enumerate() {
        for p in 0..NP {
            v[s][p] = _mm256_mul_pd(_mm256_set1_pd(k[s]), _mm256_broadcast_sd(&f[stage][p]));
        }
    }
    v
}

/// One block's RK4 step in closed form (the new z and ż) from its
/// coefficients `co` and wire coefficients `wc` and its z and ż, with the
/// scaled stage forces `fv` of `NP` pantographs on their shapes at the
/// step's start, middle and end (`shapes[0..3][p]`):
/// `super::closed_form`'s operations in its order.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn rk4_block<const NP: usize>(
    co: &Coefficients,
    wc: &WireCoefficients,
    fv: &[[__m256d; NP]; 5],
    shapes: [[__m256d; NP]; 3],
    [z, zd]: [&Block; 2],
) -> (__m256d, __m256d) {
    // (A loop, not an array map: see [`forces`].)
    let mut c = [_mm256_setzero_pd(); 8];
    for j in 0..8 {
        c[j] = ld(&co[j]);
    }
    let wire = [ld(&wc[W::S3ZD]), ld(&wc[W::S4ZD])];
    rk4_values(&c, wire, fv, shapes, [ld(z), ld(zd)])
}

/// [`rk4_block`] on values in registers (`c`: the coefficients in the
/// order of [`C`]; `s3zd`, `s4zd`: the wire coefficients S3ZD and S4ZD):
/// four modes of one run, or (the four-run step in lanes) one mode of four
/// runs.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn rk4_values<const NP: usize>(
    c: &[__m256d; 8],
    [s3zd, s4zd]: [__m256d; 2],
    fv: &[[__m256d; NP]; 5],
    [v1, vm, ve]: [[__m256d; NP]; 3],
    [z, zd]: [__m256d; 2],
) -> (__m256d, __m256d) {
    let mut u1 = _mm256_mul_pd(fv[F::F1][0], v1[0]);
    for p in 1..NP {
        u1 = _mm256_fmadd_pd(fv[F::F1][p], v1[p], u1);
    }
    let mut zn = _mm256_fmadd_pd(c[C::R11], z, c[C::QZ]);
    zn = _mm256_fmadd_pd(c[C::R12], zd, zn);
    zn = _mm256_fmadd_pd(s4zd, u1, zn);
    for p in 0..NP {
        let weight = _mm256_fmadd_pd(s3zd, fv[F::F2][p], fv[F::F3Z][p]);
        zn = _mm256_fmadd_pd(weight, vm[p], zn);
    }
    let mut zdn = _mm256_fmadd_pd(c[C::R21], z, c[C::QZD]);
    zdn = _mm256_fmadd_pd(c[C::R22], zd, zdn);
    zdn = _mm256_fmadd_pd(c[C::T4ZD], u1, zdn);
    for p in 0..NP {
        let weight = _mm256_fmadd_pd(
            c[C::T3ZD],
            fv[F::F2][p],
            _mm256_mul_pd(s3zd, fv[F::F3ZD][p]),
        );
        zdn = _mm256_fmadd_pd(weight, vm[p], zdn);
    }
    for p in 0..NP {
        zdn = _mm256_fmadd_pd(fv[F::F4][p], ve[p], zdn);
    }
    (zn, zdn)
}

/// [`super::reduce`] for one pantograph.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn reduce(m: &Modal<1>, z: &[Block], zd: &[Block]) -> Reduction {
    let nb = m.nb();
    let (z, zd, c, wc, sag) = (&z[..nb], &zd[..nb], &m.c[..nb], &m.wc[..nb], &m.sag[..nb]);
    let (p1, pm, pe) = (&m.p1[0][..nb], &m.pm[0][..nb], &m.pe[0][..nb]);
    let h2 = _mm256_set1_pd(0.5 * m.h);
    let mut s = Sums::new();
    for b in 0..nb {
        let zb = ld(&z[b]);
        let d = displacements(zb, ld(&zd[b]), &ld_wire(&wc[b]), h2);
        let (v1, vm, ve) = (ld(&p1[b]), ld(&pm[b]), ld(&pe[b]));
        s.add(zb, &d, v1, vm, ve);
        s.add_products(ld(&c[b]), &[ld(&sag[b][0]), ld(&sag[b][1])], v1, vm, ve);
    }
    // SAFETY: this function runs with AVX2.
    unsafe { s.finish() }
}

/// [`super::update`] for one pantograph, in one pass over the modes
/// ([`pass`]), the next step's dot products into `out` (returns whether
/// there were next shapes); `shapes_given`: the next step's products of shapes alone and with the sag terms, if the
/// path has them (else they are summed here, to the same bits); `ahead`:
/// how many blocks past each next shape the step after reads its own (0:
/// not known, no [`prefetch`]).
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
    shapes_given: Option<Products>,
    ahead: usize,
    out: &mut Reduction,
) -> bool {
    let nb = m.nb();
    let (z, zd) = (&mut z[..nb], &mut zd[..nb]);
    let (p1, pm, pe) = (&m.p1[0][..nb], &m.pm[0][..nb], &m.pe[0][..nb]);
    let (nm, ne) = match next {
        Some((a, b)) => (&a[0][..nb], &b[0][..nb]),
        None => (pm, pe),
    };
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let fv = forces::<1>(&m.scales, f);
    let shapes = [p1, pm, pe, nm, ne];
    let Some(_) = next else {
        // SAFETY: this function runs with AVX2 and FMA.
        unsafe { pass::<false, false>(m, z, zd, &fv, shapes, 0) };
        return false;
    };
    // (The test of `ahead` outside the loop: inside, it cost a step at
    // M = 20 3 %.)
    // SAFETY (all): this function runs with AVX2 and FMA.
    let s = if ahead == 0 {
        unsafe { pass::<true, false>(m, z, zd, &fv, shapes, 0) }
    } else {
        unsafe { pass::<true, true>(m, z, zd, &fv, shapes, ahead) }
    };
    // Written in place: a caller's wide copy of a returned value would
    // wait for its narrow stores to reach the cache.
    *out = match shapes_given {
        Some(given) => unsafe { s.finish_with(given) },
        None => unsafe { s.finish_with(shape_products(&m.c[..nb], &m.sag[..nb], pe, nm, ne)) },
    };
    true
}

/// The one pass over the modes: each block's RK4 step from its (z, ż)
/// with the scaled stage forces `fv` on this step's shapes `[φ1, φm, φe,
/// ..]`, and where `NEXT` the next step's sums with the state
/// ([`Sums::add`]) on the next step's shapes `[.., .., φe, φm', φe']` (its
/// start is this step's end), from the values still in registers; the
/// step after's φm and φe, `ahead` blocks on, prefetched where
/// `PREFETCH`. The block's coefficients are read once for both (the
/// stage displacements' S3ZD and S4ZD are also weights of the step,
/// `crate::integrator::propagator`): from M = 200 the modes' tables and
/// the path no longer fit the first-level cache, and a second pass read
/// them again (measured, a 3-s baseline step, alternating, against two
/// passes with the revision-5 closed form: 2.61 against 3.19 ms at
/// M = 400, 1.05 against 1.11 ms at M = 200, the same at M = 100; 0.30
/// against 0.28 ms at M = 20, where the step is the pantographs' chain).
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
unsafe fn pass<const NEXT: bool, const PREFETCH: bool>(
    m: &Modal<1>,
    z: &mut [Block],
    zd: &mut [Block],
    fv: &[[__m256d; 1]; 5],
    [p1, pm, pe, nm, ne]: [&[Block]; 5],
    ahead: usize,
) -> Sums {
    let nb = m.nb();
    let (z, zd, co, wc) = (&mut z[..nb], &mut zd[..nb], &m.p[..nb], &m.wc[..nb]);
    let (p1, pm, pe, nm, ne) = (&p1[..nb], &pm[..nb], &pe[..nb], &nm[..nb], &ne[..nb]);
    let h2 = _mm256_set1_pd(0.5 * m.h);
    let mut s = Sums::new();
    for b in 0..nb {
        // SAFETY: b < nb of every slice; as this function's.
        unsafe {
            // One prefetch per cache line (two blocks) of each shape.
            if PREFETCH && b % 2 == 0 {
                prefetch(&nm[b], ahead);
                prefetch(&ne[b], ahead);
            }
            let mut c = [_mm256_setzero_pd(); 8];
            for j in 0..8 {
                c[j] = ld(&co[b][j]);
            }
            let w = ld_wire(&wc[b]);
            let ve = ld(&pe[b]);
            let shapes = [[ld(&p1[b])], [ld(&pm[b])], [ve]];
            let state = [ld(&z[b]), ld(&zd[b])];
            let (zn, zdn) = rk4_values(&c, [w[W::S3ZD], w[W::S4ZD]], fv, shapes, state);
            _mm256_storeu_pd(z[b].as_mut_ptr(), zn);
            _mm256_storeu_pd(zd[b].as_mut_ptr(), zdn);
            if NEXT {
                let d = displacements(zn, zdn, &w, h2);
                s.add(zn, &d, ve, ld(&nm[b]), ld(&ne[b]));
            }
        }
    }
    s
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

/// The products of one pantograph's shapes alone and with the sag terms
/// (`super::Products`) for a step whose shapes are `p1`, `pm`, `pe` at its
/// start, middle and end (`c`: the modes' 2ζω; `sag`: their sag terms),
/// summed as [`Sums::add_products`] sums them, so the same bits. The path
/// computes them once per run ([`crate::path::PathShapes`]); the twin for
/// two pantographs is `super::pair::shape_products`.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn shape_products(
    c: &[Block],
    sag: &[[Block; 2]],
    p1: &[Block],
    pm: &[Block],
    pe: &[Block],
) -> Products {
    let nb = c.len();
    let (sag, p1, pm, pe) = (&sag[..nb], &p1[..nb], &pm[..nb], &pe[..nb]);
    let mut s = Sums::new();
    for b in 0..nb {
        let (v1, vm, ve) = (ld(&p1[b]), ld(&pm[b]), ld(&pe[b]));
        s.add_products(ld(&c[b]), &[ld(&sag[b][0]), ld(&sag[b][1])], v1, vm, ve);
    }
    let s = &s.0;
    [
        lanes(s[4]),
        lanes(s[5]),
        lanes(s[6]),
        lanes(s[7]),
        lanes(s[8]),
    ]
}
