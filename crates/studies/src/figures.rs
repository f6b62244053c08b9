//! The figures of a study, drawn as SVG with plotters.
//!
//! Figures are drawn after the tables, from fresh runs of the points they
//! show (histories and wire shapes are not cached); they are not part of
//! the byte-for-byte check of the results. Kinds (`kind`):
//!
//! * `history` — time histories at the contact point of the selected rows:
//!   `quantity` `contact_force` (N), `displacement` (catenary, head and
//!   frame, cm), `actuator_force` (N) or `control_force` (actuator force
//!   plus the uplift force, N), with the times the pantographs pass under
//!   a support (tower or steady arm) and a dropper marked
//!   (`figures/time.rs`);
//! * `snapshots` — contact-wire shapes at `times`, `per_figure` to a file
//!   (`file` gets `-1`, `-2`, ... before `.svg`), with the pantographs'
//!   positions as dashed lines and the towers in dark grey;
//! * `sweep` — a column against a numeric axis, ours as a line with an
//!   open circle at each computed point (a convergence study's M, …) and
//!   the thesis's values as filled dots, one line per level of `series`;
//! * `bode` — |F/y_cat| in dB re 1 N/m and its phase (unwrapped, deg)
//!   against frequency (log axis) for the selected rows of a frequency
//!   study, with the thesis's values as dots ([`bode`], the drawing
//!   `pancat freq --plot` shares);
//! * `stiffness` — the static stiffness of the contact wire over the
//!   middle span of each selected row's catenary (Fig. 3.7);
//! * `histogram` — the distribution of a column over the rows (the samples
//!   of a Monte Carlo study, [`crate::sampling`]) in `bins` equal bins
//!   from its least to its greatest value, one outline per level of
//!   `series`, with the bounds of the study's `shares` on that column as
//!   dashed lines.
//! * `spectrum` — the amplitude spectrum of the contact-wire height each
//!   of `pantographs` meets in the selected rows, up to `to` Hz
//!   (`figures/spectrum.rs`).
//!
//! `rows` selects rows by axis labels (`[{ "speed": "170" }]`, any of the
//! selectors matching); empty: every row.

pub mod bode;
mod charts;
mod histogram;
mod plot;
mod spectrum;
mod time;

use std::path::{Path, PathBuf};

use pancat_sim::{RunOptions, RunReport};

use crate::analyses::{build, run, system_spec, ModesCache};
use crate::error::StudyError;
use crate::points::{matches, Point, Resolved};
pub use crate::spec::figure::{planned, FigureSpec, Quantity, Selector};
use crate::spec::figure::{snapshot_file, snapshot_title};
use crate::spec::Study;
use crate::tables::ResultTable;
use plot::{render, Plot};

fn select(resolved: &Resolved, rows: &[Selector]) -> Result<Vec<usize>, StudyError> {
    if rows.is_empty() {
        return Ok((0..resolved.points.len()).collect());
    }
    let mut out = Vec::new();
    for p in &resolved.points {
        for s in rows {
            if matches(&resolved.axes, p, s)? {
                out.push(p.index);
                break;
            }
        }
    }
    if out.is_empty() {
        return Err(StudyError::Figure(format!("no row matches {rows:?}")));
    }
    Ok(out)
}

/// Legend names of rows: the labels of the axes that differ between them.
fn legends(resolved: &Resolved, rows: &[usize]) -> Vec<String> {
    let varying: Vec<usize> = (0..resolved.axes.len())
        .filter(|&a| {
            let l0 = &resolved.points[rows[0]].labels[a];
            rows.iter().any(|&r| &resolved.points[r].labels[a] != l0)
        })
        .collect();
    rows.iter()
        .map(|&r| {
            let p = &resolved.points[r];
            let parts: Vec<String> = varying
                .iter()
                .map(|&a| {
                    let unit = resolved.units[a]
                        .as_deref()
                        .map(|u| format!(" {u}"))
                        .unwrap_or_default();
                    format!("{} = {}{unit}", resolved.axes[a], p.labels[a])
                })
                .collect();
            if parts.is_empty() {
                "ours".into()
            } else {
                parts.join(", ")
            }
        })
        .collect()
}

fn simulate_point(
    p: &Point,
    modes: &ModesCache,
    opts: &RunOptions,
) -> Result<RunReport, StudyError> {
    let spec = system_spec(&p.system).map_err(|e| StudyError::Figure(e.to_string()))?;
    let sys = build(&spec, modes).map_err(|e| StudyError::Figure(e.to_string()))?;
    run(&sys, opts).map_err(|e| StudyError::Figure(e.to_string()))
}

fn write_svg(dir: &Path, file: &str, plot: &Plot) -> Result<PathBuf, StudyError> {
    let svg = render(plot).map_err(|e| e.context(file))?;
    let path = dir.join(file);
    crate::output::write_atomic(&path, svg.as_bytes())?;
    Ok(path)
}

/// Draws every figure of a study into `dir`; one result per file.
pub fn draw_all(
    study: &Study,
    resolved: &Resolved,
    table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Vec<Result<PathBuf, StudyError>> {
    let mut out = Vec::new();
    for f in &study.figures {
        match draw(f, study, resolved, table, dir, modes) {
            Ok(paths) => out.extend(paths.into_iter().map(Ok)),
            Err(e) => out.push(Err(e)),
        }
    }
    out
}

fn draw(
    f: &FigureSpec,
    study: &Study,
    resolved: &Resolved,
    table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let draw = match f {
        FigureSpec::History { .. } => time::history,
        FigureSpec::Snapshots { .. } => time::snapshots,
        FigureSpec::Sweep { .. } => charts::sweep,
        FigureSpec::Bode { .. } => charts::bode,
        FigureSpec::Stiffness { .. } => charts::stiffness,
        FigureSpec::Histogram { .. } => {
            return histogram::histogram(f, study, resolved, table, dir).map(|p| vec![p])
        }
        FigureSpec::Spectrum { .. } => spectrum::spectrum,
    };
    draw(f, resolved, table, dir, modes)
}

/// The system description of a point, parsed.
fn system_spec_of(p: &Point) -> Result<pancat_sim::SystemSpec, StudyError> {
    system_spec(&p.system).map_err(|e| StudyError::Figure(e.to_string()))
}
