//! Simulations per second during an optimisation: the passive study at
//! 170 km/h (studies/optimize/passive-170.json), once as a short
//! Nelder–Mead run (sequential: one simulation at a time) and once as a
//! grid (parallel over rayon's pool). Criterion reports the throughput in
//! elements/s = simulations/s.
//!
//! `cargo bench -p pancat-optimize --bench optimize`

use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pancat_optimize::method::GridPoints;
use pancat_optimize::progress::NoProgress;
use pancat_optimize::{GridSettings, Method, NelderMeadSettings, Study};

fn study(method: Method) -> Study {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../studies/optimize/passive-170.json"
    ));
    let mut s = Study::from_file(&path).expect("the passive study file");
    s.spec.method = method;
    s.spec.compare.clear();
    s.compare.clear();
    s
}

fn bench(c: &mut Criterion) {
    let cases = [
        (
            "nelder_mead_passive_170",
            Method::NelderMead(NelderMeadSettings {
                max_iters: 15,
                tolerance: 1e-9,
                initial_step: None,
                restarts: 0,
            }),
        ),
        (
            "grid_parallel_passive_170",
            Method::Grid(GridSettings {
                points: GridPoints::Uniform(3),
            }),
        ),
    ];
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    for (name, method) in cases {
        let s = study(method);
        // The number of simulations is the same on every run (deterministic).
        let sims = s.run(&NoProgress).expect("a run").report.search.simulations;
        group.throughput(Throughput::Elements(sims as u64));
        group.bench_function(name, |b| b.iter(|| s.run(&NoProgress).expect("a run")));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
