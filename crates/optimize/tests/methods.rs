//! The methods on known functions: Rosenbrock, a quadratic whose minimum
//! sits on a bound, failed points, iteration limits, determinism.

use pancat_optimize::method::{GridPoints, GridThenNelderMeadSettings};
use pancat_optimize::progress::NoProgress;
use pancat_optimize::{
    minimize, DesignSpace, FnObjective, GridSettings, Method, NelderMeadSettings,
};

fn space(vars: &[(&str, f64, f64, Option<f64>)]) -> DesignSpace {
    DesignSpace::new(
        "variables",
        vars.iter()
            .map(|&(n, lo, hi, x0)| (n.to_string(), lo, hi, x0)),
    )
    .unwrap()
}

fn nm(max_iters: u64, tolerance: f64) -> Method {
    Method::NelderMead(NelderMeadSettings {
        max_iters,
        tolerance,
        initial_step: None,
        restarts: 0,
    })
}

fn rosenbrock(x: &[f64]) -> f64 {
    (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
}

#[test]
fn nelder_mead_finds_the_rosenbrock_minimum() {
    let s = space(&[("x", -2.0, 2.0, Some(-1.2)), ("y", -1.0, 3.0, Some(1.0))]);
    let out = minimize(&FnObjective(rosenbrock), &s, &nm(5000, 1e-14), &NoProgress).unwrap();
    let x = &out.best.x;
    assert!(
        (x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 2e-3,
        "{x:?}"
    );
    assert!(out.best.evaluation.cost < 1e-6);
    assert_eq!(out.termination, "Solver converged");
    assert_eq!(out.evaluations, out.history.len());
    // The history holds bounded points only.
    assert!(out
        .history
        .iter()
        .all(|r| (-2.0..=2.0).contains(&r.x[0]) && (-1.0..=3.0).contains(&r.x[1])));
}

#[test]
fn nelder_mead_finds_a_minimum_on_a_bound() {
    // Unconstrained minimum at (3, -1); the box cuts x at 2.
    let f = |x: &[f64]| (x[0] - 3.0).powi(2) + (x[1] + 1.0).powi(2);
    let s = space(&[("x", 0.0, 2.0, None), ("y", -5.0, 5.0, Some(4.0))]);
    let out = minimize(&FnObjective(f), &s, &nm(2000, 1e-14), &NoProgress).unwrap();
    let x = &out.best.x;
    assert!((x[0] - 2.0).abs() < 1e-5, "{x:?}");
    assert!((x[1] + 1.0).abs() < 1e-4, "{x:?}");
    assert!((out.best.evaluation.cost - 1.0).abs() < 1e-8);
    assert!(x[0] <= 2.0);
}

#[test]
fn grid_then_nelder_mead_on_a_bounded_quadratic() {
    let f = |x: &[f64]| (x[0] - 0.3).powi(2) + 2.0 * (x[1] - 0.9).powi(2) + (x[2] + 2.0).powi(2);
    let s = space(&[
        ("a", 0.0, 1.0, None),
        ("b", 0.0, 1.0, None),
        ("c", -1.0, 1.0, None),
    ]);
    let m = Method::GridThenNelderMead(GridThenNelderMeadSettings {
        grid: GridSettings {
            points: GridPoints::PerVariable(vec![5, 5, 3]),
        },
        nelder_mead: NelderMeadSettings {
            max_iters: 1000,
            tolerance: 1e-14,
            initial_step: None,
            restarts: 0,
        },
    });
    let out = minimize(&FnObjective(f), &s, &m, &NoProgress).unwrap();
    assert_eq!(out.stages.len(), 2);
    assert_eq!(out.stages[0].evaluations, 75);
    assert_eq!(out.history[0].x, vec![0.0, 0.0, -1.0]);
    let x = &out.best.x;
    assert!(
        (x[0] - 0.3).abs() < 1e-4 && (x[1] - 0.9).abs() < 1e-4 && (x[2] + 1.0).abs() < 1e-5,
        "{x:?}"
    );
}

#[test]
fn grid_alone_returns_the_best_grid_point() {
    let f = |x: &[f64]| (x[0] - 0.26).abs() + (x[1] - 0.74).abs();
    let s = space(&[("a", 0.0, 1.0, None), ("b", 0.0, 1.0, None)]);
    let m = Method::Grid(GridSettings {
        points: GridPoints::Uniform(5),
    });
    let out = minimize(&FnObjective(f), &s, &m, &NoProgress).unwrap();
    assert_eq!(out.evaluations, 25);
    assert_eq!(out.best.x, vec![0.25, 0.75]);
    assert_eq!(out.termination, "Grid complete (25 points)");
}

#[test]
fn failed_points_are_recorded_not_fatal() {
    // NaN (a "rejected" point) on the left half of the box.
    let f = |x: &[f64]| {
        if x[0] < 0.0 {
            f64::NAN
        } else {
            (x[0] - 0.5).powi(2)
        }
    };
    let s = space(&[("x", -1.0, 1.0, Some(-0.9))]);
    let m = Method::GridThenNelderMead(GridThenNelderMeadSettings::default());
    let out = minimize(&FnObjective(f), &s, &m, &NoProgress).unwrap();
    assert!(out.failed_evaluations >= 2);
    let failed = out
        .history
        .iter()
        .filter(|r| r.evaluation.is_failed())
        .count();
    assert_eq!(failed, out.failed_evaluations);
    assert!(out.history.iter().any(|r| r.evaluation.failure.is_some()));
    assert!((out.best.x[0] - 0.5).abs() < 1e-3);
    // Even a start where everything fails ends with a report, not a panic.
    let all_bad = |_: &[f64]| f64::INFINITY;
    let out = minimize(&FnObjective(all_bad), &s, &nm(20, 1e-6), &NoProgress).unwrap();
    assert!(out.best.evaluation.is_failed());
    assert_eq!(out.failed_evaluations, out.evaluations);
}

#[test]
fn an_iteration_limit_is_a_status() {
    let s = space(&[("x", -2.0, 2.0, Some(-1.2)), ("y", -1.0, 3.0, Some(1.0))]);
    let out = minimize(&FnObjective(rosenbrock), &s, &nm(5, 1e-14), &NoProgress).unwrap();
    assert_eq!(out.termination, "Maximum number of iterations reached");
    assert_eq!(out.stages[0].iterations, 5);
}

#[test]
fn bad_method_settings_name_the_field() {
    let s = space(&[("x", 0.0, 1.0, None)]);
    let f = FnObjective(|x: &[f64]| x[0]);
    let err = minimize(&f, &s, &nm(10, -1.0), &NoProgress).unwrap_err();
    assert!(
        err.to_string().starts_with("method.nelder_mead.tolerance"),
        "{err}"
    );
    let m = Method::Grid(GridSettings {
        points: GridPoints::PerVariable(vec![3, 3]),
    });
    let err = minimize(&f, &s, &m, &NoProgress).unwrap_err();
    assert!(err.to_string().starts_with("method.grid.points"), "{err}");
    let m = Method::Grid(GridSettings {
        points: GridPoints::Uniform(2_000_000),
    });
    assert!(minimize(&f, &s, &m, &NoProgress).is_err());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    // A rugged function, so that ties and order would show.
    let f = |x: &[f64]| ((7.0 * x[0]).sin() * (5.0 * x[1]).cos()).round() + 0.01 * (x[0] + x[1]);
    let s = space(&[("a", 0.0, 3.0, None), ("b", 0.0, 3.0, None)]);
    let m = Method::GridThenNelderMead(GridThenNelderMeadSettings {
        grid: GridSettings {
            points: GridPoints::Uniform(13),
        },
        nelder_mead: NelderMeadSettings::default(),
    });
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| minimize(&FnObjective(f), &s, &m, &NoProgress).unwrap())
    };
    let (one, four) = (run(1), run(4));
    assert_eq!(one.best, four.best);
    assert_eq!(one.history, four.history);
}

#[test]
fn restarts_add_stages_and_never_lose_the_best() {
    let s = space(&[("x", -2.0, 2.0, Some(-1.2)), ("y", -1.0, 3.0, Some(1.0))]);
    let plain = minimize(&FnObjective(rosenbrock), &s, &nm(30, 1e-14), &NoProgress).unwrap();
    let m = Method::NelderMead(NelderMeadSettings {
        max_iters: 30,
        tolerance: 1e-14,
        initial_step: None,
        restarts: 3,
    });
    let restarted = minimize(&FnObjective(rosenbrock), &s, &m, &NoProgress).unwrap();
    assert!(restarted.stages.len() > 1 && restarted.stages.len() <= 4);
    assert!(restarted.best.evaluation.cost <= plain.best.evaluation.cost);
}
