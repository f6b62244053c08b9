//! Runs the baseline a number of times, for profilers (perf, callgrind):
//! `cargo run --release -p pancat-sim --example profile -- M REPS [modes|path|build|step|statistics|batch|whole] [SYSTEM]`
//! (defaults 20, 100, whole, baseline.json) repeats the mode computation, the
//! path's shapes, the time stepping (`statistics`: with the filtered
//! statistics; `batch`: of four candidates at once,
//! [`pancat_sim::simulate_batch`], the time per run), or all of them, and prints the time per run of the fastest of 10
//! batches and the average (`build`: the system from its spec with the
//! modes given, as a search builds each candidate). SYSTEM is a file of `studies/systems/` (e.g.
//! `three-mass.json`).
use pancat_sim::{simulate, Catenary, Modes, RunOptions, System};
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let m: usize = args.get(1).map_or(20, |s| s.parse().unwrap());
    let reps: usize = args.get(2).map_or(100, |s| s.parse().unwrap());
    let what = args.get(3).map_or("whole", |s| s.as_str());
    let file = args.get(4).map_or("baseline.json", |s| s.as_str());
    let name = file.strip_suffix(".json").unwrap_or(file);
    let mut spec = pancat_sim::reference::system(name).unwrap();
    spec.catenary.sine_terms = m;
    let catenary = Catenary::from_spec(&spec.catenary, "catenary").unwrap();
    let modes = Arc::new(Modes::compute(&catenary).unwrap());
    let sys = System::with_modes(&spec, modes).unwrap();
    let mut acc = 0.0;
    // The fastest of 10 batches: the least disturbed by the rest of the machine.
    let mut best = f64::INFINITY;
    let mut total = 0.0;
    let mut batch = Vec::new();
    for _ in 0..10 {
        let t0 = std::time::Instant::now();
        for _ in 0..reps.div_ceil(10) {
            match what {
                "modes" => acc += Modes::compute(&catenary).unwrap().omega()[0],
                "path" => {
                    // A fresh copy of the modes has an empty path cache.
                    let fresh =
                        System::with_modes(&spec, Arc::new((**sys.modes()).clone())).unwrap();
                    std::hint::black_box(pancat_sim::integrator::Rk4::new(&fresh));
                }
                "build" => {
                    // What a search pays per candidate besides the run.
                    let built = System::with_modes(&spec, sys.modes().clone()).unwrap();
                    acc += built.time_step();
                }
                "step" => {
                    acc += simulate(&sys, &RunOptions::default()).unwrap().pantographs[0].delta_f
                }
                "statistics" => {
                    let opts = RunOptions {
                        statistics: true,
                        ..RunOptions::default()
                    };
                    acc += simulate(&sys, &opts).unwrap().pantographs[0].delta_f
                }
                "batch" => {
                    // Counted as one run each.
                    if batch.is_empty() {
                        batch = four(&spec, &sys);
                    }
                    let refs: Vec<&System> = batch.iter().collect();
                    for r in pancat_sim::simulate_batch(&refs, &RunOptions::default()) {
                        acc += r.unwrap().pantographs[0].delta_f / 4.0;
                    }
                }
                _ => {
                    let sys = System::from_spec(&spec).unwrap();
                    acc += simulate(&sys, &RunOptions::default()).unwrap().pantographs[0].delta_f
                }
            }
        }
        let runs = if what == "batch" { 4 } else { 1 };
        let per = t0.elapsed().as_secs_f64() / (runs * reps.div_ceil(10)) as f64;
        best = best.min(per);
        total += per / 10.0;
    }
    println!(
        "{what} M={m}: {:.3} ms per run in the fastest of 10 batches, {:.3} ms on average ({acc:.3})",
        best * 1e3,
        total * 1e3
    );
}

/// Four candidates of a search: `spec` with the head damping varied, on
/// the modes of `sys`.
fn four(spec: &pancat_sim::SystemSpec, sys: &System) -> Vec<System> {
    (0..4)
        .map(|i| {
            let mut s = spec.clone();
            s.pantographs[0].head_damping *= 1.0 + 0.1 * i as f64;
            System::with_modes(&s, sys.modes().clone()).unwrap()
        })
        .collect()
}
