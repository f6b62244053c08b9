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
    #[error("{0}")]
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

/// `value` must be finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be > 0, got {value}")))
    }
}

/// `value` must be finite and not negative.
pub fn non_negative(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be >= 0, got {value}")))
    }
}

/// `value` must be finite.
pub fn finite(field: &str, value: f64) -> Result<(), SimError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite, got {value}")))
    }
}
