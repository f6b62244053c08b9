//! Prints a digest of the full histories of several systems (the bits of
//! every sample) and their ΔF, to compare two builds of the integrator:
//! `cargo run --release -p pancat-sim --example golden > before.txt`, change
//! the code, run it again and diff. (The digest is std's `DefaultHasher`:
//! compare builds made with the same toolchain.)
use pancat_sim::{simulate, RunOptions, System, SystemSpec};
use std::hash::{DefaultHasher, Hash, Hasher};

fn main() {
    use pancat_sim::reference;
    let load = |f: &str| reference::system(f.strip_suffix(".json").unwrap()).unwrap();
    let mut cases: Vec<(String, SystemSpec)> = Vec::new();
    for f in ["baseline.json", "aluminium.json"] {
        let s = load(f);
        for v in [135.0, 170.0, 185.0] {
            let mut s = s.clone();
            s.speed_kmh = v;
            cases.push((format!("{f} {v}"), s));
        }
    }
    for name in reference::system_names().unwrap() {
        let f = format!("{name}.json");
        if f != "baseline.json" && f != "aluminium.json" {
            cases.push((f.clone(), load(&f)));
        }
    }
    // Two pantographs, one with stops, sagged, M = 23 (not a multiple of 4).
    let s = reference::variants::two_pantographs_sagged(load("baseline.json"));
    cases.push(("two pantographs".into(), s));
    cases.sort_by(|a, b| a.0.cmp(&b.0));
    for (name, spec) in cases {
        let sys = System::from_spec(&spec).unwrap();
        let r = simulate(
            &sys,
            &RunOptions {
                history_every: Some(1),
                ..Default::default()
            },
        )
        .unwrap();
        let mut h = DefaultHasher::new();
        for s in &r.history.as_ref().unwrap().samples {
            for v in [
                s.t,
                s.x,
                s.y_cat,
                s.y_head,
                s.y_frame,
                s.f_contact,
                s.f_actuator,
            ] {
                v.to_bits().hash(&mut h);
            }
        }
        let m: Vec<f64> = r.pantographs.iter().map(|m| m.delta_f).collect();
        println!("{name:40} {:016x} {:?} {:?}", h.finish(), m, r.status);
    }
}
