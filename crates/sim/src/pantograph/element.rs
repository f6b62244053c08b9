//! The elements a link of a lumped pantograph carries, in parallel: a
//! linear spring, a linear (two-way) damper and a one-way damper. This is
//! the one place that knows what a link element is; the chain's
//! right-hand side ([`super::dynamics`]), its assembled matrices
//! ([`super::assembly`]) and the RK4 step limit all ask a
//! [`LinkElements`] for what they need.
//!
//! A link joins an upper mass (nearer the head) to a lower mass or to the
//! ground. Its relative displacement d and velocity v are the upper end's
//! minus the lower end's (the ground's are 0), m and m/s; the force it puts
//! on its upper end is returned by [`LinkElements::force_between`] or
//! [`LinkElements::force_to_ground`], N (the lower end gets the opposite).
//!
//! # Adding a kind of element (an inerter, a friction link, ...)
//! A new element must provide, here:
//! 1. its coefficient(s) as a field of [`LinkElements`], with its rule in
//!    [`LinkElements::check`] (and its list in [`crate::spec::LumpedSpec`],
//!    read by [`LinkElements::from_lists`]);
//! 2. its force term in `LinkLaw::force_between` and
//!    `LinkLaw::force_to_ground` (which [`LinkElements`]' forces are,
//!    and a batch of runs evaluates lane by lane), **after** the existing terms, so
//!    that the sums of the existing elements keep their order and the
//!    thesis's numbers their bits;
//! 3. its linearisation about the static equilibrium:
//!    [`LinkElements::linear_stiffness`] and
//!    [`LinkElements::linear_damping`] (what [`super::assembly`] puts in K
//!    and C); an element that adds inertance (an inerter) also makes the
//!    mass matrix non-diagonal, which [`super::assembly`] and the
//!    right-hand side (which divides by the masses) would then have to
//!    solve with;
//! 4. its fastest rate for the step limit, in
//!    [`LinkElements::largest_damping`] (a damper's) or
//!    [`LinkElements::largest_stiffness`] (a spring's).
//!
//! and tests: a closed-form response of a chain carrying it
//! (`tests/lumped.rs`).

use serde::Serialize;

use crate::error::{invalid, non_negative, SimError};
use crate::lanes::{Lanes, Real, WIDTH};

/// The elements of one link, in parallel (SI: N/m, N·s/m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct LinkElements {
    /// Spring, N/m.
    pub stiffness: f64,
    /// Two-way damper, N·s/m.
    pub damping: f64,
    /// Damper acting only while the upper end moves down relative to the
    /// lower one (v < 0), N·s/m.
    pub one_way_damping: f64,
}

impl LinkElements {
    /// Link i's elements from the lists of a [`crate::spec::LumpedSpec`]
    /// (absent lists mean zeros).
    pub fn from_lists(
        i: usize,
        stiffnesses: &[f64],
        dampings: Option<&[f64]>,
        one_way_dampings: Option<&[f64]>,
    ) -> Self {
        LinkElements {
            stiffness: stiffnesses[i],
            damping: dampings.map_or(0.0, |d| d[i]),
            one_way_damping: one_way_dampings.map_or(0.0, |d| d[i]),
        }
    }

    /// Checks the coefficients; `field(list)` names link i's entry of a list
    /// in errors (e.g. `pantographs[0].lumped.dampings[1]`).
    pub fn check(&self, field: impl Fn(&str) -> String) -> Result<(), SimError> {
        non_negative(&field("stiffnesses"), self.stiffness)?;
        non_negative(&field("dampings"), self.damping)?;
        non_negative(&field("one_way_dampings"), self.one_way_damping)?;
        Ok(())
    }

    /// The force on the upper mass of a link between two masses, N:
    /// −B v − K d − B₁ min(v, 0).
    #[inline(always)]
    pub fn force_between(&self, d: f64, v: f64) -> f64 {
        self.law().force_between(d, v)
    }

    /// The force on the bottom mass of its link to the ground, added to
    /// `start` (the actuator force when the actuator acts on the bottom
    /// mass, else 0), N: start − B v − B₁ min(v, 0) − K d. (The terms are
    /// summed in this order, not that of [`LinkElements::force_between`]:
    /// each is the order of the original two-mass code, whose numbers are
    /// kept to the bit.)
    #[inline(always)]
    pub fn force_to_ground(&self, start: f64, d: f64, v: f64) -> f64 {
        self.law().force_to_ground(start, d, v)
    }

    /// The coefficients as a [`LinkLaw`].
    #[inline(always)]
    pub(crate) fn law(&self) -> LinkLaw<f64> {
        LinkLaw {
            damping: self.damping,
            stiffness: self.stiffness,
            one_way_damping: self.one_way_damping,
        }
    }

    /// Stiffness of the linearised link (what it adds to K), N/m.
    pub fn linear_stiffness(&self) -> f64 {
        self.stiffness
    }

    /// Damping of the linearised link (what it adds to C), N·s/m: the
    /// two-way damper only (the one-way damper is non-linear and left out).
    pub fn linear_damping(&self) -> f64 {
        self.damping
    }

    /// The largest damping the link can exert (both dampers acting), N·s/m.
    pub fn largest_damping(&self) -> f64 {
        self.damping + self.one_way_damping
    }

    /// The largest stiffness the link can exert, N/m.
    pub fn largest_stiffness(&self) -> f64 {
        self.stiffness
    }
}

/// A link's force law over any [`Real`]: one run's coefficients, or
/// several runs' lane by lane ([`crate::lanes`]). [`LinkElements`] forces
/// are these; a new element's term goes here (see the module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkLaw<T> {
    pub(crate) damping: T,
    pub(crate) stiffness: T,
    pub(crate) one_way_damping: T,
}

impl<T: Real> LinkLaw<T> {
    /// [`LinkElements::force_between`].
    #[inline(always)]
    pub(crate) fn force_between(&self, d: T, v: T) -> T {
        -self.damping * v - self.stiffness * d - self.one_way_damping * v.min(T::splat(0.0))
    }

    /// [`LinkElements::force_to_ground`].
    #[inline(always)]
    pub(crate) fn force_to_ground(&self, start: T, d: T, v: T) -> T {
        start - self.damping * v - self.one_way_damping * v.min(T::splat(0.0)) - self.stiffness * d
    }
}

impl LinkLaw<Lanes> {
    /// Lane `c` is `laws[c]`.
    #[inline(always)]
    pub(crate) fn gather(laws: [LinkLaw<f64>; WIDTH]) -> Self {
        LinkLaw {
            damping: Lanes::from_fn(|c| laws[c].damping),
            stiffness: Lanes::from_fn(|c| laws[c].stiffness),
            one_way_damping: Lanes::from_fn(|c| laws[c].one_way_damping),
        }
    }
}

/// Checks that a per-link list has one entry per mass; `field` names it.
pub(crate) fn check_length(field: &str, list: &[f64], masses: usize) -> Result<(), SimError> {
    if list.len() != masses {
        return Err(invalid(
            field,
            format!(
                "needs one entry per mass ({masses}: link i joins mass i to mass i + 1, the last joins the bottom mass to the ground), got {}",
                list.len()
            ),
        ));
    }
    Ok(())
}
