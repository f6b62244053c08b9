//! A 3,000 s baseline run, damped (the thesis's ζ = 0.02) against the same
//! run undamped: long after the pantograph has left, the damped catenary's
//! modal states decay towards zero. Without the flush of decayed values
//! (`pancat_sim::run::DECAYED`) they became subnormal and the damped run
//! cost 21× the undamped one (6.6 s against 0.31 s); the target is at most
//! 1.5×.

use criterion::{criterion_group, criterion_main, Criterion};
use pancat_sim::{simulate, RunOptions, System};

fn run_3000s(damping_ratio: f64) -> System {
    let mut spec = pancat_sim::reference::system("baseline").unwrap();
    spec.catenary.damping_ratio = Some(damping_ratio);
    spec.duration = 3000.0;
    System::from_spec(&spec).unwrap()
}

fn bench(c: &mut Criterion) {
    for (name, zeta) in [("undamped", 0.0), ("damped (zeta = 0.02)", 0.02)] {
        let sys = run_3000s(zeta);
        c.bench_function(&format!("3000 s baseline run, {name}"), |b| {
            b.iter(|| simulate(std::hint::black_box(&sys), &RunOptions::default()).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(8));
    targets = bench
}
criterion_main!(benches);
