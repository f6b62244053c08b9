//! Contact-force metrics, accumulated on the fly while a run steps.
//!
//! [`ContactMonitor`] takes one sample per step and per pantograph and keeps
//! running statistics, so a run needs no history to report ΔF, the
//! force statistics, the largest wire uplift and the losses of contact.
//! Separation start and end times are located between samples by linear
//! interpolation of the shoe compression; durations are classified as Peters
//! does (Section 1.2.1): < 5 ms harmless, 5–20 ms damaging, > 20 ms power lost.
//!
//! The running moments and extremes are `Moments`, over any number type
//! (`crate::lanes::Real`): a run's own, or a batch's lane by lane while its
//! runs step in lanes (`LaneMonitors`, [`crate::run::simulate_batch`]),
//! the same operations either way. A new running metric goes in
//! `Moments::update` (and the lanes' gather and scatter), or, where it
//! branches per run as the separations do, in
//! `ContactMonitor::track_separation`'s kind of per-run code.

use serde::{Deserialize, Serialize};

use crate::lanes::{Lanes, Real, WIDTH};
use crate::statistics::{ContactStatistics, StatisticsDetail};

/// Separations counted by duration (Peters' classes).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SeparationClasses {
    /// Shorter than 5 ms.
    pub under_5ms: usize,
    /// From 5 ms to 20 ms.
    pub from_5_to_20ms: usize,
    /// Longer than 20 ms.
    pub over_20ms: usize,
}

/// Losses of contact in the window.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Separations {
    /// Number of separations.
    pub count: usize,
    /// Total time out of contact, s.
    pub total_time: f64,
    /// Longest separation, s.
    pub longest: f64,
    /// Counts by duration.
    pub by_duration: SeparationClasses,
}

/// The largest upward displacement of the contact wire at the contact point.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PeakUplift {
    /// When, s.
    pub time: f64,
    /// Where along the catenary, m.
    pub position: f64,
    /// How much, m.
    pub displacement: f64,
}

/// What a run reports for one pantograph, over its evaluation window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactMetrics {
    /// Pantograph name.
    pub pantograph: String,
    /// Window actually evaluated (start, end), s.
    pub window: (f64, f64),
    /// Number of samples in the window.
    pub samples: usize,
    /// Contact-force variation ΔF = max − min, N.
    pub delta_f: f64,
    /// Smallest contact force, N.
    pub min_force: f64,
    /// Largest contact force, N.
    pub max_force: f64,
    /// Mean contact force, N.
    pub mean_force: f64,
    /// Standard deviation of the contact force, N.
    pub std_force: f64,
    /// Largest catenary displacement at the contact point.
    pub peak_uplift: PeakUplift,
    /// Losses of contact.
    pub separations: Separations,
    /// Smallest and largest actuator force (N), for an active pantograph.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_force: Option<(f64, f64)>,
    /// Filtered statistics over their own window, when the run asked for
    /// them ([`crate::statistics`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statistics: Option<ContactStatistics>,
    /// The statistics' losses of contact, support uplifts and histogram.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statistics_detail: Option<StatisticsDetail>,
}

impl ContactMetrics {
    /// Whether the pantograph lost contact in the window.
    pub fn lost_contact(&self) -> bool {
        self.separations.count > 0
    }

    /// Whether every number reported is finite (window, forces, peak
    /// uplift, separation times, actuator range).
    pub fn all_finite(&self) -> bool {
        let s = &self.separations;
        let u = &self.peak_uplift;
        let (a0, a1) = self.actuator_force.unwrap_or((0.0, 0.0));
        [
            self.window.0,
            self.window.1,
            self.delta_f,
            self.min_force,
            self.max_force,
            self.mean_force,
            self.std_force,
            u.time,
            u.position,
            u.displacement,
            s.total_time,
            s.longest,
            a0,
            a1,
        ]
        .iter()
        .all(|v| v.is_finite())
            && self.statistics.as_ref().is_none_or(|st| {
                let w = &st.window;
                [
                    st.mean,
                    st.std,
                    st.statistical_max,
                    st.statistical_min,
                    st.max,
                    st.min,
                    st.loss_of_contact_percent,
                    st.support_uplift_max.unwrap_or(0.0),
                    w.start,
                    w.end,
                    w.start_position,
                    w.end_position,
                ]
                .iter()
                .all(|v| v.is_finite())
            })
    }
}

/// Running statistics of one pantograph's contact.
#[derive(Debug, Clone)]
pub struct ContactMonitor {
    name: String,
    from: f64,
    to: f64,
    active: bool,
    samples: usize,
    moments: Moments<f64>,
    seps: Separations,
    open_since: Option<f64>,
    last: Option<(f64, f64)>,
}

/// Whether a sample at `t` (s) lies in the window [from, to] (to 1 ns).
#[inline(always)]
fn within(from: f64, to: f64, t: f64) -> bool {
    let eps = 1e-9;
    !(t < from - eps || t > to + eps)
}

/// A monitor's running moments and extremes over any [`Real`]: one run's,
/// or a batch's lane by lane ([`LaneMonitors`]); the one home of their
/// update.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moments<T> {
    mean: T,
    m2: T,
    min: T,
    max: T,
    /// The largest uplift: when (s), where (m), how much (m).
    peak_time: T,
    peak_position: T,
    peak_displacement: T,
    /// The actuator force's range, N.
    actuator_min: T,
    actuator_max: T,
}

impl<T: Real> Moments<T> {
    fn new(from: f64) -> Self {
        Moments {
            mean: T::splat(0.0),
            m2: T::splat(0.0),
            min: T::splat(f64::INFINITY),
            max: T::splat(f64::NEG_INFINITY),
            peak_time: T::splat(from),
            peak_position: T::splat(0.0),
            peak_displacement: T::splat(f64::NEG_INFINITY),
            actuator_min: T::splat(f64::INFINITY),
            actuator_max: T::splat(f64::NEG_INFINITY),
        }
    }

    /// The sample at `t` (s), position `x` (m), the `samples`-th in the
    /// window ([`ContactMonitor::observe`]).
    #[inline(always)]
    fn update(
        &mut self,
        samples: usize,
        (t, x): (f64, f64),
        y_cat: T,
        compression: T,
        actuator: T,
    ) {
        let force = compression.max(T::splat(0.0));
        let delta = force - self.mean;
        self.mean = self.mean + delta / T::splat(samples as f64);
        self.m2 = self.m2 + delta * (force - self.mean);
        self.min = self.min.min(force);
        self.max = self.max.max(force);
        let higher = T::greater(y_cat, self.peak_displacement);
        if T::any(higher) {
            self.peak_time = T::select(higher, T::splat(t), self.peak_time);
            self.peak_position = T::select(higher, T::splat(x), self.peak_position);
            self.peak_displacement = T::select(higher, y_cat, self.peak_displacement);
        }
        self.actuator_min = self.actuator_min.min(actuator);
        self.actuator_max = self.actuator_max.max(actuator);
    }
}

impl ContactMonitor {
    /// A monitor for the window [from, to] (absolute times, s).
    pub fn new(name: &str, from: f64, to: f64, active: bool) -> Self {
        ContactMonitor {
            name: name.to_string(),
            from,
            to,
            active,
            samples: 0,
            moments: Moments::new(from),
            seps: Separations::default(),
            open_since: None,
            last: None,
        }
    }

    /// Takes the sample at time `t` (s): position `x` (m), wire displacement
    /// `y_cat` (m), shoe compression force `compression` (N, negative when
    /// separated) and actuator force (N).
    #[inline(always)]
    pub fn observe(&mut self, t: f64, x: f64, y_cat: f64, compression: f64, actuator: f64) {
        if !self.in_window(t) {
            return;
        }
        self.samples += 1;
        let samples = self.samples;
        self.moments
            .update(samples, (t, x), y_cat, compression, actuator);
        self.track_separation(t, compression);
    }

    /// Whether a sample at `t` (s) lies in the window.
    #[inline(always)]
    fn in_window(&self, t: f64) -> bool {
        within(self.from, self.to, t)
    }

    /// The separation state after the sample at `t` (s) with the shoe
    /// compression `compression` (N).
    #[inline(always)]
    pub(crate) fn track_separation(&mut self, t: f64, compression: f64) {
        let separated = compression <= 0.0;
        match (self.open_since, separated) {
            (None, true) => {
                // Separation starts between the last sample and this one.
                let start = match self.last {
                    Some((t0, c0)) if c0 > 0.0 => t0 + (t - t0) * c0 / (c0 - compression),
                    _ => t,
                };
                self.open_since = Some(start);
            }
            (Some(start), false) => {
                let end = match self.last {
                    Some((t0, c0)) => t0 + (t - t0) * (-c0) / (compression - c0),
                    None => t,
                };
                self.close(end - start);
                self.open_since = None;
            }
            _ => {}
        }
        self.last = Some((t, compression));
    }

    fn close(&mut self, duration: f64) {
        let s = &mut self.seps;
        s.count += 1;
        s.total_time += duration;
        s.longest = s.longest.max(duration);
        if duration < 0.005 {
            s.by_duration.under_5ms += 1;
        } else if duration <= 0.020 {
            s.by_duration.from_5_to_20ms += 1;
        } else {
            s.by_duration.over_20ms += 1;
        }
    }

    /// The metrics; a separation still open is closed at the last sample.
    pub fn finish(mut self) -> ContactMetrics {
        if let (Some(start), Some((t, _))) = (self.open_since, self.last) {
            self.close(t - start);
        }
        let n = self.samples.max(1) as f64;
        let m = self.moments;
        let (min, max) = if self.samples > 0 {
            (m.min, m.max)
        } else {
            (0.0, 0.0)
        };
        ContactMetrics {
            pantograph: self.name,
            window: (self.from, self.to),
            samples: self.samples,
            delta_f: max - min,
            min_force: min,
            max_force: max,
            mean_force: m.mean,
            std_force: (m.m2 / n).sqrt(),
            peak_uplift: if self.samples > 0 {
                PeakUplift {
                    time: m.peak_time,
                    position: m.peak_position,
                    displacement: m.peak_displacement,
                }
            } else {
                PeakUplift::default()
            },
            separations: self.seps,
            actuator_force: if self.active && self.samples > 0 {
                Some((m.actuator_min, m.actuator_max))
            } else {
                None
            },
            statistics: None,
            statistics_detail: None,
        }
    }
}

/// The monitors of a batch's runs ([`crate::run::simulate_batch`]) while
/// they step in lanes: their moments lane by lane, each run's separations
/// in its own monitor. The same operations on the same values as each
/// monitor alone, so the same bits.
pub(crate) struct LaneMonitors {
    from: f64,
    to: f64,
    samples: usize,
    moments: Moments<Lanes>,
}

impl LaneMonitors {
    /// The monitors `ms` in lanes, or `None` where their windows or
    /// sample counts differ.
    pub(crate) fn gather(ms: [&ContactMonitor; WIDTH]) -> Option<Self> {
        let m0 = ms[0];
        if ms
            .iter()
            .any(|m| (m.from, m.to, m.samples) != (m0.from, m0.to, m0.samples))
        {
            return None;
        }
        let l = |f: &dyn Fn(&Moments<f64>) -> f64| Lanes::from_fn(|c| f(&ms[c].moments));
        Some(LaneMonitors {
            from: m0.from,
            to: m0.to,
            samples: m0.samples,
            moments: Moments {
                mean: l(&|m| m.mean),
                m2: l(&|m| m.m2),
                min: l(&|m| m.min),
                max: l(&|m| m.max),
                peak_time: l(&|m| m.peak_time),
                peak_position: l(&|m| m.peak_position),
                peak_displacement: l(&|m| m.peak_displacement),
                actuator_min: l(&|m| m.actuator_min),
                actuator_max: l(&|m| m.actuator_max),
            },
        })
    }

    /// [`ContactMonitor::observe`]'s moments of each run's sample at `t`
    /// (s): the position `x` (m) and each run's wire uplift, compression
    /// and actuator force lane by lane. Whether the sample lies in the
    /// window; if so, each run's monitor then takes its separations
    /// ([`ContactMonitor::track_separation`]).
    #[inline(always)]
    pub(crate) fn observe(
        &mut self,
        (t, x): (f64, f64),
        y_cat: Lanes,
        compression: Lanes,
        actuator: Lanes,
    ) -> bool {
        if !within(self.from, self.to, t) {
            return false;
        }
        self.samples += 1;
        self.moments
            .update(self.samples, (t, x), y_cat, compression, actuator);
        true
    }

    /// The moments back into the runs' monitors `ms`.
    pub(crate) fn scatter(&self, ms: [&mut ContactMonitor; WIDTH]) {
        let m = &self.moments;
        for (c, mon) in ms.into_iter().enumerate() {
            mon.samples = self.samples;
            mon.moments = Moments {
                mean: m.mean.0[c],
                m2: m.m2.0[c],
                min: m.min.0[c],
                max: m.max.0[c],
                peak_time: m.peak_time.0[c],
                peak_position: m.peak_position.0[c],
                peak_displacement: m.peak_displacement.0[c],
                actuator_min: m.actuator_min.0[c],
                actuator_max: m.actuator_max.0[c],
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_and_separations() {
        let mut m = ContactMonitor::new("p", 0.0, 1.0, false);
        // Force 100 N, then a 10 ms separation located by interpolation, then 50 N.
        m.observe(0.0, 0.0, 0.01, 100.0, 0.0);
        m.observe(0.01, 0.1, 0.02, 100.0, 0.0);
        m.observe(0.02, 0.2, 0.0, -100.0, 0.0); // crosses zero at 0.015
        m.observe(0.03, 0.3, 0.0, 100.0, 0.0); // crosses back at 0.025
        let r = m.finish();
        assert_eq!(r.samples, 4);
        assert_eq!(r.separations.count, 1);
        assert!((r.separations.total_time - 0.010).abs() < 1e-12);
        assert_eq!(r.separations.by_duration.from_5_to_20ms, 1);
        assert_eq!(r.delta_f, 100.0);
        assert_eq!(r.peak_uplift.time, 0.01);
        assert!((r.mean_force - 75.0).abs() < 1e-12);
    }
}
