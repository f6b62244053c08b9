//! The five classes of Riccati problems the solver used to refuse although
//! a stabilising solution exists (issue 18).
//!
//! Where a test reproduces an old refusal it also checks that the old
//! criterion — closed-loop poles below −δ with δ = √ε ‖H‖_F, the size of
//! the Hamiltonian — would indeed have refused, so the test can fail for
//! the reason it is about.

use crate::common;

use common::{rel_diff, Lcg};
use nalgebra::{Complex, DMatrix, DVector};
use pancat_lqr::{care, LqrError, LqrProblem, RiccatiWarning};

fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, v)
}

/// The old stability margin δ = √ε ‖H‖_F of a standard problem.
fn old_margin(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    let g = b * r.clone().try_inverse().unwrap() * b.transpose();
    let h2 = 2.0 * a.norm_squared() + g.norm_squared() + q.norm_squared();
    f64::EPSILON.sqrt() * h2.sqrt()
}

fn max_re(poles: &[Complex<f64>]) -> f64 {
    poles.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

// ---- 1. Indefinite Q ----

#[test]
fn indefinite_q_with_a_stabilising_solution_is_solved() {
    // CAREX 2.5 at ε = 1: Q = [−7 −3; −3 0] is indefinite, X = [2 1; 1 1].
    let e = 1.0;
    let a = m(2, 2, &[3.0 - e, 1.0, 4.0, 2.0 - e]);
    let b = m(2, 1, &[1.0, 1.0]);
    let q = m(
        2,
        2,
        &[4.0 * e - 11.0, 2.0 * e - 5.0, 2.0 * e - 5.0, 2.0 * e - 2.0],
    );
    let r = m(1, 1, &[1.0]);
    assert!(q.clone().symmetric_eigen().eigenvalues.min() < -1.0);
    let p = LqrProblem::new(a, b, q, r, None).unwrap();
    let s = care(&p).unwrap();
    assert!(
        rel_diff(&s.x, &m(2, 2, &[2.0, 1.0, 1.0, 1.0])) < 1e-13,
        "{}",
        s.x
    );
    assert!(s.relative_residual < 1e-14);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // The closed loop is A − GX = [−ε −1; 1 −ε]: poles −1 ± i.
    for l in &s.closed_loop_poles {
        assert!((l.re + 1.0).abs() < 1e-12 && (l.im.abs() - 1.0).abs() < 1e-12);
    }

    // An inverse-constructed problem with a known answer: pick B, R, an
    // indefinite symmetric X and a stable F, set A = F + GX and
    // Q = XGX − AᵀX − XA. Then X solves the CARE with A − GX = F stable:
    // it is the stabilising solution, and Q is indefinite.
    let n = 8;
    let mut g = Lcg(31);
    let b = g.matrix(n, 2);
    let r = DMatrix::identity(2, 2) * 0.5;
    let gm = &b * r.clone().try_inverse().unwrap() * b.transpose();
    let mx = g.matrix(n, n);
    let x = (&mx + mx.transpose()) * 0.5;
    let f = g.matrix(n, n) * (1.0 / (n as f64).sqrt()) - DMatrix::identity(n, n) * 2.0;
    let a = &f + &gm * &x;
    let q = &x * &gm * &x - a.transpose() * &x - &x * &a;
    let q = (&q + q.transpose()) * 0.5;
    let qe = q.clone().symmetric_eigen().eigenvalues;
    assert!(qe.min() < 0.0 && qe.max() > 0.0, "Q indefinite");
    assert!(
        x.clone().symmetric_eigen().eigenvalues.min() < 0.0,
        "X indefinite"
    );
    let p = LqrProblem::new(a, b, q, r, None).unwrap();
    let s = care(&p).unwrap();
    assert!(
        rel_diff(&s.x, &x) < 1e-10,
        "‖ΔX‖/‖X‖ = {:e}",
        rel_diff(&s.x, &x)
    );
    assert!(s.relative_residual < 1e-12);
    let fe = pancat_lqr::eigenvalues(&f).unwrap();
    for (l1, l2) in s.closed_loop_poles.iter().zip(&fe) {
        assert!((l1 - l2).norm() < 1e-9, "{l1} vs {l2}");
    }
}

#[test]
fn indefinite_q_is_refused_only_for_the_hamiltonian_s_reason() {
    // Scalar a = 1, b = 1, q = −2: 2x − x² − 2 = 0 has no real root; the
    // Hamiltonian [1 −1; 2 −1] has the eigenvalues ±i.
    let e = pancat_lqr::solve_care(
        &m(1, 1, &[1.0]),
        &m(1, 1, &[1.0]),
        &m(1, 1, &[-2.0]),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, LqrError::HamiltonianOnAxis { im, .. } if (im - 1.0).abs() < 1e-6),
        "{e}"
    );
    assert!(e.to_string().contains("imaginary axis"), "{e}");
    // An indefinite weight with an unstable mode out of the input's reach:
    // the stable subspace is not a graph, and the reason is named.
    let e = pancat_lqr::solve_care(
        &m(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        &m(2, 1, &[0.0, 1.0]),
        &m(2, 2, &[1.0, 0.0, 0.0, -0.5]),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, LqrError::NotStabilisable { re, .. } if (re - 1.0).abs() < 1e-12),
        "{e}"
    );
}

// ---- 2. Badly scaled data ----

#[test]
fn badly_scaled_problem_is_solved_like_its_well_scaled_twin() {
    // A well-scaled problem with an uncontrollable stable mode at −0.25
    // (a closed-loop pole whatever the gain), seen in states x = T z with
    // T = diag(1e-3, 1e-1, 1e1, 1e3), with the cost in other units
    // (Q and R times c = 1e6): entries of A from 1e-6 to 1e6, of Q up to
    // 5e11, ‖H‖ ≈ 5e11.
    let a = m(
        4,
        4,
        &[
            -0.25, 0.0, 0.0, 0.0, //
            1.0, 0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, //
            0.5, -2.0, -1.0, 0.3,
        ],
    );
    let b = m(4, 1, &[0.0, 0.0, 0.0, 1.0]);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 2.0, 1.0, 0.5]));
    let r = m(1, 1, &[1.0]);
    let base =
        care(&LqrProblem::new(a.clone(), b.clone(), q.clone(), r.clone(), None).unwrap()).unwrap();
    let t = DVector::from_vec(vec![1e-3, 1e-1, 1e1, 1e3]);
    let ti = t.map(|v| 1.0 / v);
    // x = T z: A_z = T⁻¹AT, B_z = T⁻¹B; cost c (zᵀ(TQT)z + uᵀRu).
    let c = 1e6;
    let tm = DMatrix::from_diagonal(&t);
    let tim = DMatrix::from_diagonal(&ti);
    let az = &tim * &a * &tm;
    let bz = &tim * &b;
    let qz = &tm * &q * &tm * c;
    let rz = &r * c;
    let entries: Vec<f64> = az
        .iter()
        .chain(bz.iter())
        .chain(qz.iter())
        .chain(rz.iter())
        .map(|v| v.abs())
        .filter(|&v| v > 0.0)
        .collect();
    let (lo, hi) = entries
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    assert!(lo <= 1e-5 && hi >= 1e5, "entries {lo:e} … {hi:e}");
    let delta_old = old_margin(&az, &bz, &qz, &rz);
    let p = LqrProblem::new(az, bz, qz, rz, None).unwrap();
    let s = care(&p).unwrap();
    assert!(s.relative_residual < 1e-12, "{}", s.relative_residual);
    // The same problem: X_z = c T X T, K_z = K T, the same poles.
    let back = &tim * &s.x * &tim / c;
    assert!(rel_diff(&back, &base.x) < 1e-10, "{back} vs {}", base.x);
    assert!(rel_diff(&(&s.k * &tim), &base.k) < 1e-10);
    let slow = s
        .closed_loop_poles
        .iter()
        .find(|l| (l.re + 0.25).abs() < 1e-9)
        .expect("the pole at −0.25");
    assert_eq!(slow.im, 0.0);
    assert!(max_re(&s.closed_loop_poles) < 0.0);
    // The old criterion compared that pole with −δ, δ ≈ 1.5e4.
    assert!(
        delta_old > 1e3 && -0.25 > -delta_old,
        "δ_old = {delta_old:e}"
    );
    // The CAREX case the old solver refused this way: 2.7 (magnetic tape
    // drive) at ε = 1e-6, "a closed-loop pole has Re λ = −0.2501, not below
    // the margin −δ = −1.490e4".
    let e = 1e-6;
    let (a, b) = (
        m(
            4,
            4,
            &[
                0.0,
                0.4,
                0.0,
                0.0, //
                0.0,
                0.0,
                0.345,
                0.0, //
                0.0,
                -0.524 / e,
                -0.465 / e,
                0.262 / e, //
                0.0,
                0.0,
                0.0,
                -1.0 / e,
            ],
        ),
        m(4, 1, &[0.0, 0.0, 0.0, 1.0 / e]),
    );
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 0.0, 1.0, 0.0]));
    let r = m(1, 1, &[1.0]);
    let delta_old = old_margin(&a, &b, &q, &r);
    let s = care(&LqrProblem::new(a, b, q, r, None).unwrap()).unwrap();
    assert!(s.relative_residual <= 1e-10);
    let slow = max_re(&s.closed_loop_poles);
    assert!((slow + 0.2501).abs() < 1e-3, "slowest pole {slow}");
    assert!(
        slow > -delta_old && delta_old > 1e4,
        "δ_old = {delta_old:e}"
    );
}

// ---- 3. Ill-conditioned but solvable ----

#[test]
fn ill_conditioned_problem_is_solved_with_its_conditioning_and_a_warning() {
    // CAREX 2.1 at ε = 1e-6: A = diag(1, −2), B = [ε; 0], the unstable mode
    // nearly out of reach: ‖X‖ ≈ 2e12.
    let eps = 1e-6;
    let c = m(1, 2, &[1.0, 1.0]);
    let p = LqrProblem::new(
        m(2, 2, &[1.0, 0.0, 0.0, -2.0]),
        m(2, 1, &[eps, 0.0]),
        c.transpose() * &c,
        m(1, 1, &[1.0]),
        None,
    )
    .unwrap();
    let s = care(&p).unwrap();
    let sq = (1.0f64 + eps * eps).sqrt();
    let x12 = 1.0 / (2.0 + sq);
    let exact = m(
        2,
        2,
        &[
            (1.0 + sq) / (eps * eps),
            x12,
            x12,
            (1.0 - eps * x12) * (1.0 + eps * x12) / 4.0,
        ],
    );
    assert!((s.x.norm() - 2e12).abs() < 1e9, "‖X‖ = {:e}", s.x.norm());
    assert!(rel_diff(&s.x, &exact) < 1e-12);
    assert!(
        (s.x[(1, 1)] - exact[(1, 1)]).abs() < 1e-9,
        "small entry {}",
        s.x[(1, 1)]
    );
    assert!(s.relative_residual <= 1e-10);
    assert!(s.condition_estimate.is_finite() && s.condition_estimate > 1.0);
    assert!(
        s.warnings.iter().any(
            |w| matches!(w, RiccatiWarning::NearlyUnstabilisable { re, sigma, .. }
            if (re - 1.0).abs() < 1e-12 && *sigma < 1e-6)
        ),
        "{:?}",
        s.warnings
    );
    // A problem ill-conditioned in the strict sense (CAREX 2.2, Arnold &
    // Laub's R = [1+ε 1; 1 1] nearly singular, at ε = 1e-8): κ ≫ 1e8,
    // solved, warned.
    let e = 1e-8;
    let c = m(1, 2, &[10.0, 100.0]);
    let p = LqrProblem::new(
        m(2, 2, &[-0.1, 0.0, 0.0, -0.02]),
        m(2, 2, &[0.1, 0.0, 0.001, 0.01]),
        c.transpose() * &c,
        m(2, 2, &[1.0 + e, 1.0, 1.0, 1.0]),
        None,
    )
    .unwrap();
    let s = care(&p).unwrap();
    assert!(s.relative_residual <= 1e-10);
    assert!(s.condition_estimate > 1e9, "{:e}", s.condition_estimate);
    assert!(s
        .warnings
        .iter()
        .any(|w| matches!(w, RiccatiWarning::IllConditioned { condition_estimate } if *condition_estimate == s.condition_estimate)));
    assert!(s
        .warnings
        .iter()
        .any(|w| w.to_string().contains("condition estimate")));
}

// ---- 4. No false verdict of non-detectability ----

/// A chain of 15 unit masses between two walls (springs k, mass-
/// proportional damping α, so every mode has Re λ = −α/2), a force on the
/// first mass, and a cost on the position and velocity of the middle mass
/// only: the 7 antisymmetric modes (14 eigenvalues) are not seen by the
/// cost — and are stable.
fn mass_chain(
    k: f64,
    alpha: f64,
    w: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nm = 15;
    let n = 2 * nm;
    let mut a = DMatrix::zeros(n, n);
    for i in 0..nm {
        a[(i, nm + i)] = 1.0;
        a[(nm + i, i)] = -2.0 * k;
        if i > 0 {
            a[(nm + i, i - 1)] = k;
        }
        if i + 1 < nm {
            a[(nm + i, i + 1)] = k;
        }
        a[(nm + i, nm + i)] = -alpha;
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(nm, 0)] = 1.0;
    let mut q = DMatrix::zeros(n, n);
    q[(7, 7)] = w;
    q[(nm + 7, nm + 7)] = w;
    (a, b, q, DMatrix::identity(1, 1))
}

#[test]
fn stable_modes_the_cost_does_not_see_do_not_block_the_solution() {
    let (alpha, k, w) = (2.0, 1e4, 1e8);
    let (a, b, q, r) = mass_chain(k, alpha, w);
    let delta_old = old_margin(&a, &b, &q, &r);
    let p = LqrProblem::new(a, b, q, r, None).unwrap();
    let s = care(&p).unwrap();
    assert_eq!(p.n_states(), 30);
    assert!(s.relative_residual <= 1e-10, "{}", s.relative_residual);
    assert!(max_re(&s.closed_loop_poles) < 0.0);
    // The unobserved modes stay where they were: 14 poles at Re λ = −α/2.
    let kept = s
        .closed_loop_poles
        .iter()
        .filter(|l| (l.re + alpha / 2.0).abs() < 1e-6)
        .count();
    assert!(
        kept >= 14,
        "{kept} poles kept at −α/2: {:?}",
        s.closed_loop_poles
    );
    // The old margin called those poles "on the imaginary axis".
    assert!(-alpha / 2.0 > -delta_old, "δ_old = {delta_old:e}");
    // A real undetectable mode on the axis is still refused: pin the chain
    // to nothing (no wall springs at all would need a rigid-body mode), so
    // take the double integrator with a velocity-only cost.
    let e = pancat_lqr::solve_care(
        &m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        &m(2, 1, &[0.0, 1.0]),
        &m(2, 2, &[0.0, 0.0, 0.0, 1.0]),
        &m(1, 1, &[1.0]),
        None,
    )
    .unwrap_err();
    assert!(
        matches!(e, LqrError::NotDetectable { re, .. } if re.abs() < 1e-9),
        "{e}"
    );
}

// ---- 5. Closed-loop poles within rounding of the imaginary axis ----

#[test]
fn near_axis_closed_loop_poles_are_a_warning_not_an_error() {
    // A lightly damped oscillator (ζ = 1e-10) that the cost does not
    // weigh: X = 0, K = 0, the poles −1e-10 ± i stay.
    let d = 1e-10;
    let p = LqrProblem::new(
        m(2, 2, &[-d, 1.0, -1.0, -d]),
        m(2, 1, &[0.0, 1.0]),
        DMatrix::zeros(2, 2),
        m(1, 1, &[1.0]),
        None,
    )
    .unwrap();
    let s = care(&p).unwrap();
    assert!(s.x.norm() < 1e-12, "{}", s.x);
    let near: Vec<_> = s
        .warnings
        .iter()
        .filter_map(|w| match w {
            RiccatiWarning::NearAxisPoles { poles } => Some(poles.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(near.len(), 1, "{:?}", s.warnings);
    assert_eq!(near[0].len(), 2);
    for [re, im] in &near[0] {
        assert!(
            (re + d).abs() < 1e-12 && (im.abs() - 1.0).abs() < 1e-12,
            "{re} {im}"
        );
    }
    assert!(s
        .warnings
        .iter()
        .any(|w| w.to_string().contains("imaginary axis")));

    // The same oscillator, lightly damped and unweighted, beside a plant the
    // cost does weigh and the input drives (a double integrator, which the
    // oscillator also pushes): the gain acts on the plant, the near-axis
    // poles stay, the residual is small, and the warning names them.
    let mut a = DMatrix::zeros(4, 4);
    a.view_mut((0, 0), (2, 2))
        .copy_from(&m(2, 2, &[-d, 3.0, -3.0, -d]));
    a[(2, 3)] = 1.0;
    a[(3, 0)] = 0.5;
    let b = m(4, 1, &[0.0, 0.0, 0.0, 1.0]);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![0.0, 0.0, 4.0, 1.0]));
    let p = LqrProblem::new(a, b, q, m(1, 1, &[1.0]), None).unwrap();
    let s = care(&p).unwrap();
    assert!(s.relative_residual <= 1e-10, "{}", s.relative_residual);
    let near = s
        .warnings
        .iter()
        .find_map(|w| match w {
            RiccatiWarning::NearAxisPoles { poles } => Some(poles.clone()),
            _ => None,
        })
        .expect("a near-axis warning");
    assert_eq!(near.len(), 2, "{near:?}");
    assert!(near
        .iter()
        .all(|[re, im]| (re + d).abs() < 1e-12 && (im.abs() - 3.0).abs() < 1e-12));
    // The double integrator's closed loop (x₂ weight 4, ẋ₂ weight 1):
    // s² + √5 s + 2 (K = [√4, √(2√4 + 1)]), as if the oscillator were not there.
    let mut rest: Vec<_> = s
        .closed_loop_poles
        .iter()
        .filter(|l| l.re < -1e-3)
        .collect();
    rest.sort_by(|a, b| a.im.total_cmp(&b.im));
    assert_eq!(rest.len(), 2);
    let sum = rest[0] + rest[1];
    let prod = rest[0] * rest[1];
    assert!(
        (sum.re + 5f64.sqrt()).abs() < 1e-9 && (prod.re - 2.0).abs() < 1e-9,
        "{sum} {prod}"
    );

    // The CAREX case the old solver refused: 2.8 (Arnold & Laub, Ex. 2) at
    // ε = 1e-6, "a closed-loop pole has Re λ = −4.997e-13, not below the
    // margin −δ = −9.424e-8": now the solution, with the poles named.
    let e = 1e-6;
    let a = m(
        4,
        4,
        &[
            -e, 1.0, 0.0, 0.0, //
            -1.0, -e, 0.0, 0.0, //
            0.0, 0.0, e, 1.0, //
            0.0, 0.0, -1.0, e,
        ],
    );
    let p = LqrProblem::new(
        a,
        DMatrix::from_element(4, 1, 1.0),
        DMatrix::from_element(4, 4, 1.0),
        m(1, 1, &[1.0]),
        None,
    )
    .unwrap();
    let s = care(&p).unwrap();
    assert!(s.relative_residual <= 1e-10, "{}", s.relative_residual);
    assert!(max_re(&s.closed_loop_poles) < 0.0);
    let near = s
        .warnings
        .iter()
        .find_map(|w| match w {
            RiccatiWarning::NearAxisPoles { poles } => Some(poles.clone()),
            _ => None,
        })
        .expect("a near-axis warning");
    assert!(
        near.iter()
            .all(|[re, im]| *re < 0.0 && re.abs() < 1e-10 && (im.abs() - 1.0).abs() < 1e-6),
        "{near:?}"
    );
}
