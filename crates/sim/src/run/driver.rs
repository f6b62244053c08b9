//! One run's state as the driver steps it ([`Run`]): its records, its
//! integrator and its state vector, and the steps that take it from the
//! first to the last, the lean ones ([`crate::integrator`]) split into the
//! parts a batch of runs interleaves ([`super::batch`]). A single run
//! ([`super::simulate`]) and every run of a batch go through the same
//! functions here, so a run gives the same bits in either.

use super::checks::{after_step, diverged};
use super::{lower_masses, observe_sample, observe_sample_at, snapshot, window};
use super::{RunOptions, RunReport, RunStatus};
use super::{SimError, MAX_HISTORY_BYTES};
use crate::catenary::basis::Aligned;
use crate::integrator::{Lean, LeanStep, Rk4};
use crate::metrics::{ContactMetrics, ContactMonitor};
use crate::observe::{ContactSample, Observer};
use crate::pantograph::Stop;
use crate::statistics::StatisticsRecorder;
use crate::system::System;
use crate::trace::{History, Sample, Snapshot};

/// A run in progress: what it records, its integrator, its state, and how
/// far it has come.
pub(super) struct Run {
    history: Option<History>,
    snapshot_steps: Vec<usize>,
    snapshots: Vec<Snapshot>,
    monitors: Vec<ContactMonitor>,
    recorder: Option<StatisticsRecorder>,
    rk4: Rk4,
    y: Aligned<f64>,
    stops: Vec<Stop>,
    phi: Vec<f64>,
    last_contacts: Vec<Option<(f64, f64)>>,
    pub(super) status: RunStatus,
    reached: usize,
    /// The first step the general loop takes (the lean steps took those before).
    first: usize,
    /// The lean steps' data, where they may run.
    pub(super) lean: Option<Lean>,
    st: LeanStep,
    contacts: [Option<(f64, f64)>; 2],
}

impl Run {
    /// A run of `sys` from its initial state, recording what `opts` asks;
    /// `lean_ok`: whether the lean steps may take it (nothing recorded
    /// step by step, pantographs of a dispatched kind).
    pub(super) fn new(
        sys: &System,
        opts: &RunOptions,
        n_p: usize,
        lean_ok: bool,
    ) -> Result<Run, SimError> {
        let dt = sys.time_step;
        let steps = sys.steps;
        let history_len = opts
            .history_every
            .map(|every| (steps / every.max(1) + 1) * n_p);
        if let Some(len) = history_len {
            let bytes = len.saturating_mul(std::mem::size_of::<Sample>());
            if bytes > MAX_HISTORY_BYTES {
                return Err(SimError::Resource(format!(
                    "the history would take {:.1} GiB (limit {:.1} GiB): record every k-th step instead",
                    bytes as f64 / (1u64 << 30) as f64,
                    MAX_HISTORY_BYTES as f64 / (1u64 << 30) as f64
                )));
            }
        }
        let history = history_len.map(|len| History {
            samples: Vec::with_capacity(len),
            masses: sys
                .pantographs
                .iter()
                .map(|p| p.n_masses())
                .max()
                .unwrap_or(2),
        });
        let snapshot_steps: Vec<usize> = opts
            .snapshot_times
            .iter()
            .map(|t| ((t / dt).round().max(0.0) as usize).min(steps))
            .collect();
        let monitors = (0..n_p)
            .map(|p| {
                let (from, to) = window(sys, p);
                let pant = &sys.pantographs[p];
                ContactMonitor::new(&pant.name, from, to, pant.gains().is_some())
            })
            .collect();
        let statistics = sys.statistics.as_ref().ok().filter(|_| opts.statistics);
        let recorder = statistics.map(|st| StatisticsRecorder::new(sys, st));
        let rk4 = Rk4::new(sys);
        // One or two pantographs and nothing recorded but their metrics and
        // statistics (a search's runs): the lean steps (`integrator/lean.rs`,
        // the same bits) up to the last step, which the general loop takes
        // with the last sample.
        let lean = (lean_ok && history.is_none() && snapshot_steps.is_empty())
            .then(|| rk4.lean(sys))
            .flatten();
        Ok(Run {
            history,
            snapshot_steps,
            snapshots: Vec::new(),
            monitors,
            recorder,
            rk4,
            y: Aligned::from_slice(64, &sys.initial_state()),
            stops: vec![Stop::Free; n_p],
            phi: vec![0.0; sys.n_modes()],
            last_contacts: vec![None; n_p],
            status: RunStatus::Completed,
            reached: 0,
            first: 0,
            lean,
            st: LeanStep::default(),
            contacts: [None; 2],
        })
    }

    /// The first half of lean step `k` (the run has a [`Lean`]): the
    /// contacts at the step's start.
    #[inline(always)]
    pub(super) fn lean_begin<F: crate::arith::MulAdd>(
        &mut self,
        sys: &System,
        k: usize,
        n_p: usize,
        ns: usize,
    ) {
        let Some(lean) = &self.lean else { return };
        let contacts = &mut self.contacts[..n_p];
        lean.begin::<F>(
            &mut self.st,
            sys,
            k,
            &self.y,
            &self.stops,
            n_p,
            ns,
            contacts,
        );
    }

    /// Lean step `k`'s samples at its start to the monitors; `false` where
    /// the run ends there (diverged).
    #[inline(always)]
    pub(super) fn lean_observe(&mut self, sys: &System, k: usize, n_p: usize) -> bool {
        let t = k as f64 * sys.time_step;
        let contacts = &self.contacts[..n_p];
        if let Some(s) = diverged(sys, &self.y, contacts, k, t, &mut self.reached) {
            self.status = s;
            self.first = sys.steps + 1;
            return false;
        }
        for (p, contact) in contacts.iter().enumerate() {
            let Some((y_cat, compression)) = *contact else {
                continue;
            };
            let sample = (y_cat, compression, self.st.rest(p));
            let (monitor, recorder) = (&mut self.monitors[p], self.recorder.as_mut());
            observe_sample(sys, p, t, &self.y, sample, monitor, recorder);
        }
        if let Some(r) = self.recorder.as_mut() {
            r.observe_supports(t, &self.y[..sys.n_modes()]);
        }
        self.reached = k;
        true
    }

    /// The second half of lean step `k`; `false` where the run ends after
    /// it (a non-finite state).
    #[inline(always)]
    pub(super) fn lean_complete<F: crate::arith::MulAdd>(
        &mut self,
        sys: &System,
        k: usize,
        n_p: usize,
        ns: usize,
    ) -> bool {
        let Some(lean) = &self.lean else { return false };
        lean.complete::<F>(&mut self.st, sys, k, &mut self.y, &mut self.stops, n_p, ns);
        self.end_step(sys, k)
    }

    /// The monitor of the run's first pantograph.
    pub(super) fn monitor(&self) -> &ContactMonitor {
        &self.monitors[0]
    }

    /// [`Run::monitor`], to change.
    pub(super) fn monitor_mut(&mut self) -> &mut ContactMonitor {
        &mut self.monitors[0]
    }

    /// The length of the state vector.
    pub(super) fn state_len(&self) -> usize {
        self.y.len()
    }

    /// The lean data, taken out for a batch to step the run with
    /// ([`Run::put_lean`] gives it back).
    pub(super) fn take_lean(&mut self) -> Option<Lean> {
        self.lean.take()
    }

    /// Gives back what [`Run::take_lean`] took.
    pub(super) fn put_lean(&mut self, lean: Lean) {
        self.lean = Some(lean);
    }

    /// The state, the carried step and the (one pantograph's) stop, which
    /// a batch gathers and scatters.
    pub(super) fn lane_parts(&mut self) -> (&mut [f64], &mut LeanStep, &mut Stop) {
        (&mut self.y, &mut self.st, &mut self.stops[0])
    }

    /// Lean step `k`'s sample at its start as a batch took it (the
    /// contact of the run's one pantograph, the static wire height `rest`
    /// and the pantograph's state `pant`), as [`Run::lean_observe`] takes
    /// it (the batch has checked it for divergence).
    #[inline(always)]
    pub(super) fn observe_lane(
        &mut self,
        sys: &System,
        k: usize,
        contact: Option<(f64, f64)>,
        rest: f64,
        pant: &[f64; 5],
    ) {
        let t = k as f64 * sys.time_step;
        if let Some((y_cat, compression)) = contact {
            let sample = (y_cat, compression, rest);
            let (monitor, recorder) = (&mut self.monitors[0], self.recorder.as_mut());
            observe_sample_at(sys, 0, t, pant, sample, monitor, recorder);
        }
        self.reached = k;
    }

    /// Whether the run records the statistics' samples.
    pub(super) fn records(&self) -> bool {
        self.recorder.is_some()
    }

    /// The statistics' sample at `t` (s) of the run's one pantograph at
    /// `x` (m) with its compression (N), as [`Run::lean_observe`] records it
    /// (a batch with its monitors in lanes).
    #[inline(always)]
    pub(super) fn record_sample(&mut self, t: f64, x: f64, compression: f64) {
        if let Some(r) = self.recorder.as_mut() {
            r.observe(0, t, x, compression);
        }
    }

    /// The statistics' uplift at the watched supports at `t` (s), with
    /// mode i's displacement `z(i)`, as [`Run::lean_observe`] takes it (a
    /// batch, whose runs' modal states are in lanes).
    #[inline(always)]
    pub(super) fn record_supports(&mut self, t: f64, z: impl Fn(usize) -> f64) {
        if let Some(r) = self.recorder.as_mut() {
            r.observe_supports_by(t, z);
        }
    }

    /// The run goes on from step `k`'s start (a batch took the steps
    /// before).
    pub(super) fn resume_at(&mut self, k: usize) {
        self.first = k;
        self.reached = k.saturating_sub(1);
    }

    /// The checks after lean step `k` ([`after_step`]); whether the run
    /// goes on.
    #[inline(always)]
    pub(super) fn end_step(&mut self, sys: &System, k: usize) -> bool {
        let t = k as f64 * sys.time_step;
        if let Some(s) = after_step(sys, &mut self.y, k, t, &mut self.reached) {
            self.status = s;
            self.first = sys.steps + 1;
            return false;
        }
        self.first = k + 1;
        true
    }

    /// The lean steps from `from` to the last but one (where the run has
    /// a [`Lean`]), one after another.
    #[inline(always)]
    pub(super) fn lean_steps<F: crate::arith::MulAdd>(
        &mut self,
        sys: &System,
        from: usize,
        n_p: usize,
        ns: usize,
    ) {
        self.lean_steps_to::<F>(sys, from, sys.steps - 1, n_p, ns);
    }

    /// The lean steps from `from` to `to` (excluded; at most the last but
    /// one), one after another.
    #[inline(always)]
    pub(super) fn lean_steps_to<F: crate::arith::MulAdd>(
        &mut self,
        sys: &System,
        from: usize,
        to: usize,
        n_p: usize,
        ns: usize,
    ) {
        if self.lean.is_none() || self.status != RunStatus::Completed {
            return;
        }
        for k in from..to.min(sys.steps - 1) {
            self.lean_begin::<F>(sys, k, n_p, ns);
            if !self.lean_observe(sys, k, n_p) || !self.lean_complete::<F>(sys, k, n_p, ns) {
                break;
            }
        }
    }

    /// The rest of the run in the general loop (after the lean steps, if
    /// any: at least the last sample), and its report.
    #[inline(always)]
    pub(super) fn finish<F: crate::arith::MulAdd>(
        mut self,
        sys: &System,
        opts: &RunOptions,
        observers: &mut [&mut dyn Observer],
        n_p: usize,
        ns: usize,
    ) -> RunReport {
        let (dt, steps, n) = (sys.time_step, sys.steps, sys.n_modes());
        if let Some(lean) = &self.lean {
            lean.hand_over(&self.st, &mut self.rk4, self.first);
        }
        let (rk4, y, stops) = (&mut self.rk4, &mut self.y, &mut self.stops);
        for k in self.first..=steps {
            let t = k as f64 * dt;
            // The sample at t: from the step's first stage, or (last sample) computed here.
            if k < steps {
                self.last_contacts
                    .copy_from_slice(&rk4.begin_n::<F>(sys, t, y, stops, n_p, ns, k > 0)[..n_p]);
            } else {
                for (p, c) in self.last_contacts.iter_mut().enumerate() {
                    *c = sys.contact(p, t, y, &mut self.phi);
                }
            }
            let contacts: &[Option<(f64, f64)>] = &self.last_contacts;
            if let Some(s) = diverged(sys, y, contacts, k, t, &mut self.reached) {
                self.status = s;
                break;
            }
            let record = opts.history_every.is_some_and(|e| k % e.max(1) == 0);
            let monitors = self.monitors[..n_p].iter_mut().zip(contacts);
            for (p, (monitor, contact)) in monitors.enumerate() {
                let Some((y_cat, compression)) = *contact else {
                    continue;
                };
                let s = &y[sys.pantograph_offset(p)..];
                let rest = if k < steps {
                    rk4.rest(p)
                } else {
                    sys.modes.static_profile(sys.position(p, t))
                };
                let sample = (y_cat, compression, rest);
                let (x, uplift, actuator) =
                    observe_sample(sys, p, t, y, sample, monitor, self.recorder.as_mut());
                if !observers.is_empty() {
                    let sample = ContactSample {
                        t,
                        pantograph: p,
                        x,
                        y_cat,
                        uplift,
                        compression,
                        actuator,
                        states: &s[..sys.pantographs[p].n_states()],
                    };
                    for o in observers.iter_mut() {
                        o.contact(&sample);
                    }
                }
                if record {
                    if let Some(h) = self.history.as_mut() {
                        h.samples.push(Sample {
                            t,
                            pantograph: p,
                            x,
                            y_cat,
                            y_head: s[0],
                            y_frame: s[2],
                            y_lower: lower_masses(&sys.pantographs[p], s),
                            f_contact: compression.max(0.0),
                            f_actuator: actuator,
                        });
                    }
                }
            }
            if let Some(r) = self.recorder.as_mut() {
                r.observe_supports(t, &y[..n]);
            }
            for o in observers.iter_mut() {
                o.modal(t, &y[..n]);
            }
            for _ in self.snapshot_steps.iter().filter(|&&s| s == k) {
                self.snapshots
                    .push(snapshot(sys, t, y, opts.snapshot_points));
            }
            self.reached = k;
            if k == steps {
                break;
            }
            rk4.complete_n::<F>(sys, t, dt, y, stops, n_p, ns);
            if let Some(s) = after_step(sys, y, k, t, &mut self.reached) {
                self.status = s;
                break;
            }
        }
        let mut pantographs: Vec<ContactMetrics> = self
            .monitors
            .into_iter()
            .map(ContactMonitor::finish)
            .collect();
        let statistics = sys.statistics.as_ref().ok().filter(|_| opts.statistics);
        if let (Some(st), Some(r)) = (statistics, &self.recorder) {
            let stats = crate::statistics::compute(st, r);
            for (m, s) in pantographs.iter_mut().zip(stats) {
                if let Some((st, detail)) = s {
                    m.statistics = Some(st);
                    m.statistics_detail = Some(detail);
                }
            }
        }
        RunReport {
            system: sys.name.clone(),
            speed_kmh: sys.speed * 3.6,
            status: self.status,
            time_reached: self.reached as f64 * dt,
            steps: self.reached,
            modes: n,
            pantographs,
            warnings: sys.warnings.clone(),
            history: self.history,
            snapshots: self.snapshots,
        }
    }
}
