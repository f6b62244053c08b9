//! The eigenproblem K Γ = ω² M Γ of the catenary's sine-series model, and
//! the Cholesky factor of K for its static solutions.
//!
//! With the wires alone the mass matrix is diagonal, and the problem is
//! the symmetric one `M^{-1/2} K M^{-1/2}` (docs/thesis.md: A.54 and A.59
//! as printed are wrong; this is the form derived from the energies), as
//! before point masses existed. Once an element adds mass, M is full and
//! the problem is reduced with the Cholesky factor M = L Lᵀ to the
//! symmetric `L⁻¹ K L⁻ᵀ` (two triangular solves), whose orthonormal
//! eigenvectors Q give the mass-normalised modes Γ = L⁻ᵀ Q (ΓᵀMΓ = QᵀQ = I).
//! Both forms split into independent blocks where the layout's symmetries
//! decouple sine terms (the two parities of a layout symmetric about
//! midspan, and within them the classes of equal spans: see
//! `decoupled_blocks`); so does K's factor ([`StiffnessFactor`]).
//!
//! The dense linear algebra is faer's (blocked Householder
//! tridiagonalisation, divide and conquer on the tridiagonal matrix,
//! blocked Cholesky and triangular solves), always sequential (`Par::Seq`:
//! the same bits at any thread count); nalgebra types at this module's
//! boundary. A new element needs nothing here: it adds to K and M
//! ([`super::element`]).

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, MatRef, Par};
use nalgebra::{DMatrix, DVector};

use super::basis::zeros;
use super::element::MassMatrix;
use crate::error::SimError;

/// Eigenvalues ω² (rad²/s², in no particular order) and mass-normalised
/// eigenvectors (columns, ΓᵀMΓ = I; rows as in [`super::modes::energy_matrices`])
/// of K Γ = ω² M Γ: the symmetric problem for a diagonal mass matrix, the
/// generalised one for a full one, each on its independent blocks where
/// the layout's symmetries split it. What [`super::Modes::compute`] solves; public for
/// the benchmarks (crates/sim/benches/modes.rs).
pub fn modal_eigen(
    k: &DMatrix<f64>,
    mass: &MassMatrix,
    m_terms: usize,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let finite = |a: &DMatrix<f64>| a.iter().all(|v| v.is_finite());
    let mass_finite = match mass {
        MassMatrix::Diagonal(d) => d.iter().all(|v| v.is_finite() && *v > 0.0),
        MassMatrix::Full(m) => finite(m),
    };
    if !(finite(k) && mass_finite) {
        return Err(SimError::Numerical(
            "catenary: the stiffness or mass matrix has an entry that is not finite (or a wire mass that is not positive)".into(),
        ));
    }
    match mass {
        MassMatrix::Diagonal(mass) => {
            let inv_sqrt: DVector<f64> = mass.map(|m| 1.0 / m.sqrt());
            let mut kt = k.clone();
            for (j, mut col) in kt.column_iter_mut().enumerate() {
                for (i, v) in col.iter_mut().enumerate() {
                    *v *= inv_sqrt[i] * inv_sqrt[j];
                }
            }
            let (values, mut vectors) = symmetric_eigen(kt, m_terms)?;
            for mut col in vectors.column_iter_mut() {
                for (v, s) in col.iter_mut().zip(inv_sqrt.iter()) {
                    *v *= s;
                }
            }
            Ok((values, vectors))
        }
        MassMatrix::Full(mass) => generalised_eigen(k, mass, m_terms),
    }
}

/// A faer copy of a nalgebra matrix (both column-major).
fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols()).to_owned()
}

/// A nalgebra copy of a faer matrix.
fn to_nalgebra(a: MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// Eigenvalues (ascending) and orthonormal eigenvectors (columns) of the
/// symmetric matrix `a` (its lower triangle is read), or `None` where the
/// tridiagonal solver does not converge (faer's iteration cap).
fn faer_eigen(a: MatRef<'_, f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = a.nrows();
    let par = Par::Seq;
    let mut u = Mat::<f64>::zeros(n, n);
    let mut s = Diag::<f64>::zeros(n);
    let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    let values = (0..n).map(|i| s[i]).collect();
    Some((values, u))
}

/// The Cholesky factor L (lower triangle; the upper one is left as it
/// was) of the symmetric matrix `a`, or `None` where a pivot is not
/// positive (not positive definite in double precision).
fn faer_cholesky(a: &DMatrix<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let mut l = to_faer(a);
    let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    cholesky_in_place(
        l.as_mut(),
        Default::default(),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    Some(l)
}

/// The rows of the independent blocks of the problem on `mats` (K, and
/// a full M): the connected components of the graph that links rows r and
/// c wherever an entry (r, c) of one of them is above its rounding noise,
/// 16·M·ε of its largest entry (the entries carry rounding errors of about
/// M·ε relative: the sines come from a recurrence). Components in the
/// order of their first row, rows ascending; one block of every row where
/// nothing splits.
///
/// A layout's symmetries make the blocks. Point springs placed
/// symmetrically about midspan do not couple the odd sine terms,
/// symmetric about L/2, with the even ones: sin(mπ(L − x)/L) = (−1)^(m+1)
/// sin(mπx/L). Within a parity, N equal spans of the same layout couple
/// term m only with the terms m' for which m − m' or m + m' is a multiple
/// of 2N (the sums of sin(mπx/L) sin(m'πx/L) over the spans' copies of a
/// point cancel otherwise), and equally spaced droppers can decouple more
/// (the discrete orthogonality of sines at equal spacings): the baseline's
/// 3 spans split its 40 rows at M = 20 into blocks of 14, 14 and six of 2;
/// the modern catenary's 10 spans its 800 at M = 400 into nine blocks of
/// 80 and two of 40. The entries dropped
/// between blocks are rounding (the baseline's: below 1e-7 N/m, against
/// 3e6 N/m for the smallest kept); dropping them moves eigenvalues by
/// their square and mode shapes by their size over the relative gap to
/// the nearest mode of another block.
fn decoupled_blocks(mats: &[&DMatrix<f64>], m_terms: usize) -> Vec<Vec<usize>> {
    let n = 2 * m_terms;
    let noise: Vec<f64> = mats
        .iter()
        .map(|a| 16.0 * m_terms as f64 * f64::EPSILON * a.amax())
        .collect();
    let mut seen = vec![false; n];
    let mut blocks = Vec::new();
    for first in 0..n {
        if seen[first] {
            continue;
        }
        seen[first] = true;
        let mut rows = vec![first];
        let mut next = 0;
        while next < rows.len() {
            let r = rows[next];
            next += 1;
            // Column r (the matrices are symmetric: row r), contiguous.
            for (a, &e) in mats.iter().zip(&noise) {
                let col = &a.as_slice()[r * n..(r + 1) * n];
                for (c, v) in col.iter().enumerate() {
                    if v.abs() > e && !seen[c] {
                        seen[c] = true;
                        rows.push(c);
                    }
                }
            }
        }
        rows.sort_unstable();
        blocks.push(rows);
    }
    blocks
}

/// The submatrix of `a` on `rows` × `rows`.
fn pick(a: &DMatrix<f64>, rows: &[usize]) -> DMatrix<f64> {
    DMatrix::<f64>::from_fn(rows.len(), rows.len(), |i, j| a[(rows[i], rows[j])])
}

/// Each block's eigenvalues and eigenvectors from `solve`, placed in the
/// whole problem's rows (zeros outside the block), blocks in order.
fn by_blocks(
    blocks: &[Vec<usize>],
    n: usize,
    mut solve: impl FnMut(&[usize]) -> Result<(Vec<f64>, Mat<f64>), SimError>,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let mut values = DVector::<f64>::zeros(n);
    let mut vectors = zeros(n, n);
    let mut col = 0;
    for rows in blocks {
        let (v, u) = solve(rows)?;
        for j in 0..rows.len() {
            values[col] = v[j];
            for (i, &r) in rows.iter().enumerate() {
                vectors[(r, col)] = u[(i, j)];
            }
            col += 1;
        }
    }
    Ok((values, vectors))
}

/// Eigenvalues and orthonormal eigenvectors (columns) of the mass-scaled
/// stiffness matrix `kt` (2M × 2M, messenger terms then contact-wire terms),
/// solved block by block where the layout's symmetries split it
/// ([`decoupled_blocks`]): blocks of n₁, n₂, … rows cost Σ nᵢ³ against
/// (Σ nᵢ)³, and every mode shape is exactly zero outside its block.
pub(crate) fn symmetric_eigen(
    kt: DMatrix<f64>,
    m_terms: usize,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    symmetric_eigen_with(kt, m_terms, true)
}

/// [`symmetric_eigen`], with the split into blocks allowed or not.
fn symmetric_eigen_with(
    kt: DMatrix<f64>,
    m_terms: usize,
    allow_split: bool,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let solve = |a: &DMatrix<f64>| {
        faer_eigen(MatRef::from_column_major_slice(
            a.as_slice(),
            a.nrows(),
            a.ncols(),
        ))
        .ok_or_else(|| SimError::Numerical("the catenary eigenproblem did not converge".into()))
    };
    let n = 2 * m_terms;
    let blocks = decoupled_blocks(&[&kt], m_terms);
    if !allow_split || blocks.len() == 1 {
        let (values, vectors) = solve(&kt)?;
        return Ok((DVector::from_vec(values), to_nalgebra(vectors.as_ref())));
    }
    by_blocks(&blocks, n, |rows| solve(&pick(&kt, rows)))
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

/// [`generalised_eigen`], with the split into blocks allowed or not.
fn generalised_eigen_with(
    k: &DMatrix<f64>,
    mass: &DMatrix<f64>,
    m_terms: usize,
    allow_split: bool,
) -> Result<(DVector<f64>, DMatrix<f64>), SimError> {
    let n = 2 * m_terms;
    let blocks = decoupled_blocks(&[k, mass], m_terms);
    if !allow_split || blocks.len() == 1 {
        let (values, gamma) = reduced_eigen(k.clone(), mass.clone())?;
        return Ok((DVector::from_vec(values), to_nalgebra(gamma.as_ref())));
    }
    by_blocks(&blocks, n, |rows| {
        reduced_eigen(pick(k, rows), pick(mass, rows))
    })
}

/// K Γ = ω² M Γ through L⁻¹ K L⁻ᵀ, M = L Lᵀ.
fn reduced_eigen(k: DMatrix<f64>, mass: DMatrix<f64>) -> Result<(Vec<f64>, Mat<f64>), SimError> {
    let fail = |what: &str| SimError::Numerical(format!("catenary: {what}"));
    let l = faer_cholesky(&mass)
        .ok_or_else(|| fail("the mass matrix is not positive definite in double precision"))?;
    drop(mass);
    // Y = L⁻¹ K, then A = L⁻¹ Yᵀ = L⁻¹ K L⁻ᵀ (K is symmetric).
    let mut y = to_faer(&k);
    drop(k);
    solve_lower_triangular_in_place(l.as_ref(), y.as_mut(), Par::Seq);
    let mut a = y.transpose().to_owned();
    drop(y);
    solve_lower_triangular_in_place(l.as_ref(), a.as_mut(), Par::Seq);
    // Symmetric to rounding; the solver reads the lower triangle only:
    // make it the mean of the two.
    let n = a.nrows();
    for c in 0..n {
        for r in c + 1..n {
            a[(r, c)] = 0.5 * (a[(r, c)] + a[(c, r)]);
        }
    }
    // The factor's pivots are positive, but a badly scaled mass matrix can
    // still overflow the solves.
    let singular = || fail("the mass matrix's factor is singular in double precision");
    if (0..n).any(|c| (c..n).any(|r| !a[(r, c)].is_finite())) {
        return Err(singular());
    }
    let (values, mut gamma) =
        faer_eigen(a.as_ref()).ok_or_else(|| fail("the eigenproblem did not converge"))?;
    solve_upper_triangular_in_place(l.transpose(), gamma.as_mut(), Par::Seq);
    if (0..n).any(|c| (0..n).any(|r| !gamma[(r, c)].is_finite())) {
        return Err(singular());
    }
    Ok((values, gamma))
}

/// The Cholesky factor K = L Lᵀ of the stiffness matrix, for static
/// solutions K y = f (static stiffness, pre-sag), on K's independent
/// blocks where the layout's symmetries split it (`decoupled_blocks`;
/// two parity blocks: a quarter of the work and half the memory of the
/// whole factor). Public for the timing
/// example (crates/sim/examples/eigen_timing.rs).
#[derive(Debug, Clone)]
pub struct StiffnessFactor {
    /// Each block's rows of K (all of them when it does not split) and
    /// its factor L (lower triangle).
    blocks: Vec<(Vec<usize>, Mat<f64>)>,
}

impl StiffnessFactor {
    /// The factor of the stiffness matrix `k` (2M × 2M), or `None` where
    /// it is not positive definite in double precision.
    pub fn new(k: &DMatrix<f64>, m_terms: usize) -> Option<Self> {
        let blocks = decoupled_blocks(&[k], m_terms)
            .into_iter()
            .map(|rows| faer_cholesky(&pick(k, &rows)).map(|l| (rows, l)))
            .collect::<Option<Vec<_>>>()?;
        Some(Self { blocks })
    }

    /// The solution y of K y = f.
    pub fn solve(&self, f: &DVector<f64>) -> DVector<f64> {
        let y = self.solve_columns(&DMatrix::from_column_slice(f.len(), 1, f.as_slice()));
        DVector::from_column_slice(y.as_slice())
    }

    /// The solution Y of K Y = F, column by column.
    pub fn solve_columns(&self, f: &DMatrix<f64>) -> DMatrix<f64> {
        let mut y = zeros(f.nrows(), f.ncols());
        for (rows, l) in &self.blocks {
            let mut b = Mat::<f64>::from_fn(rows.len(), f.ncols(), |i, j| f[(rows[i], j)]);
            solve_lower_triangular_in_place(l.as_ref(), b.as_mut(), Par::Seq);
            solve_upper_triangular_in_place(l.transpose(), b.as_mut(), Par::Seq);
            for j in 0..f.ncols() {
                for (i, &r) in rows.iter().enumerate() {
                    y[(r, j)] = b[(i, j)];
                }
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Catenary;

    /// Whether every column of `vectors` is zero outside one of `blocks`
    /// (exactly: the blocks are solved apart).
    fn each_in_one_block(vectors: &DMatrix<f64>, blocks: &[Vec<usize>]) -> bool {
        vectors.column_iter().all(|col| {
            blocks
                .iter()
                .any(|rows| (0..col.len()).all(|r| col[r] == 0.0 || rows.binary_search(&r).is_ok()))
        })
    }

    /// The blocks of a layout symmetric about midspan and of equal spans
    /// (the baseline: 3 spans of 6 centred droppers) give the full
    /// problem's eigenvalues and (up to sign) mode shapes. Its sine terms
    /// split into the classes that its symmetries leave coupled: the odd
    /// terms m = 1, 5, 7, 11, … (m ≡ ±1 mod 6), the even m ≡ ±2 mod 6,
    /// and each multiple of 3 alone (its sine vanishes at the towers, and
    /// its couplings over each span's six equally spaced droppers cancel)
    /// — each with both wires' terms.
    #[test]
    fn blocks_solve_the_full_problem() {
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
        let blocks = decoupled_blocks(&[&kt], m);
        // Row r is term r % M + 1 of wire r / M.
        let class = |r: usize| {
            let t = r % m + 1;
            if t.is_multiple_of(3) {
                t
            } else {
                t % 2
            }
        };
        assert!(m == 20 && blocks.len() == 8, "{blocks:?}");
        for rows in &blocks {
            assert!(rows.iter().all(|&r| class(r) == class(rows[0])), "{rows:?}");
            let expected = if class(rows[0]) < 3 { 14 } else { 2 };
            assert_eq!(rows.len(), expected, "{rows:?}");
        }
        let (split_values, split_vectors) = symmetric_eigen_with(kt.clone(), m, true).unwrap();
        let (full_values, full_vectors) = symmetric_eigen_with(kt.clone(), m, false).unwrap();
        assert!(each_in_one_block(&split_vectors, &blocks));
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

    /// The generalised problem of a symmetric layout of equal spans with
    /// masses (the modern catenary: 10 spans with clamps and steady arms)
    /// splits into blocks whose modes are the full problem's,
    /// mass-normalised both ways.
    #[test]
    fn generalised_blocks_solve_the_full_problem() {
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
        let blocks = decoupled_blocks(&[&k, &mass], m);
        // Each block has terms of one parity (the layout is symmetric),
        // and the 10 equal spans split each parity further.
        for rows in &blocks {
            assert!(
                rows.iter().all(|&r| (r % m) % 2 == (rows[0] % m) % 2),
                "{rows:?}"
            );
        }
        assert!(blocks.len() > 2, "{} blocks", blocks.len());
        let (sv, sg) = generalised_eigen_with(&k, &mass, m, true).unwrap();
        let (fv, fg) = generalised_eigen_with(&k, &mass, m, false).unwrap();
        assert!(each_in_one_block(&sg, &blocks));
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

    /// K's factor on its blocks solves K y = f as nalgebra's
    /// Cholesky of the whole K does (the factor pancat used before), to
    /// κ(K)·2M·ε relative for the baseline at M = 100, and refuses a K that
    /// is not positive definite.
    #[test]
    fn stiffness_factor_solves_as_the_full_cholesky() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../studies/systems/baseline.json"
        );
        let mut spec =
            crate::SystemSpec::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
        spec.catenary.sine_terms = 100;
        let cat = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
        let m = cat.sine_terms;
        let (k, _) = super::super::modes::energy_matrices(&cat);
        let factor = StiffnessFactor::new(&k, m).unwrap();
        assert!(factor.blocks.len() > 2, "the baseline's K splits");
        let reference = nalgebra::Cholesky::new(k.clone()).unwrap();
        // A point load at 37.3 m on the contact wire, and one on each wire.
        let s = super::super::element::sines(m, cat.length, 37.3);
        let f = DMatrix::from_fn(2 * m, 2, |r, c| match (r < m, c) {
            (false, _) => s[r - m],
            (true, 1) => -s[r],
            _ => 0.0,
        });
        let (ours, theirs) = (factor.solve_columns(&f), reference.solve(&f));
        // Two backward-stable solves differ by about κ(K)·n·ε relative.
        let lambda = nalgebra::SymmetricEigen::new(k.clone()).eigenvalues;
        let kappa = lambda.amax() / lambda.min();
        let tol = kappa * (2 * m) as f64 * f64::EPSILON;
        let err = (&ours - &theirs).amax() / theirs.amax();
        eprintln!("split faer factor against nalgebra's whole one: {err:.1e} (κ(K) = {kappa:.1e}, bound {tol:.1e})");
        assert!(err <= tol, "relative difference {err:e}, bound {tol:e}");
        // One right-hand side alone: the same to rounding (faer's kernels
        // for one column and for several differ in their last bits).
        let y = factor.solve(&f.column(0).into_owned());
        assert!((&y - ours.column(0)).amax() <= 1e-14 * y.amax());
        let indefinite = &k - DMatrix::<f64>::identity(2 * m, 2 * m) * (2.0 * k.amax());
        assert!(StiffnessFactor::new(&indefinite, m).is_none());
    }
}
