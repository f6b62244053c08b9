//! The one-pass update for two pantographs with fused multiply–adds as
//! AVX2 intrinsics (the second-pantograph studies): the update of the modes
//! in one loop, then the next step's eight dot products with the state in
//! one loop and, where the path has not given them, the sixteen products
//! of shapes in two, each of which fits the sixteen vector registers (the
//! compiler's own form of the generic [`super::update`] holds them all in
//! one loop and spills most of them at every block). The same operations
//! in the same order for each value as the generic code with
//! [`crate::arith::Fused`], so the same bits (the test
//! `lean_and_general_steps_agree_to_the_bit` runs two-pantograph systems
//! through this and through the general step).

use std::arch::x86_64::*;

use super::avx2::{displacements, forces, lanes, ld, ld_wire, prefetch, rk4_block, Sums};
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
    shapes: Option<&[f64; 16]>,
    ahead: usize,
    out: &mut Reduction,
) -> bool {
    let nb = m.nb();
    let (z, zd) = (&mut z[..nb], &mut zd[..nb]);
    let p1 = [&m.p1[0][..nb], &m.p1[1][..nb]];
    let pm = [&m.pm[0][..nb], &m.pm[1][..nb]];
    let pe = [&m.pe[0][..nb], &m.pe[1][..nb]];
    debug_assert_eq!(h, m.h, "the one pass's coefficients are for another step");
    let fv = forces::<2>(&m.scales, f);
    let wc = &m.wc[..nb];
    for b in 0..nb {
        // SAFETY: b < nb of every slice.
        unsafe {
            let shapes = [
                [ld(&p1[0][b]), ld(&p1[1][b])],
                [ld(&pm[0][b]), ld(&pm[1][b])],
                [ld(&pe[0][b]), ld(&pe[1][b])],
            ];
            let (zn, zdn) = rk4_block(&m.p[b], &wc[b], &fv, shapes, [&z[b], &zd[b]]);
            _mm256_storeu_pd(z[b].as_mut_ptr(), zn);
            _mm256_storeu_pd(zd[b].as_mut_ptr(), zdn);
        }
    }
    let Some((nm, ne)) = next else {
        return false;
    };
    // The next step's shapes: its start is this step's end.
    let next = [
        pe,
        [&nm[0][..nb], &nm[1][..nb]],
        [&ne[0][..nb], &ne[1][..nb]],
    ];
    // Both pantographs' four sums with the new state in one loop (the
    // stages' displacements are the modes', the same for both; the test
    // of `ahead` outside the loop, as in `super::avx2::update`).
    let s = if ahead == 0 {
        two_sums::<false>(z, zd, m, next, 0)
    } else {
        two_sums::<true>(z, zd, m, next, ahead)
    };
    for p in 0..2 {
        out.s1[p] = lanes(s[p][0]);
        out.w2[p] = lanes(s[p][1]);
        out.w3[p] = lanes(s[p][2]);
        out.w4[p] = lanes(s[p][3]);
    }
    let given = match shapes {
        Some(g) => *g,
        None => shape_products(m.c, m.sag, next[0], next[1], next[2]),
    };
    for p in 0..2 {
        for q in 0..2 {
            out.m_1[p][q] = given[2 * p + q];
            out.e_c1[p][q] = given[4 + 2 * p + q];
            out.e_m[p][q] = given[8 + 2 * p + q];
        }
        out.g3[p] = given[12 + p];
        out.g4[p] = given[14 + p];
    }
    true
}

/// Each pantograph's four sums with the new state (`avx2::Sums::add`) on
/// its shapes at the next step's start, middle and end, `[point][p]`; the
/// step after's φm and φe, `ahead` blocks on, prefetched where `PREFETCH`.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
unsafe fn two_sums<const PREFETCH: bool>(
    z: &[Block],
    zd: &[Block],
    m: &Modal<2>,
    [n1, nm, ne]: [[&[Block]; 2]; 3],
    ahead: usize,
) -> [[__m256d; 4]; 2] {
    let nb = z.len();
    let (zd, wc) = (&zd[..nb], &m.wc[..nb]);
    let (n1, nm, ne) = (
        [&n1[0][..nb], &n1[1][..nb]],
        [&nm[0][..nb], &nm[1][..nb]],
        [&ne[0][..nb], &ne[1][..nb]],
    );
    let h2 = _mm256_set1_pd(0.5 * m.h);
    let mut s = [Sums::new(), Sums::new()];
    for b in 0..nb {
        let zn = ld(&z[b]);
        let d = displacements(zn, ld(&zd[b]), &ld_wire(&wc[b]), h2);
        for p in 0..2 {
            // One prefetch per cache line (two blocks) of each shape.
            if PREFETCH && b % 2 == 0 {
                prefetch(&nm[p][b], ahead);
                prefetch(&ne[p][b], ahead);
            }
            s[p].add(zn, &d, ld(&n1[p][b]), ld(&nm[p][b]), ld(&ne[p][b]));
        }
    }
    let [a, b] = s;
    [
        [a.0[0], a.0[1], a.0[2], a.0[3]],
        [b.0[0], b.0[1], b.0[2], b.0[3]],
    ]
}

/// The sixteen products of two pantographs' shapes alone and with the sag
/// terms for a step whose shapes are `n1`, `nm`, `ne` at its start, middle
/// and end (`c`: the modes' 2ζω; `sag`: their sag terms): φm_p·φ1_q, then
/// φe_p·(c φ1_q), then φe_p·φm_q, each at `2p + q` of its four, then φm_p·s3
/// and φe_p·s4 at `12 + p` and `14 + p`. The path computes them once per
/// run ([`crate::path::PathShapes`]), this pass where it has not.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn shape_products(
    c: &[Block],
    sag: &[[Block; 2]],
    n1: [&[Block]; 2],
    nm: [&[Block]; 2],
    ne: [&[Block]; 2],
) -> [f64; 16] {
    let nb = c.len();
    let sag = &sag[..nb];
    let (n1, nm, ne) = (
        [&n1[0][..nb], &n1[1][..nb]],
        [&nm[0][..nb], &nm[1][..nb]],
        [&ne[0][..nb], &ne[1][..nb]],
    );
    let zero = _mm256_setzero_pd();
    // φm_p·φ1_q and φe_p·φm_q in one loop, φe_p·(c φ1_q) and the sag
    // terms' in another (each fits the registers).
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
    let (mut ec1, mut g3, mut g4) = ([[zero; 2]; 2], [zero; 2], [zero; 2]);
    for b in 0..nb {
        let cb = ld(&c[b]);
        let cp1 = [
            _mm256_mul_pd(cb, ld(&n1[0][b])),
            _mm256_mul_pd(cb, ld(&n1[1][b])),
        ];
        let ve = [ld(&ne[0][b]), ld(&ne[1][b])];
        let (s3, s4) = (ld(&sag[b][0]), ld(&sag[b][1]));
        for p in 0..2 {
            for q in 0..2 {
                ec1[p][q] = _mm256_fmadd_pd(ve[p], cp1[q], ec1[p][q]);
            }
            g3[p] = _mm256_fmadd_pd(ld(&nm[p][b]), s3, g3[p]);
            g4[p] = _mm256_fmadd_pd(ve[p], s4, g4[p]);
        }
    }
    let mut r = [0.0; 16];
    for p in 0..2 {
        for q in 0..2 {
            r[2 * p + q] = lanes(m1[p][q]);
            r[4 + 2 * p + q] = lanes(ec1[p][q]);
            r[8 + 2 * p + q] = lanes(em[p][q]);
        }
        r[12 + p] = lanes(g3[p]);
        r[14 + p] = lanes(g4[p]);
    }
    r
}
