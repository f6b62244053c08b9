//! The catenary as a list of elements, each adding its part to the
//! stiffness matrix K, the mass matrix M and the static load of the
//! sine-series model.
//!
//! Both wires' displacements are sine series of M terms (A.9); the
//! generalised coordinates are `[A_1..A_M, B_1..B_M]` (messenger terms,
//! then contact-wire terms), so K and M are 2M × 2M. An element at
//! position x sees the wire through the basis vector s(x) = sin(mπx/L),
//! m = 1..M: a point spring k on one wire adds k·s sᵀ to that wire's block,
//! a point mass m adds m·s sᵀ to the mass matrix, a weight m·g adds
//! −g·m·s to the load.
//!
//! The elements, in the order they are assembled (the order fixes the
//! rounding of every sum, so the thesis's catenaries give the same bits as
//! before the list existed):
//! 1. the wires: tension, bending and distributed mass ([`super::wires`]);
//! 2. the droppers, springs between the wires ([`super::dropper`]);
//! 3. the towers, messenger supports ([`super::support`]);
//! 4. the steady arms, contact-wire supports with a mass ([`super::support`]);
//! 5. the point masses on either wire, dropper and clamp masses among them
//!    ([`super::point_mass`]).
//!
//! A new element implements [`Element`] (its stiffness, mass and load in
//! the basis above, in SI units), is validated in its own file when the
//! catenary is built (position inside the catenary, values in range, the
//! field named in every error), and is added to [`elements`]. If it adds
//! mass, the mass matrix stops being diagonal and the modes come from the
//! generalised solve ([`super::eigen`]).

use std::ops::{AddAssign, SubAssign};

use nalgebra::{DMatrix, DVector};

use super::basis::zeros;
use super::geometry::Catenary;

/// sin(mθ) and cos(mθ) for m = 1..=M from one `sin_cos` by the angle-addition
/// recurrence (rounding error grows like m·ε: below 1e-12 for M ≤ 1000).
pub(crate) fn sin_cos_series(theta: f64, sin_out: &mut [f64], cos_out: &mut [f64]) {
    let (s1, c1) = theta.sin_cos();
    let (mut s, mut c) = (s1, c1);
    for (so, co) in sin_out.iter_mut().zip(cos_out.iter_mut()) {
        *so = s;
        *co = c;
        let next_s = s * c1 + c * s1;
        c = c * c1 - s * s1;
        s = next_s;
    }
}

/// sin(mπx/L) for m = 1..=M: the basis vector s(x).
pub(crate) fn sines(m_terms: usize, length: f64, x: f64) -> Vec<f64> {
    let mut s = vec![0.0; m_terms];
    let mut c = vec![0.0; m_terms];
    sin_cos_series(std::f64::consts::PI * x / length, &mut s, &mut c);
    s
}

/// Offset of a wire's terms in the generalised coordinates: 0 for the
/// messenger, M for the contact wire.
pub(crate) fn wire_offset(wire: crate::spec::WireName, m_terms: usize) -> usize {
    match wire {
        crate::spec::WireName::Messenger => 0,
        crate::spec::WireName::ContactWire => m_terms,
    }
}

/// Σ_j k_j s(x_j) s(x_j)ᵀ (M × M) over point values `(x_j, k_j)`, as one
/// matrix product.
pub(crate) fn point_matrix(points: &[(f64, f64)], m_terms: usize, length: f64) -> DMatrix<f64> {
    use std::f64::consts::PI;
    let mut s = zeros(m_terms, points.len());
    let mut ks = zeros(m_terms, points.len());
    let mut c = vec![0.0; m_terms];
    for (j, &(x, value)) in points.iter().enumerate() {
        let col = &mut s.as_mut_slice()[j * m_terms..(j + 1) * m_terms];
        sin_cos_series(PI * x / length, col, &mut c);
        for (kv, sv) in ks.as_mut_slice()[j * m_terms..(j + 1) * m_terms]
            .iter_mut()
            .zip(col.iter())
        {
            *kv = value * sv;
        }
    }
    ks * s.transpose()
}

/// Adds `block` to the diagonal block of the wire at `offset` (0 or M).
pub(crate) fn add_to_wire(k: &mut DMatrix<f64>, offset: usize, block: &DMatrix<f64>) {
    let m = block.nrows();
    k.view_mut((offset, offset), (m, m)).add_assign(block);
}

/// Adds `block` as a spring between the two wires: +block on both diagonal
/// blocks, −block on the couplings.
pub(crate) fn add_between_wires(k: &mut DMatrix<f64>, block: &DMatrix<f64>) {
    let m = block.nrows();
    k.view_mut((0, 0), (m, m)).add_assign(block);
    k.view_mut((m, m), (m, m)).add_assign(block);
    k.view_mut((0, m), (m, m)).sub_assign(block);
    k.view_mut((m, 0), (m, m)).sub_assign(block);
}

/// The mass matrix: diagonal for bare wires (ρL/2 per term, A.15), full
/// once an element adds a point mass.
#[derive(Debug, Clone)]
pub enum MassMatrix {
    /// The diagonal, kg.
    Diagonal(DVector<f64>),
    /// The whole matrix, kg.
    Full(DMatrix<f64>),
}

impl MassMatrix {
    /// The matrix as a full one (made full on first use).
    pub fn full_mut(&mut self) -> &mut DMatrix<f64> {
        if let MassMatrix::Diagonal(d) = self {
            *self = MassMatrix::Full(DMatrix::from_diagonal(d));
        }
        match self {
            MassMatrix::Full(m) => m,
            MassMatrix::Diagonal(_) => unreachable!("made full above"),
        }
    }

    /// The diagonal entry of term `r`, kg.
    pub fn diagonal(&self, r: usize) -> f64 {
        match self {
            MassMatrix::Diagonal(d) => d[r],
            MassMatrix::Full(m) => m[(r, r)],
        }
    }
}

/// One part of the catenary.
pub trait Element {
    /// Adds the element's stiffness to `k` (2M × 2M, N/m per unit
    /// generalised coordinate).
    fn add_stiffness(&self, cat: &Catenary, k: &mut DMatrix<f64>);
    /// Adds the element's mass to `mass` (kg). Default: none.
    fn add_mass(&self, _cat: &Catenary, _mass: &mut MassMatrix) {}
    /// Adds the generalised force of the element's own weight under a
    /// downward load of 1 N per kg to `load` (length 2M, N per m/s²), the
    /// wires' distributed weight excepted (integrated exactly by
    /// [`super::Modes`]). Default: none.
    fn add_load(&self, _cat: &Catenary, _load: &mut DVector<f64>) {}
}

/// The catenary's elements in assembly order (see the module docs).
pub fn elements() -> Vec<Box<dyn Element>> {
    vec![
        Box::new(super::wires::Wires),
        Box::new(super::dropper::Droppers),
        Box::new(super::support::Towers),
        Box::new(super::support::SteadyArms),
        Box::new(super::point_mass::PointMasses),
    ]
}

/// The stiffness matrix, the mass matrix and the point weights' load
/// vector (per unit downward acceleration) of a catenary.
pub fn assemble(cat: &Catenary) -> (DMatrix<f64>, MassMatrix, DVector<f64>) {
    let n = 2 * cat.sine_terms;
    let mut k = zeros(n, n);
    let mut mass = MassMatrix::Diagonal(DVector::zeros(n));
    let mut load = DVector::zeros(n);
    for e in elements() {
        e.add_stiffness(cat, &mut k);
        e.add_mass(cat, &mut mass);
        e.add_load(cat, &mut load);
    }
    (k, mass, load)
}
