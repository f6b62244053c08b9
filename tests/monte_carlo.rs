//! Monte Carlo studies (a `samples` axis, `crates/studies/src/sampling`):
//! the same bytes whatever the thread count and as 16 shards merged; a
//! sample reproducible by its number alone; bad tolerances refused naming
//! the field; the drawn values of study 40 distributed as stated.

use std::path::{Path, PathBuf};

use crate::common;
use common::{pancat_ok as pancat, root, run};

use pancat_studies::points::resolve;
use pancat_studies::sampling::Deviation;

fn temp(name: &str) -> PathBuf {
    common::scratch("mc", name)
}

/// A small sampled study: the ideal pantograph at 225 km/h (where its
/// nominal design passes Fm − 3σ > 0 by a few newtons), 1.5 s runs,
/// `count` samples of five parameters, one of them normal.
fn small_study(count: usize) -> String {
    let ideal = root().join("studies/systems/ideal.json");
    format!(
        r#"{{
  "title": "small Monte Carlo", "source": "test",
  "base": {ideal:?},
  "overrides": {{ "speed_kmh": 225, "duration": 1.5, "statistics": {{ "lowpass_hz": 20 }} }},
  "axes": [ {{ "name": "sample", "samples": {{
    "seed": 7, "count": {count},
    "parameters": [
      {{ "path": "pantographs[0].head_mass", "uniform": {{ "relative": 0.1 }} }},
      {{ "path": "pantographs[0].frame_mass", "uniform": {{ "relative": 0.1 }} }},
      {{ "path": "pantographs[0].head_stiffness", "uniform": {{ "relative": 0.1 }} }},
      {{ "path": "pantographs[0].head_damping", "normal": {{ "relative_sigma": 0.05, "truncate": 3 }} }},
      {{ "path": "pantographs[0].series_suspension.damping", "uniform": {{ "absolute": 20 }} }}
    ],
    "shares": [ {{ "column": "fm_minus_3s", "at_most": 0 }} ] }} }} ],
  "analysis": {{ "kind": "time" }},
  "columns": [
    {{ "id": "sigma", "label": "σ (N)", "output": "stat_std", "digits": 1 }},
    {{ "id": "fm_minus_3s", "label": "Fm − 3σ (N)", "output": "stat_statistical_min", "digits": 1 }},
    {{ "id": "passes", "label": "passes", "output": "stat_passes", "digits": 3 }}
  ],
  "figures": [ {{ "kind": "histogram", "file": "h.svg", "title": "Fm − 3σ", "column": "fm_minus_3s", "bins": 8 }} ]
}}"#
    )
}

/// A folder of studies holding one study file.
fn studies_dir(dir: &Path, name: &str, text: &str) -> PathBuf {
    let d = dir.join(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("mc.json"), text).unwrap();
    d
}

fn assert_same_trees(a: &Path, b: &Path) {
    let ta = common::same_files(a, b);
    for f in [
        "README.md",
        "mc/table.md",
        "mc/table.json",
        "mc/samples.csv",
        "mc/h.svg",
    ] {
        assert!(ta.contains_key(f), "{} has no {f}", a.display());
    }
}

/// The data lines of a `samples.csv`, split into fields.
fn samples(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (head, rows)
}

#[test]
fn sixteen_shards_and_any_thread_count_give_the_same_bytes() {
    let dir = temp("shards");
    let s = |p: &Path| p.display().to_string();
    let studies = studies_dir(&dir, "studies", &small_study(40));
    let one = dir.join("one");
    let two = dir.join("two");
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        let args = ["run", "--all", "--fresh", "--threads", threads];
        let mut a: Vec<String> = args.iter().map(|x| x.to_string()).collect();
        a.extend([
            "--studies-dir".into(),
            s(&studies),
            "--results".into(),
            s(out),
        ]);
        pancat(&a.iter().map(String::as_str).collect::<Vec<_>>());
    }
    assert_same_trees(&one, &two);
    let mut shard_dirs = Vec::new();
    for i in 0..16 {
        let d = dir.join(format!("shards/{i}"));
        let text = pancat(&[
            "run",
            "--all",
            "--studies-dir",
            &s(&studies),
            "--shard",
            &format!("{i}/16"),
            "--results",
            &s(&d),
        ]);
        assert!(text.contains(&format!("shard {i}/16:")), "{text}");
        shard_dirs.push(s(&d));
    }
    let mut args = vec!["merge".to_string()];
    args.extend(shard_dirs);
    args.extend([
        "--studies-dir".into(),
        s(&studies),
        "--results".into(),
        s(&dir.join("merged")),
    ]);
    let merged = pancat(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(merged.contains("merged 16 shard folders"), "{merged}");
    assert_same_trees(&one, &dir.join("merged"));

    // The summary's share is the count of the samples' own verdicts.
    let (head, rows) = samples(&one.join("mc/samples.csv"));
    assert_eq!(rows.len(), 40);
    let col = |name: &str| head.iter().position(|h| h == name).unwrap();
    let (m3s, passes) = (col("fm_minus_3s_N"), col("passes"));
    let failing = rows.iter().filter(|r| r[passes] == "0").count();
    let at_most_0 = rows
        .iter()
        .filter(|r| r[m3s].parse::<f64>().unwrap() <= 0.0)
        .count();
    assert_eq!(failing, at_most_0, "stat_passes disagrees with Fm − 3σ");
    let md = std::fs::read_to_string(one.join("mc/table.md")).unwrap();
    let want = format!("Fm − 3σ (N) ≤ 0: {failing} of 40 (");
    assert!(md.contains(&want), "{want} not in\n{md}");
    let index = std::fs::read_to_string(one.join("README.md")).unwrap();
    assert!(
        index.contains("| 40 | 0 |"),
        "the index counts the samples:\n{index}"
    );
    // The summary's mean, least and greatest σ are those of the samples.
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("mc/table.json")).unwrap()).unwrap();
    let sigma: Vec<f64> = rows
        .iter()
        .map(|r| r[col("sigma_N")].parse().unwrap())
        .collect();
    let mean = sigma.iter().sum::<f64>() / sigma.len() as f64;
    let lo = sigma.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = sigma.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let stat = |k: usize, label: &str| {
        let row = &table["rows"][k];
        assert_eq!(row["labels"][0], label);
        row["cells"][0]["ours"].as_f64().unwrap()
    };
    approx::assert_relative_eq!(stat(0, "mean"), mean, max_relative = 1e-8);
    assert_eq!(stat(2, "min"), lo);
    assert_eq!(stat(8, "max"), hi);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sample_is_reproducible_by_its_number() {
    let dir = temp("index");
    let s = |p: &Path| p.display().to_string();
    let many = studies_dir(&dir, "many", &small_study(12));
    let few = studies_dir(&dir, "few", &small_study(3));
    for (studies, out) in [(&many, "r-many"), (&few, "r-few")] {
        pancat(&[
            "run",
            &s(&studies.join("mc.json")),
            "--no-figures",
            "--results",
            &s(&dir.join(out)),
        ]);
    }
    let (h1, r1) = samples(&dir.join("r-many/mc/samples.csv"));
    let (h2, r2) = samples(&dir.join("r-few/mc/samples.csv"));
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), 12);
    // Samples 0–2 are the same, drawn values and results, to the last digit.
    assert_eq!(r1[..3], r2[..]);
    assert_ne!(r1[3][1..6], r1[2][1..6]);

    // Through the library: each point's value is its nominal value times
    // (or plus) the draw of (seed, sample number).
    let study = pancat_studies::Study::from_json(&small_study(12)).unwrap();
    let resolved = resolve(&study, root()).unwrap();
    let spec = study.axes[0].samples.as_ref().unwrap();
    let nominal = [9.1, 17.2, 3500.0, 100.0, 250.0];
    for (i, p) in resolved.points.iter().enumerate() {
        let d = spec.draw(i).unwrap();
        for (k, param) in spec.parameters.iter().enumerate() {
            let got = pancat_sim::spec::get_path(&p.system, &param.path)
                .and_then(|v| v.as_f64())
                .unwrap();
            assert_eq!(got, d[k].apply(nominal[k]), "sample {i}, {}", param.path);
        }
        assert!(matches!(d[4], Deviation::Shift(x) if x.abs() <= 20.0));
        assert!(matches!(d[3], Deviation::Factor(f) if (f - 1.0).abs() <= 0.15));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_tolerances_are_refused_naming_the_field() {
    let dir = temp("bad");
    let good = small_study(4);
    let cases = [
        (
            r#"head_mass", "uniform": { "relative": 0.1 }"#,
            r#"head_mass", "uniform": { "relative": 1.5 }"#,
            "axis `sample`: samples.parameters[0].uniform.relative: must be below 1",
        ),
        (
            r#""normal": { "relative_sigma": 0.05, "truncate": 3 }"#,
            r#""normal": { "relative_sigma": -0.05 }"#,
            "samples.parameters[3].normal.relative_sigma: must be a finite number >= 0, got -0.05",
        ),
        (
            r#""uniform": { "absolute": 20 }"#,
            r#""uniform": { "absolute": 20, "relative": 0.1 }"#,
            "samples.parameters[4].uniform: give exactly one of `relative` and `absolute`",
        ),
        (
            r#""uniform": { "absolute": 20 }"#,
            r#""uniform": { "absolut": 20 }"#,
            "unknown field `absolut`",
        ),
        (
            r#""seed": 7, "count": 4"#,
            r#""seed": 7, "count": 0"#,
            "samples.count: must be 1 to 10000, got 0",
        ),
        (
            r#""path": "pantographs[0].head_stiffness""#,
            r#""path": "pantographs[0].frame_stiffnes""#,
            "samples.parameters[2].path: `pantographs[0].frame_stiffnes` has no value to vary",
        ),
        (
            r#""path": "pantographs[0].head_stiffness""#,
            r#""path": "pantographs[0].name""#,
            "samples.parameters[2].path: `pantographs[0].name` is \"ideal",
        ),
        (
            r#""column": "fm_minus_3s", "at_most": 0"#,
            r#""column": "fm", "at_most": 0"#,
            "samples.shares[0].column: no column `fm` (columns: sigma, fm_minus_3s, passes)",
        ),
    ];
    for (k, (from, to, want)) in cases.iter().enumerate() {
        let text = good.replacen(from, to, 1);
        assert_ne!(text, good, "case {k}: `{from}` not in the study");
        let f = dir.join(format!("bad-{k}.json"));
        std::fs::write(&f, text).unwrap();
        let out = run(&[
            "run",
            &f.display().to_string(),
            "--results",
            &dir.join("r").display().to_string(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "case {k} ran");
        assert!(err.contains(want), "case {k}: `{want}` not in:\n{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.join("r").join("bad-0").join("table.md").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn study_40_draws_each_parameter_uniformly_within_ten_percent() {
    let path = root().join("studies/40-monte-carlo-tolerances.json");
    let study = pancat_studies::load_study(&path).unwrap();
    let resolved = resolve(&study, &root().join("studies")).unwrap();
    let spec = study.axes.iter().find_map(|a| a.samples.as_ref()).unwrap();
    assert!(spec.count >= 2000);
    let base = &resolved.base;
    let speed = |p: &pancat_studies::points::Point| p.system["speed_kmh"].as_f64().unwrap();
    let first: Vec<_> = resolved
        .points
        .iter()
        .filter(|p| speed(p) == 250.0)
        .collect();
    assert_eq!(first.len(), spec.count);
    let n = first.len() as f64;
    let mut factors: Vec<Vec<f64>> = Vec::new();
    for param in &spec.parameters {
        let nominal = pancat_sim::spec::get_path(base, &param.path)
            .unwrap()
            .as_f64()
            .unwrap();
        assert!(nominal > 0.0, "{}", param.path);
        let f: Vec<f64> = first
            .iter()
            .map(|p| {
                pancat_sim::spec::get_path(&p.system, &param.path)
                    .unwrap()
                    .as_f64()
                    .unwrap()
                    / nominal
            })
            .collect();
        assert!(
            f.iter().all(|&x| (0.9 - 1e-12..1.1 + 1e-12).contains(&x)),
            "{}",
            param.path
        );
        // A factor uniform on [0.9, 1.1): mean 1, σ = 0.1/√3 = 0.0577; the
        // standard error of the mean of 2,000 is 0.00129, of the standard
        // deviation 0.0577·√(0.8/(4·2000)) = 0.00058. Bounds: 4 standard errors.
        let mean = f.iter().sum::<f64>() / n;
        let std = (f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        assert!(
            (mean - 1.0).abs() < 4.0 * 0.00129,
            "{}: mean {mean}",
            param.path
        );
        assert!(
            (std - 0.1 / 3f64.sqrt()).abs() < 4.0 * 0.00058,
            "{}: std {std}",
            param.path
        );
        factors.push(f);
    }
    // Independent: every correlation within 4/√n = 0.089 of 0.
    for a in 0..factors.len() {
        for b in a + 1..factors.len() {
            let (x, y) = (&factors[a], &factors[b]);
            let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
            let cov: f64 = x.iter().zip(y).map(|(p, q)| (p - mx) * (q - my)).sum();
            let vx: f64 = x.iter().map(|p| (p - mx).powi(2)).sum();
            let vy: f64 = y.iter().map(|q| (q - my).powi(2)).sum();
            let r = cov / (vx * vy).sqrt();
            assert!(r.abs() < 4.0 / n.sqrt(), "parameters {a} and {b}: r = {r}");
        }
    }
    // The same samples at both speeds.
    let other: Vec<_> = resolved
        .points
        .iter()
        .filter(|p| speed(p) == 225.0)
        .collect();
    assert_eq!(other.len(), spec.count);
    assert_eq!(
        other[17].system["pantographs"],
        first[17].system["pantographs"]
    );
}

#[test]
fn samples_that_fail_are_reported_and_left_out_of_the_statistics() {
    let dir = temp("errors");
    let s = |p: &Path| p.display().to_string();
    // Head masses uniform in [9.1 − 12, 9.1 + 12) kg: about one in eight is
    // not positive, and the model refuses it.
    let text = small_study(24).replacen(
        r#"head_mass", "uniform": { "relative": 0.1 }"#,
        r#"head_mass", "uniform": { "absolute": 12 }"#,
        1,
    );
    let studies = studies_dir(&dir, "studies", &text);
    pancat(&[
        "run",
        "--all",
        "--no-figures",
        "--studies-dir",
        &s(&studies),
        "--results",
        &s(&dir.join("r")),
    ]);
    // Error messages hold commas (quoted): read the lines whole.
    let (head, _) = samples(&dir.join("r/mc/samples.csv"));
    let mass = head
        .iter()
        .position(|h| h == "pantographs[0].head_mass")
        .unwrap();
    let csv = std::fs::read_to_string(dir.join("r/mc/samples.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(lines.len(), 24);
    let bad: Vec<&&str> = lines
        .iter()
        .filter(|l| l.split(',').nth(mass).unwrap().parse::<f64>().unwrap() <= 0.0)
        .collect();
    assert!(!bad.is_empty(), "no sample drew a mass <= 0");
    assert!(
        bad.iter().all(|l| l.contains("head_mass: must be > 0")),
        "{bad:?}"
    );
    let failed = lines.iter().filter(|l| !l.ends_with(',')).count();
    let md = std::fs::read_to_string(dir.join("r/mc/table.md")).unwrap();
    assert!(
        md.contains(&format!("{failed} samples met an error")),
        "{md}"
    );
    let kept = lines.len() - failed;
    assert!(md.contains(&format!("of {kept} (")), "{md}");
    let index = std::fs::read_to_string(dir.join("r/README.md")).unwrap();
    assert!(index.contains(&format!("| 24 | {failed} |")), "{index}");

    // Every sample failing is an error of the run, naming the first one's.
    let all_bad = small_study(3).replacen(
        r#""overrides": { "#,
        r#""overrides": { "pantographs[0].head_mass": -40, "#,
        1,
    );
    let f = dir.join("all-bad.json");
    std::fs::write(&f, all_bad).unwrap();
    let out = run(&["run", &s(&f), "--results", &s(&dir.join("r2"))]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("every one of its 3 points failed (the first: pantographs[0].head_mass"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
