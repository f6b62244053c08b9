//! End-to-end: `--set PATH=VALUE` on the commands that read one input file,
//! and the `wrote FILE` lines on stderr (silenced by `-q`).

use std::path::PathBuf;

use serde_json::Value;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

use crate::common;
use common::pancat_status as pancat;

fn scratch(name: &str) -> PathBuf {
    common::scratch("overrides", name)
}

/// A `--set` gives what the same value written into the file gives.
#[test]
fn set_equals_editing_the_file() {
    let dir = scratch("edit");
    let mut v: Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{ROOT}/studies/systems/baseline.json")).unwrap(),
    )
    .unwrap();
    v["catenary"]["sine_terms"] = 30.into();
    v["pantographs"][0]["head_mass"] = 9.5.into();
    v["speed_kmh"] = 150.into();
    let edited = dir.join("edited.json");
    std::fs::write(&edited, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let (code, by_file, _) = pancat(&["simulate", edited.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let (code, by_set, err) = pancat(&[
        "simulate",
        "studies/systems/baseline.json",
        "--json",
        "--set",
        "catenary.sine_terms=30",
        "--set",
        "pantographs[0].head_mass=9.5",
        "--set",
        "speed_kmh=150",
    ]);
    assert_eq!(code, 0, "{err}");
    let a: Value = serde_json::from_str(&by_file).unwrap();
    let b: Value = serde_json::from_str(&by_set).unwrap();
    assert_eq!(a["modes"], b["modes"]);
    assert_eq!(a["speed_kmh"], 150.0);
    assert_eq!(a["pantographs"], b["pantographs"]);
    // The same on modes and freq.
    let (_, m, _) = pancat(&["modes", "studies/systems/baseline.json", "--json"]);
    let (_, m30, _) = pancat(&[
        "modes",
        "studies/systems/baseline.json",
        "--json",
        "--set",
        "catenary.sine_terms=30",
    ]);
    let m: Value = serde_json::from_str(&m).unwrap();
    let m30: Value = serde_json::from_str(&m30).unwrap();
    assert_eq!(m["sine_terms"], 20);
    assert_eq!(m30["sine_terms"], 30);
    let freq = |extra: &[&str]| {
        let mut a = vec!["freq", "--json", "--at", "1,2", "--catenary-spring", "5450"];
        a.extend_from_slice(extra);
        let (code, out, err) = pancat(&a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<Value>(&out).unwrap()
    };
    let f_file = freq(&[edited.to_str().unwrap()]);
    let f_set = freq(&[
        "studies/systems/baseline.json",
        "--set",
        "pantographs[0].head_mass=9.5",
    ]);
    assert_eq!(f_file["response"], f_set["response"]);
}

/// A bad override is refused as the same value in the file would be,
/// naming the field.
#[test]
fn bad_overrides_name_the_field() {
    let cases: [(&[&str], &str); 4] = [
        (
            &[
                "simulate",
                "studies/systems/baseline.json",
                "--set",
                "catenary.sine_termz=40",
            ],
            "unknown field `sine_termz`",
        ),
        (
            &[
                "simulate",
                "studies/systems/baseline.json",
                "--set",
                "pantographs[0].head_mass=-1",
            ],
            "pantographs[0].head_mass: must be > 0, got -1",
        ),
        (
            &[
                "modes",
                "studies/systems/baseline.json",
                "--set",
                "catenary",
            ],
            "is not PATH=VALUE",
        ),
        (
            &[
                "simulate",
                "studies/systems/baseline.json",
                "--set",
                "pantographs[3].head_mass=1",
            ],
            "pantographs[3].head_mass: index 3 out of range",
        ),
    ];
    for (args, want) in cases {
        let (code, _, err) = pancat(args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(
            err.starts_with("error: studies/systems/baseline.json"),
            "{err}"
        );
    }
}

/// Every file written is named on stderr, and `-q` silences it.
#[test]
fn files_written_are_reported_unless_quiet() {
    let dir = scratch("wrote");
    let h = dir.join("h.csv");
    let svg = dir.join("bode.svg");
    let (code, _, err) = pancat(&[
        "simulate",
        "studies/systems/baseline.json",
        "--history",
        h.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(err.contains(&format!("wrote {}", h.display())), "{err}");
    let (code, _, err) = pancat(&[
        "freq",
        "studies/systems/baseline.json",
        "--from",
        "0.5",
        "--to",
        "10",
        "--points",
        "20",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(&format!("wrote {}", svg.display())), "{err}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    std::fs::remove_file(&h).unwrap();
    let (code, _, err) = pancat(&[
        "-q",
        "simulate",
        "studies/systems/baseline.json",
        "--history",
        h.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(h.exists());
    assert!(!err.contains("wrote"), "{err}");
    // A study names its tables and figures.
    let results = dir.join("results");
    let (code, _, err) = pancat(&[
        "run",
        "studies/02-stiffness-over-span.json",
        "--results",
        results.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for f in ["table.json", "table.csv", "table.md"] {
        let p = results.join("02-stiffness-over-span").join(f);
        assert!(
            err.contains(&format!("wrote {}", p.display())),
            "{f}: {err}"
        );
    }
    assert!(err.contains(".svg"), "{err}");
}
