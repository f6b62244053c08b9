//! End-to-end: the real `pancat` binary on hostile and careless inputs
//! (issue 14; `docs/bad-inputs.md`, "Hostile and careless input"), sections 1 (files) and 5 (a panic and a cache hole).
//! One `#[test]` per case.
//!
//! Each test works in its own temporary folder (`tests/hostile/mod.rs`):
//! `work/` (the current folder of the run, holding the inputs and the
//! results) beside `outside/` (files a bad input might try to reach). Every
//! test checks that nothing outside `work/` changed, and the file tests also
//! that nothing in `work/` changed but what they name.

use crate::hostile;

use std::process::Command;

use hostile::*;
use serde_json::{json, Value};

// ---- 1. Files ----------------------------------------------------------

#[test]
fn figure_file_with_parent_folder_is_refused() {
    let s = Sandbox::new("fig-parent");
    let mut st = stiffness_study();
    st["figures"][0]["file"] = json!("../../outside/x.svg");
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json", "--results", "results"]),
        "figures[0].file: must be a plain file name",
    );
    s.check_outside();
    assert!(!s.work().join("results/study").exists());
}

#[test]
fn figure_file_absolute_is_refused() {
    let s = Sandbox::new("fig-abs");
    let mut st = stiffness_study();
    let target = s.root.join("outside/abs.svg");
    st["figures"][0]["file"] = json!(target.display().to_string());
    s.write("study.json", &st);
    refused(&s.run(&["run", "study.json"]), "figures[0].file");
    s.check_outside();
}

#[test]
fn study_named_dot_dot_is_refused() {
    let s = Sandbox::new("study-dotdot");
    std::fs::create_dir_all(s.work().join("results")).unwrap();
    std::fs::write(s.work().join("results/mine.svg"), "<svg/>").unwrap();
    // `...json` has the file stem `..`: its results folder would be `results/..`.
    s.write("...json", &stiffness_study());
    refused(&s.run(&["run", "...json"]), "the study's name `..`");
    assert!(s.work().join("results/mine.svg").exists());
    assert!(!s.work().join("table.md").exists());
    s.check_outside();
}

/// Cleaning removes only figures that pancat wrote (its manifest), never
/// a file of the user's in the results folder.
#[test]
fn cleaning_removes_only_files_of_the_manifest() {
    let s = Sandbox::new("manifest");
    s.write("study.json", &stiffness_study());
    ok(&s.run(&["run", "study.json"]));
    let dir = s.work().join("results/study");
    assert!(dir.join("k.svg").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join(".manifest")).unwrap(),
        "k.svg\n"
    );
    std::fs::write(dir.join("notes.svg"), "<svg>mine</svg>").unwrap();
    let mut st = stiffness_study();
    st["figures"][0]["file"] = json!("k2.svg");
    s.write("study.json", &st);
    ok(&s.run(&["run", "study.json"]));
    assert!(
        !dir.join("k.svg").exists(),
        "a figure pancat wrote and no longer draws stays"
    );
    assert!(dir.join("k2.svg").exists());
    assert!(dir.join("notes.svg").exists(), "a user's file was removed");
    s.check_outside();
}

#[test]
fn output_symlink_is_written_through_not_replaced() {
    let s = Sandbox::new("symlink");
    let sys = short_system(&s);
    let target = s.work().join("target.csv");
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink("target.csv", s.work().join("link.csv")).unwrap();
    ok(&s.run(&[
        "simulate",
        sys.to_str().unwrap(),
        "--history",
        "link.csv",
        "--history-every",
        "100",
    ]));
    let m = std::fs::symlink_metadata(s.work().join("link.csv")).unwrap();
    assert!(m.file_type().is_symlink(), "the symlink was replaced");
    assert!(std::fs::read_to_string(&target)
        .unwrap()
        .starts_with("t_s,"));
    s.check_outside();
}

#[test]
fn output_fifo_is_written_through_not_replaced() {
    let s = Sandbox::new("fifo");
    let sys = short_system(&s);
    let fifo = s.work().join("pipe.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    ok(&s.run(&[
        "simulate",
        sys.to_str().unwrap(),
        "--history",
        "pipe.csv",
        "--history-every",
        "100",
    ]));
    let text = reader.join().unwrap();
    assert!(text.starts_with("t_s,"), "{text}");
    use std::os::unix::fs::FileTypeExt;
    let m = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(
        m.file_type().is_fifo(),
        "the FIFO was replaced by a regular file"
    );
    s.check_outside();
}

#[test]
fn output_folder_is_refused() {
    let s = Sandbox::new("outdir");
    let sys = short_system(&s);
    std::fs::create_dir_all(s.work().join("out")).unwrap();
    refused(
        &s.run(&["simulate", sys.to_str().unwrap(), "--history", "out"]),
        "is a folder",
    );
    assert!(s.work().join("out").is_dir());
    s.check_outside();
}

#[test]
fn temporary_files_of_a_killed_run_are_removed() {
    let s = Sandbox::new("leftover");
    let sys = short_system(&s);
    // The PID of a process that has ended.
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let leftover = s.work().join(format!(".h.csv.tmp{dead}"));
    std::fs::write(&leftover, "half a file").unwrap();
    ok(&s.run(&[
        "simulate",
        sys.to_str().unwrap(),
        "--history",
        "h.csv",
        "--history-every",
        "100",
    ]));
    assert!(!leftover.exists());
    assert!(s.work().join("h.csv").exists());
    let names: Vec<_> = std::fs::read_dir(s.work())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(
        !names.iter().any(|n| n.to_string_lossy().contains(".tmp")),
        "{names:?}"
    );
    s.check_outside();
}

/// The temporary files of a killed `pancat run` in a study's results
/// folder are removed by the next run; those of a live process stay.
#[test]
fn temporary_files_in_a_results_folder_are_removed() {
    let s = Sandbox::new("leftover-results");
    s.write("study.json", &stiffness_study());
    let dir = s.work().join("results/study");
    std::fs::create_dir_all(&dir).unwrap();
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let leftover = dir.join(format!(".table.md.tmp{dead}"));
    std::fs::write(&leftover, "half a table").unwrap();
    // This test's own process is alive: its file is not touched.
    let live = dir.join(format!(".k.svg.tmp{}", std::process::id()));
    std::fs::write(&live, "in progress").unwrap();
    ok(&s.run(&["run", "study.json"]));
    assert!(!leftover.exists());
    assert!(live.exists());
    s.check_outside();
}

// ---- 5. A panic and a cache hole ---------------------------------------

#[test]
fn huge_digits_are_refused_not_a_panic() {
    let s = Sandbox::new("digits");
    let mut st = stiffness_study();
    st["columns"][0]["digits"] = json!(65536);
    s.write("study.json", &st);
    refused(
        &s.run(&["run", "study.json"]),
        "columns[0].digits: must be at most 17, got 65536",
    );
    s.check_outside();
}

/// A cache line edited by hand does not reach the table: the line's check
/// fails and the point is recomputed.
#[test]
fn edited_cache_line_is_recomputed() {
    let s = Sandbox::new("cache-edit");
    s.write("study.json", &stiffness_study());
    ok(&s.run(&["run", "study.json", "--no-figures"]));
    let dir = s.work().join("results/study");
    let table = std::fs::read_to_string(dir.join("table.md")).unwrap();
    let cache = dir.join(".points.jsonl");
    let text = std::fs::read_to_string(&cache).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    // Change the value of k_mean in the second line (the first is the one
    // the runner spot-checks).
    let mut line: Value = serde_json::from_str(lines[1]).unwrap();
    line["outputs"]["k_mean"] = json!(format!("{:016x}", 1.0f64.to_bits()));
    let edited = format!("{}\n{}\n", lines[0], line);
    std::fs::write(&cache, edited).unwrap();
    let out = ok(&s.run(&["run", "study.json", "--no-figures"]));
    assert!(out.contains("1 computed,    1 cached"), "{out}");
    assert_eq!(
        std::fs::read_to_string(dir.join("table.md")).unwrap(),
        table
    );
    s.check_outside();
}
