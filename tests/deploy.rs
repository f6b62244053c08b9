//! The worked examples in `deploy/`: the Slurm scripts run as a scheduler
//! would run them (the array's variables set by hand, one task after
//! another, then the merge), and their merged results compared, whole tree,
//! with an unsharded run of the same studies; `submit.sh` checked against a
//! stand-in `sbatch`; the Kubernetes manifests checked to pass the index and
//! count. The array runs [`STUDIES`] (the script's `STUDIES` variable), not
//! every study: `tests/shards.rs` shards and merges `--all`, and the whole
//! set, run 16 times over one task after another, took 42 of the test
//! command's 106 s of tests.

use std::path::PathBuf;
use std::process::Command;

use crate::common;

use common::root;

fn temp(name: &str) -> PathBuf {
    common::scratch("deploy", name)
}

fn check(out: std::process::Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{what} failed:\n{stdout}\n{stderr}");
    stdout + &stderr
}

/// The task ids of the script's `#SBATCH --array=A-B`.
fn array_range(script: &str) -> (usize, usize) {
    let line = script
        .lines()
        .find_map(|l| l.strip_prefix("#SBATCH --array="))
        .expect("an #SBATCH --array line");
    let (a, b) = line.trim().split_once('-').expect("A-B");
    (a.parse().unwrap(), b.parse().unwrap())
}

/// The studies the array runs: one of each kind that is quick to run (a
/// speed sweep, frequency responses, LQR gains, two pantographs, a search,
/// the filtered statistics).
const STUDIES: &str = "studies/01-baseline-speed.json studies/05-mass-frequency.json \
studies/21-lqr-gains.json studies/26-two-pantographs.json studies/29-optimum-suspension.json \
studies/33-statistics.json";

#[test]
fn the_slurm_array_and_its_merge_give_the_unsharded_results() {
    let dir = temp("slurm");
    let slurm = root().join("deploy/slurm");
    let array = std::fs::read_to_string(slurm.join("pancat-array.sbatch")).unwrap();
    let (min, max) = array_range(&array);
    assert_eq!((min, max), (0, 15), "the example is a 16-task array");
    let bin = env!("CARGO_BIN_EXE_pancat");
    for id in min..=max {
        let out = Command::new("bash")
            .arg(slurm.join("pancat-array.sbatch"))
            .current_dir(root())
            .env("PANCAT", bin)
            .env("SHARDS_DIR", dir.join("shards"))
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_MIN", min.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", (max - min + 1).to_string())
            .env("SLURM_CPUS_PER_TASK", "1")
            .env("STUDIES", STUDIES)
            .env_remove("JOB_COMPLETION_INDEX")
            .output()
            .unwrap();
        let text = check(out, &format!("array task {id}"));
        assert!(
            text.contains(&format!(
                "shard {id}/16 from Slurm (SLURM_ARRAY_TASK_ID={id}"
            )),
            "task {id} does not say which shard it took:\n{text}"
        );
    }
    let out = Command::new("bash")
        .arg(slurm.join("merge.sbatch"))
        .current_dir(root())
        .env("PANCAT", bin)
        .env("SHARDS_DIR", dir.join("shards"))
        .env("RESULTS_DIR", dir.join("merged"))
        .output()
        .unwrap();
    let text = check(out, "the merge job");
    assert!(text.contains("merged 16 shard folders"), "{text}");
    let out = Command::new(bin)
        .arg("run")
        .args(STUDIES.split_whitespace())
        .args(["--fresh", "--results"])
        .arg(dir.join("full"))
        .current_dir(root())
        .output()
        .unwrap();
    check(out, "the unsharded run");
    common::same_trees(&dir.join("full"), &dir.join("merged"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn submit_makes_the_merge_depend_on_the_array() {
    let dir = temp("submit");
    let log = dir.join("sbatch.log");
    let fake = dir.join("sbatch");
    std::fs::write(
        &fake,
        format!("#!/bin/sh\necho \"$@\" >> '{}'\necho 4242\n", log.display()),
    )
    .unwrap();
    let chmod = Command::new("chmod").arg("+x").arg(&fake).status().unwrap();
    assert!(chmod.success());
    let path = format!(
        "{}:{}",
        dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("sh")
        .arg(root().join("deploy/slurm/submit.sh"))
        .env("PATH", path)
        .output()
        .unwrap();
    check(out, "submit.sh");
    let calls = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(
        lines,
        [
            "--parsable pancat-array.sbatch",
            "--dependency=afterok:4242 merge.sbatch"
        ],
        "{calls}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_kubernetes_job_passes_its_index_and_count() {
    let k8s = root().join("deploy/kubernetes");
    let job = std::fs::read_to_string(k8s.join("pancat-indexed-job.yaml")).unwrap();
    assert!(job.contains("completionMode: Indexed"));
    let completions: usize = job
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions:"))
        .expect("completions")
        .trim()
        .parse()
        .unwrap();
    assert!(
        job.contains(&format!("--shard auto --shard-count {completions}")),
        "the shard count must be the Job's completions ({completions})"
    );
    let merge = std::fs::read_to_string(k8s.join("pancat-merge-job.yaml")).unwrap();
    assert!(merge.contains("pancat merge /work/shards/*"));
    // The shard command as the pod runs it, with the index Kubernetes sets.
    let dir = temp("k8s");
    let out = Command::new(env!("CARGO_BIN_EXE_pancat"))
        .args([
            "run",
            "studies/04-sag.json",
            "--shard",
            "auto",
            "--shard-count",
        ])
        .arg(completions.to_string())
        .arg("--results")
        .arg(dir.join("3"))
        .current_dir(root())
        .env("JOB_COMPLETION_INDEX", "3")
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    let text = check(out, "the shard command");
    assert!(
        text.contains(&format!(
            "shard 3/{completions} from Kubernetes (JOB_COMPLETION_INDEX=3"
        )),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
