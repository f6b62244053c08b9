//! One 3-s baseline run at 170 km/h: mode computation and time stepping
//! measured separately, at the thesis's M = 20 and at M = 100 (the stepping
//! with the path's mode shapes already evaluated, as in a search that
//! shares them: [`pancat_sim::path`]; the path's evaluation alone as
//! "path shapes"), the stepping at M = 400 (issue 15's figures); and the
//! stepping alone at M = 40, 80 and 160, to show its cost growing linearly
//! with the number of kept modes (N = M); the stepping of the
//! three-mass pantograph of `studies/systems/three-mass.json` under the same
//! catenary at M = 20, to compare with the two-mass baseline's; four
//! candidates of a search stepped together in lanes and one by one; and a run
//! with the filtered statistics ([`pancat_sim::statistics`]) at M = 20 and
//! 100, against the plain stepping.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use pancat_sim::{simulate, simulate_batch, Catenary, Modes, RunOptions, System, SystemSpec};

fn system(file: &str, m: usize) -> SystemSpec {
    let name = file.strip_suffix(".json").unwrap();
    let mut spec = pancat_sim::reference::system(name).unwrap();
    spec.catenary.sine_terms = m;
    spec
}

fn baseline(m: usize) -> SystemSpec {
    system("baseline.json", m)
}

fn bench(c: &mut Criterion) {
    for m in [20, 100, 400] {
        let spec = baseline(m);
        let sys = System::from_spec(&spec).unwrap();
        c.bench_function(&format!("path shapes 3 s M={m}"), |b| {
            b.iter(|| {
                // A fresh copy of the modes has an empty path cache.
                let fresh = System::with_modes(&spec, Arc::new((**sys.modes()).clone())).unwrap();
                pancat_sim::integrator::Rk4::new(std::hint::black_box(&fresh))
            })
        });
        if m == 400 {
            c.bench_function("time stepping 3 s M=400", |b| {
                b.iter(|| simulate(std::hint::black_box(&sys), &RunOptions::default()).unwrap())
            });
            continue;
        }
        let catenary = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
        c.bench_function(&format!("modes M={m}"), |b| {
            b.iter(|| Modes::compute(std::hint::black_box(&catenary)).unwrap())
        });
        let modes = Arc::new(Modes::compute(&catenary).unwrap());
        let sys = System::with_modes(&spec, modes).unwrap();
        c.bench_function(&format!("time stepping 3 s M={m}"), |b| {
            b.iter(|| simulate(std::hint::black_box(&sys), &RunOptions::default()).unwrap())
        });
        let with_statistics = RunOptions {
            statistics: true,
            ..RunOptions::default()
        };
        c.bench_function(&format!("time stepping 3 s with statistics M={m}"), |b| {
            b.iter(|| simulate(std::hint::black_box(&sys), &with_statistics).unwrap())
        });
        c.bench_function(&format!("whole run (modes + stepping) M={m}"), |b| {
            b.iter(|| {
                let sys = System::from_spec(std::hint::black_box(&spec)).unwrap();
                simulate(&sys, &RunOptions::default()).unwrap()
            })
        });
    }
    let sys = System::from_spec(&system("three-mass.json", 20)).unwrap();
    c.bench_function("three-mass time stepping 3 s M=20", |b| {
        b.iter(|| simulate(std::hint::black_box(&sys), &RunOptions::default()).unwrap())
    });
    // A search's four candidates (the ideal pantograph's head damping
    // varied) in lanes ([`pancat_sim::simulate_batch`]) and one by one.
    let spec = system("ideal.json", 20);
    let modes = System::from_spec(&spec).unwrap().modes().clone();
    let four: Vec<System> = (0..4)
        .map(|i| {
            let mut s = spec.clone();
            s.pantographs[0].head_damping *= 1.0 + 0.1 * i as f64;
            System::with_modes(&s, modes.clone()).unwrap()
        })
        .collect();
    let refs: Vec<&System> = four.iter().collect();
    c.bench_function("four candidates in lanes 3 s M=20", |b| {
        b.iter(|| simulate_batch(std::hint::black_box(&refs), &RunOptions::default()))
    });
    c.bench_function("four candidates one by one 3 s M=20", |b| {
        b.iter(|| {
            for s in &refs {
                simulate(std::hint::black_box(s), &RunOptions::default()).unwrap();
            }
        })
    });
    for m in [40, 80, 160] {
        let sys = System::from_spec(&baseline(m)).unwrap();
        c.bench_function(&format!("time stepping 3 s M={m}"), |b| {
            b.iter(|| simulate(std::hint::black_box(&sys), &RunOptions::default()).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
