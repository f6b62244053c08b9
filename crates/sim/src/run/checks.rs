//! The driver's checks of a run's state: a contact past any representable
//! physics ([`diverged`]), and the whole state's finiteness and the flush
//! of decayed values after a step ([`after_step`]). Both the general loop
//! and the lean one ([`crate::integrator`]) stop through these, so a run
//! ends the same way, with the same status, whichever took its steps.

use super::{all_finite, flush_decayed, RunStatus, DIVERGENCE_LIMIT, FLUSH_EVERY};
use crate::system::System;

/// The status of a run whose sample at step `k` (time `t`, s) has a
/// contact force or wire displacement past any representable physics
/// ([`DIVERGENCE_LIMIT`]): the run has diverged, and stops before the
/// sample spoils the metrics (their sums of squares must stay finite).
/// `reached` becomes `k` where the state itself is non-finite (as if found
/// at the end of the step that made it).
#[inline(always)]
pub(super) fn diverged(
    sys: &System,
    y: &[f64],
    contacts: &[Option<(f64, f64)>],
    k: usize,
    t: f64,
    reached: &mut usize,
) -> Option<RunStatus> {
    let p = contacts
        .iter()
        .position(|c| c.is_some_and(|(y, f)| !within_limits(y, f)))?;
    let quantity = match y.iter().position(|v| !v.is_finite()) {
        Some(i) => {
            *reached = k;
            non_finite_name(sys, i)
        }
        None => format!("pantographs[{p}].contact_force (diverged past {DIVERGENCE_LIMIT:e})"),
    };
    Some(RunStatus::NonFinite { time: t, quantity })
}

/// After step `k` (from `t`): the outputs (the next step's contacts) are
/// checked at the next step's start; the whole state every
/// [`FLUSH_EVERY`] steps and at the end (a non-finite value the contacts
/// do not see yet: a mode without amplitude at the pantographs, a
/// pantograph off the catenary), with the flush of decayed values. The
/// status if the state is non-finite (`reached` then becomes `k + 1`).
#[inline(always)]
pub(super) fn after_step(
    sys: &System,
    y: &mut [f64],
    k: usize,
    t: f64,
    reached: &mut usize,
) -> Option<RunStatus> {
    let (checked, flushed) = checks_after(k, sys.steps);
    if checked {
        if !all_finite(y) {
            let i = y.iter().position(|v| !v.is_finite()).unwrap_or(0);
            *reached = k + 1;
            return Some(RunStatus::NonFinite {
                time: t + sys.time_step,
                quantity: non_finite_name(sys, i),
            });
        }
        if flushed {
            flush_decayed(y);
        }
    }
    None
}

/// Whether a contact's wire displacement `y_cat` (m) and compression
/// (N) are within any representable physics ([`DIVERGENCE_LIMIT`]; a NaN
/// is not).
///
/// The wire displacement's test compares its magnitude's bits as an
/// integer (positive floats order as their bits; ∞ and NaN lie above the
/// limit's). The two tests are then of different kinds, and the compiler
/// does not pair them into one 16-byte load of a contact stored as two
/// 8-byte values just before: the processor cannot forward those stores
/// to such a load, and waits for them (seen in one build of the lean
/// step, at 5 % of a step at M = 20).
#[inline(always)]
pub(super) fn within_limits(y_cat: f64, compression: f64) -> bool {
    const MAGNITUDE: u64 = !(1 << 63);
    compression.abs() <= DIVERGENCE_LIMIT
        && (y_cat.to_bits() & MAGNITUDE) <= DIVERGENCE_LIMIT.to_bits()
}

/// After step `k` of `steps`: whether the whole state is checked for
/// finiteness, and whether its decayed values are flushed
/// ([`FLUSH_EVERY`]).
#[inline(always)]
pub(super) fn checks_after(k: usize, steps: usize) -> (bool, bool) {
    let flushed = k % FLUSH_EVERY == FLUSH_EVERY - 1;
    (flushed || k + 1 == steps, flushed)
}

fn non_finite_name(sys: &System, i: usize) -> String {
    let n = sys.padded_modes();
    if i < n {
        format!("modal displacement z_{}", i + 1)
    } else if i < 2 * n {
        format!("modal velocity of mode {}", i - n + 1)
    } else {
        let p = (0..sys.pantographs.len())
            .rfind(|&p| sys.pantograph_offset(p) <= i)
            .unwrap_or(0);
        let k = i - sys.pantograph_offset(p);
        let pant = &sys.pantographs[p];
        let names = pant.mass_names();
        let what = if k == 2 * pant.n_masses() {
            "series joint y_s".to_string()
        } else if k == 2 * pant.n_masses() + 1 {
            "lagged actuator force f_act".to_string()
        } else if k.is_multiple_of(2) {
            format!("y_{}", names[k / 2].replace(' ', "_"))
        } else {
            format!("{} velocity", names[k / 2])
        };
        format!("pantographs[{p}].{what}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_hold_both_values_to_the_same_rule() {
        let above = f64::from_bits(DIVERGENCE_LIMIT.to_bits() + 1);
        let cases = [
            (0.0, true),
            (-0.0, true),
            (1.5e-3, true),
            (-7.0, true),
            (DIVERGENCE_LIMIT, true),
            (-DIVERGENCE_LIMIT, true),
            (above, false),
            (-above, false),
            (f64::INFINITY, false),
            (f64::NEG_INFINITY, false),
            (f64::NAN, false),
            (-f64::NAN, false),
        ];
        for (v, within) in cases {
            assert_eq!(within_limits(v, 1.0), within, "wire displacement {v}");
            assert_eq!(within_limits(1.0, v), within, "compression {v}");
            assert_eq!(
                within_limits(v, v),
                within,
                "wire displacement and compression {v}"
            );
        }
    }
}
