//! Dense linear-algebra helpers on top of nalgebra, all with capped
//! iterations.
//!
//! nalgebra's `Schur::new`, `SymmetricEigen::new` and `SVD::new` iterate
//! without a cap (they can run for minutes on a badly scaled matrix), and
//! its Parlett–Reinsch balancing loops until convergence. Everything here
//! balances first, uses the `try_new` constructors with an iteration cap and
//! turns a failure into [`LqrError::Numerical`].

use nalgebra::{Complex, DMatrix, DVector, Schur, SymmetricEigen, SVD};

use crate::error::LqrError;

/// Iteration cap of the QR sweeps, per unit of dimension (plus a constant).
const ITER_PER_DIM: usize = 100;
const ITER_BASE: usize = 1_000;

/// Iteration cap of a decomposition of an n×n matrix.
pub(crate) fn max_iter(n: usize) -> usize {
    ITER_BASE + ITER_PER_DIM * n
}

/// Checks that every entry of `m` is finite.
pub(crate) fn check_finite(what: &str, m: &DMatrix<f64>) -> Result<(), LqrError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(LqrError::NonFinite(what.to_string()))
    }
}

/// Checks the shape of `m`.
pub(crate) fn check_shape(
    what: &str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LqrError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(LqrError::Dimension {
            what: what.to_string(),
            expected: format!("{rows}×{cols}"),
            got: format!("{}×{}", m.nrows(), m.ncols()),
        })
    }
}

/// The symmetric part (M + Mᵀ)/2.
pub(crate) fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

/// Checks that `m` is symmetric to 1e-8 relative and returns its symmetric part.
pub(crate) fn check_symmetric(what: &str, m: &DMatrix<f64>) -> Result<DMatrix<f64>, LqrError> {
    let norm = m.norm();
    let asym = (m - m.transpose()).norm();
    if asym > 1e-8 * norm {
        return Err(LqrError::NotSymmetric {
            what: what.to_string(),
            asymmetry: asym / norm,
        });
    }
    Ok(sym(m))
}

/// Balances `m` by a diagonal similarity of powers of two (Parlett–Reinsch,
/// at most 100 sweeps). Returns `(D⁻¹ M D, d)` with `d` the diagonal of D.
pub(crate) fn balance(m: &DMatrix<f64>) -> (DMatrix<f64>, DVector<f64>) {
    let n = m.nrows();
    let mut b = m.clone();
    let mut d = DVector::from_element(n, 1.0);
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            // Off-diagonal norms only, so the diagonal does not hide an imbalance.
            let mut c = 0.0;
            let mut r = 0.0;
            for k in 0..n {
                if k != i {
                    c += b[(k, i)] * b[(k, i)];
                    r += b[(i, k)] * b[(i, k)];
                }
            }
            let (mut c, mut r) = (c.sqrt(), r.sqrt());
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c * c + r * r;
            let mut f = 1.0;
            while c < r / 2.0 && f < 1e150 {
                c *= 2.0;
                r /= 2.0;
                f *= 2.0;
            }
            while c >= r * 2.0 && f > 1e-150 {
                c /= 2.0;
                r *= 2.0;
                f /= 2.0;
            }
            if c * c + r * r < 0.95 * s {
                converged = false;
                d[i] *= f;
                b.column_mut(i).scale_mut(f);
                b.row_mut(i).scale_mut(1.0 / f);
            }
        }
        if converged {
            break;
        }
    }
    (b, d)
}

/// Real Schur form M = U T Uᵀ (T quasi upper triangular, 2×2 blocks only
/// for complex pairs), capped. Returns `(U, T)`.
pub(crate) fn real_schur(m: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    check_finite("matrix passed to the Schur decomposition", m)?;
    let n = m.nrows();
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
    }
    let schur = Schur::try_new(m.clone(), f64::EPSILON, max_iter(n)).ok_or_else(|| {
        LqrError::Numerical(format!(
            "real Schur decomposition of a {n}×{n} matrix did not converge in {} iterations",
            max_iter(n)
        ))
    })?;
    Ok(schur.unpack())
}

/// The diagonal blocks of a quasi-triangular T: `(start, size)`, size 1 or 2.
pub(crate) fn schur_blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            blocks.push((i, 2));
            i += 2;
        } else {
            blocks.push((i, 1));
            i += 1;
        }
    }
    blocks
}

/// Eigenvalues of one diagonal block of a quasi-triangular matrix.
pub(crate) fn block_eigenvalues(t: &DMatrix<f64>, start: usize, size: usize) -> Vec<Complex<f64>> {
    if size == 1 {
        return vec![Complex::new(t[(start, start)], 0.0)];
    }
    let (a, b, c, d) = (
        t[(start, start)],
        t[(start, start + 1)],
        t[(start + 1, start)],
        t[(start + 1, start + 1)],
    );
    let half_tr = 0.5 * (a + d);
    let half_diff = 0.5 * (a - d);
    let disc = half_diff * half_diff + b * c;
    if disc >= 0.0 {
        let s = disc.sqrt();
        vec![
            Complex::new(half_tr + s, 0.0),
            Complex::new(half_tr - s, 0.0),
        ]
    } else {
        let s = (-disc).sqrt();
        vec![Complex::new(half_tr, s), Complex::new(half_tr, -s)]
    }
}

/// Eigenvalues of a real square matrix (balanced, capped Schur form),
/// sorted by real part, then imaginary part.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, LqrError> {
    if !m.is_square() {
        return Err(LqrError::Dimension {
            what: "matrix for eigenvalues".into(),
            expected: "square".into(),
            got: format!("{}×{}", m.nrows(), m.ncols()),
        });
    }
    check_finite("matrix for eigenvalues", m)?;
    let (bal, _) = balance(m);
    let (_, t) = real_schur(&bal)?;
    let mut eig: Vec<Complex<f64>> = schur_blocks(&t)
        .into_iter()
        .flat_map(|(s, k)| block_eigenvalues(&t, s, k))
        .collect();
    eig.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Ok(eig)
}

/// Eigen-decomposition of a symmetric matrix (capped): `(eigenvalues, eigenvectors)`.
pub(crate) fn symmetric_eigen(m: &DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>), LqrError> {
    check_finite("symmetric matrix", m)?;
    let n = m.nrows();
    if n == 0 {
        return Ok((DVector::zeros(0), DMatrix::zeros(0, 0)));
    }
    let e = SymmetricEigen::try_new(sym(m), f64::EPSILON, max_iter(n)).ok_or_else(|| {
        LqrError::Numerical(format!(
            "symmetric eigen-decomposition of a {n}×{n} matrix did not converge"
        ))
    })?;
    Ok((e.eigenvalues, e.eigenvectors))
}

/// Smallest eigenvalue of a symmetric matrix.
pub(crate) fn min_symmetric_eigenvalue(m: &DMatrix<f64>) -> Result<f64, LqrError> {
    let (vals, _) = symmetric_eigen(m)?;
    Ok(vals.iter().copied().fold(f64::INFINITY, f64::min))
}

/// Smallest singular value of a complex matrix (capped), with ≥ as many
/// columns as rows or vice versa: the min over min(rows, cols) values.
pub(crate) fn min_singular_value_complex(m: &DMatrix<Complex<f64>>) -> Result<f64, LqrError> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Ok(0.0);
    }
    let svd = SVD::try_new(
        m.clone(),
        false,
        false,
        f64::EPSILON,
        max_iter(m.nrows().max(m.ncols())),
    )
    .ok_or_else(|| LqrError::Numerical("complex SVD did not converge".into()))?;
    Ok(svd
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min))
}

/// Solves R Y = M for symmetric positive definite R (Cholesky), or `None`
/// when R is not positive definite.
pub(crate) fn spd_solve(r: &DMatrix<f64>, m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let chol = r.clone().cholesky()?;
    Some(chol.solve(m))
}

/// Trace of a product tr(A B) without forming it.
pub(crate) fn trace_product(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    a.component_mul(&b.transpose()).sum()
}
