//! The rules a system's run settings must meet with its model (the
//! pantographs' positions within the run, the window, the statistics, the
//! stability limit), checked in the order a description's fields are, by
//! every constructor and mutator of [`super::System`]. A new rule goes
//! here, naming the description's field it is about.

use super::stability::Limit;
use super::{time_under_catenary, RunSettings, MAX_PANTOGRAPHS};
use crate::catenary::Modes;
use crate::error::{invalid, SimError};
use crate::pantograph::Pantograph;
use crate::statistics::StatisticsSettings;

/// What run settings fix for a model, once checked ([`check`]).
pub(super) struct Checked {
    pub(super) steps: usize,
    pub(super) statistics: Result<StatisticsSettings, String>,
}

pub(super) fn too_many_pantographs(n: usize) -> Result<(), SimError> {
    if n > MAX_PANTOGRAPHS {
        return Err(invalid(
            "pantographs",
            format!("at most {MAX_PANTOGRAPHS} pantographs, got {n}"),
        ));
    }
    Ok(())
}

/// The rules `run` must meet with `modes` and `pantographs`, in the order
/// a description's fields are checked, except the stability limit
/// ([`check_step`]).
pub(super) fn check(
    modes: &Modes,
    pantographs: &[Pantograph],
    run: &RunSettings,
) -> Result<Checked, SimError> {
    too_many_pantographs(pantographs.len())?;
    let steps = run.check()?;
    if pantographs.is_empty() {
        return Err(invalid("pantographs", "must list at least one pantograph"));
    }
    let catenary = &modes.catenary;
    let length = catenary.length;
    let (speed, duration) = (run.speed(), run.duration());
    let (start, end) = run.window();
    if !(start.is_finite() && start >= 0.0) {
        return Err(invalid(
            "window.start",
            format!("must be >= 0, got {start}"),
        ));
    }
    if let Some(e) = end {
        if !(e.is_finite() && e > start) {
            return Err(invalid(
                "window.end",
                format!("must be greater than window.start ({start} s), got {e}"),
            ));
        }
    }
    for (i, p) in pantographs.iter().enumerate() {
        if speed == 0.0 && p.start_position < 0.0 {
            return Err(invalid(
                format!("pantographs[{i}].start_position"),
                format!(
                    "a standing pantograph (speed_kmh = 0) must be under the catenary (0 to {length} m), got {}",
                    p.start_position
                ),
            ));
        }
        if p.start_position >= length {
            return Err(invalid(
                format!("pantographs[{i}].start_position"),
                format!(
                    "must be before the catenary's end ({length} m), got {}",
                    p.start_position
                ),
            ));
        }
        let (entry, exit) = time_under_catenary(p.start_position, speed, length, duration);
        if entry >= duration {
            return Err(invalid(
                format!("pantographs[{i}].start_position"),
                format!(
                    "{} m behind the catenary, it arrives at {entry:.4} s, after the run ends ({duration} s)",
                    -p.start_position
                ),
            ));
        }
        let from = entry + start;
        let to = end.map_or(exit, |e| (entry + e).min(exit));
        if from >= to {
            return Err(invalid(
                "window.start",
                format!(
                    "the window starts at {from:.4} s, after the end ({to:.4} s) of pantographs[{i}]'s time under the catenary in this run (it is there from {entry:.4} s to {exit:.4} s)"
                ),
            ));
        }
    }
    let statistics = match StatisticsSettings::new(run, pantographs, catenary) {
        Err(e) if run.statistics().is_some() => return Err(e),
        other => other.map_err(|e| e.to_string()),
    };
    Ok(Checked { steps, statistics })
}

/// The time step `time_step` (s) against the model's stability `limit`.
pub(super) fn check_step(time_step: f64, limit: &Limit) -> Result<(), SimError> {
    if time_step > limit.step {
        return Err(SimError::TimeStep {
            time_step,
            max_step: limit.step,
            cause: limit.cause(),
        });
    }
    Ok(())
}
