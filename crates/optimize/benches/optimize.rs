//! Simulations per second during an optimisation, on the passive study at
//! 170 km/h (studies/optimize/passive-170.json, the thesis settings:
//! M = 20, 1 ms, 3 s). Criterion reports thrpt in elements/s =
//! simulations/s (only the simulations the search uses: the speculative
//! Nelder–Mead's unused evaluations cost time but are not counted).
//!
//! * `objective_one_thread`: the objective alone at 16 fixed points of the
//!   box (system built from the shared modes, one run, ΔF, penalty), on a
//!   one-thread pool: the cost of one evaluation, all overheads included.
//! * `system_build_one_thread`: the same 16 points up to the built
//!   system, without the run: the part of an evaluation outside the run.
//! * `nelder_mead_{argmin,speculative}_two_threads`: the simplex from the
//!   study's initial point (200 iterations at most, tolerance 0.01, no
//!   restarts; 115 evaluations), by argmin's solver and by the speculative
//!   one (the same 115 evaluations, in fewer rounds), on two threads.
//! * `optimization_two_threads`: the whole search of the file (5⁴ grid,
//!   then Nelder–Mead with two restarts; 779 simulations), on two threads,
//!   as `pancat optimize --threads 2` runs it (without the comparisons).
//!
//! `cargo bench -p pancat-optimize --bench optimize`

use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pancat_optimize::method::nelder_mead::{self, Simplex, DEFAULT_INITIAL_STEP};
use pancat_optimize::progress::NoProgress;
use pancat_optimize::state::Tracker;
use pancat_optimize::{NelderMeadSettings, Objective, Study};

fn study() -> Study {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../studies/optimize/passive-170.json"
    ));
    let mut s = Study::from_file(&path).expect("the passive study file");
    s.spec.compare.clear();
    s.compare.clear();
    s
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

fn bench(c: &mut Criterion) {
    let s = study();
    let mut group = c.benchmark_group("optimize");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(6));

    // 16 points spread over the box (2 per axis, at 1/4 and 3/4 of the range).
    let points: Vec<Vec<f64>> = (0..16)
        .map(|k| {
            s.space
                .variables
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    let f = if (k >> i) & 1 == 0 { 0.25 } else { 0.75 };
                    v.lower + f * (v.upper - v.lower)
                })
                .collect()
        })
        .collect();
    let one = pool(1);
    let sims: usize = points
        .iter()
        .map(|x| s.objective.evaluate(x).simulations)
        .sum();
    group.throughput(Throughput::Elements(sims as u64));
    group.bench_function("objective_one_thread", |b| {
        b.iter(|| {
            one.install(|| {
                points
                    .iter()
                    .map(|x| s.objective.evaluate(x).cost)
                    .sum::<f64>()
            })
        })
    });

    // The same points, the system only (the point applied to the base,
    // the system built from the shared modes: stability limit, pantograph
    // and statistics set-up, warnings): what an evaluation costs besides
    // the run itself.
    let modes = s.objective.modes.clone().expect("shared modes");
    group.bench_function("system_build_one_thread", |b| {
        b.iter(|| {
            one.install(|| {
                points
                    .iter()
                    .map(|x| {
                        let mut spec = s.objective.system_at(x).expect("a system");
                        spec.speed_kmh = s.objective.settings.speeds[0];
                        pancat_sim::System::with_modes(&spec, modes.clone())
                            .expect("a valid system")
                            .speed()
                    })
                    .sum::<f64>()
            })
        })
    });

    let two = pool(2);
    let settings = NelderMeadSettings {
        max_iters: 200,
        tolerance: 0.01,
        initial_step: None,
        restarts: 0,
    };
    let steps = vec![DEFAULT_INITIAL_STEP; s.space.dimension()];
    let x0 = s.space.initial();
    let simplex = |how: Simplex| {
        let tracker = Tracker::new(&NoProgress);
        nelder_mead::run_with(
            how,
            &s.objective,
            &s.space,
            &x0,
            &steps,
            &settings,
            &tracker,
        )
        .expect("a simplex run");
        tracker.simulations()
    };
    for (name, how) in [
        ("nelder_mead_argmin_two_threads", Simplex::Argmin),
        ("nelder_mead_speculative_two_threads", Simplex::Speculative),
    ] {
        let sims = two.install(|| simplex(how));
        group.throughput(Throughput::Elements(sims as u64));
        group.bench_function(name, |b| b.iter(|| two.install(|| simplex(how))));
    }

    let sims = s
        .run_with_threads(&NoProgress, Some(2))
        .expect("a run")
        .report
        .search
        .simulations;
    group.throughput(Throughput::Elements(sims as u64));
    group.bench_function("optimization_two_threads", |b| {
        b.iter(|| s.run_with_threads(&NoProgress, Some(2)).expect("a run"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
