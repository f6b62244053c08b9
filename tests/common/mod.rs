//! Helpers shared by the end-to-end tests (`tests/shards.rs`,
//! `tests/deploy.rs`, `tests/monte_carlo.rs`, `tests/figures.rs`,
//! `tests/overrides.rs`): running the binary in the repository root, scratch
//! folders, and comparing result trees byte for byte.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root (the binary runs there).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty scratch folder `pancat-{kind}-{pid}-{name}` under the
/// system's temporary folder.
pub fn scratch(kind: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pancat-{kind}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `pancat ARGS` in the repository root, outside any batch array
/// (`SLURM_ARRAY_TASK_ID` and `JOB_COMPLETION_INDEX` removed).
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pancat"))
        .args(args)
        .current_dir(root())
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("pancat runs")
}

/// [`run`]'s stdout, asserting that it succeeded.
pub fn pancat_ok(args: &[&str]) -> String {
    let out = run(args);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "pancat {args:?} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// [`run`]'s (exit code, stdout, stderr).
pub fn pancat_status(args: &[&str]) -> (i32, String, String) {
    let out = run(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every file under `dir` (relative path → bytes), the caches of finished
/// points left out: their lines are in finishing order, which a parallel
/// run does not fix either.
pub fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else if p.file_name().unwrap() != ".points.jsonl" {
                let rel = p.strip_prefix(base).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Asserts two trees hold the same files with the same bytes, naming the
/// files that differ; returns `a`'s tree.
pub fn same_files(a: &Path, b: &Path) -> BTreeMap<String, Vec<u8>> {
    let (ta, tb) = (tree(a), tree(b));
    let names = |t: &BTreeMap<String, Vec<u8>>| t.keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        names(&ta),
        names(&tb),
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    let differ: Vec<&String> = ta
        .iter()
        .filter(|(k, v)| tb[*k] != **v)
        .map(|(k, _)| k)
        .collect();
    assert!(differ.is_empty(), "files differ: {differ:?}");
    ta
}

/// [`same_files`], and the trees hold more than ten files.
pub fn same_trees(a: &Path, b: &Path) {
    let ta = same_files(a, b);
    assert!(
        ta.len() > 10,
        "{} holds only {} files",
        a.display(),
        ta.len()
    );
}
