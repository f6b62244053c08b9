//! A study: an optimisation file read, checked and turned into a design
//! space, a [`SimulationObjective`] and a [`Method`]; and running it.
//!
//! Checking names the field at fault (`variables[1].lower: must be < upper
//! …`, `ties[0].of: …`, `compare[1].published: …`). Paths are checked
//! against the base system by setting each one and reading the system back,
//! so a misspelt parameter fails here and not at every evaluation.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde_json::json;

use pancat_sim::spec::{get_path, set_path};
use pancat_sim::SystemSpec;

use crate::bounds::DesignSpace;
use crate::driver::{minimize, SearchOutcome};
use crate::error::{invalid, OptimizeError};
use crate::method::Method;
use crate::progress::Progress;
use crate::report::{Comparison, ParameterValue, SearchSummary, StudyReport, VariableResult};
use crate::simulation::{
    evaluate_system, modes_for, ObjectiveSettings, SimulationObjective, Tie, TieSource,
};
use crate::spec::{Aggregate, Metric, OptimisationSpec, SystemSource};
use crate::state::{history_csv, Record};

/// A comparison system, loaded.
#[derive(Debug, Clone)]
pub struct CompareSystem {
    /// Label.
    pub name: String,
    /// The system.
    pub spec: SystemSpec,
    /// Published values, one per speed.
    pub published: Option<Vec<Option<f64>>>,
}

/// A checked study, ready to run.
#[derive(Debug, Clone)]
pub struct Study {
    /// Name for reports.
    pub name: String,
    /// The file as read.
    pub spec: OptimisationSpec,
    /// The base system.
    pub base: SystemSpec,
    /// The design space.
    pub space: DesignSpace,
    /// The objective.
    pub objective: SimulationObjective,
    /// The comparison systems.
    pub compare: Vec<CompareSystem>,
}

/// A study's result: the report, the history and the best system.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// What is printed (`--json`).
    pub report: StudyReport,
    /// Every evaluation, in order.
    pub history: Vec<Record>,
    /// The base system with the best parameters applied.
    pub best_system: SystemSpec,
    /// Variable paths, in order (the history's columns).
    pub variable_names: Vec<String>,
}

impl StudyOutcome {
    /// The history as CSV (see [`history_csv`]).
    pub fn history_csv(&self) -> String {
        history_csv(&self.variable_names, &self.report.speeds, &self.history)
    }
}

fn load_system(src: &SystemSource, dir: &Path, context: &str) -> Result<SystemSpec, OptimizeError> {
    match src {
        SystemSource::Inline(s) => Ok((**s).clone()),
        SystemSource::Path(p) => {
            let path = dir.join(p);
            let text = pancat_sim::input::read_text(&path).map_err(|e| OptimizeError::Io {
                path: path.display().to_string(),
                error: e,
            })?;
            SystemSpec::from_json(&text).map_err(|e| OptimizeError::System {
                context: format!("{context} ({})", path.display()),
                error: e,
            })
        }
    }
}

fn finite_non_negative(field: &str, v: f64) -> Result<(), OptimizeError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite and >= 0, got {v}")))
    }
}

fn finite(field: &str, v: f64) -> Result<(), OptimizeError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite, got {v}")))
    }
}

/// Checks the parameter paths against the base system: each must be
/// settable, and the system with all of them set (to 1) must still read
/// back as a system description. `paths` pairs each path with its field.
fn check_paths(base: &serde_json::Value, paths: &[(String, String)]) -> Result<(), OptimizeError> {
    let mut v = base.clone();
    for (path, field) in paths {
        if path == "speed_kmh" {
            return Err(invalid(
                field,
                "the speed is set by `speeds`, not by a parameter",
            ));
        }
        set_path(&mut v, path, json!(1.0)).map_err(|e| invalid(field, e.to_string()))?;
    }
    serde_json::from_value::<SystemSpec>(v)
        .map(|_| ())
        .map_err(|e| {
            let msg = e.to_string();
            // serde names the offending key in backticks, e.g. unknown field `head_dampin`.
            let culprit = paths.iter().find(|(path, _)| {
                let leaf = path.rsplit('.').next().unwrap_or(path);
                let leaf = leaf.split('[').next().unwrap_or(leaf);
                msg.contains(&format!("`{leaf}`"))
            });
            match culprit {
                Some((path, field)) => invalid(
                    field,
                    format!("`{path}` is not a numeric parameter of the system: {msg}"),
                ),
                None => invalid(
                    "variables",
                    format!("the system with these parameters set is not valid: {msg}"),
                ),
            }
        })
}

/// The most speeds an optimisation may measure at.
pub const MAX_SPEEDS: usize = 100;

/// The most integration steps an optimisation may take in all (speeds ×
/// evaluations × steps per run): about an hour of one core with M = 20.
pub const MAX_TOTAL_STEPS: f64 = 2e10;

/// Refuses, before any simulation, a search whose largest possible number
/// of steps (speeds × the method's most evaluations × the base system's
/// steps per run) passes [`MAX_TOTAL_STEPS`].
fn check_work(
    method: &Method,
    space: &DesignSpace,
    speeds: usize,
    base: &SystemSpec,
) -> Result<(), OptimizeError> {
    let n = space.dimension() as f64;
    let nm = |s: &crate::method::NelderMeadSettings| {
        (s.restarts as f64 + 1.0) * (s.max_iters as f64 * (n + 1.0) + n + 1.0)
    };
    let grid = |g: &crate::method::GridSettings, field: &str| -> Result<f64, OptimizeError> {
        Ok(g.axes(space, field)?.iter().map(|&k| k as f64).product())
    };
    let (evaluations, field) = match method {
        Method::Grid(g) => (grid(g, "method.grid")?, "method.grid.points"),
        Method::NelderMead(s) => (nm(s), "method.nelder_mead.max_iters"),
        Method::GridThenNelderMead(s) => (
            grid(&s.grid, "method.grid_then_nelder_mead.grid")? + nm(&s.nelder_mead),
            "method.grid_then_nelder_mead",
        ),
        Method::MultiStart(s) => {
            s.check("method.multi_start")?;
            (s.starts as f64 * nm(&s.nelder_mead), "method.multi_start")
        }
    };
    let steps_per_run = if base.time_step > 0.0 {
        (base.duration / base.time_step).ceil().max(1.0)
    } else {
        1.0
    };
    let total = speeds as f64 * evaluations * steps_per_run;
    if total > MAX_TOTAL_STEPS {
        return Err(invalid(
            field,
            format!(
                "the search could take {speeds} speed(s) × {evaluations:.3e} evaluations × {steps_per_run:.0} steps = {total:.2e} integration steps, more than the {MAX_TOTAL_STEPS:.0e} allowed: use fewer points, iterations or speeds"
            ),
        ));
    }
    Ok(())
}

impl Study {
    /// Reads and checks an optimisation file.
    pub fn from_file(path: &Path) -> Result<Self, OptimizeError> {
        let text = pancat_sim::input::read_text(path).map_err(|e| OptimizeError::Io {
            path: path.display().to_string(),
            error: e,
        })?;
        let dir = path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        let default_name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        Self::from_json(&text, &dir, default_name)
    }

    /// Parses and checks an optimisation description; system paths are
    /// relative to `dir`.
    pub fn from_json(
        text: &str,
        dir: &Path,
        default_name: Option<String>,
    ) -> Result<Self, OptimizeError> {
        let spec: OptimisationSpec = serde_json::from_str(text)?;
        Self::from_spec(spec, dir, default_name)
    }

    /// Checks a parsed description.
    pub fn from_spec(
        spec: OptimisationSpec,
        dir: &Path,
        default_name: Option<String>,
    ) -> Result<Self, OptimizeError> {
        let base = load_system(&spec.system, dir, "system")?;
        let base_value = serde_json::to_value(&base)?;
        let name = spec
            .name
            .clone()
            .or(default_name)
            .unwrap_or_else(|| "optimisation".into());

        // What is measured.
        let speeds = if spec.speeds.is_empty() {
            vec![base.speed_kmh]
        } else {
            spec.speeds.clone()
        };
        for (i, &v) in spec.speeds.iter().enumerate() {
            finite_non_negative(&format!("speeds[{i}]"), v)?;
            let max = pancat_sim::system::MAX_SPEED_KMH;
            if v > max {
                return Err(invalid(
                    format!("speeds[{i}]"),
                    format!("must be at most {max} km/h, got {v:e}"),
                ));
            }
        }
        if let Aggregate::WeightedMean(w) = &spec.aggregate {
            if w.len() != speeds.len() {
                return Err(invalid(
                    "aggregate.weighted_mean",
                    format!(
                        "must give one weight per speed ({}), got {}",
                        speeds.len(),
                        w.len()
                    ),
                ));
            }
            for (i, &x) in w.iter().enumerate() {
                finite_non_negative(&format!("aggregate.weighted_mean[{i}]"), x)?;
            }
            if w.iter().sum::<f64>() <= 0.0 {
                return Err(invalid(
                    "aggregate.weighted_mean",
                    "the weights must not all be 0",
                ));
            }
        }
        if let Metric::Weighted(w) = &spec.metric {
            for (n, x) in w.named() {
                finite(&format!("metric.weighted.{n}"), x)?;
            }
            if w.named().iter().all(|&(_, x)| x == 0.0) {
                return Err(invalid(
                    "metric.weighted",
                    "the weights must not all be 0 (every point would cost 0)",
                ));
            }
        }
        if speeds.len() > MAX_SPEEDS {
            return Err(invalid(
                "speeds",
                format!("at most {MAX_SPEEDS} speeds, got {}", speeds.len()),
            ));
        }
        for (i, c) in spec.statistic_constraints.iter().enumerate() {
            let f = format!("statistic_constraints[{i}]");
            for (b, v) in [("lower", c.lower), ("upper", c.upper)] {
                if let Some(v) = v {
                    finite(&format!("{f}.{b}"), v)?;
                }
            }
            match (c.lower, c.upper) {
                (None, None) => return Err(invalid(&f, "needs `lower`, `upper` or both")),
                (Some(a), Some(b)) if a > b => {
                    return Err(invalid(
                        &f,
                        format!("lower ({a}) must not exceed upper ({b})"),
                    ))
                }
                _ => {}
            }
        }
        finite_non_negative("penalty.per_second", spec.penalty.per_second)?;
        finite_non_negative("penalty.per_separation", spec.penalty.per_separation)?;
        if let Some(p) = spec.pantograph {
            if p >= base.pantographs.len() {
                return Err(invalid(
                    "pantograph",
                    format!(
                        "the system has {} pantograph(s), got index {p}",
                        base.pantographs.len()
                    ),
                ));
            }
        }

        // What is varied.
        let space = DesignSpace::new(
            "variables",
            spec.variables
                .iter()
                .map(|v| (v.path.clone(), v.lower, v.upper, v.initial)),
        )?;
        let mut seen: HashMap<String, String> = HashMap::new();
        let mut claimed: Vec<(String, String)> = Vec::new();
        let mut claim = |path: &str, field: String| -> Result<(), OptimizeError> {
            if let Some(first) = seen.insert(path.to_string(), field.clone()) {
                return Err(invalid(
                    field,
                    format!("`{path}` is already set by {first}"),
                ));
            }
            claimed.push((path.to_string(), field));
            Ok(())
        };
        for (i, v) in spec.variables.iter().enumerate() {
            claim(&v.path, format!("variables[{i}].path"))?;
        }
        for (i, f) in spec.fixed.iter().enumerate() {
            claim(&f.path, format!("fixed[{i}].path"))?;
            finite(&format!("fixed[{i}].value"), f.value)?;
        }
        let mut ties = Vec::new();
        for (i, t) in spec.ties.iter().enumerate() {
            claim(&t.path, format!("ties[{i}].path"))?;
            finite(&format!("ties[{i}].factor"), t.factor)?;
            finite(&format!("ties[{i}].offset"), t.offset)?;
            let source = if let Some(k) = spec.variables.iter().position(|v| v.path == t.of) {
                TieSource::Variable(k)
            } else if let Some(k) = spec.fixed.iter().position(|f| f.path == t.of) {
                TieSource::Fixed(k)
            } else {
                return Err(invalid(
                    format!("ties[{i}].of"),
                    format!(
                        "`{}` is not the path of a variable or a fixed parameter",
                        t.of
                    ),
                ));
            };
            ties.push(Tie {
                path: t.path.clone(),
                source,
                factor: t.factor,
                offset: t.offset,
            });
        }
        check_paths(&base_value, &claimed)?;
        for (i, c) in spec.constraints.iter().enumerate() {
            let f = |leaf: &str| format!("constraints[{i}].{leaf}");
            if c.lower.is_none() && c.upper.is_none() {
                return Err(invalid(
                    f("path"),
                    "give a lower or an upper limit (or both)",
                ));
            }
            if let Some(lo) = c.lower {
                finite(&f("lower"), lo)?;
            }
            if let Some(hi) = c.upper {
                finite(&f("upper"), hi)?;
            }
            if let (Some(lo), Some(hi)) = (c.lower, c.upper) {
                if lo > hi {
                    return Err(invalid(
                        f("lower"),
                        format!("must be <= upper ({hi}), got {lo}"),
                    ));
                }
            }
        }

        check_work(&spec.method, &space, speeds.len(), &base)?;
        let settings = ObjectiveSettings {
            statistic_constraints: spec.statistic_constraints.clone(),
            speeds,
            metric: spec.metric,
            pantograph: spec.pantograph,
            aggregate: spec.aggregate.clone(),
            penalty: spec.penalty,
        };
        let varies_catenary = spec
            .variables
            .iter()
            .map(|v| &v.path)
            .chain(spec.fixed.iter().map(|f| &f.path))
            .chain(spec.ties.iter().map(|t| &t.path))
            .any(|p| p.starts_with("catenary"));
        let modes = if varies_catenary {
            None
        } else {
            Some(modes_for(&base).map_err(|e| OptimizeError::System {
                context: "system".into(),
                error: e,
            })?)
        };
        let objective = SimulationObjective {
            base: base_value,
            variables: spec.variables.iter().map(|v| v.path.clone()).collect(),
            fixed: spec
                .fixed
                .iter()
                .map(|f| (f.path.clone(), f.value))
                .collect(),
            ties,
            constraints: spec.constraints.clone(),
            settings,
            modes,
            split: None,
        }
        .with_split();
        // A constraint must name a number once the start point is applied.
        let mut start = objective.base.clone();
        for (path, value, _) in objective.parameters(&space.initial()) {
            let _ = set_path(&mut start, &path, json!(value));
        }
        for (i, c) in spec.constraints.iter().enumerate() {
            if get_path(&start, &c.path)
                .and_then(serde_json::Value::as_f64)
                .is_none()
            {
                return Err(invalid(
                    format!("constraints[{i}].path"),
                    format!("`{}` does not name a number in the system", c.path),
                ));
            }
        }

        let mut compare = Vec::new();
        for (i, c) in spec.compare.iter().enumerate() {
            let sys = load_system(&c.system, dir, &format!("compare[{i}].system"))?;
            if let Some(p) = &c.published {
                if p.len() != objective.settings.speeds.len() {
                    return Err(invalid(
                        format!("compare[{i}].published"),
                        format!(
                            "must give one value per speed ({}), got {}",
                            objective.settings.speeds.len(),
                            p.len()
                        ),
                    ));
                }
            }
            compare.push(CompareSystem {
                name: c.name.clone(),
                spec: sys,
                published: c.published.clone(),
            });
        }
        Ok(Study {
            name,
            spec,
            base,
            space,
            objective,
            compare,
        })
    }

    /// The method.
    pub fn method(&self) -> &Method {
        &self.spec.method
    }

    /// Evaluates the comparison systems through the study's objective.
    pub fn comparisons(&self) -> Result<Vec<Comparison>, OptimizeError> {
        let mut out = Vec::new();
        for (i, c) in self.compare.iter().enumerate() {
            let shared = self
                .objective
                .modes
                .as_ref()
                .filter(|_| c.spec.catenary == self.base.catenary)
                .cloned();
            let modes = match shared {
                Some(m) => m,
                None => modes_for(&c.spec).map_err(|e| OptimizeError::System {
                    context: format!("compare[{i}].system"),
                    error: e,
                })?,
            };
            out.push(Comparison {
                name: c.name.clone(),
                evaluation: evaluate_system(&self.objective.settings, &c.spec, Some(&modes)),
                published: c.published.clone(),
            });
        }
        Ok(out)
    }

    /// [`Study::run`] on a pool of `threads` workers (`None`: rayon's global
    /// pool, one per core). The result is the same for any count.
    pub fn run_with_threads(
        &self,
        progress: &dyn Progress,
        threads: Option<usize>,
    ) -> Result<StudyOutcome, OptimizeError> {
        match threads {
            None => self.run(progress),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| {
                    OptimizeError::Solver(format!("cannot start {n} worker threads: {e}"))
                })?
                .install(|| self.run(progress)),
        }
    }

    /// Runs the search and the comparisons.
    pub fn run(&self, progress: &dyn Progress) -> Result<StudyOutcome, OptimizeError> {
        let outcome: SearchOutcome =
            minimize(&self.objective, &self.space, &self.spec.method, progress)?;
        self.finish(outcome)
    }

    /// The study's outcome from a finished search: the best system, the
    /// report and the comparisons (also used to merge shards).
    pub fn finish(&self, outcome: SearchOutcome) -> Result<StudyOutcome, OptimizeError> {
        let best_x = outcome.best.x.clone();
        let mut best_system = self
            .objective
            .system_at(&best_x)
            .map_err(|e| OptimizeError::Solver(format!("the best point cannot be rebuilt: {e}")))?;
        best_system.name = Some(format!("{}: optimum", self.name));
        for (i, p) in best_system.pantographs.iter_mut().enumerate() {
            let old = p.name.take().unwrap_or_else(|| format!("pantographs[{i}]"));
            p.name = Some(format!("{old}, optimised"));
        }
        let variables = self
            .space
            .variables
            .iter()
            .zip(&best_x)
            .map(|(v, &b)| VariableResult {
                path: v.name.clone(),
                lower: v.lower,
                upper: v.upper,
                initial: v.initial,
                best: b,
            })
            .collect();
        let parameters = self
            .objective
            .parameters(&best_x)
            .into_iter()
            .map(|(path, value, origin)| ParameterValue {
                path,
                value,
                origin,
            })
            .collect();
        let rate = if outcome.elapsed_s > 0.0 {
            outcome.simulations as f64 / outcome.elapsed_s
        } else {
            0.0
        };
        let report = StudyReport {
            name: self.name.clone(),
            description: self.spec.description.clone(),
            method: self.spec.method.describe(),
            metric: self.spec.metric.describe(),
            aggregate: self.spec.aggregate.describe(),
            penalty: self.spec.penalty,
            speeds: self.objective.settings.speeds.clone(),
            variables,
            parameters,
            best: outcome.best.evaluation.clone(),
            search: SearchSummary {
                termination: outcome.termination.clone(),
                stages: outcome.stages.clone(),
                evaluations: outcome.evaluations,
                simulations: outcome.simulations,
                failed_evaluations: outcome.failed_evaluations,
                all_failed: outcome.all_failed,
                elapsed_s: outcome.elapsed_s,
                simulations_per_second: rate,
            },
            comparisons: self.comparisons()?,
        };
        Ok(StudyOutcome {
            report,
            history: outcome.history,
            best_system,
            variable_names: self.objective.variables.clone(),
        })
    }
}
