//! End-to-end: the real `pancat` binary on bad and suspicious input files.
//!
//! Every rejected input must end with exit code 1 and one `error:` message
//! on stderr that names the file, the field and the rule — never a panic
//! (exit 101), a hang, or NaN/inf in the output. Legal but suspicious input
//! must run and print `warning:` lines (and list them in `--json`).
//!
//! Most inputs are `studies/systems/baseline.json` with one change, written
//! to a temporary file; inputs that are not valid JSON live in
//! `tests/data/bad/`. `cargo test --test cli -- --ignored
//! cli_errors::write_bad_inputs_table` runs every case (known failures included) and
//! writes the table of `docs/bad-inputs.md` to
//! `target/tmp/bad-inputs-table.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_pancat");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Longest a single run may take before it counts as a hang.
const HANG: Duration = Duration::from_secs(60);
/// Address-space limit of each run, KiB, so that a runaway allocation fails
/// fast instead of exhausting the machine.
const MEMORY_KIB: u64 = 4 << 20;

/// What a run of the binary gave.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    timed_out: bool,
    seconds: f64,
}

/// Runs `pancat ARGS...` with a time and memory limit, capturing its output.
fn pancat(args: &[String], limit: Duration) -> Outcome {
    let dir = scratch();
    let tag = format!("{}-{:?}", std::process::id(), std::thread::current().id());
    let tag: String = tag
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect();
    let (out_path, err_path) = (
        dir.join(format!("{tag}.out")),
        dir.join(format!("{tag}.err")),
    );
    let out = std::fs::File::create(&out_path).unwrap();
    let err = std::fs::File::create(&err_path).unwrap();
    let mut cmd = if cfg!(unix) {
        let mut c = Command::new("sh");
        c.arg("-c")
            .arg(format!(
                "ulimit -v {MEMORY_KIB} 2>/dev/null; exec \"$0\" \"$@\""
            ))
            .arg(BIN);
        c
    } else {
        Command::new(BIN)
    };
    let start = Instant::now();
    let mut child = cmd
        .args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("cannot start pancat");
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let seconds = start.elapsed().as_secs_f64();
    let read = |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap()).into_owned();
    let outcome = Outcome {
        code: status.and_then(|s| s.code()),
        stdout: read(&out_path),
        stderr: read(&err_path),
        timed_out,
        seconds,
    };
    let _ = std::fs::remove_file(out_path);
    let _ = std::fs::remove_file(err_path);
    outcome
}

fn scratch() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_errors");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn baseline() -> Value {
    let path = format!("{ROOT}/studies/systems/baseline.json");
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The baseline with one dropper per span (the M = 20 resolution warning
/// does not apply) and a 1 s run: a legal system with no warning at all.
fn clean() -> Value {
    let mut v = baseline();
    v["catenary"]["layout"]["droppers_per_span"] = json!(1);
    v["duration"] = json!(1.0);
    v["window"]["start"] = json!(0.2);
    v
}

/// How a case's input is made.
enum Input {
    /// The baseline with these values set (`pancat_sim::spec::set_path` syntax).
    Set(&'static [(&'static str, &'static str)]),
    /// The warning-free [`clean`] system with these values set.
    Clean(&'static [(&'static str, &'static str)]),
    /// The baseline with this field removed.
    Remove(&'static str),
    /// The baseline's catenary block alone, with these values set.
    CatenaryOnly(&'static [(&'static str, &'static str)]),
    /// A file under `tests/data/bad/`.
    File(&'static str),
    /// A file that does not exist.
    Missing,
}

impl Input {
    fn describe(&self) -> String {
        let sets = |s: &[(&str, &str)]| {
            s.iter()
                .map(|(p, v)| format!("`{p}` = `{v}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Input::Set(s) => sets(s),
            Input::Clean([]) => "a legal system with no warning".into(),
            Input::Clean(s) => format!("legal system, {}", sets(s)),
            Input::Remove(p) => format!("`{p}` removed"),
            Input::CatenaryOnly([]) => "catenary file".into(),
            Input::CatenaryOnly(s) => format!("catenary file, {}", sets(s)),
            Input::File(f) => format!("`tests/data/bad/{f}`"),
            Input::Missing => "a file that does not exist".into(),
        }
    }

    /// Writes the input and returns its path.
    fn path(&self, name: &str) -> PathBuf {
        let apply = |mut v: Value, sets: &[(&str, &str)]| {
            for (path, value) in sets {
                let value: Value = serde_json::from_str(value).unwrap();
                pancat_sim::spec::set_path(&mut v, path, value).unwrap();
            }
            v
        };
        let v = match self {
            Input::File(f) => return PathBuf::from(format!("{ROOT}/tests/data/bad/{f}")),
            Input::Missing => return scratch().join("no-such-file.json"),
            Input::Set(s) => apply(baseline(), s),
            Input::Clean(s) => apply(clean(), s),
            Input::CatenaryOnly(s) => apply(baseline()["catenary"].clone(), s),
            Input::Remove(p) => {
                let mut v = baseline();
                let (parent, key) = p.rsplit_once('.').unwrap_or(("", p));
                let removed = node_mut(&mut v, parent)
                    .as_object_mut()
                    .unwrap()
                    .remove(key);
                assert!(removed.is_some(), "{p} is not in the baseline");
                v
            }
        };
        // One file per case *and* writer: several tests write the same case
        // at once (`messages_are_single_lines` rewrites every case).
        let writer: String = format!("{}-{:?}", std::process::id(), std::thread::current().id())
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        let path = scratch().join(format!("{name}-{writer}.json"));
        std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        path
    }
}

/// The value at `path` (`a.b[0].c`; empty: the root).
fn node_mut<'a>(mut node: &'a mut Value, path: &str) -> &'a mut Value {
    for part in path.split('.').filter(|p| !p.is_empty()) {
        let (key, index) = part.split_once('[').unwrap_or((part, ""));
        node = &mut node[key];
        if !index.is_empty() {
            node = &mut node[index.trim_end_matches(']').parse::<usize>().unwrap()];
        }
    }
    node
}

/// What a case must give.
enum Expect {
    /// Exit code 1, `error: FILE: ...` on stderr containing every string.
    Reject(&'static [&'static str]),
    /// Exit code 0; with `--json`, a `completed` report with no null
    /// (non-finite) number.
    Finite,
    /// Exit code 0 and a report of status `non_finite` (an outcome, not an
    /// error), with no null number.
    NonFiniteStatus,
    /// Exit code 0, every string in a `warning:` line on stderr, and the
    /// same warnings in `--json`'s `"warnings"`.
    Warn(&'static [&'static str]),
    /// Exit code 0 and no warning at all.
    NoWarning,
}

struct Case {
    /// Subcommand and options before the file.
    command: &'static [&'static str],
    input: Input,
    expect: Expect,
}

fn sim(input: Input, expect: Expect) -> Case {
    Case {
        command: &["simulate"],
        input,
        expect,
    }
}

fn has_non_finite(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::Number(n) => n.as_f64().is_some_and(|x| !x.is_finite()),
        Value::Array(a) => a.iter().any(has_non_finite),
        Value::Object(o) => o.values().any(has_non_finite),
        _ => false,
    }
}

fn args(case: &Case, path: &Path, json: bool) -> Vec<String> {
    let mut a: Vec<String> = case.command.iter().map(|s| s.to_string()).collect();
    if json {
        a.push("--json".into());
    }
    a.push(path.display().to_string());
    a
}

/// Runs one case and checks it; returns the outcome for the table.
fn check(name: &str, case: &Case) -> Outcome {
    let path = case.input.path(name);
    let file = path.display().to_string();
    let json = matches!(case.expect, Expect::Finite | Expect::NonFiniteStatus)
        && case.command == ["simulate"];
    let out = pancat(&args(case, &path, json), HANG);
    let context = format!(
        "{name}: {} on {}\nexit {:?}{}\n--- stderr\n{}\n--- stdout (start)\n{}",
        case.command.join(" "),
        case.input.describe(),
        out.code,
        if out.timed_out { " (killed: hang)" } else { "" },
        out.stderr,
        out.stdout.chars().take(2000).collect::<String>()
    );
    assert!(!out.timed_out, "hang: no result after {HANG:?}\n{context}");
    assert!(!out.stderr.contains("panicked"), "panic\n{context}");
    assert_ne!(out.code, Some(101), "panic\n{context}");
    match case.expect {
        Expect::Reject(parts) => {
            assert_eq!(out.code, Some(1), "exit code\n{context}");
            assert!(out.stdout.is_empty(), "output on stdout\n{context}");
            let first = out.stderr.lines().next().unwrap_or("");
            assert!(
                first.starts_with(&format!("error: {file}"))
                    || first.starts_with(&format!("error: cannot read {file}")),
                "the message must start with `error: FILE`\n{context}"
            );
            for p in parts {
                assert!(out.stderr.contains(p), "stderr lacks {p:?}\n{context}");
            }
        }
        Expect::Finite | Expect::NonFiniteStatus => {
            assert_eq!(out.code, Some(0), "exit code\n{context}");
            if case.command == ["simulate"] {
                let report: Value =
                    serde_json::from_str(&out.stdout).unwrap_or_else(|e| panic!("{e}\n{context}"));
                let status = report["status"].as_str().unwrap();
                let want = if matches!(case.expect, Expect::Finite) {
                    "completed"
                } else {
                    "non_finite"
                };
                assert_eq!(status, want, "status\n{context}");
                assert!(
                    !has_non_finite(&report),
                    "a non-finite number (null) in the report\n{context}"
                );
            } else {
                let lower = out.stdout.to_lowercase();
                assert!(
                    !lower.contains("nan") && !lower.contains("inf"),
                    "NaN/inf in the output\n{context}"
                );
            }
        }
        Expect::Warn(parts) => {
            assert_eq!(out.code, Some(0), "exit code\n{context}");
            let warnings: Vec<&str> = out
                .stderr
                .lines()
                .filter(|l| l.starts_with("warning: "))
                .collect();
            for p in parts {
                assert!(
                    warnings.iter().any(|w| w.contains(p)),
                    "no warning with {p:?}\n{context}"
                );
            }
            assert!(
                out.stdout.contains("status: completed"),
                "not completed\n{context}"
            );
            let js = pancat(&args(case, &path, true), HANG);
            assert_eq!(js.code, Some(0), "--json exit code\n{}", js.stderr);
            assert!(
                js.stdout.contains("\"warnings\""),
                "--json lacks \"warnings\"\n{}",
                js.stdout
            );
            let report: Value = serde_json::from_str(&js.stdout).unwrap();
            let listed: Vec<&str> = report["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .map(|w| w.as_str().unwrap())
                .collect();
            for p in parts {
                assert!(
                    listed.iter().any(|w| w.contains(p)),
                    "--json warnings lack {p:?}: {listed:?}"
                );
            }
            assert_eq!(
                listed.len(),
                warnings.len(),
                "stderr and --json list different warnings"
            );
        }
        Expect::NoWarning => {
            assert_eq!(out.code, Some(0), "exit code\n{context}");
            assert!(
                !out.stderr.contains("warning"),
                "unexpected warning\n{context}"
            );
            let js = pancat(&args(case, &path, true), HANG);
            let report: Value = serde_json::from_str(&js.stdout).unwrap();
            assert_eq!(report["warnings"], json!([]), "{}", js.stdout);
        }
    }
    out
}

/// One `#[test]` per case, and [`all_cases`] listing them all with
/// whether each is `#[ignore]`d (a known, reported failure).
macro_rules! cases {
    ($( $(#[$($attr:tt)*])* $name:ident => $case:expr; )*) => {
        $(
            #[test]
            $(#[$($attr)*])*
            fn $name() {
                check(stringify!($name), &$case);
            }
        )*
        fn all_cases() -> Vec<(&'static str, bool, Case)> {
            vec![$((stringify!($name), cases!(@ignored $(#[$($attr)*])*), $case)),*]
        }
    };
    (@ignored) => { false };
    (@ignored #[ignore = $reason:literal] $($rest:tt)*) => { true };
    (@ignored #[$($attr:tt)*] $($rest:tt)*) => { cases!(@ignored $($rest)*) };
}

use Expect::*;
use Input::*;

cases! {
    // ---- pantograph parameters
    head_mass_negative => sim(Set(&[("pantographs[0].head_mass", "-2")]), Reject(&["pantographs[0].head_mass: must be > 0, got -2"]));
    head_mass_zero => sim(Set(&[("pantographs[0].head_mass", "0")]), Reject(&["pantographs[0].head_mass: must be > 0, got 0"]));
    frame_mass_negative => sim(Set(&[("pantographs[0].frame_mass", "-17.2")]), Reject(&["pantographs[0].frame_mass: must be > 0, got -17.2"]));
    frame_mass_zero => sim(Set(&[("pantographs[0].frame_mass", "0")]), Reject(&["pantographs[0].frame_mass: must be > 0, got 0"]));
    shoe_stiffness_negative => sim(Set(&[("pantographs[0].shoe_stiffness", "-82300")]), Reject(&["pantographs[0].shoe_stiffness: must be > 0, got -82300"]));
    shoe_stiffness_zero => sim(Set(&[("pantographs[0].shoe_stiffness", "0")]), Reject(&["pantographs[0].shoe_stiffness: must be > 0, got 0"]));
    head_stiffness_negative => sim(Set(&[("pantographs[0].head_stiffness", "-7000")]), Reject(&["pantographs[0].head_stiffness: must be >= 0, got -7000"]));
    frame_stiffness_negative => sim(Set(&[("pantographs[0].frame_stiffness", "-1")]), Reject(&["pantographs[0].frame_stiffness: must be >= 0, got -1"]));
    head_damping_negative => sim(Set(&[("pantographs[0].head_damping", "-130")]), Reject(&["pantographs[0].head_damping: must be >= 0, got -130"]));
    frame_damping_negative => sim(Set(&[("pantographs[0].frame_damping", "-30")]), Reject(&["pantographs[0].frame_damping: must be >= 0, got -30"]));
    one_way_damping_negative => sim(Set(&[("pantographs[0].head_one_way_damping", "-5")]), Reject(&["pantographs[0].head_one_way_damping: must be >= 0, got -5"]));
    uplift_force_zero => sim(Set(&[("pantographs[0].uplift_force", "0")]), Reject(&["pantographs[0].uplift_force: must be > 0, got 0"]));
    second_pantograph_named => sim(Set(&[("pantographs", r#"[{"head_mass": 9.1, "frame_mass": 17.2, "shoe_stiffness": 82300, "head_stiffness": 7000, "uplift_force": 90}, {"head_mass": -2, "frame_mass": 17.2, "shoe_stiffness": 82300, "head_stiffness": 7000, "uplift_force": 90}]"#)]), Reject(&["pantographs[1].head_mass: must be > 0, got -2"]));
    series_suspension_zero_damping => sim(Set(&[("pantographs[0].series_suspension", r#"{"stiffness": 1000, "damping": 0}"#)]), Reject(&["pantographs[0].series_suspension.damping: must be > 0, got 0"]));
    series_suspension_zero_stiffness => sim(Set(&[("pantographs[0].series_suspension", r#"{"stiffness": 0, "damping": 300}"#)]), Reject(&["pantographs[0].series_suspension.stiffness: must be > 0, got 0"]));
    stops_lower_zero => sim(Set(&[("pantographs[0].stops", r#"{"lower": 0, "upper": 0.05}"#)]), Reject(&["pantographs[0].stops.lower: must be < 0, got 0"]));
    stops_lower_positive => sim(Set(&[("pantographs[0].stops", r#"{"lower": 0.01, "upper": 0.05}"#)]), Reject(&["pantographs[0].stops.lower: must be < 0, got 0.01"]));
    stops_upper_negative => sim(Set(&[("pantographs[0].stops", r#"{"lower": -0.05, "upper": -0.01}"#)]), Reject(&["pantographs[0].stops.upper: must be > 0, got -0.01"]));
    start_position_at_end => sim(Set(&[("pantographs[0].start_position", "196.6")]), Reject(&["pantographs[0].start_position: must be before the catenary's end (196.6 m), got 196.6"]));
    standing_pantograph_off_catenary => sim(Set(&[("speed_kmh", "0"), ("pantographs[0].start_position", "-1")]), Reject(&["pantographs[0].start_position: a standing pantograph (speed_kmh = 0) must be under the catenary"]));
    empty_pantographs => sim(Set(&[("pantographs", "[]")]), Reject(&["pantographs: must list at least one pantograph"]));

    // ---- catenary
    dropper_stiffness_negative => sim(Set(&[("catenary.layout.dropper_stiffness", "-1.75e6")]), Reject(&["catenary.layout.dropper_stiffness: must be > 0, got -1750000"]));
    tower_stiffness_negative => sim(Set(&[("catenary.layout.tower_stiffness", "-1")]), Reject(&["catenary.layout.tower_stiffness: must be > 0, got -1"]));
    explicit_dropper_stiffness_negative => sim(Set(&[("catenary.droppers", r#"[{"position": 50, "stiffness": -1}]"#)]), Reject(&["catenary.droppers[0].stiffness: must be > 0, got -1"]));
    explicit_tower_stiffness_negative => sim(Set(&[("catenary.towers", r#"[{"position": 50, "stiffness": -1}]"#)]), Reject(&["catenary.towers[0].stiffness: must be > 0, got -1"]));
    dropper_at_start => sim(Set(&[("catenary.droppers", r#"[{"position": 0, "stiffness": 1e5}]"#)]), Reject(&["catenary.droppers[0].position: must lie inside the catenary (0 < position < length = 196.6 m), got 0"]));
    dropper_at_end => sim(Set(&[("catenary.droppers", r#"[{"position": 10, "stiffness": 1e5}, {"position": 196.6, "stiffness": 1e5}]"#)]), Reject(&["catenary.droppers[1].position: must lie inside the catenary", "got 196.6"]));
    dropper_before_start => sim(Set(&[("catenary.droppers", r#"[{"position": -5, "stiffness": 1e5}]"#)]), Reject(&["catenary.droppers[0].position: must lie inside the catenary", "got -5"]));
    tower_past_end => sim(Set(&[("catenary.towers", r#"[{"position": 250, "stiffness": 1e7}]"#)]), Reject(&["catenary.towers[0].position: must lie inside the catenary", "got 250"]));
    tower_at_start => sim(Set(&[("catenary.towers", r#"[{"position": 0, "stiffness": 1e7}]"#)]), Reject(&["catenary.towers[0].position: must lie inside the catenary", "got 0"]));
    sine_terms_zero => sim(Set(&[("catenary.sine_terms", "0")]), Reject(&["catenary.sine_terms: must be >= 1, got 0"]));
    sine_terms_too_many => sim(Set(&[("catenary.sine_terms", "5000")]), Reject(&["catenary.sine_terms: M = 5000 sine terms with up to 5000 modes tabulated needs about 16.4 GiB for the mode computation, more than the 4 GiB allowed"]));
    sine_terms_negative => sim(Set(&[("catenary.sine_terms", "-1")]), Reject(&["invalid value: integer `-1`, expected usize"]));
    point_mass_outside => sim(Set(&[("catenary.point_masses", r#"[{"position": 200, "mass": 1, "wire": "messenger"}]"#)]), Reject(&["catenary.point_masses[0].position: must lie inside the catenary (0 < position < length = 196.6 m), got 200"]));
    steady_arm_at_start => sim(Set(&[("catenary.steady_arms", r#"[{"position": 0, "stiffness": 1e4}]"#)]), Reject(&["catenary.steady_arms[0].position: must lie inside the catenary"]));
    two_towers_at_one_point => sim(Set(&[("catenary.towers", r#"[{"position": 30, "stiffness": 1e6}, {"position": 30, "stiffness": 2e6}]"#)]), Reject(&["catenary.towers[1].position: two supports of the messenger at one point: 30 m is also where catenary.towers[0] is"]));
    pre_sag_deeper_than_encumbrance => sim(Set(&[("catenary.pre_sag", r#"{"depth": 2, "encumbrance": 1.5}"#)]), Reject(&["catenary.pre_sag.depth: must be less than the encumbrance (1.5 m), got 2"]));
    pre_sag_not_reachable => sim(Set(&[("catenary.pre_sag", r#"{"depth": 1, "encumbrance": 1.5}"#)]), Reject(&["catenary.pre_sag.depth: not reachable with tension-only droppers"]));
    sag_and_pre_sag => sim(Set(&[("catenary.sag", "0.05"), ("catenary.pre_sag", r#"{"depth": 0.05, "encumbrance": 1.5}"#)]), Reject(&["catenary.pre_sag: give either sag"]));
    damping_ratio_and_rayleigh => sim(Set(&[("catenary.rayleigh_damping", r#"{"alpha": 0.1, "beta": 1e-4}"#)]), Reject(&["catenary.rayleigh_damping: give either damping_ratio (modal) or rayleigh_damping, not both"]));
    point_mass_zero => sim(Set(&[("catenary.point_masses", r#"[{"position": 50, "mass": 0, "wire": "contact_wire"}]"#)]), Reject(&["catenary.point_masses[0].mass: must be > 0, got 0"]));
    slack_droppers_without_pre_sag => sim(Set(&[("catenary.slack_droppers", r#"{"within": 60}"#)]), Reject(&["catenary.slack_droppers: needs pre_sag: the droppers' static tensions come from it"]));
    layout_no_spans => sim(Set(&[("catenary.layout.spans", "0")]), Reject(&["catenary.layout.spans: must be >= 1, got 0"]));
    length_zero => sim(Set(&[("catenary.length", "0")]), Reject(&["catenary.length: must be > 0, got 0"]));
    tension_negative => sim(Set(&[("catenary.messenger.tension", "-9340")]), Reject(&["catenary.messenger.tension: must be > 0, got -9340"]));
    density_zero => sim(Set(&[("catenary.contact_wire.density", "0")]), Reject(&["catenary.contact_wire.density: must be > 0, got 0"]));
    bending_stiffness_negative => sim(Set(&[("catenary.contact_wire.bending_stiffness", "-1")]), Reject(&["catenary.contact_wire.bending_stiffness: must be >= 0, got -1"]));
    sag_negative => sim(Set(&[("catenary.sag", "-0.05")]), Reject(&["catenary.sag: must be >= 0, got -0.05"]));
    damping_ratio_one => sim(Set(&[("catenary.damping_ratio", "1.0")]), Reject(&["catenary.damping_ratio: must be in [0, 1), got 1"]));
    damping_ratio_above_one => sim(Set(&[("catenary.damping_ratio", "1.5")]), Reject(&["catenary.damping_ratio: must be in [0, 1), got 1.5"]));
    damping_ratio_negative => sim(Set(&[("catenary.damping_ratio", "-0.1")]), Reject(&["catenary.damping_ratio: must be in [0, 1), got -0.1"]));
    max_frequency_keeps_no_mode => sim(Set(&[("catenary.modes", r#"{"max_frequency_hz": 0.1}"#)]), Reject(&["catenary.modes.max_frequency_hz: keeps no mode: the lowest natural frequency is 1.0061 Hz, got 0.1"]));
    max_frequency_negative => sim(Set(&[("catenary.modes", r#"{"max_frequency_hz": -5}"#)]), Reject(&["catenary.modes.max_frequency_hz: must be > 0, got -5"]));
    unknown_mode_selection => sim(Set(&[("catenary.modes", r#""everything""#)]), Reject(&["unknown variant `everything`, expected one of `lower_half`, `all`, `max_frequency_hz`"]));

    // ---- run settings
    speed_negative => sim(Set(&[("speed_kmh", "-170")]), Reject(&["speed_kmh: must be >= 0, got -170"]));
    speed_option_negative => Case { command: &["simulate", "--speed=-5"], input: Set(&[]), expect: Reject(&["speed_kmh: must be >= 0, got -5"]) };
    time_step_past_mode_limit => sim(Set(&[("catenary.modes", r#""all""#), ("time_step", "0.002")]), Reject(&["time_step: 2e-3 s is past the RK4 stability limit of the fastest kept mode (mode 40, ", "the largest step allowed is "]));
    time_step_past_contact_limit => sim(Set(&[("time_step", "0.05")]), Reject(&["time_step: 5e-2 s is past the RK4 stability limit of pantographs[0]'s contact spring and suspension (its fastest mode", "; the largest step allowed is "]));
    time_step_zero => sim(Set(&[("time_step", "0")]), Reject(&["time_step: must be > 0, got 0"]));
    time_step_past_duration => sim(Set(&[("time_step", "5")]), Reject(&["time_step: must not exceed the duration (3 s), got 5"]));
    duration_negative => sim(Set(&[("duration", "-3")]), Reject(&["duration: must be > 0, got -3"]));
    window_start_at_duration => sim(Set(&[("window.start", "3.0")]), Reject(&["window.start: the window starts at 3.0000 s, after the end (3.0000 s) of pantographs[0]'s time under the catenary"]));
    window_start_past_duration => sim(Set(&[("window.start", "10")]), Reject(&["window.start: the window starts at 10.0000 s, after the end (3.0000 s)"]));
    window_start_negative => sim(Set(&[("window.start", "-1")]), Reject(&["window.start: must be >= 0, got -1"]));
    window_end_before_start => sim(Set(&[("window.end", "0.2")]), Reject(&["window.end: must be greater than window.start (0.5 s), got 0.2"]));

    // ---- the file format
    unknown_top_level_field => sim(Set(&[("speed", "170")]), Reject(&["unknown field `speed`, expected one of `name`, `catenary`, `pantographs`, `speed_kmh`"]));
    unknown_pantograph_field => sim(Set(&[("pantographs[0].head_mas", "9.1")]), Reject(&["unknown field `head_mas`, expected one of `name`, `head_mass`"]));
    unknown_layout_field => sim(Set(&[("catenary.layout.spanz", "3")]), Reject(&["unknown field `spanz`, expected one of `spans`"]));
    unknown_window_field => sim(Set(&[("window.stop", "2")]), Reject(&["unknown field `stop`, expected `start` or `end`"]));
    missing_head_mass => sim(Remove("pantographs[0].head_mass"), Reject(&["missing field `head_mass`"]));
    lumped_no_masses => sim(Set(&[("pantographs[0]", r#"{"lumped": {"masses": [], "stiffnesses": []}, "shoe_stiffness": 82300, "uplift_force": 90}"#)]), Reject(&["pantographs[0].lumped.masses: needs 2 to 6 masses (head first), got 0"]));
    lumped_mismatched_lists => sim(Set(&[("pantographs[0]", r#"{"lumped": {"masses": [9.1, 17.2], "stiffnesses": [7000]}, "shoe_stiffness": 82300, "uplift_force": 90}"#)]), Reject(&["pantographs[0].lumped.stiffnesses: needs one entry per mass (2: link i joins mass i to mass i + 1, the last joins the bottom mass to the ground), got 1"]));
    lumped_mass_zero => sim(Set(&[("pantographs[0]", r#"{"lumped": {"masses": [9.1, 0], "stiffnesses": [7000, 0]}, "shoe_stiffness": 82300, "uplift_force": 90}"#)]), Reject(&["pantographs[0].lumped.masses[1]: must be > 0, got 0"]));
    lumped_damping_negative => sim(Set(&[("pantographs[0]", r#"{"lumped": {"masses": [9.1, 17.2], "stiffnesses": [7000, 0], "dampings": [130, -30]}, "shoe_stiffness": 82300, "uplift_force": 90}"#)]), Reject(&["pantographs[0].lumped.dampings[1]: must be >= 0, got -30"]));
    lumped_stop_on_ground_link => sim(Set(&[("pantographs[0]", r#"{"lumped": {"masses": [9.1, 17.2], "stiffnesses": [7000, 0]}, "shoe_stiffness": 82300, "uplift_force": 90, "stops": {"lower": -0.01, "upper": 0.01, "link": 1}}"#)]), Reject(&["pantographs[0].stops.link: must name a link between two masses (0 to 0: link i joins mass i to mass i + 1; link 1 joins the bottom mass to the ground), got 1"]));
    missing_catenary => sim(Remove("catenary"), Reject(&["missing field `catenary`"]));
    missing_speed => sim(Remove("speed_kmh"), Reject(&["missing field `speed_kmh`"]));
    missing_sine_terms => sim(Remove("catenary.sine_terms"), Reject(&["missing field `sine_terms`"]));
    string_for_number => sim(Set(&[("pantographs[0].head_mass", r#""9.1""#)]), Reject(&["invalid type: string \"9.1\", expected f64"]));
    malformed_json => sim(File("malformed.json"), Reject(&["expected `,` or `}` at line 5 column 5"]));
    truncated_json => sim(File("truncated.json"), Reject(&["EOF while parsing"]));
    trailing_comma => sim(File("trailing-comma.json"), Reject(&["trailing comma at line"]));
    nan_literal => sim(File("nan.json"), Reject(&["expected value at line 1 column 15"]));
    number_out_of_range => sim(File("out-of-range.json"), Reject(&["number out of range at line 1 column 19"]));
    empty_file => sim(File("empty.json"), Reject(&["EOF while parsing a value at line 1 column 0"]));
    array_not_object => sim(File("array.json"), Reject(&["expected struct SystemSpec"]));
    missing_file => sim(Missing, Reject(&["cannot read", "No such file or directory"]));

    // ---- modes and stiffness
    modes_sine_terms_zero => Case { command: &["modes"], input: Set(&[("catenary.sine_terms", "0")]), expect: Reject(&["catenary.sine_terms: must be >= 1, got 0"]) };
    modes_dropper_outside => Case { command: &["modes"], input: Set(&[("catenary.droppers", r#"[{"position": 0, "stiffness": 1e5}]"#)]), expect: Reject(&["catenary.droppers[0].position: must lie inside the catenary"]) };
    modes_catenary_file_bad_tension => Case { command: &["modes"], input: CatenaryOnly(&[("messenger.tension", "0")]), expect: Reject(&["messenger.tension: must be > 0, got 0"]) };
    modes_unknown_field => Case { command: &["modes"], input: CatenaryOnly(&[("sine_term", "20")]), expect: Reject(&["unknown field `sine_term`"]) };
    modes_malformed_json => Case { command: &["modes"], input: File("malformed.json"), expect: Reject(&["expected `,` or `}` at line 5 column 5"]) };
    modes_missing_file => Case { command: &["modes"], input: Missing, expect: Reject(&["cannot read"]) };
    stiffness_sine_terms_zero => Case { command: &["stiffness"], input: CatenaryOnly(&[("sine_terms", "0")]), expect: Reject(&["sine_terms: must be >= 1, got 0"]) };
    stiffness_damping_ratio_one => Case { command: &["stiffness"], input: Set(&[("catenary.damping_ratio", "1")]), expect: Reject(&["catenary.damping_ratio: must be in [0, 1), got 1"]) };
    stiffness_tower_outside => Case { command: &["stiffness"], input: CatenaryOnly(&[("towers", r#"[{"position": 300, "stiffness": 1e7}]"#)]), expect: Reject(&["towers[0].position: must lie inside the catenary (0 < position < length = 196.6 m), got 300"]) };
    stiffness_truncated_json => Case { command: &["stiffness"], input: File("truncated.json"), expect: Reject(&["EOF while parsing"]) };
    modes_catenary_file => Case { command: &["modes"], input: CatenaryOnly(&[]), expect: Finite };
    stiffness_catenary_file => Case { command: &["stiffness"], input: CatenaryOnly(&[]), expect: Finite };

    // ---- huge numbers (JSON has no NaN or infinity; 1e308 is the largest)
    huge_head_mass => sim(Set(&[("pantographs[0].head_mass", "1e308")]), Reject(&["pantographs[0].head_mass: must be at most 1e12 in magnitude, got 1e308"]));
    huge_frame_mass => sim(Set(&[("pantographs[0].frame_mass", "1e308")]), Reject(&["pantographs[0].frame_mass: must be at most 1e12 in magnitude, got 1e308"]));
    huge_negative_head_mass => sim(Set(&[("pantographs[0].head_mass", "-1e308")]), Reject(&["pantographs[0].head_mass: must be > 0, got -1e308"]));
    huge_shoe_stiffness => sim(Set(&[("pantographs[0].shoe_stiffness", "1e308")]), Reject(&["pantographs[0].shoe_stiffness: must be at most 1e12 in magnitude, got 1e308"]));
    huge_head_damping => sim(Set(&[("pantographs[0].head_damping", "1e308")]), Reject(&["pantographs[0].head_damping: must be at most 1e12 in magnitude, got 1e308"]));
    huge_feedback_gain => sim(Set(&[("pantographs[0].feedback", r#"{"c1": 1e308}"#)]), Reject(&["pantographs[0].feedback.c1: must be at most 1e12 in magnitude, got 1e308"]));
    huge_uplift_force => sim(Set(&[("pantographs[0].uplift_force", "1e308")]), Reject(&["pantographs[0].uplift_force: must be at most 1e12 in magnitude, got 1e308"]));
    huge_negative_start_position => sim(Set(&[("pantographs[0].start_position", "-1e308")]), Reject(&["pantographs[0].start_position: must be at most 1e12 in magnitude, got -1e308"]));
    huge_sag => sim(Set(&[("catenary.sag", "1e308")]), Reject(&["catenary.sag: must be at most 1e12 in magnitude, got 1e308"]));
    huge_speed => sim(Set(&[("speed_kmh", "1e308")]), Reject(&["speed_kmh: must be at most 1e12 in magnitude, got 1e308"]));
    huge_duration => sim(Set(&[("duration", "1e308")]), Reject(&["duration: must be at most 1e12 in magnitude, got 1e308"]));
    tiny_time_step => sim(Set(&[("time_step", "1e-300")]), Reject(&["resource limit: duration / time_step = 3e300 steps, more than the 1e8 a run may take"]));
    huge_span_count => sim(Set(&[("catenary.layout.spans", "1000000000000000000")]), Reject(&["catenary.layout.spans: must be at most 10000, got 1000000000000000000"]));
    huge_dropper_count => sim(Set(&[("catenary.layout.droppers_per_span", "1000000000000")]), Reject(&["catenary.layout.droppers_per_span: 3 spans of 1000000000000 droppers exceed the 10000 droppers accepted"]));
    huge_tension => sim(Set(&[("catenary.contact_wire.tension", "1e308")]), Reject(&["catenary.contact_wire.tension: must be at most 1e12 in magnitude, got 1e308"]));
    huge_length => sim(Set(&[("catenary.length", "1e308")]), Reject(&["catenary.length: must be at most 1e12 in magnitude, got 1e308"]));
    huge_dropper_stiffness => sim(Set(&[("catenary.layout.dropper_stiffness", "1e308")]), Reject(&["catenary.layout.dropper_stiffness: must be at most 1e12 in magnitude, got 1e308"]));
    tiny_density => sim(Set(&[("catenary.contact_wire.density", "1e-308")]), Reject(&["catenary.contact_wire.density: must be at least 1e-6 kg/m, got 1e-308"]));
    huge_window_end => sim(Set(&[("window.end", "1e308")]), Finite);
    pantograph_arrives_after_the_run => sim(Set(&[("pantographs[0].start_position", "-200")]), Reject(&["pantographs[0].start_position: 200 m behind the catenary, it arrives at 4.2353 s, after the run ends (3 s)"]));

    // ---- at the bounds: values just inside the limits run cleanly
    length_past_limit => sim(Set(&[("catenary.length", "2e5")]), Reject(&["catenary.length: must be at most"]));
    sag_past_a_tenth_of_the_length => sim(Set(&[("catenary.sag", "20")]), Reject(&["catenary.sag: must be at most 19.66 m (a tenth of the length), got 20"]));
    speed_past_limit => sim(Set(&[("speed_kmh", "1001")]), Reject(&["speed_kmh: must be at most 1000 km/h, got 1001"]));
    too_many_point_springs => sim(Set(&[("catenary.layout.spans", "6000"), ("catenary.layout.droppers_per_span", "1")]), Reject(&["droppers and towers exceed the 10000 accepted"]));
    masses_at_bound => sim(Set(&[("pantographs[0].head_mass", "1e12"), ("pantographs[0].frame_mass", "1e12")]), Finite);
    uplift_force_at_bound => sim(Set(&[("pantographs[0].uplift_force", "1e12")]), Finite);
    dropper_and_tower_stiffness_at_bound => sim(Set(&[("catenary.layout.dropper_stiffness", "1e12"), ("catenary.layout.tower_stiffness", "1e12")]), Finite);
    bending_stiffness_at_bound => sim(Set(&[("catenary.contact_wire.bending_stiffness", "1e12")]), Finite);
    tension_at_bound => sim(Set(&[("catenary.contact_wire.tension", "1e12"), ("catenary.messenger.tension", "1e12")]), Reject(&["time_step: 1e-3 s is past the RK4 stability limit of the fastest kept mode (mode 20, ", "the largest step allowed is "]));
    density_at_bound => sim(Set(&[("catenary.contact_wire.density", "1e-6"), ("catenary.messenger.density", "1e-6")]), Reject(&["time_step: 1e-3 s is past the RK4 stability limit of pantographs[0]'s contact spring and suspension"]));
    length_at_bound => sim(Set(&[("catenary.length", "1e5")]), Finite);
    max_frequency_at_bound => sim(Set(&[("catenary.modes", r#"{"max_frequency_hz": 1e12}"#)]), Finite);
    sag_at_bound => sim(Set(&[("catenary.sag", "19.66")]), Finite);
    unstable_feedback_stops_before_the_window => sim(Set(&[("pantographs[0].feedback", r#"{"c4": -1e5}"#), ("time_step", "1e-4"), ("duration", "1")]), NonFiniteStatus);
    /// Unstable feedback (negative frame damping) is legal: the run stops
    /// with a `non_finite` status and finite metrics.
    unstable_feedback_stops_non_finite => sim(Set(&[("pantographs[0].feedback", r#"{"c4": -1e4}"#)]), NonFiniteStatus);

    // ---- warnings: legal but suspicious input runs and warns
    no_warning_for_clean_system => sim(Clean(&[]), NoWarning);
    warns_speed_above_wave_speed => sim(Clean(&[("speed_kmh", "400")]), Warn(&["speed_kmh: 400.0 km/h is 84% of the wave speed (474.7 km/h); above 70% the model's results are doubtful"]));
    warns_stops_beyond_model_range => sim(Clean(&[("pantographs[0].stops", r#"{"lower": -0.05, "upper": 0.3}"#)]), Warn(&["pantographs[0].stops: a travel beyond 0.2 m"]));
    warns_sine_terms_too_few => sim(Set(&[("duration", "1.0"), ("window.start", "0.2")]), Warn(&["catenary.sine_terms: M = 20 resolves half-waves of 9.83 m, not much finer than the 5.46 m dropper spacing"]));
}

/// serde_json's message is printed twice, e.g. `error: FILE: expected `,`
/// or `}` at line 5 column 5: expected `,` or `}` at line 5 column 5`:
/// `SimError::Json` is `#[error("{0}")]` with `#[from]`, so it displays its
/// source, and the CLI's `{:#}` appends that source again.
#[test]
fn json_error_message_printed_once() {
    let path = PathBuf::from(format!("{ROOT}/tests/data/bad/malformed.json"));
    let out = pancat(&["simulate".into(), path.display().to_string()], HANG);
    assert_eq!(out.code, Some(1));
    assert_eq!(out.stderr.matches("at line").count(), 1, "{}", out.stderr);
}

/// Every rejected input's message is one line.
#[test]
fn messages_are_single_lines() {
    for (name, ignored, case) in all_cases() {
        if ignored || !matches!(case.expect, Reject(_)) {
            continue;
        }
        let path = case.input.path(name);
        let out = pancat(&args(&case, &path, false), HANG);
        assert_eq!(out.stderr.lines().count(), 1, "{name}: {}", out.stderr);
    }
}

/// Runs every case and writes the table of `docs/bad-inputs.md`.
#[test]
#[ignore = "writes target/tmp/bad-inputs-table.md for docs/bad-inputs.md"]
fn write_bad_inputs_table() {
    let cell = |text: &str| -> String {
        let mut text = text.trim().replace('\n', " ⏎ ").replace('|', "\\|");
        if text.is_empty() {
            return "—".into();
        }
        if text.chars().count() > 400 {
            text = text.chars().take(400).collect::<String>() + " …";
        }
        // Double backticks: the messages quote names in single ones.
        format!("`` {text} ``")
    };
    let mut table = String::from(
        "| case | command | input | exit | stderr | stdout |\n|---|---|---|---|---|---|\n",
    );
    for (name, ignored, case) in all_cases() {
        let path = case.input.path(name);
        let json = matches!(case.expect, Finite | NonFiniteStatus) && case.command == ["simulate"];
        let out = pancat(&args(&case, &path, json), Duration::from_secs(20));
        let exit = match (out.timed_out, out.code) {
            (true, _) => format!("hang (killed after {:.0} s)", out.seconds),
            (false, Some(c)) => c.to_string(),
            (false, None) => "killed (signal)".into(),
        };
        let stderr = out.stderr.replace(&path.display().to_string(), "FILE");
        let stdout = match (out.code, case.command) {
            (Some(0), ["simulate"]) if json => {
                let report: Value = serde_json::from_str(&out.stdout).unwrap_or(Value::Null);
                format!(
                    "`--json`: status `{}`, {}",
                    report["status"].as_str().unwrap_or("?"),
                    if has_non_finite(&report) {
                        "**a non-finite metric (null)**"
                    } else {
                        "all numbers finite"
                    }
                )
            }
            (Some(0), ["simulate"]) => {
                let first = out.stdout.lines().next().unwrap_or("");
                format!("status: {}", first.rsplit("status: ").next().unwrap_or(""))
            }
            (Some(0), _) => format!("{} lines, no NaN/inf", out.stdout.lines().count()),
            _ if out.stdout.is_empty() => "—".into(),
            _ => cell(&out.stdout),
        };
        let _ = writeln!(
            table,
            "| {name}{} | `{}` | {} | {exit} | {} | {stdout} |",
            if ignored { " (known issue)" } else { "" },
            case.command.join(" "),
            case.input.describe(),
            cell(&stderr),
        );
    }
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad-inputs-table.md");
    std::fs::write(&out, table).unwrap();
    println!("wrote {}", out.display());
}
