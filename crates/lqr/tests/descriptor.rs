//! The generalised (descriptor) Riccati equation
//! AᵀXE + EᵀXA − (EᵀXB + N)R⁻¹(BᵀXE + Nᵀ) + Q = 0 against its transformed
//! standard problem, its input rules, and the Riccati problem file.

use crate::common;

use common::{random_problem, rel_diff, Lcg};
use nalgebra::{DMatrix, DVector};
use pancat_lqr::{care, LqrError, LqrProblem, RiccatiSpec};

fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, v)
}

/// The transformed standard problem: E ẋ = Ax + Bu is ẋ = E⁻¹A x + E⁻¹B u
/// with the same weights; its solution Y = EᵀXE, the same gain.
fn check_descriptor(seed: u64, n: usize, mi: usize, e: DMatrix<f64>, cross: bool) {
    let (a, b, q, r) = random_problem(seed, n, mi);
    let nm = cross.then(|| Lcg(seed + 100).matrix(n, mi) * 0.05);
    let pd = LqrProblem::descriptor(
        a.clone(),
        b.clone(),
        q.clone(),
        r.clone(),
        nm.clone(),
        Some(e.clone()),
    )
    .unwrap();
    let sd = care(&pd).unwrap();
    let einv = e.clone().try_inverse().unwrap();
    let ps = LqrProblem::new(&einv * &a, &einv * &b, q, r, nm).unwrap();
    let ss = care(&ps).unwrap();
    let y = e.transpose() * &sd.x * &e;
    assert!(rel_diff(&y, &ss.x) < 1e-10, "seed {seed}: EᵀXE vs Y");
    assert!(rel_diff(&sd.k, &ss.k) < 1e-10, "seed {seed}: K");
    assert!(
        sd.relative_residual <= 1e-12,
        "seed {seed}: {}",
        sd.relative_residual
    );
    for (l1, l2) in sd.closed_loop_poles.iter().zip(&ss.closed_loop_poles) {
        assert!((l1 - l2).norm() < 1e-9 * l2.norm().max(1.0), "{l1} vs {l2}");
    }
    assert!(sd.condition_estimate.is_finite() && sd.condition_estimate > 0.0);
}

#[test]
fn descriptor_form_matches_the_transformed_standard_problem() {
    // A general well-conditioned E.
    let mut g = Lcg(7);
    let e = DMatrix::identity(6, 6) * 2.0 + g.matrix(6, 6) * 0.3;
    check_descriptor(41, 6, 2, e.clone(), false);
    check_descriptor(42, 6, 2, e, true);
    // A mass matrix with entries over four decades (a diagonal E scales the
    // rows of the dynamics) plus coupling.
    let mut e = DMatrix::from_diagonal(&DVector::from_vec(vec![1e-2, 1.0, 10.0, 1e2, 3.0]));
    e[(0, 1)] = 0.3;
    e[(3, 2)] = -2.0;
    check_descriptor(43, 5, 1, e, true);
    // E = I is the standard problem, bit for bit in the gain.
    let (a, b, q, r) = random_problem(44, 4, 1);
    let pd = LqrProblem::descriptor(
        a.clone(),
        b.clone(),
        q.clone(),
        r.clone(),
        None,
        Some(DMatrix::identity(4, 4)),
    )
    .unwrap();
    let ps = LqrProblem::new(a, b, q, r, None).unwrap();
    assert!(rel_diff(&care(&pd).unwrap().x, &care(&ps).unwrap().x) < 1e-13);
}

#[test]
fn descriptor_errors_name_the_rule() {
    let (a, b, q, r) = random_problem(45, 3, 1);
    let e = m(3, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0]);
    let err = LqrProblem::descriptor(a.clone(), b.clone(), q.clone(), r.clone(), None, Some(e))
        .unwrap_err();
    assert!(matches!(err, LqrError::SingularDescriptor { .. }), "{err}");
    let err = LqrProblem::descriptor(
        a.clone(),
        b.clone(),
        q.clone(),
        r.clone(),
        None,
        Some(DMatrix::identity(2, 2)),
    )
    .unwrap_err();
    assert!(
        matches!(err, LqrError::Dimension { ref what, .. } if what == "E"),
        "{err}"
    );
    // Only the Riccati solver takes a descriptor problem.
    let p = LqrProblem::descriptor(a, b, q, r, None, Some(DMatrix::identity(3, 3) * 2.0)).unwrap();
    let err =
        pancat_lqr::gain_cost(&p, &DMatrix::zeros(1, 3), &DMatrix::identity(3, 3)).unwrap_err();
    assert!(err.to_string().contains("E = I"), "{err}");
}

#[test]
fn riccati_file_format_is_checked_field_by_field() {
    let ok = r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 0]], "r": [[1]],
                 "s": [[0], [0]], "e": [[2, 0], [0, 1]]}"#;
    let spec = RiccatiSpec::from_json(ok).unwrap();
    let (p, s) = spec.solve().unwrap();
    assert!(p.is_descriptor());
    assert!(s.relative_residual < 1e-13);
    let bad = |text: &str, want: &str| {
        let e = RiccatiSpec::from_json(text)
            .and_then(|s| s.problem())
            .unwrap_err();
        assert!(e.to_string().contains(want), "{e} (wanted {want})");
    };
    bad(
        r#"{"a": [[0]], "b": [[1]], "q": [[1]], "r": [[1]], "f": 1}"#,
        "unknown field `f`",
    );
    bad(
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1]], "r": [[1]]}"#,
        "q: must be 2×2",
    );
    bad(
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": [[1]], "e": [[1]]}"#,
        "e: must be 2×2",
    );
    bad(
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": [[1]], "n": [[1, 2]]}"#,
        "n: must be 2×1",
    );
    bad(
        r#"{"a": [[0, 1]], "b": [[0]], "q": [[1]], "r": [[1]]}"#,
        "a: must be square",
    );
    bad(
        r#"{"a": [[0, 1], [0]], "b": [[0]], "q": [[1]], "r": [[1]]}"#,
        "a: row 1 has 1 entries",
    );
    bad(
        r#"{"a": [[0, 1], [0, 0]], "b": [[0], [1]], "q": [[1, 0], [0, 1]], "r": [[-1]]}"#,
        "R is not positive definite",
    );
}
