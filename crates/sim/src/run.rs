//! The driver: runs a [`System`] from its initial state to the end and
//! reports per-pantograph metrics, with optional histories and wire shapes.
//!
//! A run whose state becomes non-finite stops at once; that is an outcome
//! ([`RunStatus::NonFinite`]), not an error.

use serde::Serialize;

use crate::error::SimError;
use crate::integrator::dispatch;
use crate::metrics::{ContactMetrics, ContactMonitor};
use crate::observe::Observer;
use crate::spec::SystemSpec;
use crate::statistics::StatisticsRecorder;
use crate::system::System;
use crate::trace::{History, Snapshot, LOWER_MASSES};

mod batch;
mod checks;
mod driver;

pub use batch::{groups_in_lanes, simulate_batch};

use driver::Run;

/// What to record besides the metrics.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Record the time histories every this many steps (1 = every step).
    pub history_every: Option<usize>,
    /// Times (s) at which to record the wire shapes.
    pub snapshot_times: Vec<f64>,
    /// Number of positions in each wire shape (default 400 when 0).
    pub snapshot_points: usize,
    /// Compute the filtered contact-force statistics
    /// ([`crate::statistics`]), with the system's settings (none when the
    /// default settings do not fit the system: see [`System::statistics`]).
    pub statistics: bool,
}

/// A contact force (N) or wire displacement (m) beyond this ends a run as diverged.
pub const DIVERGENCE_LIMIT: f64 = 1e100;

/// A state value (modal or pantograph displacement, m, or velocity, m/s)
/// smaller than this in magnitude is set to zero every [`FLUSH_EVERY`]
/// steps. Long after the catenary's vibration has decayed its modal states
/// would otherwise sink into the subnormal numbers (below 2.2e-308), where
/// every operation costs tens of times more (a 3,000 s run took 6.6 s
/// instead of 0.3 s). A value below 1e-150 is physically zero; it stays a
/// normal number for the 64 steps between flushes even at the fastest decay
/// the RK4 stability limit allows, and so do the stages' products with the
/// time step and the modal coefficients. Results of runs whose values never
/// fall that low (the thesis systems: the golden digest) are bit for bit
/// unchanged.
pub const DECAYED: f64 = 1e-150;

/// Steps between two flushes of decayed values (see [`DECAYED`]).
pub const FLUSH_EVERY: usize = 64;

/// Sets the values of `y` below [`DECAYED`] in magnitude to zero
/// (branch-free, so the compiler vectorises it).
#[inline(always)]
pub(crate) fn flush_decayed(y: &mut [f64]) {
    for v in y.iter_mut() {
        *v = if v.abs() < DECAYED { 0.0 } else { *v };
    }
}

/// Largest history a run may record, bytes.
pub const MAX_HISTORY_BYTES: usize = 2 << 30;

/// How a run ended. In a report's JSON it is flattened into the report:
/// `"status": "completed"`, or `"status": "non_finite"` with
/// `"non_finite_time"` (s) and `"non_finite_quantity"` beside it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// The run reached its end.
    Completed,
    /// The state became non-finite, or a contact force or wire displacement
    /// passed [`DIVERGENCE_LIMIT`]: the time and the first quantity affected.
    /// The metrics cover the samples before it.
    NonFinite {
        /// Time of the step that produced it, s.
        #[serde(rename = "non_finite_time")]
        time: f64,
        /// The first non-finite quantity.
        #[serde(rename = "non_finite_quantity")]
        quantity: String,
    },
}

/// The result of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// System name.
    pub system: String,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// How it ended (flattened: `"status": "completed"`, see [`RunStatus`]).
    #[serde(flatten)]
    pub status: RunStatus,
    /// Time reached, s.
    pub time_reached: f64,
    /// Steps taken.
    pub steps: usize,
    /// Kept catenary modes.
    pub modes: usize,
    /// Metrics per pantograph.
    pub pantographs: Vec<ContactMetrics>,
    /// Legal but suspicious settings.
    pub warnings: Vec<String>,
    /// Histories, if asked for.
    #[serde(skip)]
    pub history: Option<History>,
    /// Wire shapes, if asked for.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub snapshots: Vec<Snapshot>,
}

/// Whether every value is finite; branch-free partial sums (a NaN or an
/// infinity anywhere makes a sum non-finite).
#[inline(always)]
pub(crate) fn all_finite(y: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let mut chunks = y.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            acc[k] += c[k] * 0.0;
        }
    }
    let rest: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
    (acc[0] + acc[1] + acc[2] + acc[3] + rest) == 0.0
}

/// Displacements of a chain's masses below the second (m; 0 where the
/// chain has fewer): the state holds `y_1, ẏ_1, …, y_n, ẏ_n`.
fn lower_masses(p: &crate::Pantograph, s: &[f64]) -> [f64; LOWER_MASSES] {
    let mut y = [0.0; LOWER_MASSES];
    for (i, v) in y
        .iter_mut()
        .enumerate()
        .take(p.n_masses().saturating_sub(2))
    {
        *v = s[2 * (i + 2)];
    }
    y
}

/// Window of pantograph `p` in absolute time.
fn window(sys: &System, p: usize) -> (f64, f64) {
    let x0 = sys.pantographs[p].start_position;
    let (entry, exit) =
        crate::system::time_under_catenary(x0, sys.speed, sys.modes.catenary.length, sys.duration);
    let from = entry + sys.window.0;
    let to = sys.window.1.map_or(exit, |e| (entry + e).min(exit));
    (from, to)
}

/// Pantograph `p`'s sample at `t` — its wire height, compression and the
/// static wire height under it, `(y_cat, compression, rest)` — to its
/// monitor and the statistics recorder: the position, the uplift from
/// the static shape (0 but with a pre-sag) and the actuator force, which
/// the caller's other records take too. Both loops sample through this.
#[inline(always)]
fn observe_sample(
    sys: &System,
    p: usize,
    t: f64,
    y: &[f64],
    sample: (f64, f64, f64),
    monitor: &mut ContactMonitor,
    recorder: Option<&mut StatisticsRecorder>,
) -> (f64, f64, f64) {
    let states = &y[sys.pantograph_offset(p)..];
    observe_sample_at(sys, p, t, states, sample, monitor, recorder)
}

/// [`observe_sample`] with pantograph `p`'s states `states` given.
#[inline(always)]
fn observe_sample_at(
    sys: &System,
    p: usize,
    t: f64,
    states: &[f64],
    (y_cat, compression, rest): (f64, f64, f64),
    monitor: &mut ContactMonitor,
    recorder: Option<&mut StatisticsRecorder>,
) -> (f64, f64, f64) {
    let actuator = sys.pantographs[p].actuator_force(states);
    let x = sys.position(p, t);
    let uplift = y_cat - rest;
    monitor.observe(t, x, uplift, compression, actuator);
    if let Some(r) = recorder {
        r.observe(p, t, x, compression);
    }
    (x, uplift, actuator)
}

/// Runs `sys` with the recording options `opts`.
///
/// On processors with FMA (x86-64 with AVX2 and FMA, aarch64) the same
/// code runs compiled for them, with fused multiply–adds
/// ([`crate::arith`]): results equal the portable build's to rounding, and
/// are bit for bit reproducible on machines of one kind.
pub fn simulate(sys: &System, opts: &RunOptions) -> Result<RunReport, SimError> {
    simulate_with(sys, opts, &mut [])
}

/// [`simulate`] with observers ([`crate::observe`]).
pub(crate) fn simulate_with(
    sys: &System,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunReport, SimError> {
    if crate::arith::has_fma() {
        // SAFETY: the processor has what `simulate_fused` is compiled for.
        return unsafe { simulate_fused(sys, opts, observers) };
    }
    simulate_impl::<crate::arith::Plain>(sys, opts, observers)
}

#[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
unsafe fn simulate_fused(
    sys: &System,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunReport, SimError> {
    simulate_impl::<crate::arith::Fused>(sys, opts, observers)
}

#[inline(always)]
fn simulate_impl<F: crate::arith::MulAdd>(
    sys: &System,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunReport, SimError> {
    // With one or two pantographs of two or three masses the counts are
    // constants in the loop, and the compiler unrolls the loops over them
    // (in the fused build; the portable one, for processors without FMA,
    // runs the general code only, which halves what is compiled).
    if !F::FUSED {
        return simulate_n::<F>(sys, opts, observers, sys.pantographs.len(), 0);
    }
    dispatch!(sys, sys.pantographs.len(), |n_p, ns| simulate_n::<F>(
        sys, opts, observers, n_p, ns
    ))
}

#[inline(always)]
fn simulate_n<F: crate::arith::MulAdd>(
    sys: &System,
    opts: &RunOptions,
    observers: &mut [&mut dyn Observer],
    n_p: usize,
    ns: usize,
) -> Result<RunReport, SimError> {
    let mut run = Run::new(sys, opts, n_p, ns != 0 && observers.is_empty())?;
    run.lean_steps::<F>(sys, 0, n_p, ns);
    Ok(run.finish::<F>(sys, opts, observers, n_p, ns))
}

fn snapshot(sys: &System, t: f64, y: &[f64], points: usize) -> Snapshot {
    let points = if points == 0 { 400 } else { points };
    let l = sys.modes.catenary.length;
    let z = &y[..sys.n_modes()];
    let x: Vec<f64> = (0..=points).map(|j| j as f64 * l / points as f64).collect();
    // With a pre-sag, the wires' static shape under the motion (else the
    // value itself: no `+ 0.0`, which would turn −0 into +0).
    let with_rest = |y: f64, xi: f64, contact_wire: bool| {
        if sys.modes.has_static_profile() {
            y + sys.modes.static_displacement(xi, contact_wire)
        } else {
            y
        }
    };
    Snapshot {
        time: t,
        contact_wire: x
            .iter()
            .map(|&xi| with_rest(sys.modes.contact_wire_displacement(z, xi), xi, true))
            .collect(),
        messenger: x
            .iter()
            .map(|&xi| with_rest(sys.modes.messenger_displacement(z, xi), xi, false))
            .collect(),
        x,
        pantographs: (0..sys.pantographs.len())
            .map(|p| sys.position(p, t))
            .filter(|&xp| sys.under_catenary(xp))
            .collect(),
    }
}

/// ΔF of each pantograph for a system and two refinements of it.
#[derive(Debug, Clone, Serialize)]
pub struct ConvergenceReport {
    /// Sine terms and time step of the base run.
    pub base: (usize, f64),
    /// ΔF per pantograph, base run, N.
    pub delta_f: Vec<f64>,
    /// ΔF with 2M sine terms, N.
    pub delta_f_double_terms: Vec<f64>,
    /// ΔF with dt/2, N.
    pub delta_f_half_step: Vec<f64>,
}

/// Reruns a system at 2M sine terms and at dt/2 and reports ΔF for each.
pub fn convergence(spec: &SystemSpec) -> Result<ConvergenceReport, SimError> {
    let run = |s: &SystemSpec| -> Result<Vec<f64>, SimError> {
        let sys = System::from_spec(s)?;
        let r = simulate(&sys, &RunOptions::default())?;
        Ok(r.pantographs.iter().map(|m| m.delta_f).collect())
    };
    let mut doubled = spec.clone();
    doubled.catenary.sine_terms *= 2;
    let mut halved = spec.clone();
    halved.time_step /= 2.0;
    Ok(ConvergenceReport {
        base: (spec.catenary.sine_terms, spec.time_step),
        delta_f: run(spec)?,
        delta_f_double_terms: run(&doubled)?,
        delta_f_half_step: run(&halved)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fused build of the loop (where the processor has FMA) and the
    /// portable one agree to rounding: every history column to 1e-10 of its
    /// largest magnitude, ΔF to 1e-10 relative (they differ in the last bits:
    /// one rounding per multiply–add instead of two).
    #[test]
    fn fused_and_portable_loops_agree_to_rounding() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../studies/systems/baseline.json"
        );
        let mut spec = SystemSpec::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
        spec.speed_kmh = 185.0; // with losses of contact
        let sys = System::from_spec(&spec).unwrap();
        let opts = RunOptions {
            history_every: Some(1),
            ..Default::default()
        };
        let fast = simulate(&sys, &opts).unwrap();
        let portable = simulate_impl::<crate::arith::Plain>(&sys, &opts, &mut []).unwrap();
        let columns = |r: &RunReport| -> Vec<Vec<f64>> {
            let h = r.history.as_ref().unwrap();
            (0..4)
                .map(|c| {
                    h.samples
                        .iter()
                        .map(|s| [s.y_cat, s.y_head, s.y_frame, s.f_contact][c])
                        .collect()
                })
                .collect()
        };
        for (a, b) in columns(&fast).iter().zip(&columns(&portable)) {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 1e-10 * scale, "{worst:e} against scale {scale:e}");
        }
        let (a, b) = (fast.pantographs[0].delta_f, portable.pantographs[0].delta_f);
        assert!((a - b).abs() <= 1e-10 * b, "ΔF {a} against {b}");
    }
}
