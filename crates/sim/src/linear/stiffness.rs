//! The average catenary stiffness k_ave (thesis Section 3.6: "the catenary
//! is modelled as a constant spring whose value is the average catenary
//! stiffness"), for the catenary spring of [`super::LinearModel`].
//!
//! How it is derived here: the supports of the contact wire are the towers
//! and the two fixed ends. The span used is the one between consecutive
//! supports that contains the middle of the catenary (for the thesis's
//! three spans: the middle span, tower to tower, away from the fixed
//! ends). Over it the static point-load stiffness of the contact wire
//! ([`Modes::static_stiffness`], from the full 2M-term stiffness matrix) is
//! sampled at `points` midpoints; k_ave is its arithmetic mean
//! ([`Modes::mean_static_stiffness`]). The harmonic mean (1 / mean
//! compliance) and the extremes are reported beside it.

use serde::Serialize;

use crate::catenary::Modes;
use crate::error::{invalid, SimError};

/// Sample points used by `--catenary-spring auto`.
pub const DEFAULT_STIFFNESS_POINTS: usize = 400;

/// Static stiffness of the contact wire over one span.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpanStiffness {
    /// Span start, m from the catenary's left end.
    pub from: f64,
    /// Span end, m.
    pub to: f64,
    /// Arithmetic mean of the static stiffness over the span: k_ave, N/m.
    pub mean: f64,
    /// Harmonic mean (reciprocal of the mean compliance), N/m.
    pub harmonic_mean: f64,
    /// Lowest sampled stiffness, N/m.
    pub min: f64,
    /// Highest sampled stiffness, N/m.
    pub max: f64,
    /// Number of sample points.
    pub points: usize,
}

/// The span (from, to), m, between consecutive supports (towers or fixed
/// ends) that contains the catenary's midpoint.
pub fn middle_span(modes: &Modes) -> (f64, f64) {
    let cat = &modes.catenary;
    let mid = 0.5 * cat.length;
    let mut supports: Vec<f64> = std::iter::once(0.0)
        .chain(cat.towers.iter().map(|t| t.position))
        .chain(std::iter::once(cat.length))
        .collect();
    supports.sort_by(f64::total_cmp);
    supports
        .windows(2)
        .find(|w| w[0] <= mid && mid <= w[1])
        .map(|w| (w[0], w[1]))
        .unwrap_or((0.0, cat.length))
}

/// The average catenary stiffness over the middle span (see the module
/// doc), sampled at `points` (≥ 1) midpoints.
pub fn average_catenary_stiffness(modes: &Modes, points: usize) -> Result<SpanStiffness, SimError> {
    if points == 0 {
        return Err(invalid("points", "needs at least one sample point"));
    }
    let (from, to) = middle_span(modes);
    let samples: Vec<f64> = (0..points)
        .map(|i| modes.static_stiffness(from + (i as f64 + 0.5) / points as f64 * (to - from)))
        .collect();
    let mean = modes.mean_static_stiffness(from, to, points);
    let compliance = samples.iter().map(|k| 1.0 / k).sum::<f64>() / points as f64;
    let stats = SpanStiffness {
        from,
        to,
        mean,
        harmonic_mean: 1.0 / compliance,
        min: samples.iter().copied().fold(f64::INFINITY, f64::min),
        max: samples.iter().copied().fold(0.0, f64::max),
        points,
    };
    if stats.mean.is_finite() && stats.mean > 0.0 {
        Ok(stats)
    } else {
        Err(SimError::Numerical(format!(
            "average catenary stiffness over [{from}, {to}] m is not finite and positive ({})",
            stats.mean
        )))
    }
}
