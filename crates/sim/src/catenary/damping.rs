//! The catenary's damping: one modal ratio for every mode (the thesis), or
//! Rayleigh damping C = α M + β K.
//!
//! With mass-normalised modes (ΓᵀMΓ = I, ΓᵀKΓ = Ω²) Rayleigh damping is
//! diagonal in the modes, exactly: mode i of natural frequency ω_i (rad/s)
//! has the modal damping coefficient 2ζ_iω_i = α + βω_i², i.e. the damping
//! ratio ζ_i = α/(2ω_i) + βω_i/2, which may exceed 1 (an overdamped mode:
//! its two real decay rates bound the RK4 step, see
//! [`crate::system::System::stability_limit`] and [`modal_step_limit`]).

use serde::Serialize;

use crate::error::{invalid, non_negative, SimError};
use crate::spec::{RayleighSpec, DEFAULT_DAMPING_RATIO};

/// A validated Rayleigh damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rayleigh {
    /// Mass-proportional coefficient α, 1/s.
    pub alpha: f64,
    /// Stiffness-proportional coefficient β, s.
    pub beta: f64,
}

impl Rayleigh {
    /// The damping ratio of a mode of natural frequency `omega` (rad/s).
    pub fn ratio(&self, omega: f64) -> f64 {
        self.alpha / (2.0 * omega) + 0.5 * self.beta * omega
    }
}

/// The modal ratio (0 with Rayleigh damping) and the Rayleigh damping of a
/// description; `f` makes a field's path.
pub(crate) fn from_spec(
    ratio: Option<f64>,
    rayleigh: Option<&RayleighSpec>,
    f: impl Fn(&str) -> String,
) -> Result<(f64, Option<Rayleigh>), SimError> {
    match (ratio, rayleigh) {
        (Some(_), Some(_)) => Err(invalid(
            f("rayleigh_damping"),
            "give either damping_ratio (modal) or rayleigh_damping, not both",
        )),
        (_, Some(r)) => {
            non_negative(&f("rayleigh_damping.alpha"), r.alpha)?;
            non_negative(&f("rayleigh_damping.beta"), r.beta)?;
            Ok((
                0.0,
                Some(Rayleigh {
                    alpha: r.alpha,
                    beta: r.beta,
                }),
            ))
        }
        (ratio, None) => {
            let ratio = ratio.unwrap_or(DEFAULT_DAMPING_RATIO);
            if !(ratio.is_finite() && (0.0..1.0).contains(&ratio)) {
                return Err(invalid(
                    f("damping_ratio"),
                    format!("must be in [0, 1), got {ratio}"),
                ));
            }
            Ok((ratio, None))
        }
    }
}

/// The largest stable RK4 step for a mode of natural frequency `omega`
/// (rad/s) and damping ratio `zeta`, also overdamped (ζ ≥ 1: two real
/// eigenvalues −ω(ζ ± √(ζ² − 1)), the faster one on RK4's real interval), s.
pub fn modal_step_limit(omega: f64, zeta: f64) -> f64 {
    if zeta < 1.0 {
        crate::system::rk4_step_limit(omega, zeta)
    } else {
        // The radius of RK4's region on the negative real axis (ζ = 1, ω = 1).
        crate::system::rk4_step_limit(1.0, 1.0) / fastest_rate(omega, zeta)
    }
}

/// The magnitude of the faster eigenvalue of a mode of natural frequency
/// `omega` (rad/s) and damping ratio `zeta`, as [`modal_step_limit`] takes
/// it: ω, or ω(ζ + √(ζ² − 1)) overdamped, 1/s.
pub(crate) fn fastest_rate(omega: f64, zeta: f64) -> f64 {
    if zeta < 1.0 {
        omega
    } else {
        omega * (zeta + (zeta * zeta - 1.0).sqrt())
    }
}

/// The damping ratio of every kept mode of a system's catenary.
pub fn modal_damping_ratios(modes: &crate::catenary::Modes) -> Vec<f64> {
    match modes.catenary.rayleigh {
        Some(r) => modes.omega.iter().map(|&w| r.ratio(w)).collect(),
        None => vec![modes.catenary.damping_ratio; modes.n_modes()],
    }
}
