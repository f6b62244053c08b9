//! The speculative Nelder–Mead (method::speculative) against argmin's own:
//! the same evaluations in the same order, the same iterates and the same
//! best point, bit for bit, on the study files' objectives and on test
//! functions that take every kind of step, at 1, 2 and 4 threads and at
//! every speculation width.

use crate::common;

use common::{in_pool, study};

use pancat_optimize::bounds::DesignSpace;
use pancat_optimize::method::nelder_mead::{
    self, NelderMeadOutcome, Simplex, DEFAULT_INITIAL_STEP,
};
use pancat_optimize::method::speculative::StepCounts;
use pancat_optimize::progress::NoProgress;
use pancat_optimize::state::{Record, Tracker};
use pancat_optimize::{FnObjective, NelderMeadSettings, Objective};

/// One simplex run: the outcome and every evaluation recorded.
fn simplex(
    how: Simplex,
    objective: &dyn Objective,
    space: &DesignSpace,
    settings: &NelderMeadSettings,
) -> (NelderMeadOutcome, Vec<Record>) {
    let tracker = Tracker::new(&NoProgress);
    let steps = vec![DEFAULT_INITIAL_STEP; space.dimension()];
    let out = nelder_mead::run_with(
        how,
        objective,
        space,
        &space.initial(),
        &steps,
        settings,
        &tracker,
    )
    .unwrap();
    (out, tracker.into_records())
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// The two runs are the same to the bit: every recorded point and cost,
/// every evaluation's detail, the iterations, the termination and the best.
fn assert_same(
    reference: &(NelderMeadOutcome, Vec<Record>),
    run: &(NelderMeadOutcome, Vec<Record>),
) {
    let ((a, ha), (b, hb)) = (reference, run);
    assert_eq!(ha.len(), hb.len(), "number of evaluations");
    for (ra, rb) in ha.iter().zip(hb) {
        assert_eq!(bits(&ra.x), bits(&rb.x), "point of evaluation {}", ra.index);
        assert_eq!(
            ra.evaluation.cost.to_bits(),
            rb.evaluation.cost.to_bits(),
            "cost of evaluation {}",
            ra.index
        );
        assert_eq!(ra, rb);
    }
    assert_eq!(a.termination, b.termination);
    assert_eq!(a.iterations, b.iterations);
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.best_cost.to_bits(), b.best_cost.to_bits());
    assert_eq!(a.best_x.as_deref().map(bits), b.best_x.as_deref().map(bits));
}

/// Checks the speculative solver against argmin's on `objective` at 1, 2
/// and 4 threads; returns the step counts (the same at every thread count
/// but for the unused evaluations and the rounds).
fn check(
    objective: &dyn Objective,
    space: &DesignSpace,
    settings: &NelderMeadSettings,
) -> StepCounts {
    let reference = simplex(Simplex::Argmin, objective, space, settings);
    assert!(reference.0.steps.is_none());
    let mut counts = Vec::new();
    for threads in [1, 2, 4] {
        let run = in_pool(threads, || {
            simplex(Simplex::Speculative, objective, space, settings)
        });
        assert_same(&reference, &run);
        let c = run.0.steps.unwrap();
        let taken = c.reflections
            + c.expansions
            + c.outside_contractions
            + c.inside_contractions
            + c.shrinks;
        assert_eq!(taken as u64, run.0.iterations, "{c:?}");
        // The starting simplex (n + 1 points) and each shrink (n points)
        // are one round each; otherwise one point per round at one thread.
        let n = space.dimension();
        let batched = run.0.evaluations - n - c.shrinks * (n - 1);
        if threads == 1 {
            assert_eq!(c.unused, 0);
            assert_eq!(c.rounds, batched, "{c:?}");
        } else {
            assert!(c.rounds < batched, "{threads} threads: {c:?}");
        }
        counts.push(c);
    }
    let plain = |c: &StepCounts| StepCounts {
        unused: 0,
        rounds: 0,
        ..*c
    };
    assert!(counts.iter().all(|c| plain(c) == plain(&counts[0])));
    eprintln!("{counts:?}");
    counts[0]
}

fn settings(max_iters: u64, tolerance: f64) -> NelderMeadSettings {
    NelderMeadSettings {
        max_iters,
        tolerance,
        initial_step: None,
        restarts: 0,
    }
}

#[test]
fn speculative_simplex_is_argmins_on_the_passive_study() {
    let s = study("passive-170.json");
    let c = check(&s.objective, &s.space, &settings(200, 0.01));
    assert!(c.inside_contractions > 0 && c.reflections > 0, "{c:?}");
}

#[test]
fn speculative_simplex_is_argmins_on_the_active_study() {
    let s = study("active-170.json");
    check(&s.objective, &s.space, &settings(100, 0.01));
}

#[test]
fn speculative_simplex_is_argmins_on_the_statistical_study() {
    let s = study("statistical-min-ideal.json");
    check(&s.objective, &s.space, &settings(40, 0.01));
}

#[test]
fn speculative_simplex_takes_every_kind_of_step_as_argmin() {
    let space = |n: usize| {
        DesignSpace::new(
            "variables",
            (0..n).map(|i| (format!("x{i}"), -2.0, 2.0, Some(-1.2 + 0.1 * i as f64))),
        )
        .unwrap()
    };
    // Rosenbrock (reflections, expansions, contractions), a rugged
    // function with plateaus (equal costs: the tie-breaks, and shrinks), and
    // a function failing on part of the box (FAILED_COST points).
    let rosenbrock = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
    let rugged =
        |x: &[f64]| ((7.0 * x[0]).sin() * (5.0 * x[1]).cos()).round() + 0.01 * (x[0] + x[1]);
    let holed = |x: &[f64]| {
        if x[0] + x[2] > 0.5 {
            f64::NAN
        } else {
            x.iter().map(|v| (v - 0.3).powi(2)).sum::<f64>()
        }
    };
    let mut total = StepCounts::default();
    let runs: [(&dyn Objective, usize, u64, f64); 3] = [
        (&FnObjective(rosenbrock), 2, 400, 1e-12),
        (&FnObjective(rugged), 2, 300, 1e-9),
        (&FnObjective(holed), 3, 300, 1e-12),
    ];
    for (f, n, iters, tol) in runs {
        let c = check(f, &space(n), &settings(iters, tol));
        total.reflections += c.reflections;
        total.expansions += c.expansions;
        total.outside_contractions += c.outside_contractions;
        total.inside_contractions += c.inside_contractions;
        total.shrinks += c.shrinks;
    }
    assert!(
        total.reflections > 0
            && total.expansions > 0
            && total.outside_contractions > 0
            && total.inside_contractions > 0
            && total.shrinks > 0,
        "{total:?}"
    );
}

/// The report as JSON without its two timings (the only numbers that may
/// change from run to run).
fn untimed(report: &pancat_optimize::StudyReport) -> String {
    let mut v = serde_json::to_value(report).unwrap();
    let search = v["search"].as_object_mut().unwrap();
    assert!(search.remove("elapsed_s").is_some());
    assert!(search.remove("simulations_per_second").is_some());
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn the_whole_passive_study_is_the_same_at_any_thread_count() {
    // The file as committed (5⁴ grid, then the simplex with two restarts):
    // the same history and report, byte for byte, at 1, 2 and 4 threads.
    let s = study("passive-170.json");
    let runs: Vec<_> = [1, 2, 4]
        .into_iter()
        .map(|t| s.run_with_threads(&NoProgress, Some(t)).unwrap())
        .collect();
    assert!(
        runs[0].report.search.simulations > 625,
        "the grid and the simplex"
    );
    for r in &runs[1..] {
        assert_eq!(r.history_csv(), runs[0].history_csv());
        assert_eq!(untimed(&r.report), untimed(&runs[0].report));
        assert_eq!(r.best_system, runs[0].best_system);
    }
}
