//! The unilateral contact between a pantograph's shoe and the contact wire.
//!
//! The shoe is a spring K_s between the head and the wire. In the static
//! state it is compressed by F_0/K_s. With y_h the head's and y_cat the
//! wire's displacement at the contact point (both from that state, up), the
//! compression force is `F_0 + K_s (y_h − y_cat)`; the contact force is that
//! value when positive and zero otherwise: the shoe can push on the wire but
//! never pull it (loss of contact). Contact is regained as soon as the
//! compression is positive again.
//!
//! # How the integrator treats the switch
//! The law `max(0, ·)` is evaluated inside every right-hand-side call of
//! RK4, with no event location. It is *continuous* in the state (only its
//! slope jumps), so RK4 keeps its accuracy away from the switch and loses
//! order only in the one step that straddles it, where the local error is
//! O(K_s·Δy·dt) instead of O(dt⁵). With the thesis's 1 ms step the head
//! moves a few micrometres in a step, and the test
//! `contact_force_converges_with_step` shows ΔF changing by well under 0.1%
//! when dt is halved, losses of contact included — accurate enough for
//! every quantity reported. Separation times are located between steps by
//! linear interpolation of the compression (see [`crate::metrics`]).

use crate::lanes::Real;

/// Compression force of the shoe spring (negative when it would be in tension), N.
#[inline(always)]
pub fn compression(uplift_force: f64, shoe_stiffness: f64, y_head: f64, y_cat: f64) -> f64 {
    compression_of(uplift_force, shoe_stiffness, y_head, y_cat)
}

/// [`compression`] over any [`Real`] (a batch's runs lane by lane).
#[inline(always)]
pub(crate) fn compression_of<T: Real>(
    uplift_force: T,
    shoe_stiffness: T,
    y_head: T,
    y_cat: T,
) -> T {
    uplift_force + shoe_stiffness * (y_head - y_cat)
}

/// The contact force: the compression when positive, else 0 (loss of contact), N.
#[inline(always)]
pub fn contact_force(compression: f64) -> f64 {
    contact_force_of(compression)
}

/// [`contact_force`] over any [`Real`].
#[inline(always)]
pub(crate) fn contact_force_of<T: Real>(compression: T) -> T {
    compression.max(T::splat(0.0))
}
