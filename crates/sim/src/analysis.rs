//! Analyses built from many runs of one system: what a study or a program
//! asks of the model beyond a single run.
//!
//! * [`loss_of_contact_speed`] — the lowest speed at which a pantograph
//!   loses contact: a scan of speeds ([`SpeedScan`]) from `from_kmh` to
//!   `to_kmh` by `step_kmh`, then bisection between the last speed that
//!   keeps contact and the first that loses it, to `tolerance_kmh`
//!   ([`bracket_onset`], which takes any monotone yes/no test of a speed).
//!   Contact kept up to the end of the scan is an outcome
//!   ([`OnsetStatus::NoLossUpTo`]), as is a run that diverges
//!   ([`OnsetStatus::Diverged`]); only bad settings and systems that
//!   cannot be built are errors.
//!
//! A new analysis provides: its settings as a struct with a `validate`
//! that names the field and the rule broken, a result type whose status
//! says how it ended (an outcome, never an error), and one function from a
//! [`SystemSpec`] (with shared [`Modes`]) to that result. Speeds are in
//! km/h, as in [`SystemSpec::speed_kmh`]; times in s.

use std::sync::Arc;

use serde::Serialize;

use crate::error::{invalid, SimError};
use crate::{simulate, Modes, RunOptions, RunStatus, System, SystemSpec};

/// A scan of speeds and the bisection after it, km/h.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedScan {
    /// First speed scanned, km/h (≥ 0).
    pub from_kmh: f64,
    /// Last speed scanned, km/h (> `from_kmh`).
    pub to_kmh: f64,
    /// Step of the scan, km/h (> 0).
    pub step_kmh: f64,
    /// The bisection stops when the bracket is at most this wide, km/h (> 0).
    pub tolerance_kmh: f64,
}

impl SpeedScan {
    /// Checks the settings: every value finite, 0 ≤ from < to, step > 0,
    /// tolerance > 0. The error names the field (`from_kmh`, …).
    pub fn validate(&self) -> Result<(), SimError> {
        let fields = [
            ("from_kmh", self.from_kmh),
            ("to_kmh", self.to_kmh),
            ("step_kmh", self.step_kmh),
            ("tolerance_kmh", self.tolerance_kmh),
        ];
        for (field, v) in fields {
            if !v.is_finite() {
                return Err(invalid(field, format!("must be a finite number, got {v}")));
            }
        }
        if self.from_kmh < 0.0 {
            return Err(invalid(
                "from_kmh",
                format!("must be >= 0, got {}", self.from_kmh),
            ));
        }
        if self.to_kmh <= self.from_kmh {
            return Err(invalid(
                "to_kmh",
                format!(
                    "must be greater than from_kmh ({}), got {}",
                    self.from_kmh, self.to_kmh
                ),
            ));
        }
        if self.step_kmh <= 0.0 {
            return Err(invalid(
                "step_kmh",
                format!("must be > 0, got {}", self.step_kmh),
            ));
        }
        if self.tolerance_kmh <= 0.0 {
            return Err(invalid(
                "tolerance_kmh",
                format!("must be > 0, got {}", self.tolerance_kmh),
            ));
        }
        Ok(())
    }

    /// The speeds of the scan, km/h: `from + i·step` up to `to`, and `to`
    /// itself when the steps do not land on it.
    pub fn speeds(&self) -> impl Iterator<Item = f64> {
        let (from, to, step) = (self.from_kmh, self.to_kmh, self.step_kmh);
        let n = ((to - from) / step + 1e-9).floor() as usize;
        let last = from + n as f64 * step;
        let tail = (last < to - 1e-9).then_some(to);
        (0..=n).map(move |i| from + i as f64 * step).chain(tail)
    }
}

/// Where a monotone test of speed changes from "no" to "yes".
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bracket {
    /// The highest speed found to give "no", below `first_yes`, km/h;
    /// `None` when the first speed of the scan already gives "yes".
    pub last_no: Option<f64>,
    /// The lowest speed found to give "yes", km/h; `None` when no speed of
    /// the scan does.
    pub first_yes: Option<f64>,
    /// How many speeds were tested.
    pub evaluations: usize,
}

/// Scans the speeds of `scan` in order until `test` says yes, then bisects
/// between the last "no" and that "yes" until they are at most
/// `tolerance_kmh` apart (or adjacent floating-point numbers). `test` is
/// taken to be monotone (no, …, no, yes, … yes); an error of `test` stops
/// the search and is returned.
pub fn bracket_onset<E>(
    scan: &SpeedScan,
    mut test: impl FnMut(f64) -> Result<bool, E>,
) -> Result<Bracket, E> {
    let mut evaluations = 0usize;
    let mut run = |v: f64| {
        evaluations += 1;
        test(v)
    };
    let mut last_no: Option<f64> = None;
    let mut first_yes: Option<f64> = None;
    for v in scan.speeds() {
        if run(v)? {
            first_yes = Some(v);
            break;
        }
        last_no = Some(v);
    }
    if let (Some(mut lo), Some(mut hi)) = (last_no, first_yes) {
        while hi - lo > scan.tolerance_kmh {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break; // no number between them: as close as f64 allows
            }
            if run(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        last_no = Some(lo);
        first_yes = Some(hi);
    }
    Ok(Bracket {
        last_no,
        first_yes,
        evaluations,
    })
}

/// The settings of [`loss_of_contact_speed`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LossOfContactSearch {
    /// The speeds scanned and the bisection's tolerance.
    pub scan: SpeedScan,
    /// Which pantograph's contact is watched (index into the system's).
    pub pantograph: usize,
    /// Only separations longer than this count, s (≥ 0); 0: any
    /// separation counts (the run's `lost_contact`).
    pub min_separation_s: f64,
}

/// How a loss-of-contact search ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum OnsetStatus {
    /// Contact is lost at `onset_kmh`; `kept_kmh` is the highest speed
    /// below it found to keep contact (`None` when the scan's first speed
    /// already loses it).
    Found {
        /// The lowest speed found to lose contact, km/h.
        onset_kmh: f64,
        /// The highest speed below it found to keep contact, km/h.
        kept_kmh: Option<f64>,
    },
    /// Contact is kept at every speed of the scan, up to `to_kmh`.
    NoLossUpTo {
        /// The scan's last speed, km/h.
        to_kmh: f64,
        /// The highest speed run (the scan's last), km/h.
        kept_kmh: f64,
    },
    /// The run at `speed_kmh` diverged: its state became non-finite at
    /// `time` s (`quantity` first); the search stopped there.
    Diverged {
        /// The speed of the run, km/h.
        speed_kmh: f64,
        /// Time of the step that produced it, s.
        time: f64,
        /// The first non-finite quantity.
        quantity: String,
    },
}

/// The result of [`loss_of_contact_speed`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LossOfContact {
    /// How it ended.
    pub status: OnsetStatus,
    /// Runs made (scan and bisection).
    pub runs: usize,
}

/// Why a scan stopped early (internal).
enum Stop {
    Error(SimError),
    Diverged(f64, f64, String),
}

/// The lowest speed at which pantograph `search.pantograph` of `spec`
/// loses contact (see the module docs). Every run is `spec` at one speed,
/// with `modes` (those of `spec.catenary`) shared and default
/// [`RunOptions`]. Errors: bad settings (field named), a pantograph index
/// past the system's, a system that cannot be built at some speed.
pub fn loss_of_contact_speed(
    spec: &SystemSpec,
    modes: &Arc<Modes>,
    search: &LossOfContactSearch,
) -> Result<LossOfContact, SimError> {
    search.scan.validate()?;
    let p = search.pantograph;
    if p >= spec.pantographs.len() {
        return Err(invalid(
            "pantograph",
            format!(
                "no pantograph {p} (the system has {})",
                spec.pantographs.len()
            ),
        ));
    }
    let m = search.min_separation_s;
    if !(m.is_finite() && m >= 0.0) {
        return Err(invalid(
            "min_separation_s",
            format!("must be a finite number >= 0, got {m}"),
        ));
    }
    let mut runs = 0usize;
    let mut spec_at = spec.clone();
    let lost_at = |speed: f64| -> Result<bool, Stop> {
        spec_at.speed_kmh = speed;
        let sys = System::with_modes(&spec_at, modes.clone()).map_err(Stop::Error)?;
        let r = simulate(&sys, &RunOptions::default()).map_err(Stop::Error)?;
        runs += 1;
        if let RunStatus::NonFinite { time, quantity } = r.status {
            return Err(Stop::Diverged(speed, time, quantity));
        }
        let c = &r.pantographs[p];
        Ok(if m > 0.0 {
            c.separations.longest > m
        } else {
            c.lost_contact()
        })
    };
    let status = match bracket_onset(&search.scan, lost_at) {
        Ok(b) => match (b.first_yes, b.last_no) {
            (Some(onset_kmh), kept_kmh) => OnsetStatus::Found {
                onset_kmh,
                kept_kmh,
            },
            (None, kept) => OnsetStatus::NoLossUpTo {
                to_kmh: search.scan.to_kmh,
                kept_kmh: kept.unwrap_or(search.scan.to_kmh),
            },
        },
        Err(Stop::Error(e)) => return Err(e),
        Err(Stop::Diverged(speed_kmh, time, quantity)) => OnsetStatus::Diverged {
            speed_kmh,
            time,
            quantity,
        },
    };
    Ok(LossOfContact { status, runs })
}
