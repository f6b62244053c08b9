//! Supports: towers hold the messenger (a spring to ground, A.43), steady
//! arms (registration arms) hold the contact wire (a spring to ground with
//! the arm's mass lumped on the wire).
//!
//! A support k (N/m) at x adds k·s sᵀ (s = sin(mπx/L)) to its wire's
//! block of K; a steady arm's mass m (kg) adds m·s sᵀ to the contact
//! wire's block of the mass matrix and −m·s to the static load. Two
//! supports of one wire at one point are refused (one of them is a typing
//! error, and together they are one stiffer support).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::element::{add_to_wire, point_matrix, sines, Element, MassMatrix};
use super::geometry::Catenary;
use super::point_mass::inside;
use crate::error::{invalid, non_negative, positive, SimError};
use crate::spec::{SteadyArmLayoutSpec, SteadyArmSpec};

/// A validated steady arm on the contact wire.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyArm {
    /// Position from the left end, m.
    pub position: f64,
    /// Vertical stiffness, N/m.
    pub stiffness: f64,
    /// Mass lumped on the contact wire, kg.
    pub mass: f64,
}

/// A support of one wire on its way into the catenary, with the field to
/// name in an error and its description.
pub(crate) struct Placed<T> {
    /// Position, m.
    pub position: f64,
    /// The support.
    pub item: T,
    /// Field path of its position (explicit) or of the layout key that made it.
    pub field: String,
    /// In words, e.g. `catenary.towers[2]` or `the layout's tower at 55 m`.
    pub what: String,
    /// Whether the user wrote it out (else a layout made it).
    pub explicit: bool,
}

/// Checks the explicit steady arms (`field` is their path).
pub(crate) fn steady_arms(
    list: &[SteadyArmSpec],
    length: f64,
    field: &str,
) -> Result<Vec<Placed<SteadyArm>>, SimError> {
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            let f = format!("{field}[{i}]");
            inside(&format!("{f}.position"), s.position, length)?;
            positive(&format!("{f}.stiffness"), s.stiffness)?;
            non_negative(&format!("{f}.mass"), s.mass)?;
            Ok(Placed {
                position: s.position,
                item: SteadyArm {
                    position: s.position,
                    stiffness: s.stiffness,
                    mass: s.mass,
                },
                field: format!("{f}.position"),
                what: f,
                explicit: true,
            })
        })
        .collect()
}

/// Checks a layout's steady arm and puts one at every tower position.
pub(crate) fn layout_steady_arms(
    spec: &SteadyArmLayoutSpec,
    towers: &[f64],
    field: &str,
) -> Result<Vec<Placed<SteadyArm>>, SimError> {
    positive(&format!("{field}.stiffness"), spec.stiffness)?;
    non_negative(&format!("{field}.mass"), spec.mass)?;
    Ok(towers
        .iter()
        .map(|&position| Placed {
            position,
            item: SteadyArm {
                position,
                stiffness: spec.stiffness,
                mass: spec.mass,
            },
            field: field.to_string(),
            what: format!("the layout's steady arm at {position} m"),
            explicit: false,
        })
        .collect())
}

/// Sorts the supports of one wire (`wire`, in words) by position and
/// refuses two at one point (closer than 10⁻⁹ of the length), naming the
/// explicit one of the two (else the later).
pub(crate) fn sorted_distinct<T>(
    mut list: Vec<Placed<T>>,
    length: f64,
    wire: &str,
) -> Result<Vec<T>, SimError> {
    list.sort_by(|a, b| a.position.total_cmp(&b.position));
    for pair in list.windows(2) {
        if pair[1].position - pair[0].position <= 1e-9 * length {
            let (named, other) = if pair[1].explicit || !pair[0].explicit {
                (&pair[1], &pair[0])
            } else {
                (&pair[0], &pair[1])
            };
            return Err(invalid(
                named.field.clone(),
                format!(
                    "two supports of the {wire} at one point: {} m is also where {} is",
                    named.position, other.what
                ),
            ));
        }
    }
    Ok(list.into_iter().map(|p| p.item).collect())
}

/// The towers' stiffness (messenger supports).
pub struct Towers;

impl Element for Towers {
    fn add_stiffness(&self, cat: &Catenary, k: &mut DMatrix<f64>) {
        if cat.towers.is_empty() {
            return;
        }
        let points: Vec<(f64, f64)> = cat
            .towers
            .iter()
            .map(|t| (t.position, t.stiffness))
            .collect();
        add_to_wire(k, 0, &point_matrix(&points, cat.sine_terms, cat.length));
    }
}

/// The steady arms' stiffness, mass and weight (contact-wire supports).
pub struct SteadyArms;

impl Element for SteadyArms {
    fn add_stiffness(&self, cat: &Catenary, k: &mut DMatrix<f64>) {
        if cat.steady_arms.is_empty() {
            return;
        }
        let points: Vec<(f64, f64)> = cat
            .steady_arms
            .iter()
            .map(|s| (s.position, s.stiffness))
            .collect();
        let m = cat.sine_terms;
        add_to_wire(k, m, &point_matrix(&points, m, cat.length));
    }

    fn add_mass(&self, cat: &Catenary, mass: &mut MassMatrix) {
        let points: Vec<(f64, f64)> = cat
            .steady_arms
            .iter()
            .filter(|s| s.mass > 0.0)
            .map(|s| (s.position, s.mass))
            .collect();
        if !points.is_empty() {
            let m = cat.sine_terms;
            add_to_wire(mass.full_mut(), m, &point_matrix(&points, m, cat.length));
        }
    }

    fn add_load(&self, cat: &Catenary, load: &mut DVector<f64>) {
        let m = cat.sine_terms;
        for s in cat.steady_arms.iter().filter(|s| s.mass > 0.0) {
            for (r, v) in sines(m, cat.length, s.position).iter().enumerate() {
                load[m + r] -= s.mass * v;
            }
        }
    }
}
