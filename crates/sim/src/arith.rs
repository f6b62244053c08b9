//! Multiply–add in the hot loops: fused (one rounding, the processor's FMA
//! instruction) where the processor has it, plain `a·b + c` elsewhere.
//!
//! The loops that matter (the integrator's passes over the modes, the
//! evaluation of the mode shapes along a run's path) are generic over
//! [`MulAdd`] and compiled twice: [`Fused`] inside functions built for
//! AVX2 + FMA (chosen at run time by [`has_fma`]; on aarch64 always), and
//! [`Plain`] for processors without FMA. Both are deterministic; they
//! differ from each other by rounding (one rounding per multiply–add
//! instead of two), so a result is bit for bit reproducible on machines of
//! the same kind, and equal to rounding across kinds.

use crate::catenary::basis::{Block, LANES};

/// How `a·b + c` is rounded.
pub trait MulAdd: Copy {
    /// Whether this is [`Fused`] (only used where [`has_fma`]).
    const FUSED: bool;

    /// a·b + c.
    fn mul_add(a: f64, b: f64, c: f64) -> f64;

    /// a·b + c lane by lane.
    #[inline(always)]
    fn mul_add_block(a: Block, b: Block, c: Block) -> Block {
        std::array::from_fn(|l| Self::mul_add(a[l], b[l], c[l]))
    }

    /// s·b + c lane by lane.
    #[inline(always)]
    fn scale_add(s: f64, b: Block, c: Block) -> Block {
        std::array::from_fn(|l| Self::mul_add(s, b[l], c[l]))
    }
}

/// One rounding: the FMA instruction (only used where the processor has it,
/// else `f64::mul_add` would be a slow library call).
#[derive(Debug, Clone, Copy)]
pub struct Fused;

/// Two roundings: a multiply, then an add.
#[derive(Debug, Clone, Copy)]
pub struct Plain;

impl MulAdd for Fused {
    const FUSED: bool = true;
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

impl MulAdd for Plain {
    const FUSED: bool = false;
    #[inline(always)]
    fn mul_add(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

/// Whether this processor runs the [`Fused`] builds: x86-64 with AVX2 and
/// FMA (detected once, then a cached flag), or aarch64.
#[inline]
pub fn has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(target_arch = "aarch64")]
    {
        true
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        false
    }
}

#[allow(dead_code)]
const _: () = assert!(LANES == 4);
