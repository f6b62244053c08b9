//! The methods: a parallel grid search ([`grid`]), argmin's Nelder–Mead on
//! the sine-transformed box ([`nelder_mead`], run speculatively in parallel
//! with argmin's iterates: [`speculative`]), and the grid-then-simplex
//! combination; their settings as they appear in an optimisation file.
//!
//! ```json
//! "method": { "grid": { "points": 5 } }
//! "method": { "nelder_mead": { "max_iters": 200, "tolerance": 0.01 } }
//! "method": { "grid_then_nelder_mead": { "grid": { "points": [6, 6, 4, 4] },
//!                                        "nelder_mead": { "max_iters": 150 } } }
//! "method": { "multi_start": { "starts": 16, "nelder_mead": { "max_iters": 100 } } }
//! ```

use serde::{Deserialize, Serialize};

use crate::bounds::DesignSpace;
use crate::error::{invalid, OptimizeError};

pub mod grid;
pub mod nelder_mead;
pub mod speculative;

/// Grid points per variable: one number for all, or one per variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GridPoints {
    /// The same number on every axis.
    Uniform(usize),
    /// One number per variable, in the order of `variables`.
    PerVariable(Vec<usize>),
}

/// A full-factorial grid over the box, evaluated in parallel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSettings {
    /// Points per axis, each ≥ 1, spread evenly from lower to upper bound
    /// inclusive (a single point sits at the variable's initial value).
    /// Default 5.
    #[serde(default = "default_points")]
    pub points: GridPoints,
}

fn default_points() -> GridPoints {
    GridPoints::Uniform(5)
}

impl Default for GridSettings {
    fn default() -> Self {
        GridSettings {
            points: default_points(),
        }
    }
}

/// Largest number of grid points a study may ask for.
pub const MAX_GRID_POINTS: usize = 1_000_000;

impl GridSettings {
    /// Points on each axis, checked against the design space; `field`
    /// names the settings in errors (e.g. `method.grid`).
    pub fn axes(&self, space: &DesignSpace, field: &str) -> Result<Vec<usize>, OptimizeError> {
        let n = space.dimension();
        let axes = match &self.points {
            GridPoints::Uniform(p) => vec![*p; n],
            GridPoints::PerVariable(v) => {
                if v.len() != n {
                    return Err(invalid(
                        format!("{field}.points"),
                        format!("must list one count per variable ({n}), got {}", v.len()),
                    ));
                }
                v.clone()
            }
        };
        if let Some(i) = axes.iter().position(|&p| p == 0) {
            return Err(invalid(
                format!("{field}.points"),
                format!("must be >= 1 on every axis, got 0 on axis {i}"),
            ));
        }
        let total = axes.iter().try_fold(1usize, |acc, &p| acc.checked_mul(p));
        match total {
            Some(t) if t <= MAX_GRID_POINTS => Ok(axes),
            _ => Err(invalid(
                format!("{field}.points"),
                format!(
                    "the grid would have more than {MAX_GRID_POINTS} points; use fewer per axis"
                ),
            )),
        }
    }
}

/// Nelder–Mead settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NelderMeadSettings {
    /// Iteration limit (reaching it is a status, not an error). Default 200.
    #[serde(default = "default_max_iters")]
    pub max_iters: u64,
    /// Stop when the standard deviation of the simplex's costs falls below
    /// this, in the cost's units (N for contact-force metrics). Default 0.01.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Size of the starting simplex: each vertex moves one variable by this
    /// fraction of its range (towards the interior). Default 0.25 alone; one
    /// grid spacing after a grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_step: Option<f64>,
    /// Restarts: after a run stops, start again from its best point with a
    /// fresh starting simplex, at most this many times, while a restart
    /// improves the cost by more than `tolerance` (a simplex that has
    /// collapsed onto a ridge or a bound often gets further). Default 0.
    #[serde(default)]
    pub restarts: u32,
}

fn default_max_iters() -> u64 {
    200
}
fn default_tolerance() -> f64 {
    0.01
}

impl Default for NelderMeadSettings {
    fn default() -> Self {
        NelderMeadSettings {
            max_iters: default_max_iters(),
            tolerance: default_tolerance(),
            initial_step: None,
            restarts: 0,
        }
    }
}

impl NelderMeadSettings {
    /// Checks the settings; `field` names them in errors.
    pub fn check(&self, field: &str) -> Result<(), OptimizeError> {
        if self.max_iters == 0 {
            return Err(invalid(format!("{field}.max_iters"), "must be >= 1, got 0"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(invalid(
                format!("{field}.tolerance"),
                format!("must be > 0, got {}", self.tolerance),
            ));
        }
        if let Some(s) = self.initial_step {
            if !(s.is_finite() && s > 0.0 && s <= 1.0) {
                return Err(invalid(
                    format!("{field}.initial_step"),
                    format!("must be in (0, 1], got {s}"),
                ));
            }
        }
        Ok(())
    }
}

/// A grid, then Nelder–Mead from the grid's best point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GridThenNelderMeadSettings {
    /// The grid. Default: 5 points per axis.
    #[serde(default)]
    pub grid: GridSettings,
    /// The simplex search. Default: [`NelderMeadSettings::default`], with a
    /// starting simplex one grid spacing wide.
    #[serde(default)]
    pub nelder_mead: NelderMeadSettings,
}

/// Nelder–Mead from several starts, each run on its own (with its own
/// restarts); the best over all starts wins. Start 0 is the variables'
/// initial point, start `j ≥ 1` the `j`-th point of the Halton sequence
/// (bases 2, 3, 5, … one per variable) mapped onto the box: deterministic,
/// and spread over the box without a seed. The history lists the starts'
/// evaluations start by start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiStartSettings {
    /// Number of starts, 1 to [`MAX_STARTS`].
    pub starts: usize,
    /// Each start's simplex search. Default: [`NelderMeadSettings::default`].
    #[serde(default)]
    pub nelder_mead: NelderMeadSettings,
}

/// Most starts of a multi-start search.
pub const MAX_STARTS: usize = 10_000;

impl MultiStartSettings {
    /// Checks the settings; `field` names them in errors.
    pub fn check(&self, field: &str) -> Result<(), OptimizeError> {
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return Err(invalid(
                format!("{field}.starts"),
                format!("must be between 1 and {MAX_STARTS}, got {}", self.starts),
            ));
        }
        self.nelder_mead.check(&format!("{field}.nelder_mead"))
    }
}

/// The radical inverse of `j` in base `b` (the Halton sequence's coordinate).
fn radical_inverse(mut j: usize, b: usize) -> f64 {
    let (mut x, mut f) = (0.0, 1.0 / b as f64);
    while j > 0 {
        x += (j % b) as f64 * f;
        j /= b;
        f /= b as f64;
    }
    x
}

/// The first `n` primes.
fn primes(n: usize) -> Vec<usize> {
    let mut p: Vec<usize> = Vec::with_capacity(n);
    let mut k = 2;
    while p.len() < n {
        if p.iter().all(|q| k % q != 0) {
            p.push(k);
        }
        k += 1;
    }
    p
}

/// The starting points of a multi-start search ([`MultiStartSettings`]).
pub fn start_points(space: &DesignSpace, starts: usize) -> Vec<Vec<f64>> {
    let bases = primes(space.dimension());
    (0..starts)
        .map(|j| {
            if j == 0 {
                return space.initial();
            }
            space
                .variables
                .iter()
                .zip(&bases)
                .map(|(v, &b)| v.lower + (v.upper - v.lower) * radical_inverse(j, b))
                .collect()
        })
        .collect()
}

/// The search method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Grid search only.
    Grid(GridSettings),
    /// Nelder–Mead from the variables' initial values.
    NelderMead(NelderMeadSettings),
    /// Grid, then Nelder–Mead from the best grid point.
    GridThenNelderMead(GridThenNelderMeadSettings),
    /// Nelder–Mead from several starts.
    MultiStart(MultiStartSettings),
}

impl Default for Method {
    fn default() -> Self {
        Method::NelderMead(NelderMeadSettings::default())
    }
}

impl Method {
    /// A one-line description for reports.
    pub fn describe(&self) -> String {
        fn nm(s: &NelderMeadSettings) -> String {
            let restarts = match s.restarts {
                0 => String::new(),
                r => format!(", up to {r} restarts"),
            };
            format!(
                "Nelder–Mead (max {} iterations, tolerance {}{restarts})",
                s.max_iters, s.tolerance
            )
        }
        fn grid(s: &GridSettings) -> String {
            match &s.points {
                GridPoints::Uniform(p) => format!("grid ({p} points per axis)"),
                GridPoints::PerVariable(v) => format!("grid ({v:?} points per axis)"),
            }
        }
        match self {
            Method::Grid(g) => grid(g),
            Method::NelderMead(n) => nm(n),
            Method::GridThenNelderMead(s) => {
                format!("{}, then {}", grid(&s.grid), nm(&s.nelder_mead))
            }
            Method::MultiStart(s) => format!(
                "{} from each of {} starts (the initial point and Halton points)",
                nm(&s.nelder_mead),
                s.starts
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_spread_over_the_box() {
        let s = DesignSpace::new(
            "variables",
            [
                ("a".into(), 0.0, 1.0, Some(0.3)),
                ("b".into(), 10.0, 20.0, None),
            ],
        )
        .unwrap();
        let p = start_points(&s, 4);
        assert_eq!(p[0], s.initial());
        assert_eq!(p[1], vec![0.5, 10.0 + 10.0 * (1.0 / 3.0)]);
        assert_eq!(p[2], vec![0.25, 10.0 + 10.0 * (2.0 / 3.0)]);
        assert_eq!(p[3], vec![0.75, 10.0 + 10.0 * (1.0 / 9.0)]);
        let bad = MultiStartSettings {
            starts: 0,
            nelder_mead: NelderMeadSettings::default(),
        };
        let e = bad.check("method.multi_start").unwrap_err().to_string();
        assert!(e.starts_with("method.multi_start.starts"), "{e}");
    }
}
