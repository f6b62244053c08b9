//! The mode computation ([`Modes::compute`]: assembly, eigen-solve, shape
//! table, static factor, sag state) and its eigen-solve alone
//! ([`modal_eigen`], on matrices assembled beforehand), for the baseline
//! catenary at M = 400 and 1000 and the modern high-speed catenary (full
//! mass matrix: the generalised problem) at its own M = 400 and at 1000.
//! Issue 15's targets: `Modes::compute` ≤ 120 ms at M = 400 and ≤ 1.5 s at
//! M = 1000, one core.
//!
//! `PANCAT_BENCH_MODES=400` (a comma-separated list of M) restricts the
//! sizes measured.

use criterion::{criterion_group, criterion_main, Criterion};
use pancat_sim::catenary::eigen::modal_eigen;
use pancat_sim::catenary::modes::energy_matrices;
use pancat_sim::{Catenary, Modes};
use std::hint::black_box;

fn catenary(file: &str, m: Option<usize>) -> Catenary {
    let name = file.strip_suffix(".json").unwrap();
    let mut spec = pancat_sim::reference::system(name).unwrap();
    if let Some(m) = m {
        spec.catenary.sine_terms = m;
    }
    Catenary::from_spec(&spec.catenary, "catenary").unwrap()
}

fn bench(c: &mut Criterion) {
    let sizes: Option<Vec<usize>> = std::env::var("PANCAT_BENCH_MODES")
        .ok()
        .map(|v| v.split(',').map(|m| m.trim().parse().unwrap()).collect());
    let cases = [
        ("baseline", "baseline.json", Some(400)),
        ("baseline", "baseline.json", Some(1000)),
        ("modern", "modern-high-speed.json", None),
        ("modern", "modern-high-speed.json", Some(1000)),
    ];
    let mut group = c.benchmark_group("modes");
    group.sample_size(10);
    for (name, file, m) in cases {
        let cat = catenary(file, m);
        let m = cat.sine_terms();
        if sizes.as_ref().is_some_and(|s| !s.contains(&m)) {
            continue;
        }
        group.bench_function(format!("{name} M = {m}: Modes::compute"), |b| {
            b.iter(|| Modes::compute(black_box(&cat)).unwrap())
        });
        let (k, mass) = energy_matrices(&cat);
        group.bench_function(format!("{name} M = {m}: eigen-solve alone"), |b| {
            b.iter(|| modal_eigen(black_box(&k), black_box(&mass), m).unwrap())
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(std::time::Duration::from_secs(5)).warm_up_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
