//! The pantograph as a linear system: state-space model, poles and
//! frequency response (thesis Section 2.3, `pancat freq`).
//!
//! [`LinearModel`] is the single source of the pantograph's *linear*
//! dynamics in pancat: the frequency-response tool and the LQR design both
//! start from it. It linearises the equations of [`crate::pantograph`]
//! about the static equilibrium:
//!
//! * the uplift force F_0 is a constant and drops out of the perturbation
//!   equations;
//! * the stops and the one-way dampers are non-linear and are **left out**
//!   (a linear model sees only the two-way dampers B_h, B_f);
//! * the shoe spring K_s is taken as always in contact (no loss of contact).
//!
//! Units: SI throughout (m, N, kg, s); frequencies in Hz where the name says so.

mod freq;
mod model;
mod poles;
mod stiffness;

pub use freq::{transfer_matrix, Frequencies, FrequencyResponse, FrequencyRow, Gain};
pub use model::{effective_stiffness, LinearModel};
pub use poles::{eigenvalues, Pole, SCHUR_MAX_ITERATIONS};
pub use stiffness::{
    average_catenary_stiffness, middle_span, SpanStiffness, DEFAULT_STIFFNESS_POINTS,
};
