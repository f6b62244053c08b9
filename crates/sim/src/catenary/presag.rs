//! Pre-sag: the static state of a catenary whose droppers are cut to give
//! the contact wire a target profile under gravity.
//!
//! The target is a parabola of the given depth at the middle of every span
//! (between messenger supports: towers and the fixed ends), zero at the
//! supports. A dropper of stiffness k at x whose length differs by e from
//! the distance between the wires adds the load k·e·[s; −s] (s =
//! sin(mπx/L), messenger terms then contact-wire terms) to the static
//! equilibrium K y = f; a steady arm k at x set at a height e adds k·e·s
//! to the contact wire's terms. With f_g the weight of the wires and point
//! masses under gravity, the offsets of the D droppers and the S steady
//! arms solve the (D + S) × (D + S) system that puts the contact wire on
//! the target at every dropper, s(x_d)ᵀ y_B = −p(x_d), and at the height
//! of its supports (0) at every steady arm. (Without steady arms the wire
//! at a tower hangs where the droppers and its tension put it.)
//!
//! Rules, checked here (errors name `catenary.pre_sag.…`): the depth is
//! below the encumbrance, there are droppers, every dropper is in tension
//! in the static state (droppers cannot push: a profile that needs a
//! pushing dropper is not reachable) and has a positive length
//! (encumbrance + messenger displacement − contact-wire displacement).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::element::sines;
use super::geometry::Catenary;
use crate::error::{invalid, non_negative, positive, SimError};
use crate::spec::PreSagSpec;

/// A validated pre-sag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PreSag {
    /// Depth at midspan, m.
    pub depth: f64,
    /// Encumbrance, m.
    pub encumbrance: f64,
    /// Gravity, m/s².
    pub gravity: f64,
}

/// Checks a pre-sag description (`f` makes a field's path); `sag` is the
/// catenary's `sag`, which a pre-sag replaces.
pub(crate) fn from_spec(
    spec: &PreSagSpec,
    sag: f64,
    has_droppers: bool,
    f: impl Fn(&str) -> String,
) -> Result<PreSag, SimError> {
    if sag != 0.0 {
        return Err(invalid(
            f("pre_sag"),
            format!("give either sag (a scaled gravity load, got {sag} m) or pre_sag, not both"),
        ));
    }
    non_negative(&f("pre_sag.depth"), spec.depth)?;
    positive(&f("pre_sag.encumbrance"), spec.encumbrance)?;
    positive(&f("pre_sag.gravity"), spec.gravity)?;
    if spec.depth >= spec.encumbrance {
        return Err(invalid(
            f("pre_sag.depth"),
            format!(
                "must be less than the encumbrance ({} m), got {}",
                spec.encumbrance, spec.depth
            ),
        ));
    }
    if !has_droppers {
        return Err(invalid(
            f("pre_sag"),
            "needs droppers: the profile is set by the droppers' lengths",
        ));
    }
    Ok(PreSag {
        depth: spec.depth,
        encumbrance: spec.encumbrance,
        gravity: spec.gravity,
    })
}

/// The target contact-wire displacement at `x` (m, negative down): the
/// parabola of the span holding `x`.
pub fn target(cat: &Catenary, depth: f64, x: f64) -> f64 {
    let mut a = 0.0;
    let mut b = cat.length;
    for t in &cat.towers {
        if t.position <= x {
            a = t.position;
        } else {
            b = t.position;
            break;
        }
    }
    -4.0 * depth * (x - a) * (b - x) / ((b - a) * (b - a))
}

/// The static state (generalised coordinates, m) of a pre-sagged
/// catenary under its static load (gravity on the wires and point masses
/// plus the droppers' offsets), and every dropper's static tension, N.
/// `point_load` is the point masses' generalised weight per unit
/// acceleration ([`super::element::Element::add_load`]), `stiffness` the
/// factor of K.
pub(crate) fn static_state(
    cat: &Catenary,
    p: &PreSag,
    point_load: &DVector<f64>,
    stiffness: &super::eigen::StiffnessFactor,
) -> Result<(DVector<f64>, Vec<f64>), SimError> {
    use std::f64::consts::PI;
    let m = cat.sine_terms;
    let l = cat.length;
    let g = p.gravity;
    let mut fg = point_load * g;
    for (w, rho) in [(0, cat.messenger.density), (1, cat.contact_wire.density)] {
        for t in (1..=m).step_by(2) {
            fg[w * m + t - 1] -= g * rho * 2.0 * l / (t as f64 * PI);
        }
    }
    let yg = stiffness.solve(&fg);
    // Unknowns: one length offset per dropper, then one height offset per
    // steady arm; conditions: the target at every dropper, 0 at every arm.
    let d = cat.droppers.len();
    let n = d + cat.steady_arms.len();
    let at: Vec<f64> = cat
        .droppers
        .iter()
        .map(|dr| dr.position)
        .chain(cat.steady_arms.iter().map(|a| a.position))
        .collect();
    let s: Vec<Vec<f64>> = at.iter().map(|&x| sines(m, l, x)).collect();
    let mut b = DMatrix::<f64>::zeros(2 * m, n);
    for (j, dr) in cat.droppers.iter().enumerate() {
        for r in 0..m {
            b[(r, j)] = dr.stiffness * s[j][r];
            b[(m + r, j)] = -dr.stiffness * s[j][r];
        }
    }
    for (i, a) in cat.steady_arms.iter().enumerate() {
        for r in 0..m {
            b[(m + r, d + i)] = a.stiffness * s[d + i][r];
        }
    }
    let u = stiffness.solve_columns(&b);
    let on_b = |y: &[f64], j: usize| -> f64 { (0..m).map(|r| y[m + r] * s[j][r]).sum() };
    let on_a = |y: &[f64], j: usize| -> f64 { (0..m).map(|r| y[r] * s[j][r]).sum() };
    let a = DMatrix::<f64>::from_fn(n, n, |i, j| on_b(u.column(j).as_slice(), i));
    let rhs = DVector::<f64>::from_fn(n, |i, _| {
        let want = if i < d {
            target(cat, p.depth, at[i])
        } else {
            0.0
        };
        want - on_b(yg.as_slice(), i)
    });
    let e = a.lu().solve(&rhs).ok_or_else(|| {
        SimError::Numerical(
            "catenary.pre_sag: the droppers cannot set the profile (singular system)".into(),
        )
    })?;
    let y = &yg + &u * &e;
    let mut tensions = Vec::with_capacity(d);
    for (j, dr) in cat.droppers.iter().enumerate() {
        let (ya, yb) = (on_a(y.as_slice(), j), on_b(y.as_slice(), j));
        let tension = dr.stiffness * (ya - yb - e[j]);
        if tension.is_nan() || tension <= 0.0 {
            return Err(invalid(
                "catenary.pre_sag.depth",
                format!(
                    "not reachable with tension-only droppers: the dropper at {} m would have to push ({:.1} N) to hold the contact wire {:.4} m below its supports",
                    dr.position, tension, -yb
                ),
            ));
        }
        tensions.push(tension);
        let length = p.encumbrance + ya - yb;
        if length.is_nan() || length <= 0.0 {
            return Err(invalid(
                "catenary.pre_sag.depth",
                format!(
                    "the dropper at {} m would have a length of {length:.3} m (messenger {:.3} m, contact wire {:.3} m, encumbrance {} m)",
                    dr.position, ya, yb, p.encumbrance
                ),
            ));
        }
    }
    Ok((y, tensions))
}
