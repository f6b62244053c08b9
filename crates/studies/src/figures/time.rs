//! History and wire-shape figures (fresh runs of the selected points).
//!
//! A history marks the times its pantographs pass under a support (tower
//! or steady arm) and a dropper: t = (x − x₀)/v, from the pantograph's
//! start position x₀ (m) and the speed v (m/s).

use std::path::{Path, PathBuf};

use pancat_sim::{Catenary, RunOptions};

use super::plot::{Plot, Series, Style};
use super::{legends, select, simulate_point, snapshot_file, snapshot_title, write_svg};
use super::{FigureSpec, Quantity};
use crate::analyses::{build, system_spec, ModesCache};
use crate::error::StudyError;
use crate::points::Resolved;
use crate::tables::ResultTable;

/// Draws a `history` figure.
pub(super) fn history(
    f: &FigureSpec,
    resolved: &Resolved,
    _table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let FigureSpec::History {
        file,
        title,
        quantity,
        rows,
        pantographs,
    } = f
    else {
        unreachable!("dispatched on the kind")
    };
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
            Quantity::ControlForce => "control force: actuator + uplift (N)",
        }
        .into(),
        ..Default::default()
    };
    let mut color = 0;
    // Per series: its palette index and when its pantograph passes the
    // supports and droppers.
    let mut passages: Vec<(usize, Passages)> = Vec::new();
    for (&r, name) in rows.iter().zip(&names) {
        let report = simulate_point(&resolved.points[r], modes, &opts)?;
        let spec = system_spec(&resolved.points[r].system)
            .map_err(|e| StudyError::Figure(e.to_string()))?;
        let h = report
            .history
            .ok_or_else(|| StudyError::Figure("no history recorded".into()))?;
        let m = modes
            .get(&spec.catenary)
            .map_err(|e| StudyError::Figure(e.to_string()))?;
        for &p in pantographs {
            let x0 = spec.pantographs.get(p).map_or(0.0, |q| q.start_position);
            passages.push((color, passages_of(m.catenary(), x0, spec.speed_kmh / 3.6)));
            let who = match (pantographs.len() > 1, rows.len() > 1) {
                (true, true) => format!("{name}, pantograph {}", p + 1),
                (true, false) => format!("pantograph {}", p + 1),
                (false, _) => name.clone(),
            };
            let pick = |g: &dyn Fn(&pancat_sim::trace::Sample) -> f64| -> Vec<(f64, f64)> {
                h.of(p).map(|s| (s.t, g(s))).collect()
            };
            let mut push = |name: String, points: Vec<(f64, f64)>, style| {
                plot.series.push(Series {
                    name,
                    points,
                    style,
                    color,
                });
                color += 1;
            };
            match quantity {
                Quantity::ContactForce => push(who, pick(&|s| s.f_contact), Style::Line),
                Quantity::ActuatorForce => push(who, pick(&|s| s.f_actuator), Style::Line),
                Quantity::ControlForce => {
                    let up = spec.pantographs.get(p).map_or(0.0, |q| q.uplift_force);
                    push(who, pick(&|s| s.f_actuator + up), Style::Line)
                }
                Quantity::Displacement => {
                    let pre = if rows.len() > 1 || pantographs.len() > 1 {
                        format!("{who}: ")
                    } else {
                        String::new()
                    };
                    push(
                        format!("{pre}catenary"),
                        pick(&|s| 100.0 * s.y_cat),
                        Style::Line,
                    );
                    push(
                        format!("{pre}head"),
                        pick(&|s| 100.0 * s.y_head),
                        Style::Dashed,
                    );
                    // The second mass: `frame` (two-mass form) or `mass 2`.
                    let second = spec
                        .pantographs
                        .get(p)
                        .and_then(|q| pancat_sim::Pantograph::from_spec(q, "").ok())
                        .map_or_else(|| "frame".to_string(), |q| q.mass_names()[1].clone());
                    push(
                        format!("{pre}{second}"),
                        pick(&|s| 100.0 * s.y_frame),
                        Style::Line,
                    );
                }
            }
        }
    }
    if *quantity == Quantity::ContactForce {
        plot.y_include.push(0.0);
    }
    mark_passages(&mut plot, &passages);
    Ok(vec![write_svg(dir, file, &plot)?])
}

/// When a pantograph passes the supports and the droppers, s.
#[derive(Debug, Clone, PartialEq)]
struct Passages {
    supports: Vec<f64>,
    droppers: Vec<f64>,
}

/// The times a pantograph starting at `x0` (m) at `speed` (m/s) passes
/// the supports (towers and steady arms) and the droppers of `cat`; none
/// when it stands.
fn passages_of(cat: &Catenary, x0: f64, speed: f64) -> Passages {
    let times = |xs: &mut dyn Iterator<Item = f64>| -> Vec<f64> {
        if speed <= 0.0 {
            return Vec::new();
        }
        let mut t: Vec<f64> = xs.map(|x| (x - x0) / speed).collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    };
    let towers = cat.towers().iter().map(|t| t.position);
    let arms = cat.steady_arms().iter().map(|a| a.position);
    Passages {
        supports: times(&mut towers.chain(arms)),
        droppers: times(&mut cat.droppers().iter().map(|d| d.position)),
    }
}

/// Marks the passages inside the plotted time range: when every series
/// passes at the same times, grey lines at the supports and ticks at the
/// droppers; otherwise dashed lines at the supports in each series'
/// colour (droppers left out: too many to tell apart).
fn mark_passages(plot: &mut Plot, passages: &[(usize, Passages)]) {
    let (lo, hi) = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(t), b.max(t))
        });
    let inside = |t: &&f64| (lo..=hi).contains(*t);
    let Some((_, first)) = passages.first() else {
        return;
    };
    if passages.iter().all(|(_, p)| p == first) {
        plot.towers = first.supports.iter().filter(inside).copied().collect();
        plot.ticks = first.droppers.iter().filter(inside).copied().collect();
        if !plot.towers.is_empty() {
            plot.x_label.push_str(if plot.ticks.is_empty() {
                "; grey lines: the pantograph under a support"
            } else {
                "; grey lines: the pantograph under a support, ticks: under a dropper"
            });
        }
    } else {
        for (color, p) in passages {
            plot.vlines
                .extend(p.supports.iter().filter(inside).map(|&t| (t, *color)));
        }
        if !plot.vlines.is_empty() {
            plot.x_label
                .push_str("; dashed lines: under a support, in the colour of the line");
        }
    }
}

/// Draws a `snapshots` figure.
pub(super) fn snapshots(
    f: &FigureSpec,
    resolved: &Resolved,
    _table: &ResultTable,
    dir: &Path,
    modes: &ModesCache,
) -> Result<Vec<PathBuf>, StudyError> {
    let FigureSpec::Snapshots {
        file,
        title,
        row,
        times,
        per_figure,
        sources,
    } = f
    else {
        unreachable!("dispatched on the kind")
    };
    let r = select(resolved, std::slice::from_ref(row))?[0];
    let opts = RunOptions {
        snapshot_times: times.clone(),
        snapshot_points: 400,
        ..Default::default()
    };
    let report = simulate_point(&resolved.points[r], modes, &opts)?;
    let spec =
        system_spec(&resolved.points[r].system).map_err(|e| StudyError::Figure(e.to_string()))?;
    let towers: Vec<f64> = build(&spec, modes)
        .map_err(|e| StudyError::Figure(e.to_string()))?
        .modes()
        .catenary()
        .towers()
        .iter()
        .map(|t| t.position)
        .collect();
    let mut paths = Vec::new();
    for (k, chunk) in report.snapshots.chunks((*per_figure).max(1)).enumerate() {
        let mut plot = Plot {
            title: snapshot_title(
                title,
                &chunk
                    .iter()
                    .map(|s| crate::format::round_significant(s.time, 6))
                    .collect::<Vec<_>>(),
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
                points: s
                    .x
                    .iter()
                    .zip(&s.contact_wire)
                    .map(|(&x, &y)| (x, 100.0 * y))
                    .collect(),
                style: Style::Line,
                color: c,
            });
            plot.vlines.extend(s.pantographs.iter().map(|&x| (x, c)));
        }
        paths.push(write_svg(dir, &snapshot_file(file, k), &plot)?);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::plot::{Series, Style};

    fn baseline() -> Catenary {
        let text = include_str!("../../../../studies/systems/baseline.json");
        let spec = pancat_sim::SystemSpec::from_json(text).unwrap();
        Catenary::from_spec(&spec.catenary, "catenary").unwrap()
    }

    #[test]
    fn passages_are_positions_over_speed_from_the_start() {
        let cat = baseline(); // 196.6 m, 3 spans, 6 droppers each
        let v = 170.0 / 3.6;
        let p = passages_of(&cat, -10.0, v);
        let span = 196.6 / 3.0;
        assert_eq!(p.supports.len(), 2);
        for (k, t) in p.supports.iter().enumerate() {
            approx::assert_relative_eq!(*t, ((k + 1) as f64 * span + 10.0) / v, epsilon = 1e-9);
        }
        assert_eq!(p.droppers.len(), 18);
        assert!(p.droppers.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(
            passages_of(&cat, 0.0, 0.0),
            Passages {
                supports: vec![],
                droppers: vec![]
            }
        );
    }

    #[test]
    fn marks_only_inside_the_plotted_times() {
        let series = |color| Series {
            name: String::new(),
            points: vec![(0.0, 1.0), (2.0, 1.0)],
            style: Style::Line,
            color,
        };
        let p = |s: Vec<f64>| Passages {
            supports: s,
            droppers: vec![0.5, 2.5],
        };
        let mut plot = Plot {
            series: vec![series(0), series(1)],
            ..Default::default()
        };
        mark_passages(&mut plot, &[(0, p(vec![1.0, 3.0])), (1, p(vec![1.0, 3.0]))]);
        assert_eq!(
            (plot.towers.clone(), plot.ticks.clone()),
            (vec![1.0], vec![0.5])
        );
        assert!(plot.vlines.is_empty());
        let mut plot = Plot {
            series: vec![series(0), series(1)],
            ..Default::default()
        };
        mark_passages(&mut plot, &[(0, p(vec![1.0])), (1, p(vec![1.5, 2.5]))]);
        assert_eq!(plot.vlines, vec![(1.0, 0), (1.5, 1)]);
        assert!(plot.towers.is_empty() && plot.ticks.is_empty());
    }
}
