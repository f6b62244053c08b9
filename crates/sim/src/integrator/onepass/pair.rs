//! The one-pass update for two pantographs with fused multiply–adds as
//! AVX2 intrinsics (the second-pantograph studies): the update of the modes
//! in one loop, then the next step's twenty-eight dot products in loops of
//! at most eight sums each, which fit the sixteen vector registers (the
//! compiler's own form of the generic [`super::update`] holds them all in
//! one loop and spills most of them at every block). The same operations
//! in the same order for each value as the generic code with
//! [`crate::arith::Fused`], so the same bits (the test
//! `lean_and_general_steps_agree_to_the_bit` runs two-pantograph systems
//! through this and through the general step).

use std::arch::x86_64::*;

use super::avx2::{eight_sums, forces, lanes, ld, rk4_block};
use super::{Modal, NextShapes, Reduction};
use crate::catenary::basis::Block;

/// [`super::update`] for two pantographs: the update of (z, ż) by `h`
/// with the stage forces `f`, and, with the next step's shapes, its dot
/// products into `out` (returns whether there were next shapes); `shapes`:
/// the next step's [`shape_products`], if the path has them; `ahead`: how
/// many blocks past each next shape the step after reads its own (0: not
/// known, no prefetch), as for [`super::avx2::update`].
///
/// # Safety
/// The processor must have AVX2 and FMA. Inlined: a caller compiled for
/// them gets the intrinsics inline.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(in crate::integrator) unsafe fn update(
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
    let nb = m.k.len();
    let (z, zd, k, c, q) = (
        &mut z[..nb],
        &mut zd[..nb],
        &m.k[..nb],
        &m.c[..nb],
        &m.q[..nb],
    );
    let p1 = [&m.p1[0][..nb], &m.p1[1][..nb]];
    let pm = [&m.pm[0][..nb], &m.pm[1][..nb]];
    let pe = [&m.pe[0][..nb], &m.pe[1][..nb]];
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let fv = forces::<2>(f);
    let common = [_mm256_set1_pd(m.w3z), _mm256_set1_pd(m.w4zd)];
    for b in 0..nb {
        // SAFETY: b < nb of every slice.
        unsafe {
            let shapes = [
                [ld(&p1[0][b]), ld(&p1[1][b])],
                [ld(&pm[0][b]), ld(&pm[1][b])],
                [ld(&pe[0][b]), ld(&pe[1][b])],
            ];
            let (zn, zdn) = rk4_block(&m.p[b], &common, &fv, shapes, [&z[b], &zd[b]]);
            _mm256_storeu_pd(z[b].as_mut_ptr(), zn);
            _mm256_storeu_pd(zd[b].as_mut_ptr(), zdn);
        }
    }
    let Some((nm, ne)) = next else {
        return false;
    };
    // The next step's shapes: its start is this step's end.
    let (n1, nm, ne) = (
        pe,
        [&nm[0][..nb], &nm[1][..nb]],
        [&ne[0][..nb], &ne[1][..nb]],
    );
    // Each pantograph's eight sums with the new state (the test of
    // `ahead` outside the loops, as in `super::avx2::update`).
    for p in 0..2 {
        let state = [&z[..], &zd[..], k, c, q, n1[p], nm[p], ne[p]];
        let s = if ahead == 0 {
            eight_sums::<false>(state, 0)
        } else {
            eight_sums::<true>(state, ahead)
        };
        out.s1[p] = lanes(s[0]);
        out.m_z[p] = lanes(s[1]);
        out.m_zd[p] = lanes(s[2]);
        out.m_a[p] = lanes(s[3]);
        out.e_z[p] = lanes(s[4]);
        out.e_zd[p] = lanes(s[5]);
        out.e_a[p] = lanes(s[6]);
        out.e_b[p] = lanes(s[7]);
    }
    let given = match shapes {
        Some(g) => *g,
        None => shape_products(c, n1, nm, ne),
    };
    for p in 0..2 {
        for q in 0..2 {
            out.m_1[p][q] = given[2 * p + q];
            out.e_c1[p][q] = given[4 + 2 * p + q];
            out.e_m[p][q] = given[8 + 2 * p + q];
        }
    }
    true
}

/// The twelve products of two pantographs' shapes alone for a step whose
/// shapes are `n1`, `nm`, `ne` at its start, middle and end (`c`: the
/// modes' 2ζω): φm_p·φ1_q, then φe_p·(c φ1_q), then φe_p·φm_q, each at
/// `2p + q` of its four. The path computes them once per run
/// ([`crate::path::PathShapes`]), this pass where it has not.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn shape_products(
    c: &[Block],
    n1: [&[Block]; 2],
    nm: [&[Block]; 2],
    ne: [&[Block]; 2],
) -> [f64; 12] {
    let nb = c.len();
    let (n1, nm, ne) = (
        [&n1[0][..nb], &n1[1][..nb]],
        [&nm[0][..nb], &nm[1][..nb]],
        [&ne[0][..nb], &ne[1][..nb]],
    );
    let zero = _mm256_setzero_pd();
    // φm_p·φ1_q and φe_p·φm_q in one loop, φe_p·(c φ1_q) in another (each
    // fits the registers).
    let (mut m1, mut em) = ([[zero; 2]; 2], [[zero; 2]; 2]);
    for b in 0..nb {
        let v1 = [ld(&n1[0][b]), ld(&n1[1][b])];
        let vm = [ld(&nm[0][b]), ld(&nm[1][b])];
        let ve = [ld(&ne[0][b]), ld(&ne[1][b])];
        for p in 0..2 {
            for q in 0..2 {
                m1[p][q] = _mm256_fmadd_pd(vm[p], v1[q], m1[p][q]);
                em[p][q] = _mm256_fmadd_pd(ve[p], vm[q], em[p][q]);
            }
        }
    }
    let mut ec1 = [[zero; 2]; 2];
    for b in 0..nb {
        let cb = ld(&c[b]);
        let cp1 = [
            _mm256_mul_pd(cb, ld(&n1[0][b])),
            _mm256_mul_pd(cb, ld(&n1[1][b])),
        ];
        let ve = [ld(&ne[0][b]), ld(&ne[1][b])];
        for p in 0..2 {
            for q in 0..2 {
                ec1[p][q] = _mm256_fmadd_pd(ve[p], cp1[q], ec1[p][q]);
            }
        }
    }
    let mut r = [0.0; 12];
    for p in 0..2 {
        for q in 0..2 {
            r[2 * p + q] = lanes(m1[p][q]);
            r[4 + 2 * p + q] = lanes(ec1[p][q]);
            r[8 + 2 * p + q] = lanes(em[p][q]);
        }
    }
    r
}
