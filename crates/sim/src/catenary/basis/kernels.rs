//! The kernels of [`super::ContactBasis::eval_group`]: the sines of a
//! group of points by their rotation recurrence, and one block column of
//! coefficients summed at a group's points. Each has a portable form,
//! generic over [`MulAdd`], and an AVX2 form for [`crate::arith::Fused`]
//! with the same operations in the same order (so the same bits: the test
//! `avx2_kernels_keep_the_bits`). A new kernel keeps that pairing.

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use super::{Block, GROUP, LANES, RESEED};
use crate::arith::MulAdd;

/// The sines sin((m + 1)θ_p), m < `sines.len() / GROUP`, of a group's
/// points (θ_p = `theta[p]`, sin and cos of θ_p in `s1`, `c1`; a
/// group's padding with θ = 0) by the rotation recurrence, re-seeded
/// every [`RESEED`] terms: term m's at `sines[m·GROUP + p]`.
#[inline(always)]
pub(super) fn sines_plain<F: MulAdd>(
    theta: &[f64; GROUP],
    s1: &[f64; GROUP],
    c1: &[f64; GROUP],
    sines: &mut [f64],
) {
    let mt = sines.len() / GROUP;
    let (mut s, mut c) = ([0.0; GROUP], [0.0; GROUP]);
    for m in 0..mt {
        if m == 0 {
            // Element by element (volatile: never merged into one wide
            // load): `sin_cos` stored these one at a time, and a wide
            // load of narrow stores waits for them to reach the cache.
            for p in 0..GROUP {
                // SAFETY: in bounds; reads of plain locals.
                unsafe {
                    s[p] = std::ptr::read_volatile(&s1[p]);
                    c[p] = std::ptr::read_volatile(&c1[p]);
                }
            }
        } else if m % RESEED == 0 {
            // (The padding's θ = 0 gives it sin 0 = 0 and cos 0 = 1 again.)
            for p in 0..GROUP {
                (s[p], c[p]) = sin_cos::<F>((m + 1) as f64 * theta[p]);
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
}

/// Points `4h..4h + 4` of `v` in a register, from the scalars (not a wide
/// load of values just stored one by one, which would wait for them to
/// reach the cache).
///
/// # Safety
/// The processor must have AVX.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn quad<const N: usize>(v: &[f64; N], h: usize) -> std::arch::x86_64::__m256d {
    std::arch::x86_64::_mm256_set_pd(v[4 * h + 3], v[4 * h + 2], v[4 * h + 1], v[4 * h])
}

/// [`sines_plain`] with the points' values in AVX2 registers (they went
/// through memory at every term), for `N` points: a group ([`GROUP`]) or
/// two side by side (twice the independent chains, so that the
/// recurrence's latency — a multiplication then an addition per term —
/// is hidden; term m's values at `sines[m·N + p]`). The same
/// multiplications, additions and re-seeds in the same order, so the same
/// bits. (No closures or array maps over intrinsics here: those may be
/// compiled without AVX2.)
///
/// # Safety
/// The processor must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) unsafe fn sines_avx2<const N: usize>(
    theta: &[f64; N],
    s1: &[f64; N],
    c1: &[f64; N],
    sines: &mut [f64],
) {
    use std::arch::x86_64::*;
    const { assert!(N == GROUP || N == 2 * GROUP) };
    const _: () = assert!(GROUP == 2 * LANES);
    let regs = N / LANES;
    let mt = sines.len() / N;
    let (mut sv, mut cv) = ([_mm256_setzero_pd(); 4], [_mm256_setzero_pd(); 4]);
    for h in 0..regs {
        (sv[h], cv[h]) = (quad(s1, h), quad(c1, h));
    }
    let (mut s, mut c) = (sv, cv);
    let out = sines.as_mut_ptr();
    for m in 0..mt {
        if m > 0 && m % RESEED == 0 {
            let (mut rs, mut rc) = ([0.0; N], [0.0; N]);
            for p in 0..N {
                (rs[p], rc[p]) = sin_cos::<crate::arith::Fused>((m + 1) as f64 * theta[p]);
            }
            for h in 0..regs {
                (s[h], c[h]) = (quad(&rs, h), quad(&rc, h));
            }
        } else if m > 0 {
            for h in 0..regs {
                let next = _mm256_add_pd(_mm256_mul_pd(s[h], cv[h]), _mm256_mul_pd(c[h], sv[h]));
                c[h] = _mm256_sub_pd(_mm256_mul_pd(c[h], cv[h]), _mm256_mul_pd(s[h], sv[h]));
                s[h] = next;
            }
        }
        assert!(sines.len() >= (m + 1) * N);
        for h in 0..regs {
            // SAFETY: in bounds (checked above).
            unsafe { _mm256_storeu_pd(out.add(m * N + LANES * h), s[h]) };
        }
    }
}

/// One block column of coefficients at [`GROUP`] points, into `out`:
/// `out[p] = Σ_t col[t]·sines[row(t) + p]`, t ascending (`row`
/// increasing: term t's sines, `t·stride·GROUP` for the whole sums, a
/// support's term's for [`super::SupportLayout`]); the AVX2 kernel where
/// `F` is fused. A column of no terms (a messenger mode's where the wires
/// are not coupled) sums to zeros.
#[inline(always)]
pub(super) fn group_sums<F: MulAdd>(
    col: &[Block],
    row: impl Fn(usize) -> usize,
    sines: &[f64],
    out: &mut [Block; GROUP],
) {
    *out = [[0.0; LANES]; GROUP];
    #[cfg(target_arch = "x86_64")]
    if F::FUSED && !col.is_empty() {
        // SAFETY: `Fused` runs only where the processor has AVX2 and FMA
        // (crate::arith).
        unsafe { column_avx2_by(col, row, sines, out, 1, GROUP) };
        return;
    }
    column::<F>(col, row, sines, out);
}

/// [`group_sums`]' portable kernel, term t's sines at `sines[row(t)..]`.
#[inline(always)]
fn column<F: MulAdd>(
    col: &[Block],
    row: impl Fn(usize) -> usize,
    sines: &[f64],
    acc: &mut [Block; GROUP],
) {
    for (t, c) in col.iter().enumerate() {
        let r = row(t);
        let s: &[f64; GROUP] = sines[r..r + GROUP].try_into().unwrap();
        for p in 0..GROUP {
            acc[p] = F::scale_add(s[p], *c, acc[p]);
        }
    }
}

/// [`column()`] with fused multiply–adds written as AVX2 intrinsics (the
/// compiler's own vectorisation of the loop shuffles lanes): the same
/// products added in the same order, so the same bits. Point p's sums go
/// to `out[p · step]`, for the first `np` points.
///
/// The sums are held four points to a register, one register pair per
/// mode of the block: per term two loads of the group's sines
/// (contiguous) and four broadcasts of the block's coefficients for eight
/// multiply–adds, against nine loads with a register per point (measured
/// on an AMD EPYC, alternating: a path's evaluation 2–4 % faster at M = 100
/// and 400, the same at M = 20, where the points' `sin_cos` is a quarter of
/// it). The product of a sine and a coefficient is the same either way
/// round, so each sum's value is; the registers are transposed into the
/// points' blocks at the end.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn column_avx2(
    col: &[Block],
    sines: &[f64],
    stride: usize,
    out: &mut [Block],
    step: usize,
    np: usize,
) {
    // SAFETY: the same target features.
    unsafe { column_avx2_by(col, |t| t * stride * GROUP, sines, out, step, np) }
}

/// [`column_avx2`] with term t's sines at `sines[row(t)..]` (`row`
/// increasing), as [`column()`] takes them.
///
/// # Safety
/// The processor must have AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
pub(super) unsafe fn column_avx2_by(
    col: &[Block],
    row: impl Fn(usize) -> usize,
    sines: &[f64],
    out: &mut [Block],
    step: usize,
    np: usize,
) {
    use std::arch::x86_64::*;
    const _: () = assert!(GROUP == 2 * LANES);
    let np = np.min(GROUP);
    if col.is_empty() || np == 0 {
        return;
    }
    // (The last term's row is the largest.)
    assert!(sines.len() >= row(col.len() - 1) + GROUP);
    assert!(out.len() > (np - 1) * step);
    // a[l][h]: mode l's sums at points 4h..4h + 4.
    let mut a = [[_mm256_setzero_pd(); 2]; LANES];
    let s = sines.as_ptr();
    for (t, c) in col.iter().enumerate() {
        let r = row(t);
        // SAFETY: in bounds (checked above); unaligned loads.
        let (lo, hi) = unsafe { (_mm256_loadu_pd(s.add(r)), _mm256_loadu_pd(s.add(r + LANES))) };
        for l in 0..LANES {
            let cl = _mm256_broadcast_sd(&c[l]);
            a[l][0] = _mm256_fmadd_pd(cl, lo, a[l][0]);
            a[l][1] = _mm256_fmadd_pd(cl, hi, a[l][1]);
        }
    }
    // Each half's 4 × 4 transposed: point 4h + q's block is lane q of
    // the four modes' registers.
    let mut blocks = [_mm256_setzero_pd(); GROUP];
    for h in 0..2 {
        let t0 = _mm256_unpacklo_pd(a[0][h], a[1][h]);
        let t1 = _mm256_unpackhi_pd(a[0][h], a[1][h]);
        let t2 = _mm256_unpacklo_pd(a[2][h], a[3][h]);
        let t3 = _mm256_unpackhi_pd(a[2][h], a[3][h]);
        blocks[LANES * h] = _mm256_permute2f128_pd::<0x20>(t0, t2);
        blocks[LANES * h + 1] = _mm256_permute2f128_pd::<0x20>(t1, t3);
        blocks[LANES * h + 2] = _mm256_permute2f128_pd::<0x31>(t0, t2);
        blocks[LANES * h + 3] = _mm256_permute2f128_pd::<0x31>(t1, t3);
    }
    let o = out.as_mut_ptr();
    // A whole group's stores unrolled (the sums stay in registers); a
    // last, partial group's one by one.
    // SAFETY (both): in bounds (checked above); a block is 4 f64.
    if np == GROUP {
        for p in 0..GROUP {
            unsafe { _mm256_storeu_pd(o.add(p * step).cast(), blocks[p]) };
        }
    } else {
        for p in 0..np {
            unsafe { _mm256_storeu_pd(o.add(p * step).cast(), blocks[p]) };
        }
    }
}

/// sin θ and cos θ for 0 ≤ θ ≤ 2²⁰ (a point's first sine term θ = πx/L
/// ∈ [0, π], and the re-seeds' (m + 1)θ), to within an ulp of the
/// library's `sin_cos` (and within 2⁻⁵³ absolute where the values are
/// near 0; the test `path_sines_are_the_library_sines_to_an_ulp`): the
/// quadrant k = round(2θ/π), the remainder r = θ − kπ/2 with π/2 in two
/// parts (fdlibm's `pio2_1`, 33 bits, so that kπ/2's first part is exact
/// for k < 2²⁰ and so is its subtraction, and `pio2_1t`), and fdlibm's
/// polynomials `__kernel_sin` / `__kernel_cos` on |r| ≤ π/4 (errors below
/// 2⁻⁵⁸), then sin θ and cos θ by k mod 4. Branch-free, so a group's
/// points are taken side by side (the library's `sin_cos`, one call per
/// point, was a tenth of a whole M = 20 run); the same operations in the
/// same order for every `F` but the multiply–adds, so the same bits in
/// the portable and AVX2 kernels.
#[inline(always)]
pub(super) fn sin_cos<F: MulAdd>(theta: f64) -> (f64, f64) {
    // 1.5·2⁵²: adding and subtracting it rounds to the nearest integer.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    // fdlibm's constants, by their bits (e_rem_pio2.c, k_sin.c, k_cos.c).
    const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000); // 1.570796326734...
    const PIO2_1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331); // 6.077100506506e-11
    const S: [f64; 6] = [
        f64::from_bits(0xBFC5_5555_5555_5549), // −1/6
        f64::from_bits(0x3F81_1111_1110_F8A6), // 1/120
        f64::from_bits(0xBF2A_01A0_19C1_61D5),
        f64::from_bits(0x3EC7_1DE3_57B1_FE7D),
        f64::from_bits(0xBE5A_E5E6_8A2B_9CEB),
        f64::from_bits(0x3DE5_D93A_5ACF_D57C),
    ];
    const C: [f64; 6] = [
        f64::from_bits(0x3FA5_5555_5555_554C), // 1/24
        f64::from_bits(0xBF56_C16C_16C1_5177), // −1/720
        f64::from_bits(0x3EFA_01A0_19CB_1590),
        f64::from_bits(0xBE92_7E4F_809C_52AD),
        f64::from_bits(0x3E21_EE9E_BDB4_B1C4),
        f64::from_bits(0xBDA8_FAE9_BE88_38D4),
    ];
    debug_assert!((0.0..=1_048_576.0).contains(&theta), "θ = {theta}");
    let shifted = theta * std::f64::consts::FRAC_2_PI + SHIFTER;
    // k mod 4 is in the shifted value's last two bits (its ulp is 1).
    let q = shifted.to_bits() & 3;
    let k = shifted - SHIFTER;
    let r = F::mul_add(-k, PIO2_1T, F::mul_add(-k, PIO2_1, theta));
    let z = r * r;
    let ps = F::mul_add(
        z,
        F::mul_add(z, F::mul_add(z, F::mul_add(z, S[5], S[4]), S[3]), S[2]),
        S[1],
    );
    let sin_r = F::mul_add(z * r, F::mul_add(z, ps, S[0]), r);
    let pc = F::mul_add(
        z,
        F::mul_add(
            z,
            F::mul_add(z, F::mul_add(z, F::mul_add(z, C[5], C[4]), C[3]), C[2]),
            C[1],
        ),
        C[0],
    );
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let cos_r = w + F::mul_add(z, z * pc, (1.0 - w) - hz);
    // sin θ, cos θ by quadrant: (sin r, cos r), (cos r, −sin r),
    // (−sin r, −cos r), (−cos r, sin r).
    let (s, c) = if q & 1 == 1 {
        (cos_r, sin_r)
    } else {
        (sin_r, cos_r)
    };
    let sign_s = if q >= 2 { -1.0 } else { 1.0 };
    let sign_c = if q == 1 || q == 2 { -1.0 } else { 1.0 };
    (sign_s * s, sign_c * c)
}
