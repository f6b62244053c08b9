//! The design space: named variables with bounds, and the transformation
//! that lets an unconstrained method (Nelder–Mead) search a box.
//!
//! Nelder–Mead works on an unbounded vector `u`; each design variable is
//!
//! ```text
//! x = lo + (hi − lo) · (sin(u) + 1) / 2
//! ```
//!
//! so every `u` maps inside `[lo, hi]`, the bounds themselves are reached
//! (at `u = ±π/2`, with zero slope, so a minimum on a bound is a smooth
//! stationary point in `u`), and nothing is ever clipped inside the cost.
//! The inverse used to start the simplex is `u = asin(2 (x − lo)/(hi − lo) − 1)`.

use serde::Serialize;

use crate::error::{invalid, OptimizeError};

/// One design variable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    /// Its name: for a simulation study, the parameter path it sets
    /// (e.g. `pantographs[0].head_damping`).
    pub name: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound (> lower).
    pub upper: f64,
    /// Starting value, within the bounds.
    pub initial: f64,
}

/// The box the search runs in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSpace {
    /// The variables, in the order of the parameter vector.
    pub variables: Vec<Variable>,
}

impl DesignSpace {
    /// Checks and builds a design space; `field` prefixes error paths
    /// (e.g. `variables`). An absent initial value is the middle of the range.
    pub fn new(
        field: &str,
        vars: impl IntoIterator<Item = (String, f64, f64, Option<f64>)>,
    ) -> Result<Self, OptimizeError> {
        let mut variables = Vec::new();
        for (i, (name, lower, upper, initial)) in vars.into_iter().enumerate() {
            let f = |leaf: &str| format!("{field}[{i}].{leaf}");
            if !lower.is_finite() {
                return Err(invalid(f("lower"), format!("must be finite, got {lower}")));
            }
            if !upper.is_finite() {
                return Err(invalid(f("upper"), format!("must be finite, got {upper}")));
            }
            if lower >= upper {
                return Err(invalid(
                    f("lower"),
                    format!(
                        "must be < upper ({upper}), got {lower} (to hold a parameter constant, list it under `fixed`)"
                    ),
                ));
            }
            let initial = initial.unwrap_or(0.5 * (lower + upper));
            if !(initial.is_finite() && (lower..=upper).contains(&initial)) {
                return Err(invalid(
                    f("initial"),
                    format!("must lie in [{lower}, {upper}], got {initial}"),
                ));
            }
            variables.push(Variable {
                name,
                lower,
                upper,
                initial,
            });
        }
        if variables.is_empty() {
            return Err(invalid(field, "must list at least one variable"));
        }
        Ok(DesignSpace { variables })
    }

    /// Number of variables.
    pub fn dimension(&self) -> usize {
        self.variables.len()
    }

    /// The starting point.
    pub fn initial(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.initial).collect()
    }

    /// Maps an unbounded vector `u` into the box (see the module docs).
    pub fn to_bounded(&self, u: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(u)
            .map(|(v, &u)| v.lower + (v.upper - v.lower) * 0.5 * (u.sin() + 1.0))
            .collect()
    }

    /// The inverse of [`DesignSpace::to_bounded`] on `u ∈ [−π/2, π/2]`;
    /// values outside the box are first brought onto it.
    pub fn to_unbounded(&self, x: &[f64]) -> Vec<f64> {
        self.variables
            .iter()
            .zip(x)
            .map(|(v, &x)| {
                let s = 2.0 * (x - v.lower) / (v.upper - v.lower) - 1.0;
                s.clamp(-1.0, 1.0).asin()
            })
            .collect()
    }

    /// Width of each variable's range.
    pub fn widths(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.upper - v.lower).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_round_trip_and_bounds() {
        let s = DesignSpace::new(
            "variables",
            [
                ("a".into(), -2.0, 3.0, Some(-2.0)),
                ("b".into(), 10.0, 20.0, None),
            ],
        )
        .unwrap();
        assert_eq!(s.initial(), vec![-2.0, 15.0]);
        let u = s.to_unbounded(&[0.5, 19.0]);
        let x = s.to_bounded(&u);
        assert!((x[0] - 0.5).abs() < 1e-12 && (x[1] - 19.0).abs() < 1e-12);
        for k in -50..50 {
            let x = s.to_bounded(&[k as f64 * 0.37, k as f64 * -1.3]);
            assert!((-2.0..=3.0).contains(&x[0]) && (10.0..=20.0).contains(&x[1]));
        }
        let err = DesignSpace::new("variables", [("a".into(), 1.0, 1.0, None)]).unwrap_err();
        assert!(err
            .to_string()
            .starts_with("variables[0].lower: must be < upper"));
    }
}
