//! A system's run settings, apart from its model (as rapier keeps its
//! `IntegrationParameters` apart from the bodies): the train speed, the run
//! length and time step, the metrics window and the filtered statistics'
//! settings.
//!
//! A [`RunSettings`] is a plain value: read from a description
//! ([`RunSettings::from_spec`]) or from a built system
//! ([`super::System::run_settings`]), changed with its `with_*` methods,
//! and checked only when a system takes it
//! ([`super::System::set_run_settings`]): against the rules on their own
//! ([`RunSettings::check`]: positive duration and step, at most
//! [`super::MAX_STEPS`] steps, speed from 0 to [`super::MAX_SPEED_KMH`]) and
//! against the model (every pantograph under the catenary within the run,
//! a non-empty window, the RK4 stability limit). The settings a system
//! holds have always passed these checks. A new setting must be a field
//! here with its read accessor, its `with_*` method and its rule in
//! [`RunSettings::check`] or [`super::System`]'s checks, under the name of
//! its field in [`SystemSpec`] (the errors name that field).

use crate::error::{at_most, invalid, non_negative, positive, SimError};
use crate::spec::{StatisticsSpec, SystemSpec, WindowSpec};

use super::{MAX_SPEED_KMH, MAX_STEPS};

/// How a system is run (see the module docs): not checked until a system
/// takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    speed_kmh: f64,
    duration: f64,
    time_step: f64,
    window: WindowSpec,
    statistics: Option<StatisticsSpec>,
}

impl RunSettings {
    /// The run settings of a description (its `speed_kmh`, `duration`,
    /// `time_step`, `window` and `statistics`), unchecked.
    pub fn from_spec(spec: &SystemSpec) -> Self {
        RunSettings {
            speed_kmh: spec.speed_kmh,
            duration: spec.duration,
            time_step: spec.time_step,
            window: spec.window.clone(),
            statistics: spec.statistics.clone(),
        }
    }

    /// Writes these settings into a description's fields (the inverse of
    /// [`RunSettings::from_spec`]).
    pub fn write_to(&self, spec: &mut SystemSpec) {
        spec.speed_kmh = self.speed_kmh;
        spec.duration = self.duration;
        spec.time_step = self.time_step;
        spec.window = self.window.clone();
        spec.statistics = self.statistics.clone();
    }

    /// Train speed, km/h.
    pub fn speed_kmh(&self) -> f64 {
        self.speed_kmh
    }

    /// Train speed, m/s.
    pub fn speed(&self) -> f64 {
        self.speed_kmh / 3.6
    }

    /// Run length, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// RK4 time step, s.
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// The metrics window: (start, optional end), s after each pantograph
    /// reaches the catenary.
    pub fn window(&self) -> (f64, Option<f64>) {
        (self.window.start, self.window.end)
    }

    /// The filtered statistics' settings as given (`None`: the defaults,
    /// when a run asks for statistics).
    pub fn statistics(&self) -> Option<&StatisticsSpec> {
        self.statistics.as_ref()
    }

    /// These settings at another speed, km/h.
    pub fn with_speed_kmh(mut self, speed_kmh: f64) -> Self {
        self.speed_kmh = speed_kmh;
        self
    }

    /// These settings with another run length, s.
    pub fn with_duration(mut self, duration: f64) -> Self {
        self.duration = duration;
        self
    }

    /// These settings with another time step, s.
    pub fn with_time_step(mut self, time_step: f64) -> Self {
        self.time_step = time_step;
        self
    }

    /// These settings with another metrics window (start, optional end), s
    /// after each pantograph reaches the catenary.
    pub fn with_window(mut self, start: f64, end: Option<f64>) -> Self {
        self.window = WindowSpec { start, end };
        self
    }

    /// These settings with other filtered-statistics settings (`None`: the
    /// defaults).
    pub fn with_statistics(mut self, statistics: Option<StatisticsSpec>) -> Self {
        self.statistics = statistics;
        self
    }

    /// The rules these settings must meet on their own, whatever the model
    /// (speed, duration, time step, number of steps); the number of RK4
    /// steps, or the first rule broken, naming its field.
    pub fn check(&self) -> Result<usize, SimError> {
        non_negative("speed_kmh", self.speed_kmh)?;
        at_most("speed_kmh", self.speed_kmh, MAX_SPEED_KMH, "km/h")?;
        positive("duration", self.duration)?;
        positive("time_step", self.time_step)?;
        let steps = (self.duration / self.time_step).round();
        if steps > MAX_STEPS as f64 {
            return Err(SimError::Resource(format!(
                "duration / time_step = {steps:e} steps, more than the {MAX_STEPS:e} a run may take"
            )));
        }
        if self.time_step > self.duration {
            return Err(invalid(
                "time_step",
                format!(
                    "must not exceed the duration ({} s), got {}",
                    self.duration, self.time_step
                ),
            ));
        }
        Ok(steps as usize)
    }
}
