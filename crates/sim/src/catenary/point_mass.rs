//! Point masses on either wire: clamps, fittings, a dropper's or steady
//! arm's lumped mass.
//!
//! A mass m (kg) at x on a wire adds m·s sᵀ (s = sin(mπx/L)) to that
//! wire's block of the mass matrix, which then is no longer diagonal, and
//! its weight −m·s per unit downward acceleration to the static load.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::element::{add_to_wire, point_matrix, sines, wire_offset, Element, MassMatrix};
use super::geometry::Catenary;
use crate::error::{invalid, positive, SimError};
use crate::spec::{PointMassSpec, WireName};

/// A validated point mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointMass {
    /// Position from the left end, m.
    pub position: f64,
    /// Mass, kg.
    pub mass: f64,
    /// The wire it is fixed to.
    pub wire: WireName,
}

/// Checks a list of point masses (`field` is its path).
pub(crate) fn from_specs(
    list: &[PointMassSpec],
    length: f64,
    field: &str,
) -> Result<Vec<PointMass>, SimError> {
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let f = format!("{field}[{i}]");
            inside(&format!("{f}.position"), p.position, length)?;
            positive(&format!("{f}.mass"), p.mass)?;
            Ok(PointMass {
                position: p.position,
                mass: p.mass,
                wire: p.wire,
            })
        })
        .collect()
}

/// `position` must lie strictly inside the catenary (the wires are fixed
/// at both ends, where an element would have no effect).
pub(crate) fn inside(field: &str, position: f64, length: f64) -> Result<(), SimError> {
    if position.is_finite() && position > 0.0 && position < length {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!(
                "must lie inside the catenary (0 < position < length = {length} m), got {position}"
            ),
        ))
    }
}

/// The point masses' mass and weight.
pub struct PointMasses;

impl Element for PointMasses {
    fn add_stiffness(&self, _cat: &Catenary, _k: &mut DMatrix<f64>) {}

    fn add_mass(&self, cat: &Catenary, mass: &mut MassMatrix) {
        for wire in [WireName::Messenger, WireName::ContactWire] {
            let points: Vec<(f64, f64)> = cat
                .point_masses
                .iter()
                .filter(|p| p.wire == wire)
                .map(|p| (p.position, p.mass))
                .collect();
            if !points.is_empty() {
                let block = point_matrix(&points, cat.sine_terms, cat.length);
                add_to_wire(mass.full_mut(), wire_offset(wire, cat.sine_terms), &block);
            }
        }
    }

    fn add_load(&self, cat: &Catenary, load: &mut DVector<f64>) {
        let m_terms = cat.sine_terms;
        for p in &cat.point_masses {
            let s = sines(m_terms, cat.length, p.position);
            let offset = wire_offset(p.wire, m_terms);
            for (r, v) in s.iter().enumerate() {
                load[offset + r] -= p.mass * v;
            }
        }
    }
}
