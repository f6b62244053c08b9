//! A progress sink that asks to stop ends a search with
//! `OptimizeError::Cancelled`, after few more evaluations.

use crate::common;

use common::in_pool;
use std::sync::atomic::{AtomicUsize, Ordering};

use pancat_optimize::progress::Progress;
use pancat_optimize::{minimize, DesignSpace, FnObjective, Method, OptimizeError};

/// Asks to stop once `after` evaluations were reported.
struct CancelAfter {
    seen: AtomicUsize,
    after: usize,
}

impl Progress for CancelAfter {
    fn evaluated(&self, _best: f64) {
        self.seen.fetch_add(1, Ordering::Relaxed);
    }
    fn cancelled(&self) -> bool {
        self.seen.load(Ordering::Relaxed) >= self.after
    }
}

fn space() -> DesignSpace {
    DesignSpace::new(
        "variables",
        [
            ("a".to_string(), -2.0, 2.0, Some(1.5)),
            ("b".to_string(), -2.0, 2.0, Some(-1.0)),
        ],
    )
    .unwrap()
}

fn run(method: &str) -> (Result<usize, OptimizeError>, usize) {
    let calls = AtomicUsize::new(0);
    let objective = FnObjective(|x: &[f64]| {
        calls.fetch_add(1, Ordering::Relaxed);
        (x[0] - 0.3).powi(2) + (x[1] + 0.2).powi(2)
    });
    let method: Method = serde_json::from_str(method).unwrap();
    let progress = CancelAfter {
        seen: AtomicUsize::new(0),
        after: 10,
    };
    let out = minimize(&objective, &space(), &method, &progress).map(|o| o.evaluations);
    (out, calls.load(Ordering::Relaxed))
}

#[test]
fn a_cancelled_grid_stops() {
    let (out, calls) = run(r#"{"grid": {"points": 60}}"#);
    assert!(
        matches!(out, Err(OptimizeError::Cancelled { .. })),
        "{out:?}"
    );
    // 3600 points; each worker thread finishes at most the point it started.
    assert!(calls < 10 + 64, "{calls} evaluations");
}

const SIMPLEX: &str = r#"{"nelder_mead": {"max_iters": 10000, "tolerance": 1e-30, "restarts": 5}}"#;

#[test]
fn a_cancelled_simplex_stops() {
    // One thread: the simplex evaluates one point at a time, so exactly
    // the 10 points before the stop are evaluated.
    let (out, calls) = in_pool(1, || run(SIMPLEX));
    assert!(
        matches!(out, Err(OptimizeError::Cancelled { .. })),
        "{out:?}"
    );
    assert_eq!(calls, 10);
}

#[test]
fn a_cancelled_speculative_simplex_stops() {
    // Four threads: each round also evaluates up to 3 speculative points
    // the search may not use, but nothing is evaluated after the stop.
    let (out, calls) = in_pool(4, || run(SIMPLEX));
    assert!(
        matches!(out, Err(OptimizeError::Cancelled { .. })),
        "{out:?}"
    );
    assert!((10..=10 + 3 * 10).contains(&calls), "{calls} evaluations");
}

#[test]
fn an_uncancelled_search_is_unchanged() {
    let calls = AtomicUsize::new(0);
    let objective = FnObjective(|x: &[f64]| {
        calls.fetch_add(1, Ordering::Relaxed);
        x[0] * x[0] + x[1] * x[1]
    });
    let method: Method = serde_json::from_str(r#"{"grid": {"points": 5}}"#).unwrap();
    let out = minimize(
        &objective,
        &space(),
        &method,
        &pancat_optimize::progress::NoProgress,
    )
    .unwrap();
    assert_eq!(out.evaluations, 25);
    assert_eq!(out.best.evaluation.cost, 0.0);
}
