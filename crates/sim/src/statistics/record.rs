//! What a run records for the statistics when they are asked for: each
//! pantograph's contact-force record while it is under the catenary, and
//! the largest contact-wire uplift at each support in its window.
//!
//! Storage is reserved before the run, so recording does not allocate in
//! the loop; a run that does not ask for statistics builds no recorder.

use crate::system::System;

use super::settings::{StatisticsSettings, TIME_EPS};

/// A support watched for one pantograph over its window.
#[derive(Debug, Clone)]
pub(crate) struct SupportWatch {
    pub pantograph: usize,
    pub position: f64,
    pub from: f64,
    pub to: f64,
    /// The kept modes' contact-wire shapes at the support (exact sine series).
    phi: Vec<f64>,
    /// The static (sag) displacement there, m.
    rest: f64,
    /// Largest uplift so far (m) and when (s).
    pub max: (f64, f64),
}

/// The statistics recorder of one run.
#[derive(Debug, Clone)]
pub struct StatisticsRecorder {
    /// Per pantograph: (t s, x m, shoe compression N) at every sample under the catenary.
    pub(crate) records: Vec<Vec<(f64, f64, f64)>>,
    pub(crate) supports: Vec<SupportWatch>,
}

impl StatisticsRecorder {
    /// A recorder for `sys` with its statistics settings `st`, its storage reserved.
    pub fn new(sys: &System, st: &StatisticsSettings) -> Self {
        let modes = &sys.modes;
        let mut supports = Vec::new();
        for (p, &(from, to)) in st.windows.iter().enumerate() {
            let (a, b) = (sys.position(p, from), sys.position(p, to));
            for &s in st.supports.iter().filter(|&&s| s >= a && s <= b) {
                let phi = modes.contact_wire_shapes(s);
                let rest = phi
                    .iter()
                    .zip(&modes.sag_displacement)
                    .map(|(f, z)| f * z)
                    .sum();
                supports.push(SupportWatch {
                    pantograph: p,
                    position: s,
                    from,
                    to,
                    phi,
                    rest,
                    max: (f64::NEG_INFINITY, from),
                });
            }
        }
        StatisticsRecorder {
            records: (0..sys.pantographs.len())
                .map(|_| Vec::with_capacity(sys.steps + 1))
                .collect(),
            supports,
        }
    }

    /// Takes pantograph `p`'s sample at `t` (s): position `x` (m) and shoe
    /// compression (N, negative when separated).
    #[inline(always)]
    pub fn observe(&mut self, p: usize, t: f64, x: f64, compression: f64) {
        self.records[p].push((t, x, compression));
    }

    /// Takes the modal displacements `z` at `t` (s): the contact wire's
    /// uplift at each watched support whose window holds `t`.
    #[inline]
    pub fn observe_supports(&mut self, t: f64, z: &[f64]) {
        self.observe_supports_by(t, |i| z[i]);
    }

    /// [`StatisticsRecorder::observe_supports`] with mode i's displacement
    /// `z(i)` (a batch's run in its lane: `crate::run::batch`): the same
    /// sums in the same order.
    #[inline(always)]
    pub(crate) fn observe_supports_by(&mut self, t: f64, z: impl Fn(usize) -> f64) {
        for w in &mut self.supports {
            if t < w.from - TIME_EPS || t > w.to + TIME_EPS {
                continue;
            }
            let y: f64 = w.phi.iter().enumerate().map(|(i, f)| f * z(i)).sum::<f64>() - w.rest;
            if y > w.max.0 {
                w.max = (y, t);
            }
        }
    }
}
