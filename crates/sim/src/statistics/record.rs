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

impl SupportWatch {
    /// Takes the modal part `modal` (m) of the contact wire's displacement
    /// here at `t` (s): the uplift from the static shape, if the largest.
    #[inline(always)]
    fn update(&mut self, modal: f64, t: f64) {
        let y = modal - self.rest;
        if y > self.max.0 {
            self.max = (y, t);
        }
    }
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
    /// `z(i)` (a batch's run in its lane: `crate::run::batch`). Each
    /// support's sum is Σ φ_i z_i, the products added one after another
    /// from −0 (as `Iterator::sum` adds them); two supports in their window
    /// are summed side by side in one loop, each in its own order, so the
    /// two chains of additions overlap.
    #[inline(always)]
    pub(crate) fn observe_supports_by(&mut self, t: f64, z: impl Fn(usize) -> f64) {
        let inside = |w: &SupportWatch| !(t < w.from - TIME_EPS || t > w.to + TIME_EPS);
        let mut i = 0;
        while i < self.supports.len() {
            let (head, tail) = self.supports.split_at_mut(i + 1);
            let w = &mut head[i];
            if !inside(w) {
                i += 1;
                continue;
            }
            match tail
                .first_mut()
                .filter(|v| inside(v) && v.phi.len() == w.phi.len())
            {
                Some(v) => {
                    let (mut a, mut b) = (-0.0_f64, -0.0_f64);
                    for (k, (f, g)) in w.phi.iter().zip(&v.phi).enumerate() {
                        let zk = z(k);
                        a += f * zk;
                        b += g * zk;
                    }
                    w.update(a, t);
                    v.update(b, t);
                    i += 2;
                }
                None => {
                    let mut a = -0.0_f64;
                    for (k, f) in w.phi.iter().enumerate() {
                        a += f * z(k);
                    }
                    w.update(a, t);
                    i += 1;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The supports summed side by side give the bits of each summed alone
    /// with `Iterator::sum` (the code before): four supports, one of them
    /// outside its window part of the time, so pairs and singles both run.
    #[test]
    fn supports_side_by_side_keep_the_bits() {
        let n = 23;
        let watch = |position: f64, from: f64| SupportWatch {
            pantograph: 0,
            position,
            from,
            to: 1.0,
            phi: (0..n)
                .map(|i| ((i + 1) as f64 * position).sin() * (i as f64 - 7.5) * 1e-3)
                .collect(),
            rest: 1e-4 * position,
            max: (f64::NEG_INFINITY, from),
        };
        let supports = vec![
            watch(1.0, 0.0),
            watch(2.0, 0.5),
            watch(3.0, 0.0),
            watch(4.0, 0.0),
        ];
        let mut recorder = StatisticsRecorder {
            records: Vec::new(),
            supports: supports.clone(),
        };
        let mut alone = supports;
        for step in 0..60 {
            let t = step as f64 * 0.02;
            let z: Vec<f64> = (0..n).map(|i| (7.0 * t + i as f64).cos() * 1e-2).collect();
            recorder.observe_supports(t, &z);
            for w in &mut alone {
                if t < w.from - TIME_EPS || t > w.to + TIME_EPS {
                    continue;
                }
                let y = w.phi.iter().zip(&z).map(|(f, z)| f * z).sum::<f64>() - w.rest;
                if y > w.max.0 {
                    w.max = (y, t);
                }
            }
        }
        for (a, b) in recorder.supports.iter().zip(&alone) {
            assert_eq!(
                a.max.0.to_bits(),
                b.max.0.to_bits(),
                "support at {}",
                a.position
            );
            assert_eq!(a.max.1, b.max.1);
        }
    }
}
