//! The simulation objective: a design point → a system description → one
//! run per speed → a contact-force metric with a loss-of-contact penalty →
//! one cost.
//!
//! A point is applied to the base system's JSON with
//! [`pancat_sim::spec::set_path`]: first the variables, then the fixed
//! values, then the ties (`path = factor × of + offset`). The constraints
//! are checked on the result, which is then read back as a
//! [`SystemSpec`] (only the blocks the paths touch are copied and read at
//! each point: [`crate::base`]). The catenary's modes are computed once and shared
//! ([`pancat_sim::System::with_modes`]) unless a parameter path changes the catenary.
//! Speeds run in parallel and are collected in order.
//!
//! Anything that goes wrong for one point (a rule of the model broken, a
//! constraint violated, a non-finite run) makes a failed [`Evaluation`],
//! never an error or a panic.

use std::sync::Arc;

use rayon::prelude::*;
use serde_json::{json, Value};

use pancat_sim::spec::{get_path, set_path};
use pancat_sim::{simulate, Modes, RunOptions, RunStatus, SystemSpec};

use crate::base::SplitBase;
use crate::problem::{Evaluation, Objective, SpeedOutcome, FAILED_COST};
use crate::spec::{Aggregate, ConstraintSpec, Metric, PenaltySpec, StatisticConstraintSpec};

/// What is measured and how: the part of a study shared by the search and
/// the comparison systems.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectiveSettings {
    /// Speeds, km/h (at least one).
    pub speeds: Vec<f64>,
    /// Metric at each speed.
    pub metric: Metric,
    /// Pantograph evaluated; `None`: the worst of all.
    pub pantograph: Option<usize>,
    /// How the speeds combine.
    pub aggregate: Aggregate,
    /// Loss-of-contact penalty.
    pub penalty: PenaltySpec,
    /// Limits on the filtered statistics at every speed.
    pub statistic_constraints: Vec<StatisticConstraintSpec>,
}

impl ObjectiveSettings {
    /// Whether the runs must compute the filtered statistics.
    pub fn needs_statistics(&self) -> bool {
        self.metric.weights().uses_statistics() || !self.statistic_constraints.is_empty()
    }
}

/// The catenary's modes for `spec`.
pub fn modes_for(spec: &SystemSpec) -> Result<Arc<Modes>, pancat_sim::SimError> {
    Ok(Arc::new(Modes::from_spec(&spec.catenary, "catenary")?))
}

fn outcome(
    settings: &ObjectiveSettings,
    speed: f64,
    m: &pancat_sim::ContactMetrics,
) -> Result<SpeedOutcome, String> {
    let w = settings.metric.weights();
    let mut metric = w.delta_f * m.delta_f
        + w.std_force * m.std_force
        + w.max_force * m.max_force
        + w.min_force * m.min_force;
    if settings.needs_statistics() {
        let st = m.statistics.as_ref().ok_or_else(|| {
            format!(
                "{}: no filtered statistics at {speed} km/h (record too short)",
                m.pantograph
            )
        })?;
        metric += w.filtered_std * st.std
            + w.statistical_min * st.statistical_min
            + w.statistical_max * st.statistical_max
            + w.statistical_range * (st.statistical_max - st.statistical_min)
            + w.loss_of_contact_percent * st.loss_of_contact_percent;
        for c in &settings.statistic_constraints {
            let name = c.statistic.name();
            let v = c.statistic.of(st).ok_or_else(|| {
                format!("{name} is constrained, but the window passes no support")
            })?;
            if c.lower.is_some_and(|lo| v < lo) || c.upper.is_some_and(|hi| v > hi) {
                return Err(format!(
                    "{name} = {v:.4} {} at {speed} km/h violates the statistic constraint [{}, {}]",
                    c.statistic.unit(),
                    c.lower.map_or("-inf".into(), |v| v.to_string()),
                    c.upper.map_or("inf".into(), |v| v.to_string()),
                ));
            }
        }
    }
    let s = &m.separations;
    let penalty = settings.penalty.per_second * s.total_time
        + settings.penalty.per_separation * s.count as f64;
    Ok(SpeedOutcome {
        speed_kmh: speed,
        metric,
        penalty,
        value: metric + penalty,
        delta_f: m.delta_f,
        std_force: m.std_force,
        min_force: m.min_force,
        max_force: m.max_force,
        separations: s.count,
        separation_time: s.total_time,
        actuator_force: m.actuator_force,
        statistics: m.statistics.clone(),
    })
}

/// One run of `spec` at `speed`: the outcome of the pantograph evaluated, or
/// why it failed, and whether a simulation ran (a system the model rejects
/// never runs). `modes` are reused when given.
fn run_speed(
    settings: &ObjectiveSettings,
    spec: &SystemSpec,
    modes: Option<&Arc<Modes>>,
    speed: f64,
) -> (Result<SpeedOutcome, String>, usize) {
    match system_at_speed(spec, modes, speed) {
        Err(e) => (Err(e), 0),
        Ok(sys) => (measure(settings, &sys, speed), 1),
    }
}

/// `spec`'s system at `speed` (km/h; on `modes` when given), or why the
/// model rejects it.
fn system_at_speed(
    spec: &SystemSpec,
    modes: Option<&Arc<Modes>>,
    speed: f64,
) -> Result<pancat_sim::System, String> {
    let mut spec = spec.clone();
    spec.speed_kmh = speed;
    match modes {
        Some(m) => pancat_sim::System::with_modes(&spec, m.clone()),
        None => pancat_sim::System::from_spec(&spec),
    }
    .map_err(|e| format!("rejected by the model: {e}"))
}

/// Runs a built system and takes the metric of the pantograph evaluated.
fn measure(
    settings: &ObjectiveSettings,
    sys: &pancat_sim::System,
    speed: f64,
) -> Result<SpeedOutcome, String> {
    check_statistics(settings, sys, speed)?;
    measured(settings, speed, simulate(sys, &run_options(settings)))
}

/// What the runs record for `settings`.
fn run_options(settings: &ObjectiveSettings) -> RunOptions {
    RunOptions {
        statistics: settings.needs_statistics(),
        ..RunOptions::default()
    }
}

/// Why a system cannot give the filtered statistics `settings` need, if so.
fn check_statistics(
    settings: &ObjectiveSettings,
    sys: &pancat_sim::System,
    speed: f64,
) -> Result<(), String> {
    if settings.needs_statistics() {
        if let Err(e) = sys.statistics() {
            return Err(format!("no filtered statistics at {speed} km/h: {e}"));
        }
    }
    Ok(())
}

/// The metric of the pantograph evaluated in a run's report.
fn measured(
    settings: &ObjectiveSettings,
    speed: f64,
    report: Result<pancat_sim::RunReport, pancat_sim::SimError>,
) -> Result<SpeedOutcome, String> {
    let report = report.map_err(|e| format!("run failed at {speed} km/h: {e}"))?;
    if let RunStatus::NonFinite { time, quantity } = &report.status {
        return Err(format!(
            "non-finite {quantity} at t = {time} s, {speed} km/h"
        ));
    }
    let pick = |m: &pancat_sim::ContactMetrics| outcome(settings, speed, m);
    let all: Vec<SpeedOutcome> = match settings.pantograph {
        Some(i) => report
            .pantographs
            .get(i)
            .map(pick)
            .into_iter()
            .collect::<Result<_, String>>()?,
        None => report
            .pantographs
            .iter()
            .map(pick)
            .collect::<Result<_, String>>()?,
    };
    all.into_iter()
        .reduce(|a, b| if b.value > a.value { b } else { a })
        .ok_or_else(|| "the run reported no pantograph metrics".to_string())
        .and_then(|o| {
            if o.value.is_finite() {
                Ok(o)
            } else {
                Err(format!("non-finite metric at {speed} km/h"))
            }
        })
}

/// Evaluates a whole system (no design variables) with `settings`: the
/// runs at every speed in parallel, collected in speed order.
pub fn evaluate_system(
    settings: &ObjectiveSettings,
    spec: &SystemSpec,
    modes: Option<&Arc<Modes>>,
) -> Evaluation {
    let runs: Vec<(Result<SpeedOutcome, String>, usize)> = settings
        .speeds
        .par_iter()
        .map(|&v| run_speed(settings, spec, modes, v))
        .collect();
    combine(settings, runs)
}

/// [`evaluate_system`] of each of `specs` (or the reason there is none),
/// on the shared `modes`: the same evaluations, with the runs of all the
/// systems at each speed taken together ([`pancat_sim::simulate_batch`]:
/// several runs at once on one core where they can be).
pub fn evaluate_systems(
    settings: &ObjectiveSettings,
    specs: &[Result<SystemSpec, String>],
    modes: &Arc<Modes>,
) -> Vec<Evaluation> {
    let mut runs: Vec<Vec<(Result<SpeedOutcome, String>, usize)>> =
        vec![Vec::with_capacity(settings.speeds.len()); specs.len()];
    let opts = run_options(settings);
    for &speed in &settings.speeds {
        // Each point's system at this speed; those that can run, together.
        let mut built = Vec::with_capacity(specs.len());
        for (i, spec) in specs.iter().enumerate() {
            let Ok(spec) = spec else { continue };
            match system_at_speed(spec, Some(modes), speed) {
                Err(e) => runs[i].push((Err(e), 0)),
                Ok(sys) => match check_statistics(settings, &sys, speed) {
                    Err(e) => runs[i].push((Err(e), 1)),
                    Ok(()) => built.push((i, sys)),
                },
            }
        }
        let systems: Vec<&pancat_sim::System> = built.iter().map(|(_, s)| s).collect();
        let reports = pancat_sim::simulate_batch(&systems, &opts);
        for ((i, _), report) in built.iter().zip(reports) {
            runs[*i].push((measured(settings, speed, report), 1));
        }
    }
    specs
        .iter()
        .zip(runs)
        .map(|(spec, runs)| match spec {
            Err(e) => Evaluation::failed(e.clone(), 0),
            Ok(_) => combine(settings, runs),
        })
        .collect()
}

/// One system's evaluation from its runs at each speed, in speed order
/// (each an outcome or why there is none, and the simulations it took).
fn combine(
    settings: &ObjectiveSettings,
    runs: Vec<(Result<SpeedOutcome, String>, usize)>,
) -> Evaluation {
    let simulations = runs.iter().map(|r| r.1).sum();
    let mut speeds = Vec::with_capacity(runs.len());
    for (r, _) in runs {
        match r {
            Ok(o) => speeds.push(o),
            Err(e) => return Evaluation::failed(e, simulations),
        }
    }
    let values: Vec<f64> = speeds.iter().map(|s| s.value).collect();
    let cost = match &settings.aggregate {
        Aggregate::WorstCase => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        Aggregate::Mean => values.iter().sum::<f64>() / values.len() as f64,
        Aggregate::WeightedMean(w) => {
            values.iter().zip(w).map(|(v, w)| v * w).sum::<f64>() / w.iter().sum::<f64>()
        }
    };
    if !cost.is_finite() || cost >= FAILED_COST {
        return Evaluation::failed(format!("cost {cost} is out of range"), simulations);
    }
    Evaluation {
        cost,
        penalty: speeds.iter().map(|s| s.penalty).sum(),
        speeds,
        simulations,
        failure: None,
    }
}

/// How many points [`SimulationObjective::evaluate_many`] takes together:
/// the runs [`pancat_sim::simulate_batch`] takes at once.
pub const AT_ONCE: usize = 4;

/// Where a tie takes its value from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TieSource {
    /// The i-th design variable.
    Variable(usize),
    /// The i-th fixed value.
    Fixed(usize),
}

/// A resolved tie.
#[derive(Debug, Clone, PartialEq)]
pub struct Tie {
    /// Parameter set.
    pub path: String,
    /// What it follows.
    pub source: TieSource,
    /// Factor.
    pub factor: f64,
    /// Offset.
    pub offset: f64,
}

/// How a parameter got its value at a design point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// A design variable.
    Variable,
    /// A fixed value.
    Fixed,
    /// A tie.
    Tie,
}

/// The simulation objective of a study (built by [`crate::study::Study`]).
#[derive(Debug, Clone)]
pub struct SimulationObjective {
    /// The base system as JSON.
    pub base: Value,
    /// Variable paths, in parameter-vector order.
    pub variables: Vec<String>,
    /// Fixed values.
    pub fixed: Vec<(String, f64)>,
    /// Ties, applied after variables and fixed values.
    pub ties: Vec<Tie>,
    /// Constraints on the final values.
    pub constraints: Vec<ConstraintSpec>,
    /// What is measured.
    pub settings: ObjectiveSettings,
    /// Shared catenary modes; `None` when a parameter changes the catenary.
    pub modes: Option<Arc<Modes>>,
    /// The base split for fast evaluation ([`SplitBase`]): set by
    /// [`SimulationObjective::with_split`] from the fields above (and to be
    /// set again if they change); `None`: every point goes the plain way.
    pub split: Option<SplitBase>,
}

impl SimulationObjective {
    /// Every parameter set at `x`, with its origin, in the order applied.
    pub fn parameters(&self, x: &[f64]) -> Vec<(String, f64, Origin)> {
        let mut out: Vec<(String, f64, Origin)> = self
            .variables
            .iter()
            .zip(x)
            .map(|(p, &v)| (p.clone(), v, Origin::Variable))
            .collect();
        out.extend(
            self.fixed
                .iter()
                .map(|(p, v)| (p.clone(), *v, Origin::Fixed)),
        );
        for t in &self.ties {
            let from = match t.source {
                TieSource::Variable(i) => x.get(i).copied().unwrap_or(f64::NAN),
                TieSource::Fixed(i) => self.fixed.get(i).map_or(f64::NAN, |f| f.1),
            };
            out.push((t.path.clone(), t.factor * from + t.offset, Origin::Tie));
        }
        out
    }

    /// Splits the base for the paths of the variables, fixed values, ties
    /// and constraints ([`SplitBase`]), so that [`Self::system_at`] copies
    /// and reads only the blocks they touch.
    pub fn with_split(mut self) -> Self {
        let paths = self
            .variables
            .iter()
            .chain(self.fixed.iter().map(|f| &f.0))
            .chain(self.ties.iter().map(|t| &t.path))
            .chain(self.constraints.iter().map(|c| &c.path));
        self.split = SplitBase::new(&self.base, paths.map(String::as_str));
        self
    }

    /// The system at `x` (variables, fixed values and ties applied, the
    /// constraints checked), or why there is none: by the split base when
    /// there is one, else [`Self::system_at_plain`]; the same either way.
    pub fn system_at(&self, x: &[f64]) -> Result<SystemSpec, String> {
        match &self.split {
            Some(split) => {
                let v = self.apply(split.touched(), x)?;
                split
                    .read(v)
                    .map_err(|e| format!("not a valid system: {e}"))
            }
            None => self.system_at_plain(x),
        }
    }

    /// [`Self::system_at`] the plain way: the point applied to a copy of
    /// the whole base JSON, read back whole.
    pub fn system_at_plain(&self, x: &[f64]) -> Result<SystemSpec, String> {
        let v = self.apply(self.base.clone(), x)?;
        serde_json::from_value(v).map_err(|e| format!("not a valid system: {e}"))
    }

    /// Sets the parameters at `x` in `v` and checks the constraints.
    fn apply(&self, mut v: Value, x: &[f64]) -> Result<Value, String> {
        for (path, value, _) in self.parameters(x) {
            if !value.is_finite() {
                return Err(format!("{path}: non-finite value {value}"));
            }
            set_path(&mut v, &path, json!(value)).map_err(|e| e.to_string())?;
        }
        for c in &self.constraints {
            let value = get_path(&v, &c.path).and_then(Value::as_f64);
            let Some(value) = value else {
                return Err(format!(
                    "{}: constrained, but the system has no number there",
                    c.path
                ));
            };
            if c.lower.is_some_and(|lo| value < lo) || c.upper.is_some_and(|hi| value > hi) {
                return Err(format!(
                    "{}: {value} violates the constraint [{}, {}]",
                    c.path,
                    c.lower.map_or("-inf".into(), |v| v.to_string()),
                    c.upper.map_or("inf".into(), |v| v.to_string()),
                ));
            }
        }
        Ok(v)
    }
}

impl Objective for SimulationObjective {
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        match self.system_at(x) {
            Ok(spec) => evaluate_system(&self.settings, &spec, self.modes.as_ref()),
            Err(e) => Evaluation::failed(e, 0),
        }
    }

    /// Four points at a time, in parallel, each four's runs at a speed
    /// together ([`evaluate_systems`]); the points left over (fewer than
    /// four, which could not go together) each alone, in parallel too.
    fn evaluate_many(&self, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        let Some(modes) = &self.modes else {
            return xs.par_iter().map(|x| self.evaluate(x)).collect();
        };
        let whole = xs.len() - xs.len() % AT_ONCE;
        let mut tasks: Vec<&[Vec<f64>]> = xs[..whole].chunks(AT_ONCE).collect();
        tasks.extend(xs[whole..].chunks(1));
        let chunks: Vec<Vec<Evaluation>> = tasks
            .into_par_iter()
            .map(|xs| {
                let specs: Vec<_> = xs.iter().map(|x| self.system_at(x)).collect();
                evaluate_systems(&self.settings, &specs, modes)
            })
            .collect();
        chunks.into_iter().flatten().collect()
    }
}
