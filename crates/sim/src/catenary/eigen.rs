//! The eigenproblem K Γ = ω² M Γ of the catenary's sine-series model.
//!
//! With the wires alone the mass matrix is diagonal, and the problem is
//! the symmetric one `M^{-1/2} K M^{-1/2}` (docs/thesis.md: A.54 and A.59
//! as printed are wrong; this is the form derived from the energies), as
//! before point masses existed: the thesis's catenaries keep their bits.
//! Once an element adds mass, M is full and the problem is reduced with
//! the Cholesky factor M = L Lᵀ to the symmetric `L⁻¹ K L⁻ᵀ`, whose
//! orthonormal eigenvectors Q give the mass-normalised modes Γ = L⁻ᵀ Q
//! (ΓᵀMΓ = QᵀQ = I). Both forms split into the two parity blocks when the
//! elements are placed symmetrically (see `symmetric_eigen`).

use nalgebra::{Cholesky, DMatrix, DVector, SymmetricEigen};

use super::basis::zeros;
use crate::error::SimError;

/// Iteration cap for the symmetric eigen-solver (it has none by default).
const EIGEN_MAX_ITERATIONS: usize = 100_000;

/// Eigenvalues and orthonormal eigenvectors (columns) of the mass-scaled
/// stiffness matrix `kt` (2M × 2M, messenger terms then contact-wire terms).
///
/// Point springs placed symmetrically about midspan (the usual layout: equal
/// spans, droppers centred) do not couple the odd sine terms, symmetric about
/// L/2, with the even ones, antisymmetric: sin(mπ(L − x)/L) = (−1)^(m+1)
/// sin(mπx/L). Then `kt` is two blocks, and solving them apart costs a
/// quarter of the full problem. The blocks are used when every coupling
/// entry is below 16·M·ε of the largest entry: below the rounding error of
/// the entries themselves (M = 20: 7·10⁻¹⁴; the baseline's couplings are
/// 2·10⁻¹⁵). Dropping them moves eigenvalues by their square and mode
/// shapes by their size over the relative gap to the nearest mode of the
/// other parity.
pub(crate) fn symmetric_eigen(
    kt: DMatrix<f64>,
    m_terms: usize,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    symmetric_eigen_with(kt, m_terms, true)
}

/// [`symmetric_eigen`], with the split into parity blocks allowed or not.
fn symmetric_eigen_with(
    kt: DMatrix<f64>,
    m_terms: usize,
    allow_split: bool,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let solve = |a: DMatrix<f64>| {
        SymmetricEigen::try_new(a, f64::EPSILON, EIGEN_MAX_ITERATIONS)
            .ok_or_else(|| SimError::Numerical("the catenary eigenproblem did not converge".into()))
    };
    let n = 2 * m_terms;
    // Index r is term m = r % M + 1 of wire r / M; parity 0 for odd m.
    let parity = |r: usize| (r % m_terms) % 2;
    let largest = kt.amax();
    let mut coupling = 0.0f64;
    for c in 0..n {
        for r in 0..n {
            if parity(r) != parity(c) {
                coupling = coupling.max(kt[(r, c)].abs());
            }
        }
    }
    // The entries themselves carry rounding errors of about M·ε relative
    // (the sines come from a recurrence): couplings below that are noise.
    let noise = 16.0 * m_terms as f64 * f64::EPSILON * largest;
    let decoupled = coupling <= noise && m_terms >= 2;
    if !(decoupled && allow_split) {
        let eig = solve(kt)?;
        return Ok((eig.eigenvalues, eig.eigenvectors));
    }
    let mut values = DVector::<f64>::zeros(n);
    let mut vectors = zeros(n, n);
    let mut col = 0;
    for p in 0..2 {
        let rows: Vec<usize> = (0..n).filter(|&r| parity(r) == p).collect();
        let block = DMatrix::<f64>::from_fn(rows.len(), rows.len(), |i, j| kt[(rows[i], rows[j])]);
        let eig = solve(block)?;
        for j in 0..rows.len() {
            values[col] = eig.eigenvalues[j];
            for (i, &r) in rows.iter().enumerate() {
                vectors[(r, col)] = eig.eigenvectors[(i, j)];
            }
            col += 1;
        }
    }
    Ok((values, vectors))
}

/// Index r is term m = r % M + 1 of wire r / M; parity 0 for odd m.
fn parity(r: usize, m_terms: usize) -> usize {
    (r % m_terms) % 2
}

/// Largest entry coupling the two parities, and the rounding noise of the
/// entries below which such couplings are dropped (as in [`symmetric_eigen`]).
fn parity_coupling(a: &DMatrix<f64>, m_terms: usize) -> (f64, f64) {
    let n = a.nrows();
    let mut coupling = 0.0f64;
    for c in 0..n {
        for r in 0..n {
            if parity(r, m_terms) != parity(c, m_terms) {
                coupling = coupling.max(a[(r, c)].abs());
            }
        }
    }
    (coupling, 16.0 * m_terms as f64 * f64::EPSILON * a.amax())
}

/// Eigenvalues and mass-normalised eigenvectors (columns, ΓᵀMΓ = I) of
/// K Γ = ω² M Γ for a full symmetric positive definite mass matrix `mass`.
pub(crate) fn generalised_eigen(
    k: &DMatrix<f64>,
    mass: &DMatrix<f64>,
    m_terms: usize,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    generalised_eigen_with(k, mass, m_terms, true)
}

/// [`generalised_eigen`], with the split into parity blocks allowed or not.
fn generalised_eigen_with(
    k: &DMatrix<f64>,
    mass: &DMatrix<f64>,
    m_terms: usize,
    allow_split: bool,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let n = 2 * m_terms;
    let (ck, nk) = parity_coupling(k, m_terms);
    let (cm, nm) = parity_coupling(mass, m_terms);
    if !(allow_split && ck <= nk && cm <= nm && m_terms >= 2) {
        return reduced_eigen(k.clone(), mass.clone());
    }
    let mut values = DVector::<f64>::zeros(n);
    let mut vectors = zeros(n, n);
    let mut col = 0;
    for p in 0..2 {
        let rows: Vec<usize> = (0..n).filter(|&r| parity(r, m_terms) == p).collect();
        let pick = |a: &DMatrix<f64>| {
            DMatrix::<f64>::from_fn(rows.len(), rows.len(), |i, j| a[(rows[i], rows[j])])
        };
        let (v, g) = reduced_eigen(pick(k), pick(mass))?;
        for j in 0..rows.len() {
            values[col] = v[j];
            for (i, &r) in rows.iter().enumerate() {
                vectors[(r, col)] = g[(i, j)];
            }
            col += 1;
        }
    }
    Ok((values, vectors))
}

/// K Γ = ω² M Γ through L⁻¹ K L⁻ᵀ, M = L Lᵀ.
fn reduced_eigen(
    k: DMatrix<f64>,
    mass: DMatrix<f64>,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let fail = |what: &str| SimError::Numerical(format!("catenary: {what}"));
    let l = Cholesky::new(mass)
        .ok_or_else(|| fail("the mass matrix is not positive definite in double precision"))?
        .unpack();
    // Y = L⁻¹ K, then A = L⁻¹ Yᵀ = L⁻¹ K L⁻ᵀ (K is symmetric).
    let mut y = k;
    if !l.solve_lower_triangular_mut(&mut y) {
        return Err(fail("the mass matrix's factor is singular"));
    }
    y.transpose_mut();
    if !l.solve_lower_triangular_mut(&mut y) {
        return Err(fail("the mass matrix's factor is singular"));
    }
    // Symmetric to rounding; make it exactly so for the solver.
    let n = y.nrows();
    for c in 0..n {
        for r in c + 1..n {
            let v = 0.5 * (y[(r, c)] + y[(c, r)]);
            y[(r, c)] = v;
            y[(c, r)] = v;
        }
    }
    let eig = SymmetricEigen::try_new(y, f64::EPSILON, EIGEN_MAX_ITERATIONS)
        .ok_or_else(|| fail("the eigenproblem did not converge"))?;
    let mut gamma = eig.eigenvectors;
    if !l.tr_solve_lower_triangular_mut(&mut gamma) {
        return Err(fail("the mass matrix's factor is singular"));
    }
    Ok((eig.eigenvalues, gamma))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Catenary;

    /// The parity blocks of a symmetric layout give the full problem's
    /// eigenvalues and (up to sign) mode shapes.
    #[test]
    fn parity_blocks_solve_the_full_problem() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../studies/systems/baseline.json"
        );
        let spec = crate::SystemSpec::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
        let cat = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
        let m = cat.sine_terms;
        let (k, mass) = super::super::modes::energy_matrices(&cat);
        let super::super::element::MassMatrix::Diagonal(mass) = mass else {
            panic!("the baseline's mass matrix is diagonal")
        };
        let inv_sqrt = mass.map(|v| 1.0 / v.sqrt());
        let kt = DMatrix::from_fn(2 * m, 2 * m, |i, j| k[(i, j)] * inv_sqrt[i] * inv_sqrt[j]);
        let (split_values, split_vectors) = symmetric_eigen_with(kt.clone(), m, true).unwrap();
        let (full_values, full_vectors) = symmetric_eigen_with(kt.clone(), m, false).unwrap();
        // The split did happen: each eigenvector lives on one parity.
        let one_parity = (0..2 * m).all(|c| {
            let odd: f64 = (0..2 * m)
                .filter(|r| (r % m).is_multiple_of(2))
                .map(|r| split_vectors[(r, c)].abs())
                .sum();
            let even: f64 = (0..2 * m)
                .filter(|r| (r % m) % 2 == 1)
                .map(|r| split_vectors[(r, c)].abs())
                .sum();
            odd == 0.0 || even == 0.0
        });
        assert!(one_parity);
        let sorted = |v: &DVector<f64>| {
            let mut i: Vec<usize> = (0..v.len()).collect();
            i.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
            i
        };
        let (si, fi) = (sorted(&split_values), sorted(&full_values));
        // A backward-stable solver's eigenvalues are good to about n·ε·‖A‖,
        // its eigenvectors to that over the gap to the next eigenvalue.
        let tol = (2 * m) as f64 * f64::EPSILON * full_values.amax();
        for (&a, &b) in si.iter().zip(&fi) {
            let (x, y) = (split_values[a], full_values[b]);
            assert!((x - y).abs() <= tol, "{x} vs {y} (tolerance {tol:e})");
            let gap = fi
                .iter()
                .filter(|&&c| c != b)
                .map(|&c| (full_values[c] - y).abs())
                .fold(f64::INFINITY, f64::min);
            if gap > 100.0 * tol {
                let dot = split_vectors.column(a).dot(&full_vectors.column(b)).abs();
                let bound = (10.0 * tol / gap).powi(2) + 1e-14;
                assert!(
                    1.0 - dot <= bound,
                    "mode at {y}: |cos| = {dot}, gap {gap:e}"
                );
            }
        }
    }

    /// The generalised problem of a symmetric layout with masses (the
    /// modern catenary: clamps and steady arms) splits into parity blocks
    /// whose modes are the full problem's, mass-normalised both ways.
    #[test]
    fn generalised_parity_blocks_solve_the_full_problem() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../studies/systems/modern-high-speed.json"
        );
        let mut spec =
            crate::SystemSpec::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
        spec.catenary.sine_terms = 40;
        let cat = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
        let m = cat.sine_terms;
        let (k, mass) = super::super::modes::energy_matrices(&cat);
        let super::super::element::MassMatrix::Full(mass) = mass else {
            panic!("clamp masses make the mass matrix full")
        };
        let (sv, sg) = generalised_eigen_with(&k, &mass, m, true).unwrap();
        let (fv, fg) = generalised_eigen_with(&k, &mass, m, false).unwrap();
        // The split happened: every mode lives on one parity.
        assert!((0..2 * m).all(|c| {
            let odd = (0..2 * m)
                .filter(|r| parity(*r, m) == 0)
                .any(|r| sg[(r, c)] != 0.0);
            let even = (0..2 * m)
                .filter(|r| parity(*r, m) == 1)
                .any(|r| sg[(r, c)] != 0.0);
            !(odd && even)
        }));
        let sorted = |v: &DVector<f64>| {
            let mut i: Vec<usize> = (0..v.len()).collect();
            i.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
            i
        };
        let (si, fi) = (sorted(&sv), sorted(&fv));
        let tol = (2 * m) as f64 * f64::EPSILON * fv.amax();
        for (&a, &b) in si.iter().zip(&fi) {
            assert!((sv[a] - fv[b]).abs() <= tol, "{} vs {}", sv[a], fv[b]);
        }
        for g in [&sg, &fg] {
            let gmg = g.transpose() * &mass * g;
            let err = (gmg - DMatrix::<f64>::identity(2 * m, 2 * m)).amax();
            assert!(err < 1e-10, "ΓᵀMΓ − I: {err:e}");
        }
    }
}
