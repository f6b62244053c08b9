//! A speculative Nelder–Mead: argmin's [`NelderMead`] step for step, with
//! the points it may need next evaluated at once on rayon's pool.
//!
//! argmin's Nelder–Mead evaluates one point at a time: the reflection, then
//! — depending on its cost — the expansion or one of the two contractions,
//! or a shrink of the whole simplex. All three follow-up points are known
//! before the reflection's cost is: the expansion `x₀ + γ(x_r − x₀)`, the
//! outside contraction `x₀ + ρ(x_r − x₀)` and the inside contraction
//! `x₀ + ρ(x_w − x₀)` (`x₀` the centroid, `x_w` the worst point). So
//! [`SpeculativeNelderMead`] evaluates the reflection together with up to
//! `width − 1` of them (by default one fewer than rayon's threads, at most
//! three), then takes argmin's decision with argmin's comparisons and
//! tie-breaks. The starting simplex and a shrink's points do not depend on
//! each other's costs and are evaluated all at once as well.
//!
//! Only the evaluations argmin's solver would make are *committed*
//! ([`BatchCost::commit`], in argmin's order); a speculative evaluation the
//! decision does not use is dropped unrecorded (counted in
//! [`StepCounts::unused`]). The simplex, the iterates, the history and the
//! best point are therefore those of argmin's [`NelderMead`] to the bit,
//! whatever the width or the thread count; only the wall time changes (and
//! the CPU time, by the unused evaluations). The arithmetic is argmin's:
//! the same `argmin_math` operations in the same order (centroid as a fold
//! from the best point, then a multiplication by `1/n`; α = 1, γ = 2,
//! ρ = σ = 0.5), and the same stable sort by cost.
//!
//! What it costs: the unused evaluations' CPU time. On passive-170 from
//! its initial point (115 evaluations, tests/speculative.rs) two threads
//! take 86 rounds instead of 115 for 37 unused evaluations (+32 % CPU in
//! the simplex), four threads 63 rounds for 138. That pays when the
//! threads have cores to themselves; on a machine already oversubscribed
//! it does not: measured on the shared 2-core machine at load 5–7, the
//! simplex took 198–231 ms speculatively against 120–127 ms by argmin's
//! solver (criterion, `nelder_mead_*_two_threads`). One thread
//! (`--threads 1`) speculates nothing.
//!
//! The solver runs under argmin's [`argmin::core::Executor`], which keeps
//! the iteration limit, the best point and the termination, as for
//! argmin's own solver.
//!
//! [`NelderMead`]: argmin::solver::neldermead::NelderMead

use argmin::core::{
    Error as ArgminError, IterState, Problem, Solver, TerminationReason, TerminationStatus, KV,
};
use argmin_math::{ArgminAdd, ArgminMul, ArgminSub};
use rayon::prelude::*;

/// A cost function whose evaluation and recording are separate, so that
/// points can be evaluated speculatively in parallel and only the ones
/// used recorded, in order.
pub trait BatchCost: Sync {
    /// An evaluated point, not yet recorded.
    type Pending: Send;
    /// Evaluates the point `u` (no side effects beyond the evaluation).
    fn evaluate(&self, u: &[f64]) -> Self::Pending;
    /// Records an evaluation the search uses and returns its cost.
    fn commit(&self, pending: Self::Pending) -> f64;
    /// [`BatchCost::evaluate`] of every point of `us`, in order (by
    /// default in parallel on rayon's pool).
    fn evaluate_many(&self, us: &[Vec<f64>]) -> Vec<Self::Pending> {
        us.par_iter().map(|u| self.evaluate(u)).collect()
    }
}

/// What the simplex did, step by step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepCounts {
    /// Iterations that took the reflection.
    pub reflections: usize,
    /// Iterations that tried an expansion.
    pub expansions: usize,
    /// Iterations that took an outside contraction.
    pub outside_contractions: usize,
    /// Iterations that took an inside contraction.
    pub inside_contractions: usize,
    /// Iterations that shrank the simplex.
    pub shrinks: usize,
    /// Speculative evaluations made and not used (not recorded).
    pub unused: usize,
    /// Rounds of evaluation: each a batch evaluated at once, or one point.
    pub rounds: usize,
}

/// The follow-up points of an iteration, in the order they are speculated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Follow {
    Inside,
    Outside,
    Expansion,
}

/// Speculation order, by how often each follow-up is needed. From the
/// initial points of the study files (tests/speculative.rs): passive-170
/// 25 inside contractions, 15 expansions, 8 outside contractions and 14
/// plain reflections in 62 iterations; active-170 5 / 4 / 1 / 1;
/// statistical-min-ideal 12 / 7 / 5 / 6.
const ORDER: [Follow; 3] = [Follow::Inside, Follow::Expansion, Follow::Outside];

const ALPHA: f64 = 1.0;
const GAMMA: f64 = 2.0;
const RHO: f64 = 0.5;
const SIGMA: f64 = 0.5;

type State = IterState<Vec<f64>, (), (), (), (), f64>;

/// argmin's Nelder–Mead with speculative parallel evaluation (module docs).
#[derive(Debug, Clone)]
pub struct SpeculativeNelderMead {
    params: Vec<(Vec<f64>, f64)>,
    sd_tolerance: f64,
    width: Option<usize>,
    counts: StepCounts,
}

impl SpeculativeNelderMead {
    /// The solver for the starting simplex `params` (n + 1 points in n
    /// dimensions) and argmin's `sd_tolerance` (≥ 0).
    pub fn new(params: Vec<Vec<f64>>, sd_tolerance: f64) -> Result<Self, ArgminError> {
        if sd_tolerance.is_nan() || sd_tolerance < 0.0 {
            return Err(ArgminError::msg(
                "`Nelder-Mead`: sd_tolerance must be >= 0.",
            ));
        }
        Ok(SpeculativeNelderMead {
            params: params.into_iter().map(|p| (p, f64::NAN)).collect(),
            sd_tolerance,
            width: None,
            counts: StepCounts::default(),
        })
    }

    /// Points evaluated at once per iteration: 1 (sequential, as argmin) to
    /// 4 (the reflection and all three follow-ups). Default: rayon's thread
    /// count, at most 4.
    pub fn with_width(mut self, width: usize) -> Self {
        self.width = Some(width.clamp(1, 4));
        self
    }

    /// What the simplex did so far.
    pub fn counts(&self) -> StepCounts {
        self.counts
    }

    fn width(&self) -> usize {
        self.width
            .unwrap_or_else(|| rayon::current_num_threads().clamp(1, 4))
    }

    fn sort(&mut self) {
        self.params
            .sort_by(|a, b| a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal));
    }

    fn centroid(&self) -> Vec<f64> {
        let n = self.params.len() - 1;
        self.params
            .iter()
            .take(n)
            .skip(1)
            .fold(self.params[0].0.clone(), |acc, p| acc.add(&p.0))
            .mul(&(1.0 / (n as f64)))
    }

    /// Evaluates `points` at once and returns them in order, not committed.
    fn batch<O: BatchCost>(
        &mut self,
        problem: &Problem<O>,
        points: &[Vec<f64>],
    ) -> Result<Vec<O::Pending>, ArgminError> {
        let o = inner(problem)?;
        self.counts.rounds += 1;
        Ok(if points.len() == 1 {
            vec![o.evaluate(&points[0])]
        } else {
            o.evaluate_many(points)
        })
    }
}

fn inner<O>(problem: &Problem<O>) -> Result<&O, ArgminError> {
    problem
        .problem
        .as_ref()
        .ok_or_else(|| ArgminError::msg("`Nelder-Mead`: the problem is gone"))
}

/// Commits one evaluation, counted as argmin counts its cost calls.
fn commit<O: BatchCost>(problem: &mut Problem<O>, p: O::Pending) -> Result<f64, ArgminError> {
    problem.problem("cost_count", |o| Ok(o.commit(p)))
}

impl<O: BatchCost> Solver<O, State> for SpeculativeNelderMead {
    fn name(&self) -> &str {
        "Nelder-Mead method (speculative)"
    }

    fn init(
        &mut self,
        problem: &mut Problem<O>,
        state: State,
    ) -> Result<(State, Option<KV>), ArgminError> {
        let points: Vec<Vec<f64>> = self.params.iter().map(|p| p.0.clone()).collect();
        let pending = self.batch(problem, &points)?;
        for (slot, p) in self.params.iter_mut().zip(pending) {
            slot.1 = commit(problem, p)?;
        }
        self.sort();
        Ok((
            state.param(self.params[0].0.clone()).cost(self.params[0].1),
            None,
        ))
    }

    fn next_iter(
        &mut self,
        problem: &mut Problem<O>,
        state: State,
    ) -> Result<(State, Option<KV>), ArgminError> {
        let n = self.params.len();
        let x0 = self.centroid();
        let best_cost = self.params[0].1;
        let (worst, worst_cost) = self.params[n - 1].clone();
        let second_worst_cost = self.params[n - 2].1;

        let xr = x0.add(&x0.sub(&worst).mul(&ALPHA));
        let point = |f: Follow| match f {
            Follow::Expansion => x0.add(&xr.sub(&x0).mul(&GAMMA)),
            Follow::Outside => x0.add(&xr.sub(&x0).mul(&RHO)),
            Follow::Inside => x0.add(&worst.sub(&x0).mul(&RHO)),
        };
        let guesses: Vec<Follow> = ORDER.iter().copied().take(self.width() - 1).collect();
        let mut points = vec![xr.clone()];
        points.extend(guesses.iter().map(|&f| point(f)));
        let mut pending = self.batch(problem, &points)?.into_iter();
        let mut points = points.into_iter();
        let (xr, r) = (points.next(), pending.next());
        let (Some(xr), Some(r)) = (xr, r) else {
            return Err(ArgminError::msg("`Nelder-Mead`: lost the reflection"));
        };
        let mut spare: Vec<(Follow, Vec<f64>, O::Pending)> = guesses
            .into_iter()
            .zip(points)
            .zip(pending)
            .map(|((f, u), p)| (f, u, p))
            .collect();
        // The follow-up `f`: its point and its cost, committed (evaluated
        // now unless it was speculated).
        let mut follow = |s: &mut Self,
                          problem: &mut Problem<O>,
                          f: Follow|
         -> Result<(Vec<f64>, f64), ArgminError> {
            let (u, p) = match spare.iter().position(|g| g.0 == f) {
                Some(i) => {
                    let (_, u, p) = spare.swap_remove(i);
                    (u, p)
                }
                None => {
                    let u = point(f);
                    let mut p = s.batch(problem, std::slice::from_ref(&u))?;
                    (u, p.remove(0))
                }
            };
            Ok((u, commit(problem, p)?))
        };

        let xr_cost = commit(problem, r)?;
        let action = if xr_cost < second_worst_cost && xr_cost >= best_cost {
            self.params[n - 1] = (xr, xr_cost);
            self.counts.reflections += 1;
            "Reflection"
        } else if xr_cost < best_cost {
            let (xe, xe_cost) = follow(self, problem, Follow::Expansion)?;
            self.params[n - 1] = if xe_cost < xr_cost {
                (xe, xe_cost)
            } else {
                (xr, xr_cost)
            };
            self.counts.expansions += 1;
            "Expansion"
        } else if xr_cost >= second_worst_cost {
            if xr_cost < worst_cost {
                let (xc, xc_cost) = follow(self, problem, Follow::Outside)?;
                if xc_cost <= xr_cost {
                    self.params[n - 1] = (xc, xc_cost);
                    self.counts.outside_contractions += 1;
                    "ContractionOutside"
                } else {
                    self.shrink(problem)?;
                    "Shrink"
                }
            } else {
                let (xc, xc_cost) = follow(self, problem, Follow::Inside)?;
                if xc_cost < worst_cost {
                    self.params[n - 1] = (xc, xc_cost);
                    self.counts.inside_contractions += 1;
                    "ContractionInside"
                } else {
                    self.shrink(problem)?;
                    "Shrink"
                }
            }
        } else {
            return Err(ArgminError::msg("`NelderMead`: Reached unreachable point."));
        };
        self.counts.unused += spare.len();
        self.sort();
        Ok((
            state.param(self.params[0].0.clone()).cost(self.params[0].1),
            Some(argmin::kv!("action" => action.to_string();)),
        ))
    }

    fn terminate(&mut self, _state: &State) -> TerminationStatus {
        let n = self.params.len() as f64;
        let c0: f64 = self.params.iter().map(|(_, c)| *c).sum::<f64>() / n;
        let s: f64 = (1.0 / (n - 1.0)
            * self
                .params
                .iter()
                .map(|(_, c)| (*c - c0).powi(2))
                .sum::<f64>())
        .sqrt();
        if s < self.sd_tolerance {
            return TerminationStatus::Terminated(TerminationReason::SolverConverged);
        }
        TerminationStatus::NotTerminated
    }
}

impl SpeculativeNelderMead {
    /// Every point but the best moved halfway to the best, all evaluated at
    /// once, committed in argmin's order.
    fn shrink<O: BatchCost>(&mut self, problem: &mut Problem<O>) -> Result<(), ArgminError> {
        let x0 = self.params[0].0.clone();
        for (p, _) in self.params.iter_mut().skip(1) {
            *p = x0.add(&p.sub(&x0).mul(&SIGMA));
        }
        let points: Vec<Vec<f64>> = self.params.iter().skip(1).map(|p| p.0.clone()).collect();
        let pending = self.batch(problem, &points)?;
        for (slot, p) in self.params.iter_mut().skip(1).zip(pending) {
            slot.1 = commit(problem, p)?;
        }
        self.counts.shrinks += 1;
        Ok(())
    }
}
