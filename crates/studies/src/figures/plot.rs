//! A small line-plot description and its SVG rendering with plotters:
//! the one drawing layer of pancat's figures (the studies' and `pancat
//! freq --plot`'s). A [`Plot`] is one panel; [`render`] draws one,
//! [`render_panels`] stacks several under one title (a Bode figure).
//! What a new kind of mark needs: a field on [`Plot`] (positions in the
//! axis's unit) and its drawing in `chart`.

use plotters::coord::combinators::{BindKeyPoints, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::StudyError;

/// A drawing error, as a figure error.
fn figure(e: impl std::fmt::Display) -> StudyError {
    StudyError::Figure(e.to_string())
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Filled circles (e.g. the thesis's values).
    Markers,
    /// A solid line with an open circle at each point (computed points
    /// joined, e.g. a convergence sweep).
    LineMarkers,
}

/// One series of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// Palette index.
    pub color: usize,
}

/// A plot: axes, series, vertical marker lines.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// X axis label, with its unit.
    pub x_label: String,
    /// Y axis label, with its unit.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Vertical dashed lines (x, palette index): pantograph positions.
    pub vlines: Vec<(f64, usize)>,
    /// Vertical dark grey lines: towers (supports).
    pub towers: Vec<f64>,
    /// Short grey ticks up from the x axis: droppers.
    pub ticks: Vec<f64>,
    /// X range to show at least (e.g. the same range on stacked panels).
    pub x_include: Vec<f64>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Y range to show at least (e.g. to include 0).
    pub y_include: Vec<f64>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The palette colour `i` (cycling).
fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn tick(v: f64) -> String {
    if v.abs() < 1e-9 {
        return "0".into();
    }
    let a = v.abs();
    let s = if !(1e-3..1e6).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    };
    // Trim trailing zeros of a decimal part.
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A tick-label formatter.
type Formatter<'a> = dyn Fn(&f64) -> String + 'a;

/// Labels of a logarithmic axis: only 1, 2 and 5 times a power of ten,
/// each once.
#[derive(Default)]
struct LogTicks {
    shown: std::cell::RefCell<Vec<String>>,
}

impl LogTicks {
    fn label(&self, v: f64) -> String {
        if v.is_nan() || v <= 0.0 {
            return String::new();
        }
        let decade = 10f64.powf(v.log10().floor());
        let m = v / decade;
        let nice = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .any(|n| (m - n).abs() < 0.02 * n);
        if !nice {
            return String::new();
        }
        let text = tick(crate::format::round_significant(v, 2));
        let mut shown = self.shown.borrow_mut();
        if shown.contains(&text) {
            return String::new();
        }
        shown.push(text.clone());
        text
    }
}

fn bounds(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        return (lo / 1.3, hi * 1.3);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let d = hi.abs().max(1.0) * 0.05;
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// The smallest and largest value (positive ones on a log axis), padded
/// a little on a log axis only.
fn extent(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || hi <= lo {
        return bounds([lo, hi].into_iter(), log);
    }
    if log {
        (lo / 1.05, hi * 1.05)
    } else {
        (lo, hi)
    }
}

/// Renders `plot` to an SVG document.
pub fn render(plot: &Plot) -> Result<String, StudyError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (900, 540)).into_drawing_area();
        root.fill(&WHITE).map_err(figure)?;
        panel(&root, plot)?;
        root.present().map_err(figure)?;
    }
    Ok(buf)
}

/// Renders `panels` one above the other, `height` pixels each, under
/// `title` (the panels' own titles are drawn too, when not empty).
pub fn render_panels(title: &str, panels: &[Plot], height: u32) -> Result<String, StudyError> {
    let mut buf = String::new();
    {
        let n = panels.len().max(1);
        let size = (900, height * n as u32 + 40);
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(figure)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(figure)?;
        for (area, plot) in root.split_evenly((n, 1)).iter().zip(panels) {
            panel(area, plot)?;
        }
        root.present().map_err(figure)?;
    }
    Ok(buf)
}

/// Draws one panel into `area`.
fn panel(area: &DrawingArea<SVGBackend<'_>, Shift>, plot: &Plot) -> Result<(), StudyError> {
    let root = area;
    let xs = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let xs = xs
        .chain(plot.vlines.iter().map(|v| v.0))
        .chain(plot.x_include.iter().copied());
    let (x0, x1) = extent(xs, plot.log_x);
    let ys = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1));
    let (y0, y1) = bounds(ys.chain(plot.y_include.iter().copied()), plot.log_y);
    // Headroom for the legend, top right.
    let rows = plot.series.len() as f64;
    let room = (0.06 + 0.045 * rows).min(0.45);
    let y1 = if plot.log_y {
        y1 * (y1 / y0).powf(room)
    } else {
        y1 + room * (y1 - y0)
    };
    match (plot.log_x, plot.log_y) {
        (false, false) => chart(root, plot, x0..x1, y0..y1),
        (true, false) => chart(root, plot, log_axis(x0, x1), y0..y1),
        (false, true) => chart(root, plot, x0..x1, log_axis(y0, y1)),
        (true, true) => chart(root, plot, log_axis(x0, x1), log_axis(y0, y1)),
    }
}

/// A logarithmic axis from `lo` to `hi` (> 0) with grid lines at 1, 2
/// and 5 times each power of ten inside it (only the powers when it spans
/// more than four decades), and light ones at 1…9 times them: labels below
/// the first power of ten too (0.5 on 0.5–10 Hz), which plotters' own log
/// axis leaves out.
fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let (mut bold, mut light) = (Vec::new(), Vec::new());
    let first = lo.log10().floor() as i32;
    let last = hi.log10().ceil() as i32;
    let nice: &[f64] = if last - first > 4 {
        &[1.0]
    } else {
        &[1.0, 2.0, 5.0]
    };
    for e in first..=last {
        for m in 1..10 {
            // m·10^e, correctly rounded (0.3, not 3 × 0.1).
            let v = if e < 0 {
                f64::from(m) / 10f64.powi(-e)
            } else {
                f64::from(m) * 10f64.powi(e)
            };
            if (lo..=hi).contains(&v) {
                light.push(v);
                if nice.contains(&f64::from(m)) {
                    bold.push(v);
                }
            }
        }
    }
    (lo..hi)
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

fn chart<X, Y>(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    plot: &Plot,
    x: X,
    y: Y,
) -> Result<(), StudyError>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let err = |e: DrawingAreaErrorKind<std::io::Error>| figure(e);
    let mut builder = ChartBuilder::on(root);
    if !plot.title.is_empty() {
        builder.caption(&plot.title, ("sans-serif", 20));
    }
    let mut c = builder
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    let fmt = |v: &f64| tick(*v);
    let log_x = LogTicks::default();
    let log_y = LogTicks::default();
    let fx = |v: &f64| log_x.label(*v);
    let fy = |v: &f64| log_y.label(*v);
    let fx: &Formatter = if plot.log_x { &fx } else { &fmt };
    let fy: &Formatter = if plot.log_y { &fy } else { &fmt };
    c.configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_label_formatter(fx)
        .y_label_formatter(fy)
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    let (ylo, yhi) = {
        let r = c.plotting_area().get_y_range();
        (r.start, r.end)
    };
    for &t in &plot.towers {
        c.draw_series(std::iter::once(PathElement::new(
            vec![(t, ylo), (t, yhi)],
            RGBColor(110, 110, 110).stroke_width(1),
        )))
        .map_err(err)?;
    }
    if !plot.ticks.is_empty() {
        let top = if plot.log_y {
            ylo * (yhi / ylo).powf(0.03)
        } else {
            ylo + 0.03 * (yhi - ylo)
        };
        c.draw_series(plot.ticks.iter().map(|&t| {
            PathElement::new(
                vec![(t, ylo), (t, top)],
                RGBColor(120, 120, 120).stroke_width(1),
            )
        }))
        .map_err(err)?;
    }
    for &(xv, k) in &plot.vlines {
        c.draw_series(DashedLineSeries::new(
            vec![(xv, ylo), (xv, yhi)],
            6,
            4,
            color(k).stroke_width(1),
        ))
        .map_err(err)?;
    }
    for s in &plot.series {
        let col = color(s.color);
        match s.style {
            Style::Line => c
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    col.stroke_width(2),
                ))
                .map_err(err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                }),
            Style::Dashed => c
                .draw_series(DashedLineSeries::new(
                    s.points.iter().copied(),
                    8,
                    5,
                    col.stroke_width(2),
                ))
                .map_err(err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 8, y)], col.stroke_width(2))
                }),
            Style::Markers => c
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 5, col.filled())))
                .map_err(err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled())),
            Style::LineMarkers => {
                c.draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    col.stroke_width(2),
                ))
                .map_err(err)?;
                c.draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, 3, col.stroke_width(2))),
                )
                .map_err(err)?
                .label(s.name.as_str())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (20, 0)], col.stroke_width(2))
                        + Circle::new((10, 0), 3, col.stroke_width(2))
                })
            }
        };
    }
    if !plot.series.is_empty() {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_an_svg() {
        let plot = Plot {
            title: "t".into(),
            x_label: "time (s)".into(),
            y_label: "force (N)".into(),
            series: vec![
                Series {
                    name: "a".into(),
                    points: vec![(0.0, 1.0), (1.0, 2.0)],
                    style: Style::Line,
                    color: 0,
                },
                Series {
                    name: "b".into(),
                    points: vec![(0.5, 1.5)],
                    style: Style::Markers,
                    color: 1,
                },
            ],
            vlines: vec![(0.5, 0)],
            towers: vec![0.25],
            log_y: true,
            ..Default::default()
        };
        let svg = render(&plot).unwrap();
        assert!(svg.starts_with("<svg"));
        let two = render_panels("both", &[plot.clone(), plot.clone()], 300).unwrap();
        assert_eq!(two.matches("time (s)").count(), 2);
        assert!(svg.contains("time (s)"));
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(20000.0), "20000");
    }

    #[test]
    fn log_axes_have_grid_lines_below_the_first_power_of_ten() {
        let axis = log_axis(0.3, 20.0);
        assert_eq!(axis.bold_points(), &[0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        assert_eq!(axis.light_points().first(), Some(&0.3));
        assert_eq!(axis.light_points().len(), 7 + 9 + 2);
        // Over more than four decades: the powers of ten only.
        assert_eq!(
            log_axis(0.05, 2000.0).bold_points(),
            &[0.1, 1.0, 10.0, 100.0, 1000.0]
        );
    }
}
