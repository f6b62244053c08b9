//! Nelder–Mead, by argmin, on the sine-transformed box.
//!
//! argmin's [`NelderMead`] searches an unbounded vector `u` (by default run
//! as [`SpeculativeNelderMead`], the same iterates to the bit with the
//! candidate points evaluated at once on rayon's pool, see
//! [`super::speculative`]; [`Simplex`] picks the implementation); the cost
//! function maps `u` into the box with [`DesignSpace::to_bounded`]
//! (`x = lo + (hi − lo)(sin u + 1)/2`, see [`crate::bounds`]) before the
//! objective sees it. Every evaluation is recorded in the [`Tracker`] with
//! its bounded `x`. The starting simplex is the start point and, for each
//! variable, the start point moved by `step × range` of that variable
//! (up, or down where up would leave the box), mapped back to `u`.
//!
//! argmin stops when the standard deviation of the simplex's costs falls
//! below the tolerance ("Solver converged") or at the iteration limit
//! ("Maximum number of iterations reached"); both are outcomes.

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;

use crate::bounds::DesignSpace;
use crate::error::OptimizeError;
use crate::method::speculative::{BatchCost, SpeculativeNelderMead, StepCounts};
use crate::method::NelderMeadSettings;
use crate::problem::{Evaluation, Objective};
use crate::state::{Stage, Tracker};

/// Starting-simplex size when neither the settings nor a grid give one.
pub const DEFAULT_INITIAL_STEP: f64 = 0.25;

/// The argmin problem: the objective seen through the box transformation.
struct BoxedCost<'a, 'p> {
    objective: &'a dyn Objective,
    space: &'a DesignSpace,
    tracker: &'a Tracker<'p>,
}

impl CostFunction for BoxedCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> Result<f64, ArgminError> {
        // Never an Err: argmin's Nelder–Mead unwraps the costs of its
        // starting simplex. A bad point is a failed evaluation instead.
        Ok(self.commit(BatchCost::evaluate(self, u)))
    }
}

impl BatchCost for BoxedCost<'_, '_> {
    type Pending = (Vec<f64>, Evaluation);

    fn evaluate(&self, u: &[f64]) -> Self::Pending {
        let x = self.space.to_bounded(u);
        // A cancelled search evaluates nothing more: every point fails,
        // the simplex's costs become equal and argmin stops at once.
        let e = if self.tracker.progress().cancelled() {
            Evaluation::failed("cancelled", 0)
        } else if x.iter().all(|v| v.is_finite()) {
            self.objective.evaluate(&x)
        } else {
            Evaluation::failed("the simplex left the finite numbers", 0)
        };
        (x, e)
    }

    fn commit(&self, (x, e): Self::Pending) -> f64 {
        self.tracker.record(Stage::NelderMead, x, e)
    }

    /// The points the objective can take go to it together
    /// ([`Objective::evaluate_many`]); each point's evaluation is as alone.
    fn evaluate_many(&self, us: &[Vec<f64>]) -> Vec<Self::Pending> {
        let xs: Vec<Vec<f64>> = us.iter().map(|u| self.space.to_bounded(u)).collect();
        if self.tracker.progress().cancelled()
            || xs.iter().any(|x| !x.iter().all(|v| v.is_finite()))
        {
            return us.iter().map(|u| BatchCost::evaluate(self, u)).collect();
        }
        let evaluations = self.objective.evaluate_many(&xs);
        xs.into_iter().zip(evaluations).collect()
    }
}

/// Which implementation runs the simplex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Simplex {
    /// argmin's [`NelderMead`], one point at a time (the reference).
    Argmin,
    /// [`SpeculativeNelderMead`]: argmin's iterates, candidates evaluated
    /// at once (as many as rayon has threads, at most 4).
    #[default]
    Speculative,
}

/// What the simplex search reports.
#[derive(Debug, Clone, PartialEq)]
pub struct NelderMeadOutcome {
    /// argmin's termination reason, as text.
    pub termination: String,
    /// Iterations made.
    pub iterations: u64,
    /// Evaluations made.
    pub evaluations: usize,
    /// The best point argmin reports (bounded coordinates), if any.
    pub best_x: Option<Vec<f64>>,
    /// Its cost.
    pub best_cost: f64,
    /// The steps taken and the speculative work (the speculative solver
    /// only).
    pub steps: Option<StepCounts>,
}

/// The starting simplex around `x0` (bounded coordinates), as `u` vectors;
/// `steps[i]` is the move of variable `i` as a fraction of its range.
pub fn initial_simplex(space: &DesignSpace, x0: &[f64], steps: &[f64]) -> Vec<Vec<f64>> {
    let mut simplex = vec![space.to_unbounded(x0)];
    for (i, v) in space.variables.iter().enumerate() {
        let h = steps[i] * (v.upper - v.lower);
        let mut x = x0.to_vec();
        // Up if that stays in the box, else down; else to the farther bound.
        x[i] = if x0[i] + h <= v.upper {
            x0[i] + h
        } else if x0[i] - h >= v.lower {
            x0[i] - h
        } else if v.upper - x0[i] >= x0[i] - v.lower {
            v.upper
        } else {
            v.lower
        };
        simplex.push(space.to_unbounded(&x));
    }
    simplex
}

/// Runs Nelder–Mead from `x0` with starting-simplex sizes `steps` (one per
/// variable, fractions of its range, in (0, 1]), by the default
/// [`Simplex`].
pub fn run(
    objective: &dyn Objective,
    space: &DesignSpace,
    x0: &[f64],
    steps: &[f64],
    settings: &NelderMeadSettings,
    tracker: &Tracker<'_>,
) -> Result<NelderMeadOutcome, OptimizeError> {
    run_with(
        Simplex::default(),
        objective,
        space,
        x0,
        steps,
        settings,
        tracker,
    )
}

/// [`run`] by the given implementation.
pub fn run_with(
    simplex: Simplex,
    objective: &dyn Objective,
    space: &DesignSpace,
    x0: &[f64],
    steps: &[f64],
    settings: &NelderMeadSettings,
    tracker: &Tracker<'_>,
) -> Result<NelderMeadOutcome, OptimizeError> {
    settings.check("method.nelder_mead")?;
    tracker.progress().stage("nelder-mead", None);
    let before = tracker.evaluations();
    let problem = BoxedCost {
        objective,
        space,
        tracker,
    };
    let solver_error = |e: ArgminError| OptimizeError::Solver(e.to_string());
    let simplex0 = initial_simplex(space, x0, steps);
    let (termination, iterations, best_u, best_cost, steps) = match simplex {
        Simplex::Argmin => {
            let solver = NelderMead::new(simplex0)
                .with_sd_tolerance(settings.tolerance)
                .map_err(solver_error)?;
            let result = Executor::new(problem, solver)
                .configure(|state| state.max_iters(settings.max_iters))
                .run()
                .map_err(solver_error)?;
            let state = result.state();
            (
                state.get_termination_reason().map(|r| r.text().to_string()),
                state.get_iter(),
                state.get_best_param().cloned(),
                state.get_best_cost(),
                None,
            )
        }
        Simplex::Speculative => {
            let solver =
                SpeculativeNelderMead::new(simplex0, settings.tolerance).map_err(solver_error)?;
            let result = Executor::new(problem, solver)
                .configure(|state| state.max_iters(settings.max_iters))
                .run()
                .map_err(solver_error)?;
            let state = result.state();
            (
                state.get_termination_reason().map(|r| r.text().to_string()),
                state.get_iter(),
                state.get_best_param().cloned(),
                state.get_best_cost(),
                Some(result.solver().counts()),
            )
        }
    };
    Ok(NelderMeadOutcome {
        termination: termination.unwrap_or_else(|| "Running".to_string()),
        iterations,
        evaluations: tracker.evaluations() - before,
        best_x: best_u.map(|u| space.to_bounded(&u)),
        best_cost,
        steps,
    })
}
