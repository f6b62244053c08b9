//! Running studies: points in parallel (rayon), catenary modes shared,
//! finished points cached, results written atomically.
//!
//! The results do not depend on the thread count: each point is computed on
//! its own and the results are put back in the points' order before the
//! tables are built. A point that fails records its error in its row and
//! the others go on. Tables are written only once every point is done, so an
//! interrupted run leaves the previous results intact; the points it had
//! finished are in the study's cache ([`crate::cache`]) and a rerun computes
//! only the missing ones.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::analyses::{evaluate, evaluate_many, ModesCache};
use crate::cache::{point_key, PointCache, PointResult, CACHE_FILE};
pub use crate::catalog::{load_study, study_files, study_name};
use crate::error::StudyError;
use crate::points::{resolve, Resolved};
use crate::spec::Study;
use crate::tables::ResultTable;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunnerOptions {
    /// Ignore (and rewrite) the cache of finished points.
    pub fresh: bool,
    /// Compute at most this many missing points, then stop without writing
    /// the tables (for tests of interruption; `None`: no limit).
    pub limit: Option<usize>,
    /// Show a progress bar (only ever on a terminal).
    pub progress: bool,
    /// Draw the figures.
    pub figures: bool,
    /// Worker threads; `None`: rayon's global pool (one per core, or the
    /// pool the caller installed).
    pub threads: Option<usize>,
}

impl Default for RunnerOptions {
    fn default() -> Self {
        RunnerOptions {
            fresh: false,
            limit: None,
            progress: true,
            figures: true,
            threads: None,
        }
    }
}

/// What a study run did.
#[derive(Debug, Clone)]
pub struct StudyRun {
    /// The study's name.
    pub name: String,
    /// Its results folder.
    pub dir: PathBuf,
    /// Number of points.
    pub points: usize,
    /// Points computed in this run.
    pub computed: usize,
    /// Points taken from the cache.
    pub reused: usize,
    /// Points that met an error.
    pub failed: usize,
    /// Whether every point is done and the tables were written.
    pub complete: bool,
    /// Whether the cache disagreed with a recomputed point and was dropped.
    pub cache_dropped: bool,
    /// Figures written.
    pub figures: Vec<PathBuf>,
    /// Every file of results written, in order: the tables, then the
    /// figures (not the point cache and the figure manifest, pancat's own
    /// bookkeeping).
    pub written: Vec<PathBuf>,
    /// Problems that did not stop the run (figures that could not be drawn).
    pub warnings: Vec<String>,
    /// The table, when complete.
    pub table: Option<ResultTable>,
}

/// Runs studies, sharing catenary modes between them.
#[derive(Debug, Default)]
pub struct Runner {
    /// Options.
    pub options: RunnerOptions,
    /// Modes shared by every point and study of this runner.
    pub modes: ModesCache,
    pool: Option<rayon::ThreadPool>,
    cancel: Arc<AtomicBool>,
}

fn progress_bar(len: usize, name: &str, wanted: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::hidden());
    if wanted && std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{msg:28} [{bar:30}] {pos}/{len} points ({elapsed})")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(name.to_string());
    }
    bar
}

impl Runner {
    /// A runner with these options.
    pub fn new(options: RunnerOptions) -> Result<Self, StudyError> {
        let pool = match options.threads {
            Some(0) => return Err(StudyError::Invalid("threads: must be at least 1".into())),
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| StudyError::Io(format!("cannot start {n} threads: {e}")))?,
            ),
            None => None,
        };
        Ok(Runner {
            options,
            modes: ModesCache::default(),
            pool,
            cancel: Arc::default(),
        })
    }

    /// A flag that stops the runner when set (from any thread; the Python
    /// package sets it on a keyboard interrupt): points not yet started are
    /// skipped and the study ends with [`StudyError::Cancelled`].
    pub fn cancel_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.cancel)
    }

    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }

    /// Runs one study file and writes its results to `results_root/<name>/`.
    pub fn run_study(&self, path: &Path, results_root: &Path) -> Result<StudyRun, StudyError> {
        let study = load_study(path)?;
        let name = study_name(path);
        if let Some(rule) = crate::files::plain_file_name(&name) {
            return Err(StudyError::Invalid(format!(
                "{}: the study's name `{name}` (its file name without `.json`) {rule}; it names its results folder",
                path.display()
            )));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let resolved = resolve(&study, dir).map_err(|e| e.context(&path.display().to_string()))?;
        self.run_resolved(&name, &study, &resolved, &results_root.join(&name))
    }

    /// Runs a resolved study, writing into `out`.
    pub fn run_resolved(
        &self,
        name: &str,
        study: &Study,
        resolved: &Resolved,
        out: &Path,
    ) -> Result<StudyRun, StudyError> {
        self.run_resolved_with(name, study, resolved, out, false)
    }

    /// [`Runner::run_resolved`]; with `cached_only` (a merge of shards,
    /// [`crate::shard`]) every point must be in the cache: none is
    /// computed or spot-checked, and a missing one is an error.
    pub fn run_resolved_with(
        &self,
        name: &str,
        study: &Study,
        resolved: &Resolved,
        out: &Path,
        cached_only: bool,
    ) -> Result<StudyRun, StudyError> {
        check_memory(resolved)?;
        let io = |e: std::io::Error| StudyError::Io(format!("{}: {e}", out.display()));
        std::fs::create_dir_all(out).map_err(io)?;
        crate::files::remove_leftovers(out);
        let keys: Vec<String> = resolved
            .points
            .iter()
            .map(|p| point_key(&p.system, &p.analysis))
            .collect();
        let mut cache = PointCache::open(&out.join(CACHE_FILE), self.options.fresh).map_err(io)?;
        let eval = |i: usize| -> PointResult {
            let p = &resolved.points[i];
            evaluate(&p.system, &p.analysis, &self.modes).map_err(|e| e.to_string())
        };
        // Spot check: recompute one cached point; a disagreement means the
        // model changed since the cache was written.
        let mut cache_dropped = false;
        if cached_only {
            let missing = (0..keys.len())
                .filter(|&i| cache.get(&keys[i]).is_none())
                .count();
            if missing > 0 {
                return Err(StudyError::Invalid(format!(
                    "{name}: {missing} of its {} points are not in the merged shards",
                    keys.len()
                )));
            }
        } else if let Some(i) = (0..keys.len()).find(|&i| cache.get(&keys[i]).is_some()) {
            if cache.get(&keys[i]) != Some(&eval(i)) {
                cache.clear().map_err(io)?;
                cache_dropped = true;
            }
        }
        let mut missing: Vec<usize> = (0..keys.len())
            .filter(|&i| cache.get(&keys[i]).is_none())
            .collect();
        let reused = keys.len() - missing.len();
        let limited = self.options.limit.is_some_and(|l| l < missing.len());
        if let Some(l) = self.options.limit {
            missing.truncate(l);
        }
        let bar = progress_bar(missing.len(), name, self.options.progress);
        let append_errors = AtomicUsize::new(0);
        let cancelled = || self.cancel.load(Ordering::Relaxed);
        // A few points at a time: their runs may go together (`evaluate_many`).
        let fresh: Vec<(usize, PointResult)> = self.install(|| {
            missing
                .par_chunks(AT_ONCE)
                .filter(|_| !cancelled())
                .flat_map_iter(|chunk| {
                    let results = self.evaluate_chunk(resolved, chunk);
                    let done: Vec<(usize, PointResult)> =
                        chunk.iter().copied().zip(results).collect();
                    for (i, r) in &done {
                        if cache.append(&keys[*i], r).is_err() {
                            append_errors.fetch_add(1, Ordering::Relaxed);
                        }
                        bar.inc(1);
                    }
                    done
                })
                .collect()
        });
        bar.finish_and_clear();
        if cancelled() {
            return Err(StudyError::Cancelled {
                computed: fresh.len(),
            });
        }
        let mut run = StudyRun {
            name: name.to_string(),
            dir: out.to_path_buf(),
            points: keys.len(),
            computed: fresh.len(),
            reused,
            failed: 0,
            complete: false,
            cache_dropped,
            figures: Vec::new(),
            written: Vec::new(),
            warnings: Vec::new(),
            table: None,
        };
        if append_errors.load(Ordering::Relaxed) > 0 {
            run.warnings
                .push("some finished points could not be written to the cache".into());
        }
        if limited {
            return Ok(run);
        }
        let mut results: Vec<Option<PointResult>> = vec![None; keys.len()];
        for (i, r) in fresh {
            results[i] = Some(r);
        }
        let results: Vec<PointResult> = results
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                r.or_else(|| cache.get(&keys[i]).cloned())
                    .unwrap_or_else(|| Err("point not computed".into()))
            })
            .collect();
        run.failed = results.iter().filter(|r| r.is_err()).count();
        // A sampled study writes its summary as the table and every sample
        // to `samples.csv`; its figures are drawn from the samples.
        let full = crate::tables::build(name, study, resolved, &results)?;
        let summary = crate::sampling::summarise(study, &full)?;
        if summary.is_some() {
            let csv = crate::sampling::samples_csv(study, resolved, &full);
            let path = out.join(crate::sampling::SAMPLES_FILE);
            crate::output::write_atomic(&path, csv.as_bytes())?;
            run.written.push(path);
        }
        run.written.extend(crate::output::write_table(
            out,
            summary.as_ref().unwrap_or(&full),
        )?);
        if self.options.figures {
            let drawn = crate::figures::draw_all(study, resolved, &full, out, &self.modes);
            for d in drawn {
                match d {
                    Ok(p) => {
                        run.written.push(p.clone());
                        run.figures.push(p);
                    }
                    Err(e) => run.warnings.push(format!("figure: {e}")),
                }
            }
            // Remove only the figures (and samples) an earlier run wrote and
            // this one did not.
            let mut mine = run.figures.clone();
            if summary.is_some() {
                mine.push(out.join(crate::sampling::SAMPLES_FILE));
            }
            let manifest = crate::files::Manifest::read(out);
            manifest.remove_stale(out, &mine);
            let written = crate::files::Manifest {
                files: mine
                    .iter()
                    .filter_map(|p| p.file_name().and_then(|n| n.to_str()).map(str::to_string))
                    .collect(),
            };
            if let Err(e) = written.write(out) {
                run.warnings.push(format!("manifest: {e}"));
            }
        }
        run.complete = true;
        run.table = Some(summary.unwrap_or(full));
        Ok(run)
    }

    /// Computes the points `indices` of a resolved study that are not yet
    /// in the cache `out/.points.jsonl`, appending them there (a shard's
    /// share of a study, [`crate::shard`]); returns (computed, reused).
    pub fn compute_points(
        &self,
        resolved: &Resolved,
        indices: &[usize],
        out: &Path,
    ) -> Result<(usize, usize), StudyError> {
        check_memory(resolved)?;
        let io = |e: std::io::Error| StudyError::Io(format!("{}: {e}", out.display()));
        std::fs::create_dir_all(out).map_err(io)?;
        crate::files::remove_leftovers(out);
        let cache = PointCache::open(&out.join(CACHE_FILE), self.options.fresh).map_err(io)?;
        let key = |i: usize| point_key(&resolved.points[i].system, &resolved.points[i].analysis);
        let missing: Vec<usize> = indices
            .iter()
            .copied()
            .filter(|&i| cache.get(&key(i)).is_none())
            .collect();
        let bar = progress_bar(missing.len(), "shard", self.options.progress);
        let failed = AtomicUsize::new(0);
        self.install(|| {
            missing.par_chunks(AT_ONCE).for_each(|chunk| {
                for (&i, r) in chunk.iter().zip(self.evaluate_chunk(resolved, chunk)) {
                    if cache.append(&key(i), &r).is_err() {
                        failed.fetch_add(1, Ordering::Relaxed);
                    }
                    bar.inc(1);
                }
            })
        });
        bar.finish_and_clear();
        if failed.load(Ordering::Relaxed) > 0 {
            return Err(StudyError::Io(format!(
                "{}: {} finished points could not be written to the cache",
                out.display(),
                failed.load(Ordering::Relaxed)
            )));
        }
        Ok((missing.len(), indices.len() - missing.len()))
    }

    /// The points `chunk` of a resolved study, evaluated together
    /// ([`evaluate_many`]).
    fn evaluate_chunk(&self, resolved: &Resolved, chunk: &[usize]) -> Vec<PointResult> {
        let points: Vec<(&serde_json::Value, &serde_json::Value)> = chunk
            .iter()
            .map(|&i| (&resolved.points[i].system, &resolved.points[i].analysis))
            .collect();
        evaluate_many(&points, &self.modes)
            .into_iter()
            .map(|r| r.map_err(|e| e.to_string()))
            .collect()
    }

    /// Runs every study of `studies_dir` and writes `results_root/README.md`.
    pub fn run_all(
        &self,
        studies_dir: &Path,
        results_root: &Path,
    ) -> Result<Vec<StudyRun>, StudyError> {
        let mut runs = Vec::new();
        for f in study_files(studies_dir)? {
            runs.push(self.run_study(&f, results_root)?);
        }
        if runs.iter().all(|r| r.complete) {
            crate::index::write_index(studies_dir, results_root)?;
        }
        Ok(runs)
    }
}

/// How many points the runner evaluates together ([`evaluate_many`]):
/// the runs [`pancat_sim::simulate_batch`] takes at once.
const AT_ONCE: usize = 4;

/// The most memory a study's catenary modes may take, bytes (the machines
/// this project runs on have 24 GiB).
pub const MAX_STUDY_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// Estimated memory of the modes a study computes (each distinct catenary's
/// eigenproblem, factorisation and shape table), bytes. Each run's own
/// history is bounded by the simulation crate.
pub fn estimate_memory(resolved: &Resolved) -> f64 {
    let mut seen = std::collections::HashSet::new();
    let mut bytes = 0.0;
    for p in &resolved.points {
        let Some(cat) = p.system.get("catenary") else {
            continue;
        };
        if !seen.insert(cat.to_string()) {
            continue;
        }
        let m = cat
            .get("sine_terms")
            .and_then(|v| v.as_f64())
            .unwrap_or(0.0)
            .max(4.0);
        let kept = match cat.get("modes").and_then(|v| v.as_str()) {
            Some("lower_half") | None => m,
            _ => 2.0 * m,
        };
        // Stiffness, eigenvectors, Cholesky factor and work copies (2M × 2M),
        // and the shape table (32M + 1 rows of 2N values).
        bytes += 8.0 * (4.0 * 4.0 * m * m + (32.0 * m + 1.0) * 2.0 * kept);
    }
    bytes
}

/// Refuses, before any work, a study whose modes would not fit in memory.
fn check_memory(resolved: &Resolved) -> Result<(), StudyError> {
    let bytes = estimate_memory(resolved);
    if bytes > MAX_STUDY_BYTES {
        let gib = |b: f64| b / (1u64 << 30) as f64;
        return Err(StudyError::Invalid(format!(
            "the study's catenary modes would take an estimated {:.1} GiB, more than the {:.0} GiB allowed: use fewer distinct catenaries or fewer sine terms",
            gib(bytes),
            gib(MAX_STUDY_BYTES)
        )));
    }
    Ok(())
}
