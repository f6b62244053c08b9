//! The figures of a study, drawn as SVG with plotters.
//!
//! Figures are drawn after the tables, from fresh runs of the points they
//! show (histories and wire shapes are not cached); they are not part of
//! the byte-for-byte check of the results. Kinds (`kind`):
//!
//! * `history` — time histories at the contact point of the selected rows:
//!   `quantity` `contact_force` (N), `displacement` (catenary, head and
//!   frame, cm) or `actuator_force` (N);
//! * `snapshots` — contact-wire shapes at `times`, `per_figure` to a file
//!   (`file` gets `-1`, `-2`, ... before `.svg`), with the pantographs'
//!   positions as dashed lines and the towers in grey;
//! * `sweep` — a column against a numeric axis, ours as a line and the
//!   thesis's values as dots, one line per level of `series`;
//! * `bode` — |F/y_cat| against frequency (log–log) for the selected rows
//!   of a frequency study, with the thesis's values as dots;
//! * `stiffness` — the static stiffness of the contact wire over the
//!   middle span of each selected row's catenary (Fig. 3.7).
//!
//! `rows` selects rows by axis labels (`[{ "speed": "170" }]`, any of the
//! selectors matching); empty: every row.

mod plot;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use pancat_sim::linear::{middle_span, Frequencies, LinearModel};
use pancat_sim::{Pantograph, RunOptions, RunReport};

use crate::analyses::{build, run, system_spec, AnalysisSpec, ModesCache};
use crate::points::{matches, Point, Resolved};
use crate::spec::Study;
use crate::tables::ResultTable;
use crate::StudyError;
use plot::{render, Plot, Series, Style};

/// A row selector: axis name → label.
pub type Selector = BTreeMap<String, Value>;

/// One figure of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FigureSpec {
    /// Time histories at the contact point.
    History {
        /// File name in the results folder (`.svg`).
        file: String,
        /// Title.
        title: String,
        /// `contact_force`, `displacement` or `actuator_force`.
        quantity: Quantity,
        /// Rows shown. Default: all.
        #[serde(default)]
        rows: Vec<Selector>,
        /// Pantographs shown. Default `[0]`.
        #[serde(default = "first")]
        pantographs: Vec<usize>,
    },
    /// Contact-wire shapes.
    Snapshots {
        /// File name; `-k` is inserted before `.svg` for the k-th file.
        file: String,
        /// Title (each file's time span is appended).
        title: String,
        /// The row shown (must select one row). Default: the first row.
        #[serde(default)]
        row: Selector,
        /// Times, s.
        times: Vec<f64>,
        /// Shapes per file. Default 5.
        #[serde(default = "five")]
        per_figure: usize,
        /// The thesis's figure numbers, one per file (shown in the titles).
        #[serde(default)]
        sources: Vec<String>,
    },
    /// A column against a numeric axis.
    Sweep {
        /// File name.
        file: String,
        /// Title.
        title: String,
        /// The axis on the x axis (its labels must be numbers).
        x: String,
        /// The column id on the y axis.
        column: String,
        /// An axis whose levels become separate lines. Default none.
        #[serde(default)]
        series: Option<String>,
    },
    /// Frequency response magnitude.
    Bode {
        /// File name.
        file: String,
        /// Title.
        title: String,
        /// Rows shown. Default: all.
        #[serde(default)]
        rows: Vec<Selector>,
        /// Lowest frequency, Hz. Default 0.3.
        #[serde(default = "f_from")]
        from: f64,
        /// Highest frequency, Hz. Default 20.
        #[serde(default = "f_to")]
        to: f64,
    },
    /// Static stiffness over the middle span.
    Stiffness {
        /// File name.
        file: String,
        /// Title.
        title: String,
        /// Rows shown. Default: all.
        #[serde(default)]
        rows: Vec<Selector>,
    },
}

/// What a history figure shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Contact force, N.
    ContactForce,
    /// Catenary, head and frame displacement at the contact point, cm.
    Displacement,
    /// Actuator force, N.
    ActuatorForce,
}

fn first() -> Vec<usize> {
    vec![0]
}
fn five() -> usize {
    5
}
fn f_from() -> f64 {
    0.3
}
fn f_to() -> f64 {
    20.0
}

fn snapshot_file(file: &str, k: usize) -> String {
    let stem = file.strip_suffix(".svg").unwrap_or(file);
    format!("{stem}-{}.svg", k + 1)
}

/// The files a study's figures will be written to, with their titles.
pub fn planned(study: &Study) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for f in &study.figures {
        match f {
            FigureSpec::Snapshots {
                file,
                title,
                times,
                per_figure,
                sources,
                ..
            } => {
                for (k, chunk) in times.chunks((*per_figure).max(1)).enumerate() {
                    out.push((snapshot_file(file, k), snapshot_title(title, chunk, sources.get(k))));
                }
            }
            FigureSpec::History { file, title, .. }
            | FigureSpec::Sweep { file, title, .. }
            | FigureSpec::Bode { file, title, .. }
            | FigureSpec::Stiffness { file, title, .. } => out.push((file.clone(), title.clone())),
        }
    }
    out
}

fn snapshot_title(title: &str, chunk: &[f64], source: Option<&String>) -> String {
    let span = match (chunk.first(), chunk.last()) {
        (Some(a), Some(b)) => format!(" between {a} and {b} s"),
        _ => String::new(),
    };
    match source {
        Some(s) => format!("{s}: {title}{span}"),
        None => format!("{title}{span}"),
    }
}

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
                    let unit = resolved.units[a].as_deref().map(|u| format!(" {u}")).unwrap_or_default();
                    format!("{} = {}{unit}", resolved.axes[a], p.labels[a])
                })
                .collect();
            if parts.is_empty() { "ours".into() } else { parts.join(", ") }
        })
        .collect()
}

fn simulate_point(p: &Point, modes: &ModesCache, opts: &RunOptions) -> Result<RunReport, StudyError> {
    let spec = system_spec(&p.system).map_err(StudyError::Figure)?;
    let sys = build(&spec, modes).map_err(StudyError::Figure)?;
    run(&sys, opts).map_err(StudyError::Figure)
}

fn write_svg(dir: &Path, file: &str, plot: &Plot) -> Result<PathBuf, StudyError> {
    let svg = render(plot).map_err(|e| StudyError::Figure(format!("{file}: {e}")))?;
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
        match draw(f, resolved, table, dir, modes) {
            Ok(paths) => out.extend(paths.into_iter().map(Ok)),
            Err(e) => out.push(Err(e)),
        }
    }
    out
}

fn draw(
    f: &FigureSpec,
    resolved: &Resolved,
    table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    match f {
        FigureSpec::History {
            file,
            title,
            quantity,
            rows,
            pantographs,
        } => {
            let rows = select(resolved, rows)?;
            let names = legends(resolved, &rows);
            let opts = RunOptions {
                history_every: Some(2),
                ..Default::default()
            };
            let mut plot = Plot {
                title: title.clone(),
                x_label: "time (s)".into(),
                y_label: match quantity {
                    Quantity::ContactForce => "contact force (N)",
                    Quantity::Displacement => "displacement at the contact point (cm)",
                    Quantity::ActuatorForce => "actuator force (N)",
                }
                .into(),
                ..Default::default()
            };
            let mut color = 0;
            for (&r, name) in rows.iter().zip(&names) {
                let report = simulate_point(&resolved.points[r], modes, &opts)?;
                let h = report
                    .history
                    .ok_or_else(|| StudyError::Figure("no history recorded".into()))?;
                for &p in pantographs {
                    let who = match (pantographs.len() > 1, rows.len() > 1) {
                        (true, true) => format!("{name}, pantograph {}", p + 1),
                        (true, false) => format!("pantograph {}", p + 1),
                        (false, _) => name.clone(),
                    };
                    let pick = |g: &dyn Fn(&pancat_sim::trace::Sample) -> f64| -> Vec<(f64, f64)> {
                        h.of(p).map(|s| (s.t, g(s))).collect()
                    };
                    let mut push = |name: String, points: Vec<(f64, f64)>, style| {
                        plot.series.push(Series { name, points, style, color });
                        color += 1;
                    };
                    match quantity {
                        Quantity::ContactForce => push(who, pick(&|s| s.f_contact), Style::Line),
                        Quantity::ActuatorForce => push(who, pick(&|s| s.f_actuator), Style::Line),
                        Quantity::Displacement => {
                            let pre = if rows.len() > 1 || pantographs.len() > 1 { format!("{who}: ") } else { String::new() };
                            push(format!("{pre}catenary"), pick(&|s| 100.0 * s.y_cat), Style::Line);
                            push(format!("{pre}head"), pick(&|s| 100.0 * s.y_head), Style::Dashed);
                            push(format!("{pre}frame"), pick(&|s| 100.0 * s.y_frame), Style::Line);
                        }
                    }
                }
            }
            if *quantity == Quantity::ContactForce {
                plot.y_include.push(0.0);
            }
            Ok(vec![write_svg(dir, file, &plot)?])
        }
        FigureSpec::Snapshots {
            file,
            title,
            row,
            times,
            per_figure,
            sources,
        } => {
            let r = select(resolved, std::slice::from_ref(row))?[0];
            let opts = RunOptions {
                snapshot_times: times.clone(),
                snapshot_points: 400,
                ..Default::default()
            };
            let report = simulate_point(&resolved.points[r], modes, &opts)?;
            let spec = system_spec(&resolved.points[r].system).map_err(StudyError::Figure)?;
            let towers: Vec<f64> = build(&spec, modes)
                .map_err(StudyError::Figure)?
                .modes
                .catenary
                .towers
                .iter()
                .map(|t| t.position)
                .collect();
            let mut paths = Vec::new();
            for (k, chunk) in report.snapshots.chunks((*per_figure).max(1)).enumerate() {
                let mut plot = Plot {
                    title: snapshot_title(
                        title,
                        &chunk.iter().map(|s| crate::format::round_significant(s.time, 6)).collect::<Vec<_>>(),
                        sources.get(k),
                    ),
                    x_label: "position along the catenary (m)".into(),
                    y_label: "contact-wire displacement (cm)".into(),
                    towers: towers.clone(),
                    ..Default::default()
                };
                for (c, s) in chunk.iter().enumerate() {
                    plot.series.push(Series {
                        name: format!("t = {} s", crate::format::label_number(s.time)),
                        points: s.x.iter().zip(&s.contact_wire).map(|(&x, &y)| (x, 100.0 * y)).collect(),
                        style: Style::Line,
                        color: c,
                    });
                    plot.vlines.extend(s.pantographs.iter().map(|&x| (x, c)));
                }
                paths.push(write_svg(dir, &snapshot_file(file, k), &plot)?);
            }
            Ok(paths)
        }
        FigureSpec::Sweep {
            file,
            title,
            x,
            column,
            series,
        } => {
            let ax = resolved
                .axes
                .iter()
                .position(|a| a == x)
                .ok_or_else(|| StudyError::Figure(format!("no axis `{x}`")))?;
            let j = table
                .columns
                .iter()
                .position(|c| &c.id == column)
                .ok_or_else(|| StudyError::Figure(format!("no column `{column}`")))?;
            let sa = match series {
                Some(s) => Some(
                    resolved
                        .axes
                        .iter()
                        .position(|a| a == s)
                        .ok_or_else(|| StudyError::Figure(format!("no axis `{s}`")))?,
                ),
                None => None,
            };
            let mut groups: Vec<String> = Vec::new();
            for p in &resolved.points {
                let g = sa.map(|a| p.labels[a].clone()).unwrap_or_default();
                if !groups.contains(&g) {
                    groups.push(g);
                }
            }
            let unit = |a: usize| resolved.units[a].as_deref().map(|u| format!(" ({u})")).unwrap_or_default();
            let mut plot = Plot {
                title: title.clone(),
                x_label: format!("{}{}", resolved.axes[ax], unit(ax)),
                y_label: table.columns[j].label.clone(),
                ..Default::default()
            };
            for (gi, g) in groups.iter().enumerate() {
                let (mut ours, mut thesis) = (Vec::new(), Vec::new());
                for (p, r) in resolved.points.iter().zip(&table.rows) {
                    if sa.is_some_and(|a| &p.labels[a] != g) {
                        continue;
                    }
                    let xv = p.labels[ax].parse::<f64>().ok().or(p.numbers[ax]).unwrap_or(p.index as f64);
                    if let Some(v) = r.cells[j].ours {
                        ours.push((xv, v));
                    }
                    if let Some(t) = r.cells[j].thesis.as_ref().and_then(|t| t.value) {
                        thesis.push((xv, t));
                    }
                }
                let name = |w: &str| match sa {
                    Some(a) => format!("{w}, {} = {g}{}", resolved.axes[a], resolved.units[a].as_deref().map(|u| format!(" {u}")).unwrap_or_default()),
                    None => w.to_string(),
                };
                plot.series.push(Series { name: name("ours"), points: ours, style: Style::Line, color: gi });
                if !thesis.is_empty() {
                    plot.series.push(Series { name: name("thesis"), points: thesis, style: Style::Markers, color: gi });
                }
            }
            Ok(vec![write_svg(dir, file, &plot)?])
        }
        FigureSpec::Bode { file, title, rows, from, to } => {
            let rows = select(resolved, rows)?;
            let names = legends(resolved, &rows);
            let mut plot = Plot {
                title: title.clone(),
                x_label: "frequency (Hz)".into(),
                y_label: "contact force per unit wire displacement |F/y| (N/m)".into(),
                log_x: true,
                log_y: true,
                ..Default::default()
            };
            for (c, (&r, name)) in rows.iter().zip(&names).enumerate() {
                let p = &resolved.points[r];
                let AnalysisSpec::Frequency { catenary_spring, pantograph, with_feedback, .. } =
                    AnalysisSpec::from_value(&p.analysis)?
                else {
                    return Err(StudyError::Figure("a bode figure needs a frequency analysis".into()));
                };
                let spec = system_spec(&p.system).map_err(StudyError::Figure)?;
                let ps = spec.pantographs.get(pantograph).ok_or_else(|| StudyError::Figure("no such pantograph".into()))?;
                let fig = |e: pancat_sim::SimError| StudyError::Figure(e.to_string());
                let model = LinearModel::from_pantograph(&Pantograph::from_spec(ps, "").map_err(fig)?, catenary_spring, with_feedback).map_err(fig)?;
                let resp = model.frequency_response(&Frequencies::Log { from: *from, to: *to, points: 300 }).map_err(fig)?;
                plot.series.push(Series {
                    name: name.clone(),
                    points: resp.rows.iter().map(|r| (r.frequency_hz, r.contact_force.magnitude)).collect(),
                    style: Style::Line,
                    color: c,
                });
                let thesis: Vec<(f64, f64)> = table.rows[r]
                    .cells
                    .iter()
                    .zip(&table.settings["study"]["columns"].as_array().cloned().unwrap_or_default())
                    .filter_map(|(cell, col)| Some((col.get("frequency")?.as_f64()?, cell.thesis.as_ref()?.value?)))
                    .collect();
                if !thesis.is_empty() {
                    plot.series.push(Series { name: format!("thesis, {name}"), points: thesis, style: Style::Markers, color: c });
                }
            }
            Ok(vec![write_svg(dir, file, &plot)?])
        }
        FigureSpec::Stiffness { file, title, rows } => {
            let rows = select(resolved, rows)?;
            let names = legends(resolved, &rows);
            let mut plot = Plot {
                title: title.clone(),
                x_label: "distance from the tower (m)".into(),
                y_label: "static stiffness of the contact wire (kN/m)".into(),
                y_include: vec![0.0],
                ..Default::default()
            };
            for (c, (&r, name)) in rows.iter().zip(&names).enumerate() {
                let spec = system_spec(&resolved.points[r].system).map_err(StudyError::Figure)?;
                let m = modes.get(&spec.catenary).map_err(StudyError::Figure)?;
                let (a, b) = middle_span(&m);
                let n = 300;
                let points = (0..=n)
                    .map(|i| {
                        let x = a + (b - a) * i as f64 / n as f64;
                        (x - a, m.static_stiffness(x) / 1000.0)
                    })
                    .collect();
                plot.series.push(Series { name: name.clone(), points, style: Style::Line, color: c });
            }
            Ok(vec![write_svg(dir, file, &plot)?])
        }
    }
}
