//! The methods: a parallel grid search ([`grid`]), argmin's Nelder–Mead on
//! the sine-transformed box ([`nelder_mead`]), and the grid-then-simplex
//! combination; their settings as they appear in an optimisation file.
//!
//! ```json
//! "method": { "grid": { "points": 5 } }
//! "method": { "nelder_mead": { "max_iters": 200, "tolerance": 0.01 } }
//! "method": { "grid_then_nelder_mead": { "grid": { "points": [6, 6, 4, 4] },
//!                                        "nelder_mead": { "max_iters": 150 } } }
//! ```

use serde::{Deserialize, Serialize};

use crate::bounds::DesignSpace;
use crate::error::{invalid, OptimizeError};

pub mod grid;
pub mod nelder_mead;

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
        }
    }
}
