//! Tests of the contact-wire basis and its kernels against the portable
//! code, the library's sines and the grid maximum.

use super::*;

/// Amplitudes of `modes` columns over two wires of `m` terms each, every
/// column on one parity of terms (alternating), as a symmetric layout's.
fn one_parity_amplitudes(m: usize, modes: usize) -> DMatrix<f64> {
    DMatrix::from_fn(2 * m, modes, |r, i| {
        let term = r % m;
        if term % 2 == i % 2 {
            ((r * 7 + i * 13) as f64 * 0.37).sin() / (1 + term) as f64
        } else {
            0.0
        }
    })
}

/// Amplitudes of `modes` columns over two wires of `m` terms each, on
/// the classes of terms of a layout of 3 equal spans (the baseline's:
/// `super::super::eigen::decoupled_blocks`): in turn the terms m ≡ ±1
/// mod 6, those ≡ ±2 mod 6, and one multiple of 3 alone.
fn class_amplitudes(m: usize, modes: usize) -> DMatrix<f64> {
    DMatrix::from_fn(2 * m, modes, |r, i| {
        let term = r % m + 1;
        let on = match i % 3 {
            0 => term % 6 == 1 || term % 6 == 5,
            1 => term % 6 == 2 || term % 6 == 4,
            _ => term == 3 * (1 + (i / 3) % (m / 3)),
        };
        if on {
            ((r * 7 + i * 13) as f64 * 0.37).sin() / term as f64
        } else {
            0.0
        }
    })
}

/// The shapes at `xs` (the scratch starts as NaN: no value may depend on
/// what it held).
fn values(basis: &ContactBasis, xs: &[f64]) -> Vec<f64> {
    let mut sines = vec![f64::NAN; basis.scratch_len()];
    let mut out = vec![[f64::NAN; LANES]; xs.len() * basis.width()];
    basis.eval_points::<Plain>(xs, &mut sines, &mut out);
    out.as_flattened().to_vec()
}

/// The portable kernels with fused rounding (`f64::mul_add`): what the
/// AVX2 kernels must reproduce.
#[derive(Clone, Copy)]
struct FusedPortable;

impl MulAdd for FusedPortable {
    const FUSED: bool = false;
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

fn values_with<F: MulAdd>(basis: &ContactBasis, xs: &[f64]) -> Vec<f64> {
    let mut sines = vec![f64::NAN; basis.scratch_len()];
    let mut out = vec![[f64::NAN; LANES]; xs.len() * basis.width()];
    basis.eval_points::<F>(xs, &mut sines, &mut out);
    out.as_flattened().to_vec()
}

/// The path's seeds of the sine recurrence (`kernels::sin_cos`: a
/// point's first term, θ ∈ [0, π], and the re-seeds' (m + 1)θ) are the
/// library's `sin_cos` to within an ulp where they are above 1e-3 and
/// to within 2⁻⁵³ (an ulp of values in [1/2, 1)) anywhere: on fine
/// grids of [0, π] and of [0, 1000π] (M = 1000's last re-seed), at the
/// quadrants' edges up to 1000π and their neighbours, and at 0.
#[test]
fn path_sines_are_the_library_sines_to_an_ulp() {
    use std::f64::consts::{FRAC_PI_4, PI};
    let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
    let mut thetas: Vec<f64> = (0..=200_000).map(|j| PI * j as f64 / 200_000.0).collect();
    thetas.extend((0..=400_000).map(|j| 1000.0 * PI * j as f64 / 400_000.0));
    for e in 0..=4000 {
        let edge = e as f64 * FRAC_PI_4;
        let (mut up, mut down) = (edge, edge);
        for _ in 0..20 {
            thetas.extend([up, down]);
            (up, down) = (up.next_up(), down.next_down());
        }
    }
    let (mut worst_ulps, mut worst_abs) = (0, 0.0_f64);
    for &theta in thetas.iter().filter(|t| **t >= 0.0) {
        let (s, c) = kernels::sin_cos::<FusedPortable>(theta);
        let (s0, c0) = theta.sin_cos();
        for (got, want) in [(s, s0), (c, c0)] {
            worst_abs = worst_abs.max((got - want).abs());
            if want.abs() > 1e-3 {
                worst_ulps = worst_ulps.max(ulps(got, want));
            }
        }
    }
    eprintln!("worst: {worst_ulps} ulps, {worst_abs:e} absolute");
    assert!(worst_ulps <= 1, "{worst_ulps} ulps");
    assert!(worst_abs <= f64::EPSILON / 2.0, "{worst_abs:e}");
}

/// The AVX2 kernels (sines, column sums written straight to the points'
/// blocks, the support layout's) give the portable code's values to the
/// bit: with and without the support layout, past a re-seed of the sines
/// ([`RESEED`]) in a pair of groups and alone (past [`PAIRS_UP_TO`]),
/// with and without a static shape, a pair of groups then a last group
/// of fewer than [`GROUP`] points.
#[test]
fn avx2_kernels_keep_the_bits() {
    if !crate::arith::has_fma() {
        eprintln!("skipped: this processor has no FMA");
        return;
    }
    let l = 196.6;
    let xs: Vec<f64> = (0..19).map(|j| (j as f64 * 0.37).fract() * l).collect();
    for (m, modes) in [(20, 7), (37, 10), (RESEED + 9, 8), (2 * RESEED + 3, 9)] {
        let rest: Vec<f64> = (0..m).map(|t| 0.01 / (1 + t) as f64).collect();
        for a in [
            one_parity_amplitudes(m, modes),
            class_amplitudes(m, modes),
            DMatrix::from_fn(2 * m, modes, |r, i| {
                ((r * 3 + i * 5) as f64 * 0.21).cos() / (1 + r % m) as f64
            }),
        ] {
            for r in [None, Some(rest.as_slice())] {
                let basis = ContactBasis::new(&a, m, l, r);
                let got = values_with::<crate::arith::Fused>(&basis, &xs);
                let want = values_with::<FusedPortable>(&basis, &xs);
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.to_bits(), w.to_bits(), "M = {m}: {g} against {w}");
                }
            }
        }
    }
}

/// [`grid_max`] as first written: one node at a time.
fn grid_max_one_by_one(a: &[f64], cells: usize) -> f64 {
    let period = 2 * cells;
    let wave = cosine_wave(cells);
    let mut best = 0.0f64;
    for j in 0..=cells {
        let (mut r, mut f) = (0usize, 0.0);
        for ak in a {
            f += ak * wave[r];
            r = (r + j) % period;
        }
        best = best.max(f);
    }
    best
}

/// The grid's values by the DCT are the term-by-term sums to rounding
/// (4·log₂(2·cells)·ε of Σ|a_k|), and its maximum theirs.
#[test]
fn grid_max_by_dct_is_the_sums_to_rounding() {
    for m in [DCT_FROM / 2, 100, 400] {
        let a: Vec<f64> = (0..2 * m + 1)
            .map(|k| ((k * 7) as f64 * 0.31).sin() / (1 + k) as f64)
            .collect();
        let cells = 32 * m;
        let by_dct = grid_values_by_dct(&a, cells);
        let scale: f64 = a.iter().map(|v| v.abs()).sum();
        let tol = 4.0 * ((2 * cells) as f64).log2() * f64::EPSILON * scale;
        let mut worst = 0.0f64;
        for (j, v) in by_dct.iter().enumerate() {
            let direct: f64 = a
                .iter()
                .enumerate()
                .map(|(k, ak)| ak * (std::f64::consts::PI * (k * j) as f64 / cells as f64).cos())
                .sum();
            worst = worst.max((v - direct).abs());
        }
        assert!(worst <= tol, "M = {m}: {worst:e} against {tol:e}");
        let max = by_dct.iter().fold(0.0, |b: f64, v| b.max(*v));
        approx::assert_abs_diff_eq!(grid_max(&a, cells), max.max(0.0), epsilon = 0.0);
        approx::assert_abs_diff_eq!(grid_max_one_by_one(&a, cells), max, epsilon = tol);
    }
}

/// The largest inverse effective mass on the grid: [`grid_max`] gives
/// the one-node-at-a-time loop's value to the bit below [`DCT_FROM`]
/// terms, and the maximum of Σφ_i² evaluated directly at the grid's nodes
/// to rounding (above [`DCT_FROM`] too).
#[test]
fn max_sum_of_squares_is_the_grid_maximum() {
    for (m, modes) in [(4, 3), (20, 7), (37, 10), (80, 9)] {
        let a: Vec<f64> = (0..2 * m + 1)
            .map(|k| ((k * 7) as f64 * 0.31).sin())
            .collect();
        let cells = 32 * m;
        if a.len() < DCT_FROM {
            assert_eq!(
                grid_max(&a, cells).to_bits(),
                grid_max_one_by_one(&a, cells).to_bits()
            );
        }
        let l = 196.6;
        let amplitudes = DMatrix::from_fn(2 * m, modes, |r, i| {
            ((r * 3 + i * 5) as f64 * 0.21).cos() / (1 + r % m) as f64
        });
        let basis = ContactBasis::new(&amplitudes, m, l, None);
        let direct = (0..=cells)
            .map(|j| {
                basis
                    .at(j as f64 * l / cells as f64)
                    .0
                    .iter()
                    .map(|p| p * p)
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        let got = basis.max_sum_of_squares(&amplitudes);
        approx::assert_relative_eq!(got, direct, max_relative = 1e-12);
    }
}

/// The kernel regrouped by the columns' supports gives the full sums'
/// values to the bit (padding included), with and without a static shape,
/// for one parity per column (a symmetric layout's) and for the classes
/// of equal spans; a layout whose columns have every term keeps the full
/// sums.
#[test]
fn support_regrouping_keeps_the_bits() {
    let (m, l) = (37, 196.6);
    let xs: Vec<f64> = (0..19).map(|j| j as f64 * l / 18.0).collect();
    let rest: Vec<f64> = (0..m)
        .map(|t| {
            if t % 2 == 0 {
                0.01 / (1 + t) as f64
            } else {
                0.0
            }
        })
        .collect();
    for modes in [1, 5, 10, 23] {
        // Also with four columns of no contact-wire terms (messenger
        // modes of uncoupled wires): a regrouped block of no terms.
        let mut uncoupled = class_amplitudes(m, modes + 4);
        for i in modes..modes + 4 {
            uncoupled.view_mut((m, i), (m, 1)).fill(0.0);
        }
        for a in [
            one_parity_amplitudes(m, modes),
            class_amplitudes(m, modes),
            uncoupled,
        ] {
            for r in [None, Some(rest.as_slice())] {
                let basis = ContactBasis::new(&a, m, l, r);
                assert!(basis.support.is_some(), "{modes} modes");
                let mut full = basis.clone();
                full.support = None;
                let (got, want) = (values(&basis, &xs), values(&full, &xs));
                assert_eq!(got.len(), want.len());
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.to_bits(), w.to_bits(), "{g} against {w}");
                }
                if crate::arith::has_fma() {
                    // The AVX2 kernels' regrouped sums too.
                    type Fused = crate::arith::Fused;
                    let got = values_with::<Fused>(&basis, &xs);
                    let want = values_with::<Fused>(&full, &xs);
                    for (g, w) in got.iter().zip(&want) {
                        assert_eq!(g.to_bits(), w.to_bits(), "fused: {g} against {w}");
                    }
                }
            }
        }
    }
    let dense = DMatrix::from_fn(2 * m, 5, |r, i| ((r * 3 + i * 5) as f64 * 0.21).cos());
    assert!(ContactBasis::new(&dense, m, l, None).support.is_none());
}
