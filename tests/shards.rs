//! End-to-end: `pancat run --all` split into 3 shards and merged gives the
//! same results tree, byte for byte, as an unsharded `pancat run --all`;
//! the same for a grid optimisation; and the merge refuses a missing, a
//! duplicated and a changed shard, saying what is wrong.

use std::path::{Path, PathBuf};

use crate::common;
use common::{pancat_ok as pancat, root, run, same_trees};

fn temp(name: &str) -> PathBuf {
    common::scratch("shards", name)
}

fn refused(args: &[&str]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "pancat {args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

#[test]
fn three_shards_merge_to_the_unsharded_results_and_bad_sets_are_refused() {
    let dir = temp("all");
    let s = |p: &str| dir.join(p).display().to_string();
    pancat(&[
        "run",
        "--all",
        "--fresh",
        "--threads",
        "2",
        "--results",
        &s("full"),
    ]);
    for i in 0..3 {
        let text = pancat(&[
            "run",
            "--all",
            "--shard",
            &format!("{i}/3"),
            "--results",
            &s(&format!("shards/{i}")),
        ]);
        assert!(text.contains(&format!("shard {i}/3:")), "{text}");
    }
    let merged = pancat(&[
        "merge",
        &s("shards/0"),
        &s("shards/1"),
        &s("shards/2"),
        "--results",
        &s("merged"),
    ]);
    assert!(merged.contains("merged 3 shard folders"), "{merged}");
    same_trees(&dir.join("full"), &dir.join("merged"));

    // A missing shard.
    let e = refused(&[
        "merge",
        &s("shards/0"),
        &s("shards/2"),
        "--results",
        &s("bad"),
    ]);
    assert!(e.contains("1 of 3 shards missing: 1/3"), "{e}");
    // A duplicated shard (and, with it, its points twice).
    let e = refused(&[
        "merge",
        &s("shards/0"),
        &s("shards/1"),
        &s("shards/1"),
        &s("shards/2"),
        "--results",
        &s("bad"),
    ]);
    assert!(e.contains("shard 1/3 is given 2 times"), "{e}");
    assert!(!e.contains("overlap"), "{e}");
    // A folder that is not a shard.
    let e = refused(&["merge", &s("full"), "--results", &s("bad")]);
    assert!(e.contains("no shard manifest"), "{e}");
    // A study changed after the shards ran.
    let changed = dir.join("studies");
    copy_dir(&root().join("studies"), &changed);
    let sag = changed.join("04-sag.json");
    let text = std::fs::read_to_string(&sag).unwrap();
    let edited = text.replacen("\"title\": \"", "\"title\": \"Changed: ", 1);
    assert_ne!(text, edited, "04-sag.json has no title");
    std::fs::write(&sag, edited).unwrap();
    let e = refused(&[
        "merge",
        &s("shards/0"),
        &s("shards/1"),
        &s("shards/2"),
        "--studies-dir",
        &s("studies"),
        "--results",
        &s("bad"),
    ]);
    assert!(e.contains("04-sag changed since"), "{e}");
    assert!(!dir.join("bad").join("README.md").exists());
    // A shard folder may hold one shard only.
    let e = refused(&[
        "run",
        "--all",
        "--shard",
        "2/3",
        "--results",
        &s("shards/1"),
    ]);
    assert!(e.contains("already holds another shard"), "{e}");
    let e = refused(&["run", "--all", "--shard", "3/3", "--results", &s("x")]);
    assert!(e.contains("--shard") && e.contains("0/3 to 2/3"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `method` on a two-variable search unsharded and as 3 shards, and
/// compares; then the merge's refusals.
fn sharded_search(tag: &str, method: &str) {
    let dir = temp(tag);
    let s = |p: &str| dir.join(p).display().to_string();
    let spec = r#"{
      "name": "shard test",
      "system": "SYSTEMS/ideal.json",
      "variables": [
        { "path": "pantographs[0].series_suspension.stiffness", "lower": 100, "upper": 2500, "initial": 1000 },
        { "path": "pantographs[0].series_suspension.damping", "lower": 10, "upper": 250, "initial": 250 }
      ],
      "fixed": [ { "path": "pantographs[0].frame_damping", "value": 0 } ],
      "speeds": [170],
      "method": METHOD,
      "compare": [ { "name": "ideal", "system": "SYSTEMS/ideal.json", "published": [72.6] } ]
    }"#
    .replace("SYSTEMS", &root().join("studies/systems").display().to_string())
    .replace("METHOD", method);
    let opt = dir.join("search.json");
    std::fs::write(&opt, &spec).unwrap();
    let opt = opt.display().to_string();
    let single = |name: &str, extra: &[&str]| {
        let mut args = vec![
            "optimize".to_string(),
            opt.clone(),
            "--quiet".into(),
            "--report".into(),
            s(&format!("{name}/report.json")),
            "--history".into(),
            s(&format!("{name}/history.csv")),
            "--write-system".into(),
            s(&format!("{name}/best.json")),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        std::fs::create_dir_all(dir.join(name)).unwrap();
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        pancat(&a)
    };
    single("one", &[]);
    for i in 0..3 {
        pancat(&[
            "optimize",
            &opt,
            "--quiet",
            "--shard",
            &format!("{i}/3"),
            "--results",
            &s("shards"),
        ]);
    }
    single("merged", &["--merge", &s("shards")]);
    // The same history, best system and report, but for the times.
    for f in ["history.csv", "best.json"] {
        assert_eq!(
            std::fs::read(dir.join("one").join(f)).unwrap(),
            std::fs::read(dir.join("merged").join(f)).unwrap(),
            "{f} differs"
        );
    }
    let report = |name: &str| {
        let mut v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join(name).join("report.json")).unwrap())
                .unwrap();
        let search = v["search"].as_object_mut().unwrap();
        assert!(search.remove("elapsed_s").is_some());
        assert!(search.remove("simulations_per_second").is_some());
        v
    };
    assert_eq!(report("one"), report("merged"));
    // A missing shard file, a duplicated one, one from a changed file.
    let shard = |i: usize| s(&format!("shards/search.shard-{i}-of-3.json"));
    let e = refused(&["optimize", &opt, "--merge", &shard(0), &shard(2)]);
    assert!(e.contains("1 of 3 shards missing: 1/3"), "{e}");
    let e = refused(&[
        "optimize",
        &opt,
        "--merge",
        &shard(0),
        &shard(1),
        &shard(1),
        &shard(2),
    ]);
    assert!(e.contains("shard 1/3 is given 2 times"), "{e}");
    std::fs::write(dir.join("search.json"), spec.replace("2500", "2400")).unwrap();
    let e = refused(&["optimize", &opt, "--merge", &s("shards")]);
    assert!(e.contains("made from other inputs"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sharded_grid_optimisation_merges_to_the_single_run() {
    sharded_search("grid", r#"{ "grid": { "points": 3 } }"#);
}

#[test]
fn a_sharded_grid_then_simplex_merges_to_the_single_run() {
    sharded_search(
        "grid-nm",
        r#"{ "grid_then_nelder_mead": { "grid": { "points": 3 }, "nelder_mead": { "max_iters": 10 } } }"#,
    );
}

#[test]
fn a_sharded_multi_start_search_merges_to_the_single_run() {
    sharded_search(
        "multi",
        r#"{ "multi_start": { "starts": 4, "nelder_mead": { "max_iters": 8, "restarts": 1 } } }"#,
    );
}

#[test]
fn a_single_simplex_is_refused_as_a_shard() {
    let dir = temp("nm");
    let text = std::fs::read_to_string(root().join("studies/optimize/passive-170.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut v = v;
    v["method"] = serde_json::json!({ "nelder_mead": { "max_iters": 5 } });
    v["system"] = serde_json::json!(root().join("studies/systems/ideal.json"));
    v["compare"] = serde_json::json!([]);
    let opt = dir.join("nm.json");
    std::fs::write(&opt, v.to_string()).unwrap();
    let e = refused(&[
        "optimize",
        opt.to_str().unwrap(),
        "--shard",
        "0/2",
        "--results",
        dir.to_str().unwrap(),
    ]);
    assert!(
        e.contains("method: a Nelder–Mead search from one start")
            && e.contains("cannot be split into shards"),
        "{e}"
    );
    assert!(!dir.join("nm.shard-0-of-2.json").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
