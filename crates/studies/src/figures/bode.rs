//! Bode figures, as they are read: magnitudes in dB against frequency on
//! a log axis, one panel per kind of transfer function, and below them the
//! phases (unwrapped, degrees) of every curve. The one drawing of a
//! frequency response: the studies' `bode` figures and `pancat freq
//! --plot` both build a [`Bode`] and call [`bode_svg`].
//!
//! A magnitude |G| in unit U is drawn as 20·log10(|G| / 1 U) dB re 1 U;
//! a zero magnitude (−∞ dB) is left out of the line. Phases are unwrapped
//! along each curve ([`pancat_sim::linear::unwrap_phase_deg`]).

use pancat_sim::linear::{unwrap_phase_deg, FreqReport, FrequencyResponse, Gain};

use super::plot::{render_panels, Plot, Series, Style};
use crate::error::StudyError;

/// One transfer function: its gains at increasing frequencies.
#[derive(Debug, Clone)]
pub struct BodeCurve {
    /// Legend entry.
    pub name: String,
    /// (frequency Hz, gain) pairs, frequencies increasing.
    pub points: Vec<(f64, Gain)>,
    /// Reference magnitudes drawn as dots, (Hz, |G| in the panel's unit),
    /// e.g. the thesis's values; empty: none.
    pub reference: Vec<(f64, f64)>,
    /// Legend entry of the reference dots.
    pub reference_name: String,
}

/// The curves of one magnitude panel: transfer functions of one unit.
#[derive(Debug, Clone)]
pub struct BodePanel {
    /// The quantity, e.g. `|F/y_cat|`.
    pub quantity: String,
    /// Its unit, e.g. `N/m`: magnitudes are drawn in dB re 1 of it.
    pub unit: String,
    /// The curves.
    pub curves: Vec<BodeCurve>,
}

/// A Bode figure: magnitude panels, then one phase panel.
#[derive(Debug, Clone)]
pub struct Bode {
    /// Title.
    pub title: String,
    /// The magnitude panels, top to bottom.
    pub panels: Vec<BodePanel>,
}

/// 20·log10(m), dB; `None` when not finite (a zero magnitude).
fn db(m: f64) -> Option<f64> {
    let v = 20.0 * m.log10();
    v.is_finite().then_some(v)
}

/// The magnitude panels and the phase panel of `bode`, as plots.
pub fn bode_plots(bode: &Bode) -> Result<Vec<Plot>, StudyError> {
    let frequencies = bode.panels.iter().flat_map(|p| {
        p.curves.iter().flat_map(|c| {
            c.points
                .iter()
                .map(|q| q.0)
                .chain(c.reference.iter().map(|r| r.0))
        })
    });
    let (lo, hi) = frequencies
        .filter(|f| f.is_finite() && *f > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
    if lo >= hi {
        return Err(StudyError::Figure(
            "a Bode figure needs at least two different positive frequencies".into(),
        ));
    }
    let x_label = "frequency (Hz)".to_string();
    let mut plots = Vec::new();
    let mut phase = Plot {
        x_label: x_label.clone(),
        y_label: "phase (deg)".into(),
        log_x: true,
        x_include: vec![lo, hi],
        ..Default::default()
    };
    let mut color = 0;
    for p in &bode.panels {
        let mut plot = Plot {
            x_label: x_label.clone(),
            y_label: format!("{} (dB re 1 {})", p.quantity, p.unit),
            log_x: true,
            x_include: vec![lo, hi],
            ..Default::default()
        };
        for c in &p.curves {
            plot.series.push(Series {
                name: c.name.clone(),
                points: c
                    .points
                    .iter()
                    .filter_map(|(f, g)| Some((*f, db(g.magnitude)?)))
                    .collect(),
                style: Style::Line,
                color,
            });
            if !c.reference.is_empty() {
                plot.series.push(Series {
                    name: c.reference_name.clone(),
                    points: c
                        .reference
                        .iter()
                        .filter_map(|&(f, m)| Some((f, db(m)?)))
                        .collect(),
                    style: Style::Markers,
                    color,
                });
            }
            let unwrapped = unwrap_phase_deg(c.points.iter().map(|q| q.1.phase_deg));
            phase.series.push(Series {
                name: c.name.clone(),
                points: c.points.iter().map(|q| q.0).zip(unwrapped).collect(),
                style: Style::Line,
                color,
            });
            color += 1;
        }
        plots.push(plot);
    }
    plots.push(phase);
    Ok(plots)
}

/// Height of one panel of a Bode figure, px.
const PANEL_HEIGHT: u32 = 380;

/// `bode` as an SVG document.
pub fn bode_svg(bode: &Bode) -> Result<String, StudyError> {
    render_panels(&bode.title, &bode_plots(bode)?, PANEL_HEIGHT)
}

/// The Bode figure of `pancat freq`: |F/y_cat| (N/m) in one panel, the
/// masses' |y/y_cat| (m/m: head, frame, then `mass 3`, … of a longer
/// chain) in the next, and their phases.
pub fn freq_report_bode(r: &FreqReport) -> Bode {
    let curve = |name: &str, gain: fn(&pancat_sim::linear::FrequencyRow) -> Gain| BodeCurve {
        name: name.into(),
        points: r
            .response
            .rows
            .iter()
            .map(|row| (row.frequency_hz, gain(row)))
            .collect(),
        reference: Vec::new(),
        reference_name: String::new(),
    };
    let mut masses = vec![curve("head", |x| x.head), curve("frame", |x| x.frame)];
    let extra = r.response.rows.first().map_or(0, |x| x.masses.len());
    for k in 2..extra {
        masses.push(BodeCurve {
            name: format!("mass {}", k + 1),
            points: r
                .response
                .rows
                .iter()
                .map(|row| (row.frequency_hz, row.masses[k]))
                .collect(),
            reference: Vec::new(),
            reference_name: String::new(),
        });
    }
    let spring = r
        .catenary_spring
        .map_or_else(|| "none".to_string(), |k| format!("{k:.0} N/m"));
    Bode {
        title: format!(
            "{}: response to the catenary height (catenary spring {spring}, feedback {})",
            r.pantograph,
            if r.feedback { "on" } else { "off" }
        ),
        panels: vec![
            BodePanel {
                quantity: "|F/y_cat|".into(),
                unit: "N/m".into(),
                curves: vec![curve("contact force", |x| x.contact_force)],
            },
            BodePanel {
                quantity: "|y/y_cat|".into(),
                unit: "m/m".into(),
                curves: masses,
            },
        ],
    }
}

/// The contact force of a response as a curve.
pub fn contact_force_curve(name: &str, r: &FrequencyResponse) -> BodeCurve {
    BodeCurve {
        name: name.into(),
        points: r
            .rows
            .iter()
            .map(|row| (row.frequency_hz, row.contact_force))
            .collect(),
        reference: Vec::new(),
        reference_name: String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gain(magnitude: f64, phase_deg: f64) -> Gain {
        Gain {
            magnitude,
            phase_deg,
        }
    }

    fn figure() -> Bode {
        Bode {
            title: "t".into(),
            panels: vec![BodePanel {
                quantity: "|G|".into(),
                unit: "N/m".into(),
                curves: vec![BodeCurve {
                    name: "g".into(),
                    points: vec![
                        (1.0, gain(10.0, 170.0)),
                        (2.0, gain(0.0, -170.0)),
                        (4.0, gain(1000.0, -150.0)),
                    ],
                    reference: vec![(2.0, 100.0)],
                    reference_name: "thesis".into(),
                }],
            }],
        }
    }

    #[test]
    fn magnitudes_in_db_phases_unwrapped() {
        let plots = bode_plots(&figure()).unwrap();
        assert_eq!(plots.len(), 2);
        let (mag, phase) = (&plots[0], &plots[1]);
        assert_eq!(mag.y_label, "|G| (dB re 1 N/m)");
        assert_eq!(phase.y_label, "phase (deg)");
        // 10 N/m → 20 dB, 1000 N/m → 60 dB; the zero magnitude is left out.
        assert_eq!(mag.series[0].points, vec![(1.0, 20.0), (4.0, 60.0)]);
        assert_eq!(mag.series[1].points, vec![(2.0, 40.0)]);
        assert_eq!(mag.series[1].style, Style::Markers);
        assert_eq!(
            phase.series[0].points,
            vec![(1.0, 170.0), (2.0, 190.0), (4.0, 210.0)]
        );
        assert_eq!(mag.series[0].color, phase.series[0].color);
        assert_eq!(mag.x_include, phase.x_include);
        let svg = bode_svg(&figure()).unwrap();
        assert!(svg.contains("dB re 1 N/m") && svg.contains("phase (deg)"));
    }

    #[test]
    fn one_frequency_is_not_a_figure() {
        let mut f = figure();
        f.panels[0].curves[0].points.truncate(1);
        f.panels[0].curves[0].reference.clear();
        assert!(bode_svg(&f).is_err());
    }
}
