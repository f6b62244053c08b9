//! Sharded study runs: the points of the selected studies split over the
//! tasks of a job array, and the merge that writes the same results as one
//! machine.
//!
//! * **Partition** ([`partition`]): every point of every selected study,
//!   in study order then point order, gets an estimated cost
//!   ([`estimate_cost`]); the points are taken from the dearest down (ties
//!   in that order) and each goes to the shard with the least estimated
//!   cost so far (ties: the lowest index). The partition depends only on
//!   the inputs and the shard count, so every task computes the same one.
//! * **A shard** ([`run_shard`], `pancat run … --shard I/N --results DIR`)
//!   computes only its points, into `DIR/<study>/.points.jsonl` (the cache
//!   format of [`crate::cache`], values stored as bits), and then writes its
//!   manifest `DIR/shard-I-of-N.json` ([`ShardManifest`]): the shard, the
//!   digest of its inputs and, per study, its digest and the points it
//!   computed. A manifest is written only once its points are all done;
//!   each shard needs its own `DIR`.
//! * **The merge** ([`merge`], `pancat merge DIR… --results results`)
//!   refuses, listing every problem, shards from other inputs than the
//!   studies now in the studies folder, of different counts, duplicated,
//!   missing, overlapping, or whose points are not in their cache; then
//!   writes each study's cache in point order and builds its tables and
//!   figures from it (no point is computed; a figure of a time history
//!   reruns its one simulation, as an unsharded run does), and the index
//!   when the shards
//!   covered every study of the folder — byte for byte what an unsharded
//!   run writes (only the caches' line order differs, which a parallel run
//!   does not fix either).
//!
//! A study's digest covers its file as parsed and the cache key of each of
//! its points, which holds the point's full resolved system and analysis,
//! the pancat version and the model revision.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use pancat_optimize::shard::digest;
pub use pancat_optimize::ShardId;

use crate::cache::{point_key, PointCache, CACHE_FILE};
use crate::error::StudyError;
use crate::points::{resolve, Resolved};
use crate::runner::{load_study, study_name, Runner, StudyRun};
use crate::spec::Study;

/// The format tag of a shard manifest.
pub const MANIFEST_FORMAT: &str = "pancat-study-shard/1";

/// A selected study, resolved.
#[derive(Debug, Clone)]
pub struct Selected {
    /// Its name (file stem).
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// The study.
    pub study: Study,
    /// Its points.
    pub resolved: Resolved,
    /// The cache key of each point.
    pub keys: Vec<String>,
    /// Its digest (the study as parsed, and its points' keys).
    pub digest: String,
}

/// Reads and resolves the study files, in the order given.
pub fn select(files: &[PathBuf]) -> Result<Vec<Selected>, StudyError> {
    files
        .iter()
        .map(|path| {
            let study = load_study(path)?;
            let name = study_name(path);
            if let Some(rule) = crate::files::plain_file_name(&name) {
                return Err(StudyError::Invalid(format!(
                    "{}: the study's name `{name}` {rule}",
                    path.display()
                )));
            }
            let dir = path.parent().unwrap_or(Path::new("."));
            let resolved =
                resolve(&study, dir).map_err(|e| e.context(&path.display().to_string()))?;
            let keys: Vec<String> = resolved
                .points
                .iter()
                .map(|p| point_key(&p.system, &p.analysis))
                .collect();
            let text = serde_json::json!({ "study": study, "points": keys }).to_string();
            Ok(Selected {
                digest: digest(text.as_bytes()),
                name,
                path: path.clone(),
                study,
                resolved,
                keys,
            })
        })
        .collect()
}

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
}

/// A point's estimated cost, in units of one mode-step: for a time run the
/// integration steps (duration / time step) times the state size (the
/// catenary's kept modes plus ten per pantograph); for a search by
/// simulation (`optimize`) one run per evaluation it may make (grid points,
/// plus the simplex's iteration limit per restart) and speed; for the other
/// kinds (frequency response, stiffness, LQR), whose work is dense linear
/// algebra on the modes, seven times the cube of the kept modes (about 0.6
/// of a 3 s run at M = 20, as measured). Only the balance of the shards
/// depends on it, never a number.
pub fn estimate_cost(system: &Value, analysis: &Value) -> f64 {
    let m = num(system, &["catenary", "sine_terms"])
        .unwrap_or(20.0)
        .max(1.0);
    let kept = match system
        .get("catenary")
        .and_then(|c| c.get("modes"))
        .and_then(Value::as_str)
    {
        Some("lower_half") | None => m,
        _ => 2.0 * m,
    };
    let pantographs = system
        .get("pantographs")
        .and_then(Value::as_array)
        .map_or(1, Vec::len) as f64;
    let steps = num(system, &["duration"]).unwrap_or(3.0)
        / num(system, &["time_step"]).unwrap_or(1e-3).max(1e-9);
    let run = steps.clamp(1.0, 1e12) * (kept + 10.0 * pantographs);
    match analysis.get("kind").and_then(Value::as_str) {
        Some("time") | Some("loss_of_contact") => run,
        Some("optimize") => run * search_runs(analysis.get("search").unwrap_or(&Value::Null)),
        Some("lqr") if analysis.get("simulate") == Some(&Value::Bool(true)) => {
            run + 7.0 * kept.powi(3)
        }
        _ => 7.0 * kept.powi(3),
    }
}

/// The most simulations a search (an `optimize` analysis's `search`) may
/// run, roughly: (grid points + simplex iterations × (restarts + 1)) × speeds.
fn search_runs(search: &Value) -> f64 {
    let vars = search
        .get("variables")
        .and_then(Value::as_array)
        .map_or(1, Vec::len) as i32;
    let speeds = search
        .get("speeds")
        .and_then(Value::as_array)
        .map_or(1, Vec::len)
        .max(1) as f64;
    let method = search.get("method").unwrap_or(&Value::Null);
    let grid_of = |g: &Value| -> f64 {
        g.get("points")
            .and_then(Value::as_f64)
            .map_or(0.0, |p| p.powi(vars))
    };
    let nm_of = |n: &Value| -> f64 {
        let iters = n.get("max_iters").and_then(Value::as_f64).unwrap_or(100.0);
        let restarts = n.get("restarts").and_then(Value::as_f64).unwrap_or(0.0);
        iters * (restarts + 1.0)
    };
    let evaluations = if let Some(g) = method.get("grid") {
        grid_of(g)
    } else if let Some(n) = method.get("nelder_mead") {
        nm_of(n)
    } else if let Some(b) = method.get("grid_then_nelder_mead") {
        grid_of(b.get("grid").unwrap_or(&Value::Null))
            + nm_of(b.get("nelder_mead").unwrap_or(&Value::Null))
    } else {
        100.0
    };
    evaluations.clamp(1.0, 1e9) * speeds
}

/// The points of each shard, as (study position, point index) pairs in
/// study then point order ([`crate::shard`] describes the rule).
pub fn partition(selected: &[Selected], count: usize) -> Vec<Vec<(usize, usize)>> {
    let mut all: Vec<(f64, usize, usize)> = selected
        .iter()
        .enumerate()
        .flat_map(|(s, sel)| {
            sel.resolved
                .points
                .iter()
                .enumerate()
                .map(move |(i, p)| (estimate_cost(&p.system, &p.analysis), s, i))
        })
        .collect();
    // Dearest first; a stable sort keeps study/point order among equals.
    all.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut load = vec![0.0f64; count.max(1)];
    let mut shards = vec![Vec::new(); count.max(1)];
    for (cost, s, i) in all {
        let k = (0..load.len())
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b)))
            .expect("at least one shard");
        load[k] += cost;
        shards[k].push((s, i));
    }
    for sh in &mut shards {
        sh.sort_unstable();
    }
    shards
}

/// One study's part in a shard manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestStudy {
    /// The study's name.
    pub name: String,
    /// Its digest ([`Selected::digest`]).
    pub digest: String,
    /// Its number of points.
    pub points: usize,
    /// The points this shard computed.
    pub mine: Vec<usize>,
}

/// A shard manifest, `DIR/shard-I-of-N.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardManifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// The pancat version that wrote it.
    pub pancat: String,
    /// The model revision it ran.
    pub model_revision: u32,
    /// Which shard.
    pub shard: ShardId,
    /// Digest of every selected study's digest, in order.
    pub inputs: String,
    /// Whether the selection was every study of the studies folder (the
    /// merge then writes the index).
    pub all: bool,
    /// The selected studies, in order.
    pub studies: Vec<ManifestStudy>,
    /// This shard's estimated cost and the whole selection's
    /// ([`estimate_cost`] units).
    pub estimated_cost: (f64, f64),
}

fn inputs_digest(selected: &[Selected]) -> String {
    let all: Vec<(&str, &str)> = selected
        .iter()
        .map(|s| (s.name.as_str(), s.digest.as_str()))
        .collect();
    digest(serde_json::json!(all).to_string().as_bytes())
}

fn manifest_name(shard: ShardId) -> String {
    format!("{}.json", shard.file_stem())
}

fn shard_manifests(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.file_name().and_then(|n| n.to_str()).is_some_and(|n| {
                    n.starts_with("shard-") && n.contains("-of-") && n.ends_with(".json")
                })
        })
        .collect();
    v.sort();
    v
}

/// What a shard run did.
#[derive(Debug, Clone)]
pub struct ShardRun {
    /// The manifest written.
    pub manifest: ShardManifest,
    /// Where it was written.
    pub path: PathBuf,
    /// Points computed now, and points found in the folder's cache.
    pub computed: usize,
    /// Points taken from the cache.
    pub reused: usize,
}

/// Computes shard `shard` of the selected studies into `dir` and writes
/// its manifest; `all` says the selection is the whole studies folder.
pub fn run_shard(
    runner: &Runner,
    selected: &[Selected],
    all: bool,
    shard: ShardId,
    dir: &Path,
) -> Result<ShardRun, StudyError> {
    let own = dir.join(manifest_name(shard));
    if let Some(other) = shard_manifests(dir).into_iter().find(|p| *p != own) {
        return Err(StudyError::Invalid(format!(
            "--results {}: the folder already holds another shard ({}); give each shard its own folder, e.g. --results shards/{}",
            dir.display(),
            other.display(),
            shard.index
        )));
    }
    let parts = partition(selected, shard.count);
    let mine = &parts[shard.index];
    let mut studies = Vec::new();
    let (mut computed, mut reused) = (0, 0);
    let (mut cost, mut total_cost) = (0.0, 0.0);
    for (s, sel) in selected.iter().enumerate() {
        let indices: Vec<usize> = mine.iter().filter(|p| p.0 == s).map(|p| p.1).collect();
        for p in &sel.resolved.points {
            total_cost += estimate_cost(&p.system, &p.analysis);
        }
        for &i in &indices {
            let p = &sel.resolved.points[i];
            cost += estimate_cost(&p.system, &p.analysis);
        }
        if !indices.is_empty() {
            let (c, r) = runner
                .compute_points(&sel.resolved, &indices, &dir.join(&sel.name))
                .map_err(|e| e.context(&sel.name))?;
            computed += c;
            reused += r;
        }
        studies.push(ManifestStudy {
            name: sel.name.clone(),
            digest: sel.digest.clone(),
            points: sel.keys.len(),
            mine: indices,
        });
    }
    let manifest = ShardManifest {
        format: MANIFEST_FORMAT.into(),
        pancat: env!("CARGO_PKG_VERSION").into(),
        model_revision: pancat_sim::MODEL_REVISION,
        shard,
        inputs: inputs_digest(selected),
        all,
        studies,
        estimated_cost: (cost, total_cost),
    };
    let mut text = serde_json::to_string_pretty(&manifest)?;
    text.push('\n');
    std::fs::create_dir_all(dir).map_err(|e| StudyError::Io(format!("{}: {e}", dir.display())))?;
    crate::files::write_file(&own, text.as_bytes())?;
    Ok(ShardRun {
        manifest,
        path: own,
        computed,
        reused,
    })
}

/// Merges the shard folders `dirs` into `results`, the studies read from
/// `studies_dir` by the names in the manifests, and writes the index
/// (`results/README.md`) once every study is complete; returns each
/// study's run (nothing is computed). Every problem found is listed in one
/// error.
pub fn merge(
    runner: &Runner,
    studies_dir: &Path,
    dirs: &[PathBuf],
    results: &Path,
) -> Result<Vec<StudyRun>, StudyError> {
    let mut problems: Vec<String> = Vec::new();
    let mut manifests: Vec<(PathBuf, ShardManifest)> = Vec::new();
    for d in dirs {
        let found = shard_manifests(d);
        if found.is_empty() {
            problems.push(format!(
                "{}: no shard manifest (shard-I-of-N.json): not a shard folder, or its run has not finished",
                d.display()
            ));
        }
        for m in found {
            let text = pancat_sim::input::read_text(&m)
                .map_err(|e| StudyError::Io(format!("cannot read {}: {e}", m.display())));
            match text.and_then(|t| serde_json::from_str::<ShardManifest>(&t).map_err(Into::into)) {
                Ok(man) if man.format == MANIFEST_FORMAT => manifests.push((d.clone(), man)),
                Ok(man) => problems.push(format!(
                    "{}: format `{}`, expected `{MANIFEST_FORMAT}`",
                    m.display(),
                    man.format
                )),
                Err(e) => problems.push(format!("{}: not a shard manifest: {e}", m.display())),
            }
        }
    }
    if manifests.is_empty() {
        problems.push("no shard to merge".into());
        return Err(StudyError::Invalid(merge_message(&problems)));
    }
    // The selection, as the first manifest names it, from the studies now in the folder.
    let first = &manifests[0].1;
    let files: Vec<PathBuf> = first
        .studies
        .iter()
        .map(|s| studies_dir.join(format!("{}.json", s.name)))
        .collect();
    let selected = select(&files)?;
    if first.all {
        let now: Vec<String> = crate::runner::study_files(studies_dir)?
            .iter()
            .map(|f| study_name(f))
            .collect();
        let then: Vec<&String> = first.studies.iter().map(|s| &s.name).collect();
        if now.iter().collect::<Vec<_>>() != then {
            problems.push(format!(
                "the shards ran every study of the folder then ({}), but {} now holds {}",
                then.len(),
                studies_dir.display(),
                now.join(", ")
            ));
        }
    }
    let inputs = inputs_digest(&selected);
    let count = first.shard.count;
    let mut by_index: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut good: Vec<&(PathBuf, ShardManifest)> = Vec::new();
    for entry in &manifests {
        let (d, m) = entry;
        let who = format!("shard {} ({})", m.shard, d.display());
        if m.shard.count != count {
            problems.push(format!(
                "{who}: one of {} shards, but {} is one of {count}",
                m.shard.count,
                manifests[0].0.display()
            ));
            continue;
        }
        if m.inputs != inputs {
            let names: Vec<&str> = m.studies.iter().map(|s| s.name.as_str()).collect();
            let ours: Vec<&str> = selected.iter().map(|s| s.name.as_str()).collect();
            if names != ours {
                problems.push(format!(
                    "{who}: made for other studies ({}) than the first shard ({})",
                    names.join(", "),
                    ours.join(", ")
                ));
            } else {
                let changed: Vec<&str> = m
                    .studies
                    .iter()
                    .zip(&selected)
                    .filter(|(a, b)| a.digest != b.digest)
                    .map(|(a, _)| a.name.as_str())
                    .collect();
                problems.push(format!(
                    "{who}: made from other inputs than {} holds now: {} changed since (its study file, a system it uses, or the pancat version or model revision); rerun the shards",
                    studies_dir.display(),
                    changed.join(", ")
                ));
            }
            continue;
        }
        by_index
            .entry(m.shard.index)
            .or_default()
            .push(d.display().to_string());
        good.push(entry);
    }
    for (i, ds) in &by_index {
        if ds.len() > 1 {
            problems.push(format!(
                "shard {i}/{count} is given {} times ({})",
                ds.len(),
                ds.join(", ")
            ));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !by_index.contains_key(i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        problems.push(format!(
            "{} of {count} shards missing: {}",
            missing.len(),
            missing.join(", ")
        ));
    }
    // Each point once, from the shard the partition gives it to.
    let parts = partition(&selected, count);
    let mut owner: Vec<Vec<Option<usize>>> =
        selected.iter().map(|s| vec![None; s.keys.len()]).collect();
    let mut seen = std::collections::BTreeSet::new();
    let mut overlaps: BTreeMap<(usize, usize), Vec<String>> = BTreeMap::new();
    for (d, m) in &good {
        // A shard given twice is reported above, not as overlapping itself.
        if !seen.insert(m.shard.index) {
            continue;
        }
        let who = format!("shard {} ({})", m.shard, d.display());
        let expected: Vec<(usize, usize)> = parts[m.shard.index].clone();
        let claimed: Vec<(usize, usize)> = m
            .studies
            .iter()
            .enumerate()
            .flat_map(|(s, st)| st.mine.iter().map(move |&i| (s, i)))
            .collect();
        if claimed != expected {
            problems.push(format!(
                "{who}: holds other points than the partition into {count} gives it"
            ));
        }
        for &(s, i) in &claimed {
            match owner[s].get(i) {
                Some(Some(other)) => overlaps
                    .entry((*other, m.shard.index))
                    .or_default()
                    .push(format!("{} point {i}", selected[s].name)),
                Some(None) => owner[s][i] = Some(m.shard.index),
                None => problems.push(format!(
                    "{who}: point {i} of {} does not exist",
                    selected[s].name
                )),
            }
        }
    }
    for ((a, b), points) in &overlaps {
        let shown: Vec<&str> = points.iter().take(5).map(String::as_str).collect();
        problems.push(format!(
            "shards {a}/{count} and {b}/{count} overlap: both hold {} point(s) ({}{})",
            points.len(),
            shown.join(", "),
            if points.len() > shown.len() {
                ", …"
            } else {
                ""
            }
        ));
    }
    if !problems.is_empty() {
        return Err(StudyError::Invalid(merge_message(&problems)));
    }
    // The points, from each shard's cache.
    let mut merged: Vec<BTreeMap<usize, crate::cache::PointResult>> =
        vec![BTreeMap::new(); selected.len()];
    for (d, m) in &good {
        for (s, st) in m.studies.iter().enumerate() {
            if st.mine.is_empty() {
                continue;
            }
            let sel = &selected[s];
            let cache = PointCache::open(&d.join(&sel.name).join(CACHE_FILE), false)
                .map_err(|e| StudyError::Io(format!("{}: {e}", d.display())))?;
            let lost: Vec<String> = st
                .mine
                .iter()
                .filter_map(|&i| match cache.get(&sel.keys[i]) {
                    Some(r) => {
                        merged[s].insert(i, r.clone());
                        None
                    }
                    None => Some(i.to_string()),
                })
                .collect();
            if !lost.is_empty() {
                problems.push(format!(
                    "shard {} ({}): points {} of {} are not in its cache {}",
                    m.shard,
                    d.display(),
                    lost.join(", "),
                    sel.name,
                    d.join(&sel.name).join(CACHE_FILE).display()
                ));
            }
        }
    }
    if !problems.is_empty() {
        return Err(StudyError::Invalid(merge_message(&problems)));
    }
    let mut runs = Vec::new();
    for (s, sel) in selected.iter().enumerate() {
        let out = results.join(&sel.name);
        let cache = PointCache::open(&out.join(CACHE_FILE), true)
            .map_err(|e| StudyError::Io(format!("{}: {e}", out.display())))?;
        for (i, r) in &merged[s] {
            cache
                .append(&sel.keys[*i], r)
                .map_err(|e| StudyError::Io(format!("{}: {e}", out.display())))?;
        }
        drop(cache);
        runs.push(
            runner
                .run_resolved_with(&sel.name, &sel.study, &sel.resolved, &out, true)
                .map_err(|e| e.context(&sel.path.display().to_string()))?,
        );
    }
    // As an unsharded run of studies of the folder does (`pancat run`),
    // whether they were `--all` or named: the merged studies are the
    // folder's by construction.
    if runs.iter().all(|r| r.complete) {
        crate::index::write_index(studies_dir, results)?;
    }
    Ok(runs)
}

fn merge_message(problems: &[String]) -> String {
    let mut s = format!(
        "cannot merge the shards ({} problem{}):",
        problems.len(),
        if problems.len() == 1 { "" } else { "s" }
    );
    for p in problems {
        s.push_str("\n  - ");
        s.push_str(p);
    }
    s
}
