//! The one error type of the simulation crate.
//!
//! Only bad input and failures of the numerical building blocks are errors.
//! What happens *during* a run (loss of contact, a state that becomes
//! non-finite) is an outcome, reported in [`crate::RunReport`].

/// Everything that can go wrong while reading a description or building a model.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A field of a user description breaks a rule. `field` is its path,
    /// e.g. `pantographs[1].head_mass`.
    #[error("{field}: {rule}")]
    Invalid {
        /// Path of the offending field in the description.
        field: String,
        /// The rule broken, with the value found.
        rule: String,
    },
    /// The description is not valid JSON or does not match the format.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// The time step is past the RK4 stability limit.
    #[error(
        "time_step: {time_step:e} s is past the RK4 stability limit of {cause}; the largest step allowed is {max_step:.4e} s"
    )]
    TimeStep {
        /// The step asked for, s.
        time_step: f64,
        /// The largest stable step, s.
        max_step: f64,
        /// What limits it (the fastest mode, or a pantograph's contact spring).
        cause: String,
    },
    /// A run would need more memory than allowed.
    #[error("resource limit: {0}")]
    Resource(String),
    /// A numerical building block (eigen-solver, factorisation) failed.
    #[error("numerical failure: {0}")]
    Numerical(String),
}

/// Shorthand for a `SimError::Invalid`.
pub fn invalid(field: impl Into<String>, rule: impl Into<String>) -> SimError {
    SimError::Invalid {
        field: field.into(),
        rule: rule.into(),
    }
}

/// The largest magnitude accepted for any physical input (well inside the
/// range where the model's arithmetic stays exact enough).
pub const MAX_MAGNITUDE: f64 = 1e12;

/// A number as messages print it: plain, or in e-notation when very large or small.
pub fn fmt_value(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `value` must be at most `hi`.
pub fn at_most(field: &str, value: f64, hi: f64, unit: &str) -> Result<(), SimError> {
    if value <= hi {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!(
                "must be at most {} {unit}, got {}",
                fmt_value(hi),
                fmt_value(value)
            ),
        ))
    }
}

fn bounded(field: &str, value: f64) -> Result<(), SimError> {
    if value.abs() <= MAX_MAGNITUDE {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!(
                "must be at most {MAX_MAGNITUDE:e} in magnitude, got {}",
                fmt_value(value)
            ),
        ))
    }
}

/// `value` must be finite and strictly positive (and at most [`MAX_MAGNITUDE`]).
pub fn positive(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        bounded(field, value)
    } else {
        Err(invalid(
            field,
            format!("must be > 0, got {}", fmt_value(value)),
        ))
    }
}

/// `value` must be finite and not negative (and at most [`MAX_MAGNITUDE`]).
pub fn non_negative(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        bounded(field, value)
    } else {
        Err(invalid(
            field,
            format!("must be >= 0, got {}", fmt_value(value)),
        ))
    }
}

/// `value` must be finite (and at most [`MAX_MAGNITUDE`] in magnitude).
pub fn finite(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() {
        bounded(field, value)
    } else {
        Err(invalid(field, format!("must be finite, got {value}")))
    }
}
