//! The statistics' settings, validated once when the system is built: the
//! filter, the histogram's bins, each pantograph's window in absolute time
//! and the supports (towers) whose uplift is watched.

use crate::catenary::Catenary;
use crate::error::{invalid, SimError};
use crate::pantograph::Pantograph;
use crate::spec::{StatisticsSpec, StatisticsWindowSpec};
use crate::system::{time_under_catenary, RunSettings};

use super::filter::{LowPass, PADDING};

/// Tolerance on sample times at a window's ends, s (as the metrics').
pub(crate) const TIME_EPS: f64 = 1e-9;

/// Validated statistics settings of a system.
#[derive(Debug, Clone)]
pub struct StatisticsSettings {
    /// The zero-phase low-pass filter.
    pub filter: LowPass,
    /// Histogram bin width, N.
    pub histogram_bin: f64,
    /// Each pantograph's window, absolute times (from, to), s.
    pub windows: Vec<(f64, f64)>,
    /// Positions of the supports (towers) along the catenary, m, in order.
    pub supports: Vec<f64>,
}

/// The supports bounding each span: 0, the towers in order, the length.
fn span_ends(catenary: &Catenary) -> Vec<f64> {
    let mut ends: Vec<f64> = catenary.towers.iter().map(|t| t.position).collect();
    ends.sort_by(f64::total_cmp);
    ends.insert(0, 0.0);
    ends.push(catenary.length);
    ends
}

impl StatisticsSettings {
    /// Checks the run's statistics settings ([`RunSettings::statistics`],
    /// or the defaults when they are absent) against the pantographs and
    /// the catenary. Errors name the field (`statistics.lowpass_hz`,
    /// `statistics.window.spans.to`, ...).
    pub fn new(
        run: &RunSettings,
        pantographs: &[Pantograph],
        catenary: &Catenary,
    ) -> Result<Self, SimError> {
        let default = StatisticsSpec::default();
        let st = run.statistics().unwrap_or(&default);
        let dt = run.time_step();
        let nyquist = 0.5 / dt;
        if !(st.lowpass_hz.is_finite() && st.lowpass_hz > 0.0 && st.lowpass_hz < nyquist) {
            return Err(invalid(
                "statistics.lowpass_hz",
                format!(
                    "must be > 0 and below the Nyquist frequency 1 / (2 time_step) = {nyquist} Hz, got {}",
                    st.lowpass_hz
                ),
            ));
        }
        if !(st.histogram_bin.is_finite() && st.histogram_bin > 0.0) {
            return Err(invalid(
                "statistics.histogram_bin",
                format!("must be > 0 N, got {}", st.histogram_bin),
            ));
        }
        let length = catenary.length;
        let speed = run.speed();
        // The window as positions (m) or as times after entry (s).
        enum Span {
            Relative(f64, Option<f64>),
            Positions(f64, f64, &'static str),
        }
        let window = match &st.window {
            None => {
                let (start, end) = run.window();
                Span::Relative(start, end)
            }
            Some(StatisticsWindowSpec::Time(w)) => {
                if !(w.start.is_finite() && w.start >= 0.0) {
                    return Err(invalid(
                        "statistics.window.time.start",
                        format!("must be >= 0, got {}", w.start),
                    ));
                }
                if let Some(e) = w.end {
                    if !(e.is_finite() && e > w.start) {
                        return Err(invalid(
                            "statistics.window.time.end",
                            format!("must be greater than start ({} s), got {e}", w.start),
                        ));
                    }
                }
                Span::Relative(w.start, w.end)
            }
            Some(StatisticsWindowSpec::Positions(p)) => {
                let f = "statistics.window.positions";
                if !(p.from.is_finite() && p.from >= 0.0 && p.from < length) {
                    return Err(invalid(
                        format!("{f}.from"),
                        format!(
                            "must be >= 0 and below the catenary's length ({length} m), got {}",
                            p.from
                        ),
                    ));
                }
                if !(p.to.is_finite() && p.to > p.from && p.to <= length) {
                    return Err(invalid(
                        format!("{f}.to"),
                        format!(
                            "must be greater than from ({} m) and at most the catenary's length ({length} m), got {}",
                            p.from, p.to
                        ),
                    ));
                }
                Span::Positions(p.from, p.to, "statistics.window.positions")
            }
            Some(StatisticsWindowSpec::Spans(s)) => {
                let ends = span_ends(catenary);
                let n = ends.len() - 1;
                let f = "statistics.window.spans";
                if s.from < 1 || s.from > n {
                    return Err(invalid(
                        format!("{f}.from"),
                        format!(
                            "must be a span from 1 to {n} (the catenary's spans), got {}",
                            s.from
                        ),
                    ));
                }
                if s.to < s.from || s.to > n {
                    return Err(invalid(
                        format!("{f}.to"),
                        format!(
                            "must be from `from` ({}) to {n} (the catenary's spans), got {}",
                            s.from, s.to
                        ),
                    ));
                }
                Span::Positions(ends[s.from - 1], ends[s.to], "statistics.window.spans")
            }
        };
        let mut windows = Vec::with_capacity(pantographs.len());
        for (i, p) in pantographs.iter().enumerate() {
            let x0 = p.start_position;
            let (entry, exit) = time_under_catenary(x0, speed, length, run.duration());
            let first = (entry / dt - TIME_EPS).ceil();
            let last = (exit / dt + TIME_EPS).floor();
            let samples = (last - first + 1.0).max(0.0);
            if samples <= PADDING as f64 {
                return Err(invalid(
                    "statistics",
                    format!(
                        "pantographs[{i}] is under the catenary for {samples} samples; the zero-phase filter needs more than {PADDING}"
                    ),
                ));
            }
            let (from, to) = match window {
                Span::Relative(start, end) => {
                    (entry + start, end.map_or(exit, |e| (entry + e).min(exit)))
                }
                Span::Positions(a, b, field) => {
                    if speed == 0.0 {
                        return Err(invalid(
                            field,
                            "a window in positions or spans needs a moving pantograph (speed_kmh > 0); give the window in time",
                        ));
                    }
                    ((entry.max((a - x0) / speed)), exit.min((b - x0) / speed))
                }
            };
            if from >= to - TIME_EPS {
                let field = match &st.window {
                    None => "window.start",
                    Some(StatisticsWindowSpec::Time(_)) => "statistics.window.time.start",
                    Some(StatisticsWindowSpec::Positions(_)) => "statistics.window.positions",
                    Some(StatisticsWindowSpec::Spans(_)) => "statistics.window.spans",
                };
                return Err(invalid(
                    field,
                    format!(
                        "the statistics window of pantographs[{i}] would run from {from:.4} s to {to:.4} s: empty within its time under the catenary in this run ({entry:.4} s to {exit:.4} s)"
                    ),
                ));
            }
            windows.push((from, to));
        }
        Ok(StatisticsSettings {
            filter: LowPass::new(st.lowpass_hz, dt),
            histogram_bin: st.histogram_bin,
            windows,
            supports: span_ends(catenary)[1..=catenary.towers.len()].to_vec(),
        })
    }
}
