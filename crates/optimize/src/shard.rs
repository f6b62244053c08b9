//! Shards: one piece of work split over the tasks of a job array (Slurm
//! `--array`, a Kubernetes Indexed Job) and put back together bit for bit.
//!
//! * [`ShardId`] — shard `index` of `count`, counted from 0 (`--shard 3/16`),
//!   or read from the scheduler's environment ([`ShardId::from_env`]).
//! * [`digest`] — the 128-bit digest that ties a shard to its inputs.
//! * A grid search (the grid alone, or the grid stage of
//!   grid-then-Nelder–Mead) splits into contiguous ranges of grid points
//!   ([`grid_range`]; every grid point costs about the same): shard `i` of
//!   `n` evaluates points `⌊i·P/n⌋ .. ⌊(i+1)·P/n⌋`. A multi-start
//!   Nelder–Mead search splits its starts the same way (each start is run
//!   on its own, so a shard's starts do not depend on the others).
//! * Each shard writes a [`SearchShard`] file, every `f64` stored as its
//!   bits. [`crate::Study::merge`] checks that the shards come from the
//!   same inputs and cover every point or start once, records them in order
//!   as a single machine would, runs any Nelder–Mead stage that follows a
//!   grid, and builds the same report (history, best point, comparisons);
//!   only the times differ (`elapsed_s` is the shards' sum plus the
//!   merge's).
//!
//! A Nelder–Mead search from one start is one sequential chain of
//! evaluations and is refused as a shard.

use std::collections::BTreeMap;
use std::ops::Range;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::driver::{minimize_with, run_starts, Precomputed, StageReport, StartRun};
use crate::error::{invalid, OptimizeError};
use crate::method::{grid, Method};
use crate::problem::{Evaluation, SpeedOutcome};
use crate::progress::Progress;
use crate::study::StudyOutcome;

mod id;

pub use id::{digest, ShardId, MAX_SHARDS};

/// The grid points of `shard` out of `total`: a contiguous range, the
/// shards' sizes differing by at most one.
pub fn grid_range(total: usize, shard: ShardId) -> Range<usize> {
    let at = |i: usize| ((total as u128 * i as u128) / shard.count as u128) as usize;
    at(shard.index)..at(shard.index + 1)
}

/// The format tag of a search shard file.
pub const SHARD_FORMAT: &str = "pancat-optimize-shard/1";

/// One shard of a grid or multi-start search, as written to its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SearchShard {
    /// [`SHARD_FORMAT`].
    pub format: String,
    /// The optimisation's name.
    pub study: String,
    /// [`crate::Study::inputs_digest`] of the inputs it was made from.
    pub inputs: String,
    /// Which shard.
    pub shard: ShardId,
    /// Grid points, or starts, in the whole search.
    pub grid_points: usize,
    /// The first grid point (or start) of this shard.
    pub first: usize,
    /// A grid: the evaluations of points `first ..`, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evaluations: Vec<StoredEvaluation>,
    /// A multi-start search: starts `first ..`, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub starts: Vec<StoredStart>,
    /// Wall-clock time of the shard, s.
    pub elapsed_s: f64,
}

fn bits(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn unbits(s: &str) -> Option<f64> {
    u64::from_str_radix(s, 16).ok().map(f64::from_bits)
}

/// One start of a multi-start search, its points and evaluations stored
/// as bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredStart {
    start: usize,
    records: Vec<(Vec<String>, StoredEvaluation)>,
    stages: Vec<StageReport>,
}

impl From<&StartRun> for StoredStart {
    fn from(r: &StartRun) -> Self {
        StoredStart {
            start: r.start,
            records: r
                .records
                .iter()
                .map(|(x, e)| {
                    (
                        x.iter().map(|&v| bits(v)).collect(),
                        StoredEvaluation::from(e),
                    )
                })
                .collect(),
            stages: r.stages.clone(),
        }
    }
}

impl StoredStart {
    /// The start back, or `None` when a stored value is malformed.
    pub fn decode(&self) -> Option<StartRun> {
        let mut records = Vec::new();
        for (x, e) in &self.records {
            let x: Vec<f64> = x.iter().map(|b| unbits(b)).collect::<Option<_>>()?;
            records.push((x, e.decode()?));
        }
        Some(StartRun {
            start: self.start,
            records,
            stages: self.stages.clone(),
        })
    }
}

/// An [`Evaluation`] with every `f64` stored as its bits (hex), so that a
/// merged history is exactly the computed one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoredEvaluation {
    cost: String,
    penalty: String,
    simulations: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    failure: Option<String>,
    /// Per speed: speed, metric, penalty, value, ΔF, σ, min, max,
    /// separation time (bits), then separations, then the actuator range.
    speeds: Vec<StoredSpeed>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StoredSpeed {
    values: Vec<String>,
    separations: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    actuator_force: Option<(String, String)>,
    /// The filtered statistics (serde_json's `float_roundtrip` reads back
    /// the very numbers written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    statistics: Option<pancat_sim::ContactStatistics>,
}

impl From<&Evaluation> for StoredEvaluation {
    fn from(e: &Evaluation) -> Self {
        StoredEvaluation {
            cost: bits(e.cost),
            penalty: bits(e.penalty),
            simulations: e.simulations,
            failure: e.failure.clone(),
            speeds: e
                .speeds
                .iter()
                .map(|s| StoredSpeed {
                    values: [
                        s.speed_kmh,
                        s.metric,
                        s.penalty,
                        s.value,
                        s.delta_f,
                        s.std_force,
                        s.min_force,
                        s.max_force,
                        s.separation_time,
                    ]
                    .map(bits)
                    .to_vec(),
                    separations: s.separations,
                    actuator_force: s.actuator_force.map(|(a, b)| (bits(a), bits(b))),
                    statistics: s.statistics.clone(),
                })
                .collect(),
        }
    }
}

impl StoredEvaluation {
    /// The evaluation back, or `None` when a stored value is malformed.
    pub fn decode(&self) -> Option<Evaluation> {
        let mut speeds = Vec::new();
        for s in &self.speeds {
            let v: Vec<f64> = s.values.iter().map(|b| unbits(b)).collect::<Option<_>>()?;
            if v.len() != 9 {
                return None;
            }
            let actuator_force = match &s.actuator_force {
                Some((a, b)) => Some((unbits(a)?, unbits(b)?)),
                None => None,
            };
            speeds.push(SpeedOutcome {
                speed_kmh: v[0],
                metric: v[1],
                penalty: v[2],
                value: v[3],
                delta_f: v[4],
                std_force: v[5],
                min_force: v[6],
                max_force: v[7],
                separation_time: v[8],
                separations: s.separations,
                actuator_force,
                statistics: s.statistics.clone(),
            });
        }
        Some(Evaluation {
            cost: unbits(&self.cost)?,
            penalty: unbits(&self.penalty)?,
            speeds,
            simulations: self.simulations,
            failure: self.failure.clone(),
        })
    }
}

impl crate::Study {
    /// The digest of everything the search's numbers depend on: the
    /// optimisation file as parsed, its base and comparison systems as
    /// loaded, the pancat version and the model revision.
    pub fn inputs_digest(&self) -> String {
        let text = serde_json::json!({
            "format": SHARD_FORMAT,
            "version": env!("CARGO_PKG_VERSION"),
            "model_revision": pancat_sim::MODEL_REVISION,
            "spec": self.spec,
            "base": self.base,
            "compare": self.compare.iter().map(|c| &c.spec).collect::<Vec<_>>(),
        })
        .to_string();
        digest(text.as_bytes())
    }

    /// How many pieces the method splits into: grid points, or starts. A
    /// Nelder–Mead search from one start cannot be sharded.
    pub fn shard_units(&self) -> Result<usize, OptimizeError> {
        match &self.spec.method {
            Method::Grid(g) => Ok(g.axes(&self.space, "method.grid")?.iter().product()),
            Method::GridThenNelderMead(s) => Ok(s
                .grid
                .axes(&self.space, "method.grid_then_nelder_mead.grid")?
                .iter()
                .product()),
            Method::MultiStart(s) => {
                s.check("method.multi_start")?;
                Ok(s.starts)
            }
            Method::NelderMead(_) => Err(invalid(
                "method",
                "a Nelder–Mead search from one start is one sequential chain of evaluations and cannot be split into shards: use `grid`, `grid_then_nelder_mead` (whose grid is split; the simplex runs at the merge) or `multi_start` (whose starts are split)",
            )),
        }
    }

    /// Evaluates the grid points, or runs the starts, of `shard`
    /// ([`grid_range`]).
    pub fn run_shard(
        &self,
        shard: ShardId,
        progress: &dyn Progress,
    ) -> Result<SearchShard, OptimizeError> {
        let start = Instant::now();
        let total = self.shard_units()?;
        let range = grid_range(total, shard);
        let (evaluations, starts) = match &self.spec.method {
            Method::MultiStart(s) => {
                let runs = run_starts(&self.objective, &self.space, s, range.clone(), progress)?;
                (Vec::new(), runs.iter().map(StoredStart::from).collect())
            }
            Method::Grid(g) => (self.grid_shard(g, range.clone(), progress)?, Vec::new()),
            Method::GridThenNelderMead(s) => (
                self.grid_shard(&s.grid, range.clone(), progress)?,
                Vec::new(),
            ),
            Method::NelderMead(_) => unreachable!("refused by shard_units"),
        };
        progress.finish();
        Ok(SearchShard {
            format: SHARD_FORMAT.into(),
            study: self.name.clone(),
            inputs: self.inputs_digest(),
            shard,
            grid_points: total,
            first: range.start,
            evaluations,
            starts,
            elapsed_s: start.elapsed().as_secs_f64(),
        })
    }

    fn grid_shard(
        &self,
        g: &crate::method::GridSettings,
        range: Range<usize>,
        progress: &dyn Progress,
    ) -> Result<Vec<StoredEvaluation>, OptimizeError> {
        let axes = g.axes(&self.space, "method.grid")?;
        progress.stage("grid shard", Some(range.len() as u64));
        let e = grid::evaluate(&self.objective, &self.space, &axes, range, progress);
        Ok(e.iter().map(StoredEvaluation::from).collect())
    }

    /// Merges the shards of this study's grid or starts (each named by where it came
    /// from, for the messages): refuses, listing every problem, shards from
    /// other inputs, of different counts, duplicated or missing; then
    /// records the grid in index order, runs any Nelder–Mead stage and
    /// builds the report as [`crate::Study::run`] would.
    pub fn merge(
        &self,
        shards: &[(String, SearchShard)],
        progress: &dyn Progress,
    ) -> Result<StudyOutcome, OptimizeError> {
        let total = self.shard_units()?;
        let multi = matches!(self.spec.method, Method::MultiStart(_));
        let inputs = self.inputs_digest();
        let mut problems = Vec::new();
        if shards.is_empty() {
            problems.push("no shard files were given".to_string());
        }
        let mut count: Option<(usize, &str)> = None;
        let mut found: BTreeMap<usize, Vec<&str>> = BTreeMap::new();
        let mut grid: Vec<Option<Evaluation>> = vec![None; if multi { 0 } else { total }];
        let mut runs: Vec<Option<StartRun>> = vec![None; if multi { total } else { 0 }];
        for (src, s) in shards {
            if s.format != SHARD_FORMAT {
                problems.push(format!(
                    "{src}: not a grid shard file (format `{}`, expected `{SHARD_FORMAT}`)",
                    s.format
                ));
                continue;
            }
            if s.inputs != inputs {
                problems.push(format!(
                    "{src}: shard {} was made from other inputs (digest {}; the optimisation file, its systems and the model give {inputs} now): the file, a system it names or pancat changed since; rerun that shard",
                    s.shard, s.inputs
                ));
                continue;
            }
            match count {
                None => count = Some((s.shard.count, src)),
                Some((n, first)) if n != s.shard.count => {
                    problems.push(format!(
                        "{src}: shard {} belongs to a split into {} shards, but {first} to a split into {n}",
                        s.shard, s.shard.count
                    ));
                    continue;
                }
                Some(_) => {}
            }
            let range = grid_range(total, s.shard);
            let held = if multi {
                s.starts.len()
            } else {
                s.evaluations.len()
            };
            let what = if multi { "starts" } else { "grid points" };
            if s.grid_points != total || s.first != range.start || held != range.len() {
                problems.push(format!(
                    "{src}: shard {} should hold {what} {}..{} of {total}, it holds {held} from {} of {}",
                    s.shard, range.start, range.end, s.first, s.grid_points
                ));
                continue;
            }
            found.entry(s.shard.index).or_default().push(src);
            if multi {
                for (k, st) in s.starts.iter().enumerate() {
                    match st.decode().filter(|r| r.start == range.start + k) {
                        Some(r) => runs[range.start + k] = Some(r),
                        None => {
                            problems.push(format!("{src}: start {} is malformed", range.start + k))
                        }
                    }
                }
            } else {
                for (k, e) in s.evaluations.iter().enumerate() {
                    match e.decode() {
                        Some(e) => grid[range.start + k] = Some(e),
                        None => problems.push(format!(
                            "{src}: the evaluation of grid point {} is malformed",
                            range.start + k
                        )),
                    }
                }
            }
        }
        for (i, srcs) in &found {
            if srcs.len() > 1 {
                problems.push(format!(
                    "shard {i}/{} is given {} times ({})",
                    count.map_or(0, |c| c.0),
                    srcs.len(),
                    srcs.join(", ")
                ));
            }
        }
        if let Some((n, _)) = count {
            let missing: Vec<String> = (0..n)
                .filter(|i| !found.contains_key(i))
                .map(|i| format!("{i}/{n}"))
                .collect();
            if !missing.is_empty() {
                problems.push(format!(
                    "{} of {n} shards missing: {}",
                    missing.len(),
                    missing.join(", ")
                ));
            }
        }
        if !problems.is_empty() {
            return Err(OptimizeError::Merge(problems));
        }
        let pre = if multi {
            Precomputed::Starts(
                runs.into_iter()
                    .map(|r| r.expect("every shard found"))
                    .collect(),
            )
        } else {
            Precomputed::Grid(
                grid.into_iter()
                    .map(|e| e.expect("every shard found"))
                    .collect(),
            )
        };
        let mut outcome = minimize_with(
            &self.objective,
            &self.space,
            &self.spec.method,
            progress,
            Some(pre),
        )?;
        outcome.elapsed_s += shards.iter().map(|(_, s)| s.elapsed_s).sum::<f64>();
        self.finish(outcome)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn parse_and_environment() {
        assert_eq!(
            ShardId::parse("3/16").unwrap(),
            ShardId {
                index: 3,
                count: 16
            }
        );
        for bad in ["16/16", "1", "a/2", "0/0", "-1/3"] {
            assert!(ShardId::parse(bad).is_err(), "{bad}");
        }
        let e = ShardId::parse("3/3").unwrap_err().to_string();
        assert!(e.contains("--shard") && e.contains("0/3 to 2/3"), "{e}");
        let (s, said) = ShardId::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "12"),
                ("SLURM_ARRAY_TASK_MIN", "10"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ]),
            None,
        )
        .unwrap();
        assert_eq!(s, ShardId { index: 2, count: 4 });
        assert!(
            said.contains("Slurm") && said.contains("SLURM_ARRAY_TASK_ID=12"),
            "{said}"
        );
        let (s, said) = ShardId::from_env(env(&[("JOB_COMPLETION_INDEX", "5")]), Some(8)).unwrap();
        assert_eq!(s, ShardId { index: 5, count: 8 });
        assert!(said.contains("Kubernetes"), "{said}");
        let e = ShardId::from_env(env(&[("JOB_COMPLETION_INDEX", "5")]), None).unwrap_err();
        assert!(e.to_string().contains("--shard-count"), "{e}");
        assert!(ShardId::from_env(env(&[]), None).is_err());
        let e = ShardId::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ]),
            Some(5),
        )
        .unwrap_err();
        assert!(e.to_string().contains("disagrees"), "{e}");
    }

    #[test]
    fn ranges_cover_the_grid_once() {
        for total in [0, 1, 7, 625] {
            for count in [1, 3, 16] {
                let mut next = 0;
                for index in 0..count {
                    let r = grid_range(total, ShardId { index, count });
                    assert_eq!(r.start, next);
                    assert!(r.len() <= total / count + 1);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
    }

    /// Statistics whose numbers are hard to print and read back exactly.
    fn awkward_statistics() -> pancat_sim::ContactStatistics {
        let x = |k: u32| 0.1 * f64::from(k) + 1e-17 * f64::from(k).sqrt();
        pancat_sim::ContactStatistics {
            lowpass_hz: 20.0,
            mean: x(1),
            std: x(2) / 3.0,
            statistical_max: 123.456_789_012_345_67,
            statistical_min: -9.876_543_210_987_654e-3,
            max: f64::MAX,
            min: f64::MIN_POSITIVE,
            loss_of_contact_percent: 5e-324,
            support_uplift_max: Some(2.0f64.sqrt() * 1e-3),
            window: pancat_sim::statistics::StatisticsWindow {
                start: x(5),
                end: x(29) / 7.0,
                start_position: std::f64::consts::E,
                end_position: 196.6 - x(3),
            },
        }
    }

    #[test]
    fn evaluations_round_trip_exactly() {
        let e = Evaluation {
            cost: 0.1 + 0.2,
            penalty: 1e-300,
            speeds: vec![SpeedOutcome {
                speed_kmh: 170.0,
                metric: std::f64::consts::PI,
                penalty: 0.0,
                value: 3.0,
                delta_f: 1.0 / 3.0,
                std_force: 2.0,
                min_force: -0.0,
                max_force: 5e-324,
                separations: 2,
                separation_time: 0.01,
                actuator_force: Some((-1.5, 2.5)),
                statistics: Some(awkward_statistics()),
            }],
            simulations: 1,
            failure: None,
        };
        let s = StoredEvaluation::from(&e);
        let text = serde_json::to_string(&s).unwrap();
        let back: StoredEvaluation = serde_json::from_str(&text).unwrap();
        let d = back.decode().unwrap();
        assert_eq!(d, e);
        assert_eq!(d.speeds[0].min_force.to_bits(), (-0.0f64).to_bits());
    }
}
