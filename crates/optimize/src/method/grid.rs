//! Full-factorial grid search, evaluated in parallel with rayon.
//!
//! Point `i` of the grid is decoded from `i` in row-major order (the last
//! variable varies fastest). The points are evaluated on rayon's pool in
//! any order, collected by index, and handed to the [`Tracker`] in index
//! order, so the history and the best point do not depend on the number of
//! threads or on which evaluation finished first.

use std::sync::Mutex;

use rayon::prelude::*;

use crate::bounds::DesignSpace;
use crate::problem::{Evaluation, Objective};
use crate::progress::Progress;
use crate::state::{Stage, Tracker};

/// The coordinates of grid point `index` for `axes` points per axis.
pub fn grid_point(space: &DesignSpace, axes: &[usize], mut index: usize) -> Vec<f64> {
    let mut x = vec![0.0; axes.len()];
    for (k, v) in space.variables.iter().enumerate().rev() {
        let n = axes[k];
        let j = index % n;
        index /= n;
        x[k] = if n == 1 {
            v.initial
        } else if j + 1 == n {
            v.upper
        } else {
            v.lower + (v.upper - v.lower) * j as f64 / (n - 1) as f64
        };
    }
    x
}

/// What the grid reports.
#[derive(Debug, Clone, PartialEq)]
pub struct GridOutcome {
    /// Points evaluated.
    pub points: usize,
    /// The best point (lowest cost, earliest index among equals).
    pub best_x: Vec<f64>,
    /// Its cost.
    pub best_cost: f64,
}

/// Evaluates every grid point (`axes` checked by
/// [`crate::method::GridSettings::axes`]) and records them in index order.
pub fn run(
    objective: &dyn Objective,
    space: &DesignSpace,
    axes: &[usize],
    tracker: &Tracker<'_>,
) -> GridOutcome {
    let total: usize = axes.iter().product();
    tracker.progress().stage("grid", Some(total as u64));
    let evaluations = evaluate(objective, space, axes, 0..total, tracker.progress());
    record(space, axes, evaluations, tracker)
}

/// Evaluates the grid points `range` (of `axes` points per axis) in
/// parallel and returns their evaluations in index order (one shard of a
/// grid: [`crate::shard`]).
pub fn evaluate(
    objective: &dyn Objective,
    space: &DesignSpace,
    axes: &[usize],
    range: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<Evaluation> {
    // The best cost seen so far, for the progress display only.
    let shown = Mutex::new(f64::INFINITY);
    // Points a few at a time, which the objective may evaluate at once
    // ([`Objective::evaluate_many`]: a batch of runs on one core).
    use crate::simulation::AT_ONCE;
    let starts: Vec<usize> = range.clone().step_by(AT_ONCE).collect();
    let chunks: Vec<Vec<Evaluation>> = starts
        .into_par_iter()
        .map(|start| {
            let points: Vec<Vec<f64>> = (start..(start + AT_ONCE).min(range.end))
                .map(|i| grid_point(space, axes, i))
                .collect();
            if progress.cancelled() {
                return points
                    .iter()
                    .map(|_| Evaluation::failed("cancelled", 0))
                    .collect();
            }
            let evaluations = objective.evaluate_many(&points);
            for e in &evaluations {
                let best = {
                    let mut b = shown.lock().unwrap_or_else(|p| p.into_inner());
                    *b = b.min(e.cost);
                    *b
                };
                progress.evaluated(best);
            }
            evaluations
        })
        .collect();
    chunks.into_iter().flatten().collect()
}

/// Records the evaluations of every grid point, in index order (point `i`
/// is `evaluations[i]`), and returns the grid's outcome.
pub fn record(
    space: &DesignSpace,
    axes: &[usize],
    evaluations: Vec<Evaluation>,
    tracker: &Tracker<'_>,
) -> GridOutcome {
    let total = evaluations.len();
    let mut best: Option<(Vec<f64>, f64)> = None;
    for (i, e) in evaluations.into_iter().enumerate() {
        let x = grid_point(space, axes, i);
        let cost = e.cost;
        let better = match &best {
            None => true,
            Some((_, c)) => cost < *c,
        };
        if better {
            best = Some((x.clone(), cost));
        }
        tracker.record_silent(Stage::Grid, x, e);
    }
    let (best_x, best_cost) = best.unwrap_or_else(|| (space.initial(), f64::INFINITY));
    GridOutcome {
        points: total,
        best_x,
        best_cost,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_cover_the_box_in_row_major_order() {
        let s = DesignSpace::new(
            "variables",
            [
                ("a".into(), 0.0, 1.0, None),
                ("b".into(), -1.0, 1.0, Some(0.25)),
            ],
        )
        .unwrap();
        let axes = [3, 2];
        let pts: Vec<_> = (0..6).map(|i| grid_point(&s, &axes, i)).collect();
        assert_eq!(pts[0], vec![0.0, -1.0]);
        assert_eq!(pts[1], vec![0.0, 1.0]);
        assert_eq!(pts[2], vec![0.5, -1.0]);
        assert_eq!(pts[5], vec![1.0, 1.0]);
        assert_eq!(grid_point(&s, &[1, 1], 0), vec![0.5, 0.25]);
    }
}
