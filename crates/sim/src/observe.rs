//! Observers: code that watches a run sample by sample, as argmin's
//! observers watch an optimisation.
//!
//! The driver ([`crate::run`]) computes its own metrics, statistics and
//! history; anything else a user wants from a run — a new metric, a
//! recorder of some quantity — is one type implementing [`Observer`], handed
//! to [`simulate_observed`]. It sees, at every sample (every step's start and
//! the run's end), each pantograph under the catenary ([`ContactSample`])
//! and then the modal state. An observer must not assume more than that: it
//! is called in time order, pantographs in index order, and its result is
//! whatever it keeps (read it after the run).
//!
//! What a new observer must provide: [`Observer::contact`] (may do nothing);
//! [`Observer::modal`] is optional.

use crate::error::SimError;
use crate::run::{RunOptions, RunReport};
use crate::system::System;

/// One pantograph's contact at one sample.
#[derive(Debug, Clone, Copy)]
pub struct ContactSample<'a> {
    /// Time, s.
    pub t: f64,
    /// Which pantograph (index into the system's).
    pub pantograph: usize,
    /// Its position along the catenary, m.
    pub x: f64,
    /// Contact-wire displacement there (with a pre-sag, including the static
    /// shape), m.
    pub y_cat: f64,
    /// The wire's uplift from its static shape there, m.
    pub uplift: f64,
    /// Shoe compression force, N (negative: the shoe has left the wire; the
    /// contact force is `compression.max(0.0)`).
    pub compression: f64,
    /// Actuator force, N (0 for a passive pantograph).
    pub actuator: f64,
    /// The pantograph's states (`y_1, ẏ_1, …, y_n, ẏ_n, y_s[, f_act]`: m,
    /// m/s, N), see [`crate::pantograph`].
    pub states: &'a [f64],
}

/// Watches a run (see the module docs).
pub trait Observer {
    /// A pantograph under the catenary at a sample.
    fn contact(&mut self, sample: &ContactSample);

    /// The modal displacements `z` (mass-normalised, m·√kg; the kept modes)
    /// at time `t` (s), after the sample's contacts.
    fn modal(&mut self, t: f64, z: &[f64]) {
        let _ = (t, z);
    }
}

/// [`crate::simulate`] with `observers` watching the run. The report is the
/// same as without them.
pub fn simulate_observed(
    sys: &System,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunReport, SimError> {
    crate::run::simulate_with(sys, opts, observers)
}
