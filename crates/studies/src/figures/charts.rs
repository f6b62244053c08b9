//! Sweep, Bode and stiffness figures (a Bode figure's drawing: [`super::bode`]).

use std::path::{Path, PathBuf};

use pancat_sim::linear::{middle_span, Frequencies, LinearModel};
use pancat_sim::Pantograph;

use super::bode::{bode_svg, contact_force_curve, Bode, BodePanel};
use super::plot::{Plot, Series, Style};
use super::{legends, select, system_spec_of, write_svg, FigureSpec};
use crate::analyses::{AnalysisSpec, ModesCache};
use crate::error::StudyError;
use crate::points::Resolved;
use crate::tables::ResultTable;

/// Draws a `sweep` figure: ours as a line with an open circle at each
/// computed point, the thesis's values as filled dots.
pub(super) fn sweep(
    f: &FigureSpec,
    resolved: &Resolved,
    table: &ResultTable,
    dir: &Path,
    _modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let FigureSpec::Sweep {
        file,
        title,
        x,
        column,
        series,
    } = f
    else {
        unreachable!("dispatched on the kind")
    };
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
    let unit = |a: usize| {
        resolved.units[a]
            .as_deref()
            .map(|u| format!(" ({u})"))
            .unwrap_or_default()
    };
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
            let xv = p.labels[ax]
                .parse::<f64>()
                .ok()
                .or(p.numbers[ax])
                .unwrap_or(p.index as f64);
            if let Some(v) = r.cells[j].ours {
                ours.push((xv, v));
            }
            if let Some(t) = r.cells[j].thesis.as_ref().and_then(|t| t.value) {
                thesis.push((xv, t));
            }
        }
        let name = |w: &str| match sa {
            Some(a) => format!(
                "{w}, {} = {g}{}",
                resolved.axes[a],
                resolved.units[a]
                    .as_deref()
                    .map(|u| format!(" {u}"))
                    .unwrap_or_default()
            ),
            None => w.to_string(),
        };
        plot.series.push(Series {
            name: name("ours"),
            points: ours,
            style: Style::LineMarkers,
            color: gi,
        });
        if !thesis.is_empty() {
            plot.series.push(Series {
                name: name("thesis"),
                points: thesis,
                style: Style::Markers,
                color: gi,
            });
        }
    }
    Ok(vec![write_svg(dir, file, &plot)?])
}

/// Draws a `bode` figure: |F/y_cat| in dB re 1 N/m with the thesis's
/// values as dots, and the phases ([`super::bode`]).
pub(super) fn bode(
    f: &FigureSpec,
    resolved: &Resolved,
    table: &ResultTable,
    dir: &Path,
    _modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let FigureSpec::Bode {
        file,
        title,
        rows,
        from,
        to,
    } = f
    else {
        unreachable!("dispatched on the kind")
    };
    let rows = select(resolved, rows)?;
    let names = legends(resolved, &rows);
    let mut panel = BodePanel {
        quantity: "|F/y_cat|".into(),
        unit: "N/m".into(),
        curves: Vec::new(),
    };
    for (&r, name) in rows.iter().zip(&names) {
        let p = &resolved.points[r];
        let AnalysisSpec::Frequency {
            catenary_spring,
            pantograph,
            with_feedback,
            ..
        } = AnalysisSpec::from_value(&p.analysis)?
        else {
            return Err(StudyError::Figure(
                "a bode figure needs a frequency analysis".into(),
            ));
        };
        let spec = system_spec_of(p)?;
        let ps = spec
            .pantographs
            .get(pantograph)
            .ok_or_else(|| StudyError::Figure("no such pantograph".into()))?;
        let fig = |e: pancat_sim::SimError| StudyError::Figure(e.to_string());
        let model = LinearModel::from_pantograph(
            &Pantograph::from_spec(ps, "").map_err(fig)?,
            catenary_spring,
            with_feedback,
        )
        .map_err(fig)?;
        let resp = model
            .frequency_response(&Frequencies::Log {
                from: *from,
                to: *to,
                points: 300,
            })
            .map_err(fig)?;
        let mut curve = contact_force_curve(name, &resp);
        curve.reference = table.rows[r]
            .cells
            .iter()
            .zip(
                &table.settings["study"]["columns"]
                    .as_array()
                    .cloned()
                    .unwrap_or_default(),
            )
            .filter_map(|(cell, col)| {
                Some((
                    col.get("frequency")?.as_f64()?,
                    cell.thesis.as_ref()?.value?,
                ))
            })
            .collect();
        curve.reference_name = format!("thesis, {name}");
        panel.curves.push(curve);
    }
    let svg = bode_svg(&Bode {
        title: title.clone(),
        panels: vec![panel],
    })
    .map_err(|e| e.context(file))?;
    let path = dir.join(file);
    crate::output::write_atomic(&path, svg.as_bytes())?;
    Ok(vec![path])
}

/// Draws a `stiffness` figure.
pub(super) fn stiffness(
    f: &FigureSpec,
    resolved: &Resolved,
    _table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let FigureSpec::Stiffness { file, title, rows } = f else {
        unreachable!("dispatched on the kind")
    };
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
        let spec = system_spec_of(&resolved.points[r])?;
        let m = modes
            .get(&spec.catenary)
            .map_err(|e| StudyError::Figure(e.to_string()))?;
        let (a, b) = middle_span(&m);
        let n = 300;
        let points = (0..=n)
            .map(|i| {
                let x = a + (b - a) * i as f64 / n as f64;
                (x - a, m.static_stiffness(x) / 1000.0)
            })
            .collect();
        plot.series.push(Series {
            name: name.clone(),
            points,
            style: Style::Line,
            color: c,
        });
    }
    Ok(vec![write_svg(dir, file, &plot)?])
}
