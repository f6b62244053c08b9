//! The Riccati and Lyapunov solvers: closed-form cases, random problems up
//! to 50 states, and the errors for bad input and for problems without a
//! stabilising solution.

use crate::common;

use common::{random_problem, rel_diff, Lcg};
use nalgebra::DMatrix;
use pancat_lqr::{gain_cost, lyapunov, lyapunov_dual, solve_care, LqrError, LqrProblem};

fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, v)
}

/// x = r (ã + √(ã² + b² q̃ / r)) / b² with ã = a − b n / r, q̃ = q − n² / r.
fn scalar_solution(a: f64, b: f64, q: f64, r: f64, n: f64) -> f64 {
    let at = a - b * n / r;
    let qt = q - n * n / r;
    r * (at + (at * at + b * b * qt / r).sqrt()) / (b * b)
}

#[test]
fn scalar_closed_form() {
    for &(a, b, q, r, n) in &[
        (1.0, 1.0, 1.0, 1.0, 0.0),
        (-2.0, 0.5, 3.0, 0.1, 0.0),
        (5.0, 2.0, 0.0, 1.0, 0.0), // q = 0, unstable a: x = 2ar/b²
        (0.3, 1.5, 2.0, 4.0, 0.7), // cross term
        (-1e3, 1e-2, 1e4, 1e-5, 0.0),
    ] {
        let sol = solve_care(
            &m(1, 1, &[a]),
            &m(1, 1, &[b]),
            &m(1, 1, &[q]),
            &m(1, 1, &[r]),
            (n != 0.0).then(|| m(1, 1, &[n])).as_ref(),
        )
        .unwrap();
        let x = scalar_solution(a, b, q, r, n);
        assert!(
            ((sol.x[(0, 0)] - x) / x).abs() < 1e-12,
            "a={a} b={b} q={q} r={r} n={n}: {} vs {x}",
            sol.x[(0, 0)]
        );
        let k = (b * x + n) / r;
        assert!(((sol.k[(0, 0)] - k) / k).abs() < 1e-12);
        assert!((sol.closed_loop_poles[0].re - (a - b * k)).abs() < 1e-10 * k.abs().max(1.0));
        assert!(sol.relative_residual < 1e-14, "{}", sol.relative_residual);
    }
}

#[test]
fn double_integrator_closed_form() {
    // ẍ = u, Q = diag(q1, q2), R = r:
    // X = [[x2 x3 / r, x2], [x2, x3]], x2 = √(q1 r), x3 = √(r (2 x2 + q2)).
    for &(q1, q2, r) in &[(1.0, 0.0, 1.0), (4.0, 1.0, 0.25), (1e4, 10.0, 1e-3)] {
        let sol = solve_care(
            &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            &m(2, 1, &[0.0, 1.0]),
            &m(2, 2, &[q1, 0.0, 0.0, q2]),
            &m(1, 1, &[r]),
            None,
        )
        .unwrap();
        let x2 = (q1 * r).sqrt();
        let x3 = (r * (2.0 * x2 + q2)).sqrt();
        let x = m(2, 2, &[x2 * x3 / r, x2, x2, x3]);
        assert!(rel_diff(&sol.x, &x) < 1e-12, "{} vs {x}", sol.x);
        let k = m(1, 2, &[x2 / r, x3 / r]);
        assert!(rel_diff(&sol.k, &k) < 1e-12);
        assert!(sol.relative_residual < 1e-13);
        assert!(sol.closed_loop_poles.iter().all(|l| l.re < 0.0));
    }
}

#[test]
fn two_by_two_oscillator_closed_form() {
    // Undamped oscillator ẍ = −ω² x + u, only the velocity weighted:
    // X = diag(ω² c, c) with c = √(q r) — the (2,2) equation −c²/r + q = 0,
    // the (1,2) one ω² c − ω² c = 0 — and K = [0, c/r]: pure damping.
    let w2 = 9.0;
    let (q, r) = (2.0, 0.5);
    let sol = solve_care(
        &m(2, 2, &[0.0, 1.0, -w2, 0.0]),
        &m(2, 1, &[0.0, 1.0]),
        &m(2, 2, &[0.0, 0.0, 0.0, q]),
        &m(1, 1, &[r]),
        None,
    )
    .unwrap();
    let c = (q * r).sqrt();
    let x = m(2, 2, &[w2 * c, 0.0, 0.0, c]);
    assert!(rel_diff(&sol.x, &x) < 1e-12, "{}", sol.x);
    assert!(rel_diff(&sol.k, &m(1, 2, &[0.0, c / r])) < 1e-12);
}

#[test]
fn random_problems_up_to_50_states() {
    for (seed, n, mm) in [
        (1, 2, 1),
        (2, 5, 2),
        (3, 10, 3),
        (4, 20, 2),
        (5, 35, 4),
        (6, 50, 5),
    ] {
        let (a, b, q, r) = random_problem(seed, n, mm);
        let sol = solve_care(&a, &b, &q, &r, None).unwrap();
        assert!(
            sol.relative_residual < 1e-10,
            "n={n}: {}",
            sol.relative_residual
        );
        assert!(sol.closed_loop_poles.iter().all(|l| l.re < 0.0));
        assert!(rel_diff(&sol.x, &sol.x.transpose()) < 1e-14);
        // X is the cost matrix of its own gain: tr(P_K) = tr(X).
        let p = LqrProblem::new(a.clone(), b.clone(), q.clone(), r.clone(), None).unwrap();
        let c = gain_cost(&p, &sol.k, &DMatrix::identity(n, n)).unwrap();
        assert!(c.stable);
        assert!(
            (c.cost - sol.x.trace()).abs() < 1e-9 * sol.x.trace(),
            "n={n}"
        );
        // Any other stabilising gain costs more.
        let k2 = &sol.k * 1.05;
        let c2 = gain_cost(&p, &k2, &DMatrix::identity(n, n)).unwrap();
        assert!(c2.cost > c.cost);
    }
}

#[test]
fn random_problem_with_cross_term() {
    let (a, b, q, r) = random_problem(11, 12, 3);
    let mut g = Lcg(99);
    // Keep [Q N; Nᵀ R] ⪰ 0: N small against Q and R.
    let n = g.matrix(12, 3) * 0.05;
    let sol = solve_care(&a, &b, &q, &r, Some(&n)).unwrap();
    assert!(sol.relative_residual < 1e-10);
    // Same answer as the problem rewritten without the cross term.
    let rinv = r.clone().try_inverse().unwrap();
    let at = &a - &b * &rinv * n.transpose();
    let qt = &q - &n * &rinv * n.transpose();
    let qt = (&qt + qt.transpose()) * 0.5;
    let sol2 = solve_care(&at, &b, &qt, &r, None).unwrap();
    assert!(rel_diff(&sol.x, &sol2.x) < 1e-10);
}

#[test]
fn unstabilisable_pair_is_an_error() {
    // The unstable mode λ = 1 is not reached by the input.
    let err = solve_care(
        &m(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        &m(2, 1, &[0.0, 1.0]),
        &DMatrix::identity(2, 2),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    match err {
        LqrError::NotStabilisable { re, im, .. } => {
            assert!((re - 1.0).abs() < 1e-12 && im == 0.0, "{re} {im}")
        }
        e => panic!("expected NotStabilisable, got {e}"),
    }
    // A marginal uncontrollable oscillator (±2i) is not stabilisable either.
    let err = solve_care(
        &m(3, 3, &[0.0, 2.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0, -1.0]),
        &m(3, 1, &[0.0, 0.0, 1.0]),
        &DMatrix::identity(3, 3),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(err, LqrError::NotStabilisable { im, .. } if (im.abs() - 2.0).abs() < 1e-9),
        "{err}"
    );
}

#[test]
fn undetectable_pair_is_an_error() {
    // Double integrator with only the velocity weighted: the position mode
    // λ = 0 is invisible to the cost.
    let err = solve_care(
        &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        &m(2, 1, &[0.0, 1.0]),
        &m(2, 2, &[0.0, 0.0, 0.0, 1.0]),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(err, LqrError::NotDetectable { re, .. } if re.abs() < 1e-9),
        "{err}"
    );
    // An undamped oscillator with no state weight: modes ±3i unobserved.
    let err = solve_care(
        &m(2, 2, &[0.0, 1.0, -9.0, 0.0]),
        &m(2, 1, &[0.0, 1.0]),
        &DMatrix::zeros(2, 2),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(err, LqrError::NotDetectable { im, .. } if (im.abs() - 3.0).abs() < 1e-9),
        "{err}"
    );
}

#[test]
fn bad_input_is_an_error() {
    let a = DMatrix::<f64>::identity(2, 2);
    let b = m(2, 1, &[0.0, 1.0]);
    let q = DMatrix::<f64>::identity(2, 2);
    let r = m(1, 1, &[1.0]);
    let e = solve_care(&a, &m(3, 1, &[0.0, 1.0, 0.0]), &q, &r, None).unwrap_err();
    assert!(matches!(e, LqrError::Dimension { .. }), "{e}");
    let e = solve_care(&a, &b, &q, &DMatrix::identity(2, 2), None).unwrap_err();
    assert!(matches!(e, LqrError::Dimension { .. }), "{e}");
    let e = solve_care(&a, &b, &q, &m(1, 1, &[0.0]), None).unwrap_err();
    assert!(matches!(e, LqrError::RNotPositiveDefinite { .. }), "{e}");
    let e = solve_care(&a, &b, &q, &m(1, 1, &[-1.0]), None).unwrap_err();
    assert!(matches!(e, LqrError::RNotPositiveDefinite { .. }), "{e}");
    let e = solve_care(&a, &b, &m(2, 2, &[1.0, 0.5, 0.0, 1.0]), &r, None).unwrap_err();
    assert!(matches!(e, LqrError::NotSymmetric { .. }), "{e}");
    let e = solve_care(&m(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]), &b, &q, &r, None).unwrap_err();
    assert!(matches!(e, LqrError::NonFinite(_)), "{e}");
    // An indefinite Q is not bad input (the solver decides whether a
    // stabilising solution exists): here the unstable mode λ = 1 of the
    // first state is out of the input's reach.
    let e = solve_care(&a, &b, &m(2, 2, &[1.0, 0.0, 0.0, -1e-3]), &r, None).unwrap_err();
    assert!(
        matches!(e, LqrError::NotStabilisable { re, .. } if (re - 1.0).abs() < 1e-12),
        "{e}"
    );
}

#[test]
fn lyapunov_random_residuals() {
    for (seed, n) in [(21, 3), (22, 17), (23, 40)] {
        let mut g = Lcg(seed);
        let a = g.matrix(n, n) * (1.0 / (n as f64).sqrt()) - DMatrix::identity(n, n) * 1.5;
        let mq = g.matrix(n, n);
        let q = mq.transpose() * mq;
        let x = lyapunov(&a, &q).unwrap();
        let res = a.transpose() * &x + &x * &a + &q;
        assert!(
            res.norm() < 1e-12 * (q.norm() + 2.0 * a.norm() * x.norm()),
            "n={n}"
        );
        let w = lyapunov_dual(&a, &q).unwrap();
        let res = &a * &w + &w * a.transpose() + &q;
        assert!(
            res.norm() < 1e-12 * (q.norm() + 2.0 * a.norm() * w.norm()),
            "n={n}"
        );
    }
}
