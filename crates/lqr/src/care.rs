//! The continuous-time algebraic Riccati equation (CARE)
//!
//! ```text
//! AᵀX + XA − (XB + N) R⁻¹ (BᵀX + Nᵀ) + Q = 0
//! ```
//!
//! for its stabilising solution X (A − BK stable, K = R⁻¹(BᵀX + Nᵀ)).
//!
//! Method:
//!
//! 1. The cross term is folded in (Ã = A − BR⁻¹Nᵀ, Q̃ = Q − NR⁻¹Nᵀ,
//!    G = BR⁻¹Bᵀ) and the Hamiltonian H = [Ã, −G; −Q̃, −Ãᵀ] formed.
//! 2. Its matrix sign function S = sign(H) by the Newton iteration
//!    Z ← (Z/c + c Z⁻¹)/2 with Byers' determinant scaling c = |det Z|^{1/2n}
//!    (switched off once the relative step is below 1e-2). The iteration
//!    breaks down or does not converge when H has eigenvalues on the
//!    imaginary axis.
//! 3. The stable invariant subspace is the null space of S + I, spanned by
//!    [I; X]: X solves the overdetermined [S₁₂; S₂₂ + I] X = −[S₁₁ + I; S₂₁]
//!    (least squares by SVD). A rank-deficient left side means the subspace
//!    is not a graph (no stabilising solution).
//! 4. Newton–Kleinman refinement in correction form: with K and
//!    A_K = A − BK from the current X, solve A_Kᵀ Δ + Δ A_K + Res(X) = 0
//!    (Bartels–Stewart) and set X ← X + Δ, while the relative residual
//!    falls.
//! 5. Check: every closed-loop pole must have Re λ < −δ with
//!    δ = √ε ‖H‖_F (poles on the imaginary axis otherwise slip through).
//!
//! On failure the PBH tests classify the cause: a mode with Re λ ≥ −δ that
//! B cannot move ([`LqrError::NotStabilisable`]), or a mode with
//! |Re λ| ≤ δ that Q̃ does not see ([`LqrError::NotDetectable`]); otherwise
//! [`LqrError::NoStabilisingSolution`] says which step failed.

use nalgebra::{Complex, DMatrix, SVD};

use crate::error::LqrError;
use crate::linalg::{eigenvalues, max_iter, min_singular_value_complex, sym};
use crate::lyapunov::lyapunov;
use crate::problem::LqrProblem;

/// Settings of the Riccati solver. The defaults suit problems up to a few
/// hundred states.
#[derive(Debug, Clone, PartialEq)]
pub struct RiccatiOptions {
    /// Cap on the sign-function iterations (default 100; typical 10–25).
    pub max_sign_iterations: usize,
    /// Relative step ‖Z_{k+1} − Z_k‖_F / ‖Z_{k+1}‖_F at which the sign
    /// iteration stops (default 1e-12; it also stops once it stagnates
    /// below 1e-6).
    pub sign_tolerance: f64,
    /// Cap on the Newton–Kleinman correction steps (default 10).
    pub max_newton_steps: usize,
}

impl Default for RiccatiOptions {
    fn default() -> Self {
        RiccatiOptions {
            max_sign_iterations: 100,
            sign_tolerance: 1e-12,
            max_newton_steps: 10,
        }
    }
}

/// The stabilising solution of a CARE and what comes with it.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// The stabilising solution X (n×n, symmetric, positive semidefinite
    /// for a detectable problem). The optimal cost from x₀ is x₀ᵀ X x₀.
    pub x: DMatrix<f64>,
    /// The optimal gain K = R⁻¹(BᵀX + Nᵀ), m×n; the control is u = −K x.
    pub k: DMatrix<f64>,
    /// Eigenvalues of A − BK, sorted by real part, 1/s.
    pub closed_loop_poles: Vec<Complex<f64>>,
    /// ‖Res(X)‖_F / (‖Q‖_F + 2‖AᵀX‖_F + ‖(XB + N)K‖_F).
    pub relative_residual: f64,
    /// −max Re λ(A − BK), 1/s (> δ, see the module docs).
    pub stability_margin: f64,
    /// The margin δ = √ε ‖H‖_F the poles were checked against, 1/s.
    pub required_margin: f64,
    /// Sign-function iterations taken.
    pub sign_iterations: usize,
    /// Newton–Kleinman correction steps accepted.
    pub newton_steps: usize,
}

/// Solves the CARE of `p` with default options.
pub fn care(p: &LqrProblem) -> Result<RiccatiSolution, LqrError> {
    care_with(p, &RiccatiOptions::default())
}

/// Convenience: checks the matrices ([`LqrProblem::new`]) and solves.
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution, LqrError> {
    let p = LqrProblem::new(a.clone(), b.clone(), q.clone(), r.clone(), n.cloned())?;
    care(&p)
}

/// Solves the CARE of `p`.
pub fn care_with(p: &LqrProblem, opts: &RiccatiOptions) -> Result<RiccatiSolution, LqrError> {
    let n = p.n_states();
    if n == 0 {
        return Ok(RiccatiSolution {
            x: DMatrix::zeros(0, 0),
            k: DMatrix::zeros(p.n_inputs(), 0),
            closed_loop_poles: Vec::new(),
            relative_residual: 0.0,
            stability_margin: f64::INFINITY,
            required_margin: 0.0,
            sign_iterations: 0,
            newton_steps: 0,
        });
    }
    let h = hamiltonian(p);
    let hnorm = h.norm();
    let delta = f64::EPSILON.sqrt() * hnorm;
    let (s, sign_iterations) = match sign_function(&h, opts) {
        Ok(s) => s,
        Err(reason) => return Err(diagnose(p, delta, reason)),
    };
    let x0 = match graph_solution(&s, n) {
        Ok(x) => x,
        Err(reason) => return Err(diagnose(p, delta, reason)),
    };
    let (x, newton_steps) = newton_refine(p, x0, opts.max_newton_steps);
    if !x.iter().all(|v| v.is_finite()) {
        return Err(diagnose(
            p,
            delta,
            "the solution has non-finite entries".into(),
        ));
    }
    let k = p.gain(&x);
    let poles = eigenvalues(&p.closed_loop(&k))?;
    let max_re = poles.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    if max_re.is_nan() || max_re >= -delta {
        return Err(diagnose(
            p,
            delta,
            format!(
                "a closed-loop pole has Re λ = {max_re:.3e}, not below the margin −δ = {:.3e}",
                -delta
            ),
        ));
    }
    let (_, relative_residual) = p.residual(&x);
    Ok(RiccatiSolution {
        x,
        k,
        closed_loop_poles: poles,
        relative_residual,
        stability_margin: -max_re,
        required_margin: delta,
        sign_iterations,
        newton_steps,
    })
}

/// H = [Ã, −G; −Q̃, −Ãᵀ].
fn hamiltonian(p: &LqrProblem) -> DMatrix<f64> {
    let n = p.n_states();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&p.a_tilde);
    h.view_mut((0, n), (n, n)).copy_from(&(-&p.g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-&p.q_tilde));
    h.view_mut((n, n), (n, n))
        .copy_from(&(-p.a_tilde.transpose()));
    h
}

/// The matrix sign function by the scaled Newton iteration. `Err` carries
/// the reason it failed.
fn sign_function(h: &DMatrix<f64>, opts: &RiccatiOptions) -> Result<(DMatrix<f64>, usize), String> {
    let dim = h.nrows();
    let mut z = h.clone();
    let mut scaling = true;
    let mut prev = f64::INFINITY;
    for it in 1..=opts.max_sign_iterations {
        let lu = z.clone().lu();
        let u = lu.u();
        let mut logdet = 0.0;
        for i in 0..dim {
            let d = u[(i, i)].abs();
            if d == 0.0 || !d.is_finite() {
                return Err(format!(
                    "the sign iteration met a singular iterate at step {it} (the Hamiltonian has an eigenvalue on the imaginary axis)"
                ));
            }
            logdet += d.ln();
        }
        let zinv = lu
            .try_inverse()
            .ok_or_else(|| format!("the sign iteration met a singular iterate at step {it}"))?;
        let c = if scaling {
            (logdet / dim as f64).exp()
        } else {
            1.0
        };
        let znew = (&z / c + zinv * c) * 0.5;
        if !znew.iter().all(|v| v.is_finite()) {
            return Err(format!("the sign iteration overflowed at step {it}"));
        }
        let diff = (&znew - &z).norm() / znew.norm();
        z = znew;
        if diff < 1e-2 {
            scaling = false;
        }
        if diff <= opts.sign_tolerance || (diff <= 1e-6 && diff >= 0.5 * prev) {
            return Ok((z, it));
        }
        prev = diff;
    }
    Err(format!(
        "the sign iteration did not converge in {} steps (eigenvalues of the Hamiltonian on or near the imaginary axis)",
        opts.max_sign_iterations
    ))
}

/// X from the sign function: [S₁₂; S₂₂ + I] X = −[S₁₁ + I; S₂₁].
fn graph_solution(s: &DMatrix<f64>, n: usize) -> Result<DMatrix<f64>, String> {
    let mut m = DMatrix::zeros(2 * n, n);
    let mut rhs = DMatrix::zeros(2 * n, n);
    m.view_mut((0, 0), (n, n))
        .copy_from(&s.view((0, n), (n, n)));
    m.view_mut((n, 0), (n, n))
        .copy_from(&(s.view((n, n), (n, n)) + DMatrix::<f64>::identity(n, n)));
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(s.view((0, 0), (n, n)) + DMatrix::<f64>::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-s.view((n, 0), (n, n))));
    let svd = SVD::try_new(m, true, true, f64::EPSILON, max_iter(2 * n))
        .ok_or_else(|| "the SVD of the stable subspace did not converge".to_string())?;
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smin.is_nan() || smin <= 1e-12 * smax {
        return Err(format!(
            "the stable invariant subspace of the Hamiltonian is not of the form [I; X] (σ_min/σ_max = {:.2e})",
            smin / smax
        ));
    }
    let x = svd
        .solve(&rhs, 0.0)
        .map_err(|e| format!("least-squares solve failed: {e}"))?;
    Ok(sym(&x))
}

/// Newton–Kleinman refinement in correction form; keeps the best iterate.
fn newton_refine(p: &LqrProblem, x0: DMatrix<f64>, max_steps: usize) -> (DMatrix<f64>, usize) {
    let (mut res, mut rel) = p.residual(&x0);
    let mut x = x0;
    let mut steps = 0;
    for _ in 0..max_steps {
        if rel <= 4.0 * f64::EPSILON {
            break;
        }
        let k = p.gain(&x);
        let ak = p.closed_loop(&k);
        let Ok(delta) = lyapunov(&ak, &res) else {
            break;
        };
        let xn = sym(&(&x + delta));
        let (res_n, rel_n) = p.residual(&xn);
        if rel_n.is_nan() || rel_n >= rel {
            break;
        }
        let progress = rel_n / rel;
        x = xn;
        res = res_n;
        rel = rel_n;
        steps += 1;
        if progress > 0.5 {
            break;
        }
    }
    (x, steps)
}

/// Classifies a failure by the PBH tests on (Ã, B) and (Q̃, Ã).
fn diagnose(p: &LqrProblem, delta: f64, reason: String) -> LqrError {
    let n = p.n_states();
    let eig = match eigenvalues(&p.a_tilde) {
        Ok(e) => e,
        Err(_) => return LqrError::NoStabilisingSolution(reason),
    };
    let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let a_c = to_c(&p.a_tilde);
    let nb = (p.a_tilde.norm_squared() + p.b.norm_squared())
        .sqrt()
        .max(f64::MIN_POSITIVE);
    let nq = (p.a_tilde.norm_squared() + p.q_tilde.norm_squared())
        .sqrt()
        .max(f64::MIN_POSITIVE);
    let mut ctrb: Option<(Complex<f64>, f64)> = None;
    let mut obs: Option<(Complex<f64>, f64)> = None;
    for &l in eig.iter().filter(|l| l.im >= 0.0) {
        let shifted = &a_c - DMatrix::<Complex<f64>>::identity(n, n) * l;
        if l.re >= -delta {
            let mut m = DMatrix::zeros(n, n + p.n_inputs());
            m.view_mut((0, 0), (n, n)).copy_from(&shifted);
            m.view_mut((0, n), (n, p.n_inputs())).copy_from(&to_c(&p.b));
            if let Ok(s) = min_singular_value_complex(&m) {
                let s = s / nb;
                if ctrb.is_none() || ctrb.is_some_and(|(_, best)| s < best) {
                    ctrb = Some((l, s));
                }
            }
        }
        if l.re.abs() <= delta {
            let mut m = DMatrix::zeros(2 * n, n);
            m.view_mut((0, 0), (n, n)).copy_from(&shifted);
            m.view_mut((n, 0), (n, n)).copy_from(&to_c(&p.q_tilde));
            if let Ok(s) = min_singular_value_complex(&m) {
                let s = s / nq;
                if obs.is_none() || obs.is_some_and(|(_, best)| s < best) {
                    obs = Some((l, s));
                }
            }
        }
    }
    const PBH_TOL: f64 = 1e-8;
    if let Some((l, sigma)) = ctrb.filter(|&(_, s)| s <= PBH_TOL) {
        return LqrError::NotStabilisable {
            re: l.re,
            im: l.im,
            sigma,
        };
    }
    if let Some((l, sigma)) = obs.filter(|&(_, s)| s <= PBH_TOL) {
        return LqrError::NotDetectable {
            re: l.re,
            im: l.im,
            sigma,
        };
    }
    let mut msg = reason;
    if let Some((l, s)) = ctrb {
        msg.push_str(&format!(
            "; least controllable mode with Re λ ≥ −δ: λ = {:.4e}{:+.4e}i (relative PBH σ_min {s:.2e})",
            l.re, l.im
        ));
    }
    if let Some((l, s)) = obs {
        msg.push_str(&format!(
            "; least observable mode near the imaginary axis: λ = {:.4e}{:+.4e}i (relative PBH σ_min {s:.2e})",
            l.re, l.im
        ));
    }
    LqrError::NoStabilisingSolution(msg)
}
