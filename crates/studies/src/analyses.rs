//! The analysis kinds and what each computes at a point.
//!
//! Every analysis returns a flat map of named outputs (SI units). Outputs of
//! a pantograph are named `name` for pantograph 0 and `pantographs[p].name`
//! for the others; a frequency response appends `@f` (Hz), see
//! [`crate::spec::output_key`]. The analysis settings are the format's
//! [`AnalysisSpec`] (`crate::spec::analysis`); this module runs them.
//!
//! * `time` — a time simulation ([`pancat_sim::simulate`]). Per pantograph:
//!   `delta_f`, `min_force`, `max_force`, `mean_force`, `std_force` (N);
//!   `peak_time` (s), `peak_position` (m), `peak_span_position` (m past the
//!   last support: tower or fixed end), `peak_uplift` (m) of the largest
//!   wire uplift at the contact point; `separations` (count),
//!   `separation_time`, `longest_separation` (s), `lost_contact` (0/1);
//!   `actuator_min`, `actuator_max` (N, the feedback force F_act) and
//!   `control_force_min`, `control_force_max` (N, F_act + F_up: the
//!   thesis's "control force"), active pantographs only. When the system
//!   has a `statistics` object, the filtered statistics
//!   ([`pancat_sim::statistics`]): `stat_mean`, `stat_std`,
//!   `stat_statistical_max`, `stat_statistical_min`,
//!   `stat_statistical_range`, `stat_max`, `stat_min` (N),
//!   `stat_loss_of_contact_percent` (%), `stat_support_uplift_max` (m, when
//!   the window passes a support), `stat_passes` (1 when Fm − 3σ > 0, else
//!   0) and `stat_losses` (losses of contact in its window). A run
//!   whose state becomes non-finite is an error of the point.
//! * `frequency` — the linear pantograph's response to the catenary height
//!   ([`pancat_sim::linear::LinearModel`]), at `frequencies` (Hz), with an
//!   optional `catenary_spring` (N/m) in series with the shoe: outputs
//!   `contact_force@f` (|F/y_cat|, N/m), `contact_force_phase@f` (deg),
//!   `head@f`, `frame@f` (m/m) and `effective_stiffness` (N/m).
//! * `loss_of_contact` — the lowest speed with a loss of contact
//!   ([`pancat_sim::analysis::loss_of_contact_speed`]): a scan from
//!   `from` to `to` km/h by `step`, then bisection between the last speed
//!   that keeps contact and the first that loses it, to `tolerance` km/h.
//!   Outputs `onset_speed` (the lowest speed found to lose contact, km/h),
//!   `kept_speed` (the highest below it found to keep contact, km/h),
//!   `runs`; when contact is kept up to `to`, `no_loss_up_to` (km/h). With
//!   `min_separation` (s) only separations longer than that count.
//! * `lqr`, `optimize` — see [`crate::design`]; an `lqr` analysis with
//!   `"simulate": true` also runs the point's system with the designed
//!   gains (structured when there is a structure) as the pantograph's
//!   feedback and gives the `time` outputs beside the design's, and the
//!   gains it ran as `run.c1`….
//! * `stiffness` — the catenary's static stiffness over its middle span:
//!   `k_mean`, `k_harmonic`, `k_min`, `k_max`, `k_midspan`, `k_tower`
//!   (N/m), `wave_speed` (m/s), `first_mode_hz` (Hz).

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use serde_json::Value;

use pancat_sim::analysis::SpeedScan;
use pancat_sim::linear::{average_catenary_stiffness, Frequencies, LinearModel};
use pancat_sim::{
    loss_of_contact_speed, Catenary, CatenarySpec, LossOfContactSearch, Modes, OnsetStatus,
    Pantograph, RunOptions, RunReport, RunStatus, System, SystemSpec,
};

use crate::error::StudyError;
use crate::spec::output_key;
pub use crate::spec::{system_spec, AnalysisSpec, Outputs};

/// One catenary's modes, or the message of the error computing them met
/// (kept as text: the cell is shared and cloned).
type ModesCell = Arc<OnceLock<Result<Arc<Modes>, String>>>;

/// Catenary modes shared between points (and studies) with the same
/// catenary, keyed by the catenary description's JSON.
#[derive(Debug, Default)]
pub struct ModesCache {
    map: Mutex<HashMap<String, ModesCell>>,
}

impl ModesCache {
    /// The modes of `spec`, computed once.
    pub fn get(&self, spec: &CatenarySpec) -> Result<Arc<Modes>, StudyError> {
        let key = serde_json::to_string(spec).map_err(StudyError::point)?;
        let cell = {
            let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
            map.entry(key).or_default().clone()
        };
        cell.get_or_init(|| {
            Modes::from_spec(spec, "catenary")
                .map(Arc::new)
                .map_err(|e| e.to_string())
        })
        .clone()
        .map_err(StudyError::Point)
    }

    /// How many distinct catenaries have been seen.
    pub fn len(&self) -> usize {
        self.map.lock().map(|m| m.len()).unwrap_or(0)
    }

    /// Whether no catenary has been seen.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Builds a ready-to-run system with shared modes.
pub fn build(spec: &SystemSpec, modes: &ModesCache) -> Result<System, StudyError> {
    let m = modes.get(&spec.catenary)?;
    System::with_modes(spec, m).map_err(StudyError::point)
}

/// Runs a system; a non-finite state is an error.
pub fn run(sys: &System, opts: &RunOptions) -> Result<RunReport, StudyError> {
    checked(pancat_sim::simulate(sys, opts))
}

/// A run's report, where the run completed (a non-finite state is an error).
fn checked(r: Result<RunReport, pancat_sim::SimError>) -> Result<RunReport, StudyError> {
    let r = r.map_err(StudyError::point)?;
    if let RunStatus::NonFinite { time, quantity } = &r.status {
        return Err(StudyError::Point(format!(
            "the run diverged: {quantity} became non-finite at t = {time} s"
        )));
    }
    Ok(r)
}

/// [`evaluate`] of each point `(system, analysis)` of `points`, in order:
/// the same outputs, with the runs of the time analyses (without
/// statistics) taken together ([`pancat_sim::simulate_batch`]: four at once
/// on one core where they can be, a sweep's pantographs under one catenary
/// at one speed).
pub fn evaluate_many(
    points: &[(&Value, &Value)],
    modes: &ModesCache,
) -> Vec<Result<Outputs, StudyError>> {
    let mut out: Vec<Option<Result<Outputs, StudyError>>> = points.iter().map(|_| None).collect();
    let mut built: Vec<(usize, System)> = Vec::with_capacity(points.len());
    for (i, &(system, analysis)) in points.iter().enumerate() {
        let time = matches!(AnalysisSpec::from_value(analysis), Ok(AnalysisSpec::Time));
        let spec = system_spec(system);
        match spec {
            Ok(spec) if time && spec.statistics.is_none() => match build(&spec, modes) {
                Ok(sys) => built.push((i, sys)),
                Err(e) => out[i] = Some(Err(e)),
            },
            _ => out[i] = Some(evaluate(system, analysis, modes)),
        }
    }
    let systems: Vec<&System> = built.iter().map(|(_, s)| s).collect();
    let reports = pancat_sim::simulate_batch(&systems, &RunOptions::default());
    for ((i, sys), report) in built.iter().zip(reports) {
        out[*i] = Some(checked(report).map(|report| {
            let mut outputs = Outputs::new();
            time_outputs(sys, &report, &mut outputs);
            outputs
        }));
    }
    out.into_iter()
        .map(|r| r.unwrap_or_else(|| Err(StudyError::Point("not evaluated".into()))))
        .collect()
}

/// Runs every system of `specs` with the options `opts`, in parallel four
/// at a time, each four's runs together ([`pancat_sim::simulate_batch`]:
/// in lanes where they can be, a sweep's pantographs under one catenary at
/// one speed), each catenary's modes computed once (`modes`): each run's
/// report as [`pancat_sim::simulate`] gives it, or why the system cannot
/// run, in order. A system that fails does not stop the others.
pub fn simulate_many(
    specs: &[SystemSpec],
    opts: &RunOptions,
    modes: &ModesCache,
) -> Vec<Result<RunReport, StudyError>> {
    use rayon::prelude::*;
    let chunks: Vec<Vec<Result<RunReport, StudyError>>> = specs
        .par_chunks(4)
        .map(|chunk| {
            let built: Vec<Result<System, StudyError>> =
                chunk.iter().map(|spec| build(spec, modes)).collect();
            let systems: Vec<&System> = built.iter().filter_map(|b| b.as_ref().ok()).collect();
            let mut reports = pancat_sim::simulate_batch(&systems, opts).into_iter();
            built
                .into_iter()
                .map(|b| {
                    b.and_then(|_| {
                        reports
                            .next()
                            .unwrap_or_else(|| {
                                Err(pancat_sim::SimError::Resource("no report".into()))
                            })
                            .map_err(StudyError::point)
                    })
                })
                .collect()
        })
        .collect();
    chunks.into_iter().flatten().collect()
}

/// Evaluates one point.
pub fn evaluate(
    system: &Value,
    analysis: &Value,
    modes: &ModesCache,
) -> Result<Outputs, StudyError> {
    let analysis = AnalysisSpec::from_value(analysis)?;
    let spec = system_spec(system)?;
    let mut out = Outputs::new();
    match analysis {
        AnalysisSpec::Time => {
            let sys = build(&spec, modes)?;
            let opts = RunOptions {
                statistics: spec.statistics.is_some(),
                ..RunOptions::default()
            };
            let report = run(&sys, &opts)?;
            time_outputs(&sys, &report, &mut out);
        }
        AnalysisSpec::Frequency {
            frequencies,
            catenary_spring,
            pantograph,
            with_feedback,
        } => {
            let p = spec.pantographs.get(pantograph).ok_or_else(|| {
                StudyError::Point(format!("analysis.pantograph: no pantograph {pantograph}"))
            })?;
            let field = format!("pantographs[{pantograph}]");
            let p = Pantograph::from_spec(p, &field).map_err(StudyError::point)?;
            let model = LinearModel::from_pantograph(&p, catenary_spring, with_feedback)
                .map_err(StudyError::point)?;
            let r = model
                .frequency_response(&Frequencies::List(frequencies.clone()))
                .map_err(StudyError::point)?;
            let k = |name: &str, f: Option<f64>| output_key(name, pantograph, f);
            out.insert(k("effective_stiffness", None), r.effective_stiffness);
            for row in &r.rows {
                let f = Some(row.frequency_hz);
                out.insert(k("contact_force", f), row.contact_force.magnitude);
                out.insert(k("contact_force_phase", f), row.contact_force.phase_deg);
                out.insert(k("head", f), row.head.magnitude);
                out.insert(k("frame", f), row.frame.magnitude);
                // Chains of more than two masses: `mass3`, `mass4`, ...
                for (i, g) in row.masses.iter().enumerate().skip(2) {
                    out.insert(k(&format!("mass{}", i + 1), f), g.magnitude);
                }
            }
        }
        AnalysisSpec::LossOfContact {
            from,
            to,
            step,
            tolerance,
            pantograph,
            min_separation,
        } => loss_of_contact(
            &spec,
            modes,
            (from, to, step, tolerance),
            (pantograph, min_separation),
            &mut out,
        )?,
        AnalysisSpec::Stiffness { points } => {
            let m = modes.get(&spec.catenary)?;
            let s = average_catenary_stiffness(&m, points.max(1)).map_err(StudyError::point)?;
            out.insert("k_mean".into(), s.mean);
            out.insert("k_harmonic".into(), s.harmonic_mean);
            out.insert("k_min".into(), s.min);
            out.insert("k_max".into(), s.max);
            out.insert(
                "k_midspan".into(),
                m.static_stiffness(0.5 * (s.from + s.to)),
            );
            if let Some(t) = m.catenary().towers().first() {
                out.insert("k_tower".into(), m.static_stiffness(t.position));
            }
            out.insert("wave_speed".into(), m.catenary().wave_speed());
            out.insert(
                "first_mode_hz".into(),
                m.omega()[0] / (2.0 * std::f64::consts::PI),
            );
        }
        AnalysisSpec::Lqr {
            pantograph,
            k_ave,
            q,
            output_weights,
            r,
            simulate,
            initial_covariance,
            structure,
        } => {
            let mut d = serde_json::Map::new();
            d.insert("k_ave".into(), serde_json::json!(k_ave));
            if let Some(q) = q {
                d.insert("q".into(), q);
            }
            if let Some(w) = output_weights {
                d.insert("output_weights".into(), w);
            }
            d.insert("r".into(), r);
            if let Some(x0) = initial_covariance {
                d.insert("initial_covariance".into(), x0);
            }
            if let Some(st) = structure {
                d.insert("structure".into(), st);
            }
            let gains = crate::design::lqr(&spec, pantograph, &d, &mut out)?;
            if simulate {
                let gains = gains.ok_or_else(|| {
                    StudyError::Point(
                        "the structured design found no stabilising gain to simulate".into(),
                    )
                })?;
                let mut spec = spec.clone();
                let field = format!("pantographs[{pantograph}]");
                let p = Pantograph::from_spec(&spec.pantographs[pantograph], &field)
                    .map_err(StudyError::point)?;
                let feedback = p
                    .design_feedback_json(&gains)
                    .map_err(|e| StudyError::Point(format!("analysis.simulate: {e}")))?;
                spec.pantographs[pantograph].feedback =
                    Some(serde_json::from_value(feedback).map_err(StudyError::point)?);
                for (i, g) in gains.iter().enumerate() {
                    out.insert(format!("run.c{}", i + 1), *g);
                }
                let sys = build(&spec, modes)?;
                let opts = RunOptions {
                    statistics: spec.statistics.is_some(),
                    ..RunOptions::default()
                };
                let report = run(&sys, &opts)?;
                time_outputs(&sys, &report, &mut out);
            }
        }
        AnalysisSpec::Optimize {
            search,
            simulate_best,
        } => {
            let best = crate::design::optimize(system, &search, &mut out)?;
            if simulate_best {
                let sys = build(&best, modes)?;
                let opts = RunOptions {
                    statistics: best.statistics.is_some(),
                    ..RunOptions::default()
                };
                let report = run(&sys, &opts)?;
                time_outputs(&sys, &report, &mut out);
            }
        }
    }
    Ok(out)
}

/// The distance from the last support (fixed end or tower) before `x`, m.
pub fn span_position(cat: &Catenary, x: f64) -> f64 {
    let last = cat
        .towers()
        .iter()
        .map(|t| t.position)
        .filter(|&p| p <= x)
        .fold(0.0, f64::max);
    x - last
}

fn time_outputs(sys: &System, r: &RunReport, out: &mut Outputs) {
    for (p, m) in r.pantographs.iter().enumerate() {
        let mut put = |name: &str, v: f64| {
            out.insert(output_key(name, p, None), v);
        };
        put("delta_f", m.delta_f);
        put("min_force", m.min_force);
        put("max_force", m.max_force);
        put("mean_force", m.mean_force);
        put("std_force", m.std_force);
        put("peak_time", m.peak_uplift.time);
        put("peak_position", m.peak_uplift.position);
        put(
            "peak_span_position",
            span_position(sys.modes().catenary(), m.peak_uplift.position),
        );
        put("peak_uplift", m.peak_uplift.displacement);
        put("separations", m.separations.count as f64);
        put("separation_time", m.separations.total_time);
        put("longest_separation", m.separations.longest);
        put("lost_contact", if m.lost_contact() { 1.0 } else { 0.0 });
        if let (Some(st), Some(d)) = (&m.statistics, &m.statistics_detail) {
            for s in pancat_sim::Statistic::ALL {
                if let Some(v) = s.of(st) {
                    put(&format!("stat_{}", s.name()), v);
                }
            }
            put(
                "stat_passes",
                if st.statistical_min > 0.0 { 1.0 } else { 0.0 },
            );
            put("stat_losses", d.losses_of_contact.count as f64);
        }
        if let Some((lo, hi)) = m.actuator_force {
            let up = sys.pantographs()[p].uplift_force();
            put("actuator_min", lo);
            put("actuator_max", hi);
            put("control_force_min", lo + up);
            put("control_force_max", hi + up);
        }
    }
}

/// The `loss_of_contact` analysis: [`pancat_sim::loss_of_contact_speed`]
/// with the shared modes, its result as outputs; a diverged run is an
/// error of the point, as in a `time` analysis.
fn loss_of_contact(
    spec: &SystemSpec,
    modes: &ModesCache,
    (from, to, step, tolerance): (f64, f64, f64, f64),
    (pantograph, min_separation): (usize, f64),
    out: &mut Outputs,
) -> Result<(), StudyError> {
    if pantograph >= spec.pantographs.len() {
        return Err(StudyError::Point(format!(
            "analysis.pantograph: no pantograph {pantograph}"
        )));
    }
    let search = LossOfContactSearch {
        scan: SpeedScan {
            from_kmh: from,
            to_kmh: to,
            step_kmh: step,
            tolerance_kmh: tolerance,
        },
        pantograph,
        min_separation_s: min_separation,
    };
    let m = modes.get(&spec.catenary)?;
    let r = loss_of_contact_speed(spec, &m, &search).map_err(StudyError::point)?;
    let k = |name: &str| output_key(name, pantograph, None);
    match r.status {
        OnsetStatus::Found {
            onset_kmh,
            kept_kmh,
        } => {
            out.insert(k("onset_speed"), onset_kmh);
            if let Some(v) = kept_kmh {
                out.insert(k("kept_speed"), v);
            }
        }
        OnsetStatus::NoLossUpTo { to_kmh, kept_kmh } => {
            out.insert(k("no_loss_up_to"), to_kmh);
            out.insert(k("kept_speed"), kept_kmh);
        }
        OnsetStatus::Diverged { time, quantity, .. } => {
            return Err(StudyError::Point(format!(
                "the run diverged: {quantity} became non-finite at t = {time} s"
            )))
        }
    }
    out.insert("runs".into(), r.runs as f64);
    Ok(())
}
