//! Bare taut wires: a messenger and a contact wire with no droppers,
//! towers, bending stiffness or damping ([`taut_wires`]). The sine series
//! is then exact: each wire's modes are its own sine terms, at
//! ω_n = nπ/L·√(T/ρ) ([`frequencies`]); the static stiffness under a
//! point load at a is T L / (a (L − a)) ([`point_load_stiffness`]), which
//! the truncated series approaches as M grows; a point mass on the contact
//! wire has the transcendental frequency equation of
//! [`point_mass_frequency`].

use std::f64::consts::PI;

use crate::spec::CatenarySpec;

/// Length of the wires, m.
pub const LENGTH: f64 = 100.0;
/// Messenger tension (N) and density (kg/m).
pub const MESSENGER: (f64, f64) = (9000.0, 0.3);
/// Contact-wire tension (N) and density (kg/m).
pub const CONTACT_WIRE: (f64, f64) = (12000.0, 1.0);
/// Relative agreement of the computed natural frequencies with
/// [`frequencies`] (the eigen-solver's rounding).
pub const FREQUENCY_TOLERANCE: f64 = 1e-9;

/// The taut wires of `m` sine terms as a catenary description's JSON (to
/// add elements to before reading it).
pub fn taut_wires_json(m: usize) -> serde_json::Value {
    serde_json::json!({
        "length": LENGTH,
        "messenger": {"tension": MESSENGER.0, "density": MESSENGER.1},
        "contact_wire": {"tension": CONTACT_WIRE.0, "density": CONTACT_WIRE.1},
        "sine_terms": m,
        "modes": "all",
        "damping_ratio": 0.0
    })
}

/// The taut wires of `m` sine terms, every mode kept.
pub fn taut_wires(m: usize) -> CatenarySpec {
    serde_json::from_value(taut_wires_json(m)).expect("the taut wires' JSON is a catenary")
}

/// The exact natural frequencies of the `m`-term taut wires, rad/s, all 2M
/// in ascending order: kπ/L·√(T/ρ), k = 1..M, for each wire.
pub fn frequencies(m: usize) -> Vec<f64> {
    let mut exact: Vec<f64> = [MESSENGER, CONTACT_WIRE]
        .iter()
        .flat_map(|&(t, rho)| (1..=m).map(move |k| k as f64 * PI / LENGTH * (t / rho).sqrt()))
        .collect();
    exact.sort_by(f64::total_cmp);
    exact
}

/// The static stiffness of a taut wire of tension `t` (N) and length `l`
/// (m) under a point load at `a` (m): T L / (a (L − a)), N/m (the
/// deflection is P a (L − a) / (T L)).
pub fn point_load_stiffness(t: f64, l: f64, a: f64) -> f64 {
    t * l / (a * (l - a))
}

/// The lowest natural frequency (rad/s) of a point mass `m` (kg) at `a`
/// (m) on a taut string of tension `t` (N), density `rho` (kg/m) and
/// length `l` (m): the lowest root of m ω² = T k (cot ka + cot k(L − a)),
/// k = ω/c, c = √(T/ρ), by bisection to the last bits; `None` if the root
/// is not bracketed below the cotangents' first pole (it always is for
/// positive inputs).
pub fn point_mass_frequency(t: f64, rho: f64, l: f64, a: f64, m: f64) -> Option<f64> {
    let c = (t / rho).sqrt();
    let g = |w: f64| {
        let k = w / c;
        t * k * (1.0 / (k * a).tan() + 1.0 / (k * (l - a)).tan()) - m * w * w
    };
    // g > 0 near 0; the first pole of the cotangents bounds the root.
    let (mut lo, mut hi) = (1e-9, PI * c / a.max(l - a) * (1.0 - 1e-12));
    if !(g(lo) > 0.0 && g(hi) < 0.0) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The answers' own checks: the frequencies sorted, the lowest the
    /// messenger's; a vanishing point mass leaves the bare wire's
    /// frequency, a heavier one lowers it.
    #[test]
    fn the_answers_are_consistent() {
        let f = frequencies(5);
        assert_eq!(f.len(), 10);
        assert!(f.windows(2).all(|w| w[0] <= w[1]));
        let (t, rho) = CONTACT_WIRE;
        let bare = PI / LENGTH * (t / rho).sqrt();
        let light = point_mass_frequency(t, rho, LENGTH, 37.0, 1e-9).unwrap();
        assert!((light / bare - 1.0).abs() < 1e-9, "{light} vs {bare}");
        let heavy = point_mass_frequency(t, rho, LENGTH, 37.0, 10.0).unwrap();
        assert!(heavy < bare);
        assert_eq!(point_load_stiffness(t, LENGTH, 50.0), 4.0 * t / LENGTH);
        assert!(taut_wires(3).sine_terms == 3);
    }
}
