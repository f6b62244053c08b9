//! The runner's guarantees: the same bytes whatever the thread count, an
//! interrupted run leaves the previous results intact and a rerun computes
//! only the missing points, a failing point is recorded and the others go
//! on, an out-of-date cache is dropped and an edited cache line is not
//! trusted.

use std::path::{Path, PathBuf};

use pancat_studies::points::resolve;
use pancat_studies::{Runner, RunnerOptions, Study, StudyRun};

/// The workspace's `studies/` folder.
fn studies_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../studies")
}

/// A fresh, empty temporary folder for one test.
fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pancat-studies-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A 1.5 s baseline study over B_H × B_f: `bh.len() * bf.len()` points.
fn grid_study(bh: &[f64], bf: &[f64]) -> Study {
    let text = serde_json::json!({
        "title": "test grid",
        "source": "Table 3.14",
        "base": "systems/baseline.json",
        "overrides": { "duration": 1.5 },
        "axes": [
            { "name": "B_H", "path": "pantographs[0].head_damping", "values": bh },
            { "name": "B_f", "path": "pantographs[0].frame_damping", "values": bf }
        ],
        "analysis": { "kind": "time" },
        "columns": [
            { "label": "ΔF (N)", "output": "delta_f", "digits": 3 },
            { "label": "peak (cm)", "output": "peak_uplift", "scale": 100, "digits": 4 }
        ],
        "thesis": [ { "where": { "B_H": 130, "B_f": 30 }, "values": { "delta_f": 130 } } ],
        "best": [ { "column": "delta_f" } ]
    })
    .to_string();
    Study::from_json(&text).unwrap()
}

fn run(study: &Study, out: &Path, options: RunnerOptions) -> StudyRun {
    let resolved = resolve(study, &studies_dir()).unwrap();
    Runner::new(options)
        .unwrap()
        .run_resolved("grid", study, &resolved, out)
        .unwrap()
}

fn options(fresh: bool, limit: Option<usize>, threads: Option<usize>) -> RunnerOptions {
    RunnerOptions {
        fresh,
        limit,
        progress: false,
        figures: false,
        threads,
    }
}

fn tables(dir: &Path) -> Vec<(String, Vec<u8>)> {
    ["table.md", "table.csv", "table.json"]
        .iter()
        .map(|f| (f.to_string(), std::fs::read(dir.join(f)).unwrap()))
        .collect()
}

#[test]
fn one_thread_and_several_give_the_same_bytes() {
    let bh = [50.0, 75.0, 100.0, 130.0, 175.0, 250.0, 500.0, 1000.0];
    let bf = [0.0, 30.0, 60.0, 100.0, 200.0, 300.0, 500.0];
    let study = grid_study(&bh, &bf);
    let one = temp("threads-1");
    let many = temp("threads-n");
    let pool = temp("threads-pool");
    let r1 = run(&study, &one, options(true, None, Some(1)));
    assert_eq!(r1.points, 56);
    assert_eq!(r1.computed, 56);
    let rn = run(&study, &many, options(true, None, Some(3)));
    assert_eq!(rn.computed, 56);
    assert_eq!(tables(&one), tables(&many));
    // The caller's own pool (rayon::ThreadPoolBuilder), as `pancat` could install it.
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    p.install(|| run(&study, &pool, options(true, None, None)));
    assert_eq!(tables(&one), tables(&pool));
    // And from the cache: the same bytes again, nothing recomputed.
    let again = run(&study, &many, options(false, None, Some(2)));
    assert_eq!((again.computed, again.reused), (0, 56));
    assert_eq!(tables(&one), tables(&many));
    for d in [one, many, pool] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn an_interrupted_run_keeps_the_results_and_a_rerun_computes_only_what_is_missing() {
    let out = temp("resume");
    let small = grid_study(&[130.0, 250.0], &[30.0, 60.0]);
    let first = run(&small, &out, options(true, None, None));
    assert!(first.complete);
    let before = tables(&out);
    // The study grows by 6 points; the run is stopped after 4 of them.
    let big = grid_study(&[130.0, 250.0, 500.0], &[30.0, 60.0, 100.0]);
    let stopped = run(&big, &out, options(false, Some(4), None));
    assert!(!stopped.complete);
    assert_eq!((stopped.computed, stopped.reused), (4, 4));
    assert_eq!(
        tables(&out),
        before,
        "an interrupted run must leave the results intact"
    );
    // The rerun computes only the 1 point still missing.
    let resumed = run(&big, &out, options(false, None, None));
    assert!(resumed.complete);
    assert_eq!((resumed.computed, resumed.reused), (1, 8));
    assert!(!resumed.cache_dropped);
    // And its tables are those of a run from scratch.
    let scratch = temp("resume-scratch");
    run(&big, &scratch, options(true, None, None));
    assert_eq!(tables(&out), tables(&scratch));
    // `fresh` ignores the cache.
    let fresh = run(&big, &out, options(true, None, None));
    assert_eq!((fresh.computed, fresh.reused), (9, 0));
    let _ = std::fs::remove_dir_all(out);
    let _ = std::fs::remove_dir_all(scratch);
}

#[test]
fn a_failing_point_is_recorded_and_the_others_go_on() {
    let out = temp("failing");
    // A negative head damping is invalid: that point fails, the others run.
    let study = grid_study(&[130.0, -1.0, 250.0], &[30.0]);
    let r = run(&study, &out, options(true, None, None));
    assert!(r.complete);
    assert_eq!((r.points, r.failed), (3, 1));
    let t = r.table.unwrap();
    assert!(t.rows[1].error.as_deref().unwrap().contains("head_damping"));
    assert!(t.rows[0].error.is_none() && t.rows[2].error.is_none());
    assert!(t.rows[0].cells[0].ours.unwrap() > 0.0);
    let md = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(md.contains("Errors:") && md.contains("head_damping"));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn an_out_of_date_cache_is_dropped() {
    let out = temp("stale");
    let study = grid_study(&[130.0, 250.0], &[30.0]);
    run(&study, &out, options(true, None, None));
    let good = tables(&out);
    // A cache whose lines are well formed (keys and checks right) but whose
    // values are not what the model computes now, as if the model had
    // changed without a new revision: the spot check drops it.
    let cache = out.join(pancat_studies::cache::CACHE_FILE);
    let resolved = resolve(&study, &studies_dir()).unwrap();
    let c = pancat_studies::cache::PointCache::open(&cache, true).unwrap();
    for p in &resolved.points {
        let key = pancat_studies::cache::point_key(&p.system, &p.analysis);
        let mut o = pancat_studies::Outputs::new();
        o.insert("delta_f".into(), 1.0);
        o.insert("peak_uplift".into(), 1.0);
        c.append(&key, &Ok(o)).unwrap();
    }
    drop(c);
    let r = run(&study, &out, options(false, None, None));
    assert!(r.cache_dropped);
    assert_eq!((r.computed, r.reused), (2, 0));
    assert_eq!(tables(&out), good);
    let _ = std::fs::remove_dir_all(out);
}

/// A cache line edited by hand fails its check and is recomputed, whatever
/// its place in the file (the spot check looks at one point only).
#[test]
fn an_edited_cache_line_is_not_trusted() {
    let out = temp("edited");
    let study = grid_study(&[130.0, 250.0], &[30.0]);
    run(&study, &out, options(true, None, None));
    let good = tables(&out);
    let cache = out.join(pancat_studies::cache::CACHE_FILE);
    let text = std::fs::read_to_string(&cache).unwrap();
    let tampered: String = text
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            for (_, bits) in v["outputs"].as_object_mut().unwrap() {
                *bits = serde_json::json!(format!("{:016x}", 1.0f64.to_bits()));
            }
            v.to_string() + "\n"
        })
        .collect();
    std::fs::write(&cache, tampered).unwrap();
    let r = run(&study, &out, options(false, None, None));
    assert!(!r.cache_dropped);
    assert_eq!((r.computed, r.reused), (2, 0));
    assert_eq!(tables(&out), good);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn every_study_file_parses_and_resolves() {
    let files = pancat_studies::study_files(&studies_dir()).unwrap();
    assert!(files.len() >= 20);
    for f in files {
        let s = pancat_studies::load_study(&f).unwrap();
        let r = resolve(&s, f.parent().unwrap()).unwrap();
        assert!(!r.points.is_empty(), "{}", f.display());
    }
}

#[test]
fn a_study_too_big_for_memory_is_refused_before_any_work() {
    // 40 catenaries of M = 500 with all 1,000 modes kept: ~11 GiB of modes.
    let lengths: Vec<f64> = (0..40).map(|i| 190.0 + i as f64).collect();
    let study = Study::from_json(
        &serde_json::json!({
            "title": "too big",
            "source": "none",
            "base": "systems/baseline.json",
            "overrides": { "catenary.sine_terms": 500, "catenary.modes": "all" },
            "axes": [ { "name": "L", "path": "catenary.length", "values": lengths } ],
            "analysis": { "kind": "time" },
            "columns": [ { "label": "ΔF (N)", "output": "delta_f" } ]
        })
        .to_string(),
    )
    .unwrap();
    let resolved = resolve(&study, &studies_dir()).unwrap();
    let estimate = pancat_studies::runner::estimate_memory(&resolved);
    assert!(
        estimate > pancat_studies::runner::MAX_STUDY_BYTES,
        "{estimate}"
    );
    let out = temp("too-big");
    let started = std::time::Instant::now();
    let err = Runner::new(options(true, None, None))
        .unwrap()
        .run_resolved("too-big", &study, &resolved, &out)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("GiB") && err.contains("more than the 8 GiB allowed"),
        "{err}"
    );
    // Refused up front: no M = 500 eigenproblem was solved.
    assert!(started.elapsed().as_secs_f64() < 5.0);
    // And the baseline studies pass the check.
    let ok = resolve(&grid_study(&[130.0], &[30.0]), &studies_dir()).unwrap();
    assert!(pancat_studies::runner::estimate_memory(&ok) < 1e7);
}

/// Points evaluated together (`evaluate_many`: their runs in lanes where
/// they can be) give each point's outputs as alone, to the bit: a sweep of
/// the head and frame dampers, one point with a damper the model rejects
/// and one at another speed among them, and a frequency analysis.
#[test]
fn points_evaluated_together_are_evaluated_as_alone() {
    use pancat_studies::analyses::{evaluate, evaluate_many, ModesCache};
    let study = grid_study(&[50.0, 130.0, 250.0, -1.0], &[0.0, 30.0, 60.0]);
    let resolved = resolve(&study, &studies_dir()).unwrap();
    let mut points: Vec<(serde_json::Value, serde_json::Value)> = resolved
        .points
        .iter()
        .map(|p| (p.system.clone(), p.analysis.clone()))
        .collect();
    points[5].0["speed_kmh"] = serde_json::json!(150.0);
    points.push((
        points[0].0.clone(),
        serde_json::json!({ "kind": "frequency", "frequencies": [1.0, 2.0] }),
    ));
    let refs: Vec<(&serde_json::Value, &serde_json::Value)> =
        points.iter().map(|(s, a)| (s, a)).collect();
    let modes = ModesCache::default();
    let lanes = pancat_sim::run::groups_in_lanes();
    let together = evaluate_many(&refs, &modes);
    assert!(
        pancat_sim::run::groups_in_lanes() > lanes,
        "no runs went in lanes"
    );
    for (i, ((system, analysis), t)) in refs.iter().zip(&together).enumerate() {
        let alone = evaluate(system, analysis, &modes);
        assert_eq!(format!("{alone:?}"), format!("{t:?}"), "point {i}");
    }
    assert!(together.iter().any(|r| r.is_err()), "no point failed");
}

/// `simulate_many` gives each system's report as `simulate` does, to the
/// bit, and a rejected system's error without stopping the others.
#[test]
fn systems_run_together_report_as_alone() {
    use pancat_studies::analyses::{simulate_many, ModesCache};
    let base = pancat_sim::reference::system("baseline").unwrap();
    let mut specs: Vec<pancat_sim::SystemSpec> = (0..6)
        .map(|i| {
            let mut s = base.clone();
            s.pantographs[0].head_damping = 50.0 + 40.0 * i as f64;
            s
        })
        .collect();
    specs[3].pantographs[0].head_mass = Some(-1.0);
    let opts = pancat_sim::RunOptions::default();
    let together = simulate_many(&specs, &opts, &ModesCache::default());
    for (i, (spec, r)) in specs.iter().zip(&together).enumerate() {
        match pancat_sim::System::from_spec(spec) {
            Ok(sys) => {
                let alone = pancat_sim::simulate(&sys, &opts).unwrap();
                assert_eq!(
                    format!("{alone:?}"),
                    format!("{:?}", r.as_ref().unwrap()),
                    "{i}"
                );
            }
            Err(e) => assert!(
                r.as_ref().unwrap_err().to_string().contains("head_mass"),
                "{i}: {e}"
            ),
        }
    }
    assert!(together[3].is_err());
}
