//! The problem side: what an objective is and what one evaluation returns.
//!
//! Methods ([`crate::method`]) only see the [`Objective`] trait: a point in
//! the design space in, an [`Evaluation`] out. The simulation objective
//! ([`crate::simulation::SimulationObjective`]) is one implementation;
//! [`FnObjective`] wraps a plain function (used to test the methods on
//! Rosenbrock and friends).
//!
//! An evaluation never fails as a Rust error: a point the model rejects, or
//! a run that diverges, is an [`Evaluation`] with `failure` set and the cost
//! [`FAILED_COST`], so every method treats it as a very bad point.

use serde::Serialize;

/// Cost given to a failed evaluation: far above any contact-force figure,
/// yet finite, so that simplex arithmetic and sorting stay well defined.
pub const FAILED_COST: f64 = 1e12;

/// What one speed contributed to an evaluation of a simulation objective.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedOutcome {
    /// Train speed, km/h.
    pub speed_kmh: f64,
    /// The metric (e.g. ΔF) of the pantograph evaluated, N.
    pub metric: f64,
    /// The loss-of-contact penalty added, N.
    pub penalty: f64,
    /// metric + penalty: what the aggregate sees, N.
    pub value: f64,
    /// Contact-force variation max − min, N.
    pub delta_f: f64,
    /// Standard deviation of the contact force, N.
    pub std_force: f64,
    /// Smallest contact force, N.
    pub min_force: f64,
    /// Largest contact force, N.
    pub max_force: f64,
    /// Number of losses of contact.
    pub separations: usize,
    /// Total time out of contact, s.
    pub separation_time: f64,
    /// Smallest and largest actuator force (N), for an active pantograph.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_force: Option<(f64, f64)>,
    /// The filtered statistics, when the metric or a constraint needs them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statistics: Option<pancat_sim::ContactStatistics>,
}

/// The result of evaluating the objective at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The cost the method minimises ([`FAILED_COST`] when failed).
    pub cost: f64,
    /// Total loss-of-contact penalty included in the cost, N (0 for
    /// objectives without one).
    pub penalty: f64,
    /// Per-speed detail (empty for objectives that are not simulations).
    pub speeds: Vec<SpeedOutcome>,
    /// Simulations run for this evaluation.
    pub simulations: usize,
    /// Why the point failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

impl Evaluation {
    /// A successful evaluation with a plain cost.
    pub fn ok(cost: f64) -> Self {
        Evaluation {
            cost,
            penalty: 0.0,
            speeds: Vec::new(),
            simulations: 0,
            failure: None,
        }
    }

    /// A failed evaluation.
    pub fn failed(reason: impl Into<String>, simulations: usize) -> Self {
        Evaluation {
            cost: FAILED_COST,
            penalty: 0.0,
            speeds: Vec::new(),
            simulations,
            failure: Some(reason.into()),
        }
    }

    /// Whether it failed.
    pub fn is_failed(&self) -> bool {
        self.failure.is_some()
    }
}

/// A function to minimise over a box. `Sync` so that a grid can evaluate
/// points in parallel.
pub trait Objective: Sync {
    /// Evaluates the objective at `x` (one value per design variable, inside
    /// the bounds). Must not panic on any finite input.
    fn evaluate(&self, x: &[f64]) -> Evaluation;

    /// Evaluates every point of `xs`, in order: what [`Objective::evaluate`]
    /// gives for each (by default in parallel on rayon's pool). An
    /// objective that takes several points at once faster (the
    /// simulations' runs in lanes: [`crate::simulation::evaluate_systems`])
    /// gives the same this way.
    fn evaluate_many(&self, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        use rayon::prelude::*;
        xs.par_iter().map(|x| self.evaluate(x)).collect()
    }
}

/// An [`Objective`] from a plain function; a non-finite value is a failed
/// evaluation.
pub struct FnObjective<F>(pub F);

impl<F: Fn(&[f64]) -> f64 + Sync> Objective for FnObjective<F> {
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let c = (self.0)(x);
        if c.is_finite() {
            Evaluation::ok(c)
        } else {
            Evaluation::failed(format!("non-finite value {c}"), 0)
        }
    }
}
