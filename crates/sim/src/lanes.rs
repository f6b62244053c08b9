//! Numbers of one run or of several runs at once, for the formulas that a
//! batch of runs ([`crate::run::simulate_batch`]) evaluates lane by lane.
//!
//! [`Real`] is what those formulas ask of a number: the four operations,
//! a minimum and a maximum, and a choice by a condition. It is `f64` for a
//! single run and [`Lanes`] (one `f64` per run, [`WIDTH`] runs) for a
//! batch. Each operation on [`Lanes`] is the `f64` operation lane by lane
//! (IEEE arithmetic is correctly rounded, so each lane gets the bits a run
//! alone would), and the compiler makes vector instructions of them. A
//! formula written once over [`Real`] — the link forces
//! ([`crate::pantograph::LinkLaw`]), the two-mass right-hand side, the
//! contact law, the stages' wire heights — is therefore the one home of
//! that physics for both.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// How many runs a batch takes in the lanes of one [`Lanes`].
pub const WIDTH: usize = 4;

/// A number, or [`WIDTH`] numbers lane by lane (see the module docs).
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A condition: `bool`, or one per lane.
    type Mask: Copy;
    /// `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// [`f64::min`] (lane by lane).
    fn min(self, other: Self) -> Self;
    /// [`f64::max`] (lane by lane).
    fn max(self, other: Self) -> Self;
    /// `self > other` (lane by lane; false where either is NaN).
    fn greater(self, other: Self) -> Self::Mask;
    /// `yes` where `mask` holds, else `no` (lane by lane).
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Whether `mask` holds anywhere.
    fn any(mask: Self::Mask) -> bool;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn greater(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }
}

/// [`WIDTH`] numbers, one per run of a batch.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(align(32))]
pub struct Lanes(pub [f64; WIDTH]);

impl Lanes {
    /// Lane `c` is `f(c)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut out = [0.0; WIDTH];
        for (c, v) in out.iter_mut().enumerate() {
            *v = f(c);
        }
        Lanes(out)
    }

    /// `f` lane by lane.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn map2(self, o: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
        let mut out = [0.0; WIDTH];
        for l in 0..WIDTH {
            out[l] = f(self.0[l], o.0[l]);
        }
        Lanes(out)
    }
}

// On x86-64 the operations are AVX instructions: `Lanes` are only
// computed inside functions compiled for AVX2 and FMA
// ([`crate::arith::has_fma`]), where these inline to one instruction each.
#[cfg(target_arch = "x86_64")]
mod ops {
    use super::Lanes;
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    impl Lanes {
        /// The lanes as an AVX vector.
        #[inline(always)]
        pub(crate) fn m256(self) -> __m256d {
            // SAFETY: the same 32 bytes.
            unsafe { std::mem::transmute::<[f64; 4], __m256d>(self.0) }
        }

        /// An AVX vector as lanes.
        #[inline(always)]
        pub(crate) fn from_m256(a: __m256d) -> Lanes {
            // SAFETY: the same 32 bytes.
            Lanes(unsafe { std::mem::transmute::<__m256d, [f64; 4]>(a) })
        }
    }

    #[inline(always)]
    fn v(a: Lanes) -> __m256d {
        a.m256()
    }

    #[inline(always)]
    fn l(a: __m256d) -> Lanes {
        Lanes::from_m256(a)
    }

    macro_rules! lane_op {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for Lanes {
                type Output = Lanes;
                #[inline(always)]
                fn $f(self, o: Lanes) -> Lanes {
                    // SAFETY: only called where the processor has AVX (see above).
                    l(unsafe { $intr(v(self), v(o)) })
                }
            }
        };
    }
    lane_op!(Add, add, _mm256_add_pd);
    lane_op!(Sub, sub, _mm256_sub_pd);
    lane_op!(Mul, mul, _mm256_mul_pd);
    lane_op!(Div, div, _mm256_div_pd);

    impl Neg for Lanes {
        type Output = Lanes;
        #[inline(always)]
        fn neg(self) -> Lanes {
            // SAFETY: as above; −x flips the sign bit, as for an f64.
            l(unsafe { _mm256_xor_pd(v(self), _mm256_set1_pd(-0.0)) })
        }
    }

    /// [`f64::min`] lane by lane as the compiler lowers it for an `f64`
    /// (so with the same bits, signed zeros included): `o < a ? o : a`,
    /// and `o` where `a` is NaN.
    #[inline(always)]
    pub(super) fn min(a: Lanes, o: Lanes) -> Lanes {
        // SAFETY: as above.
        unsafe {
            let m = _mm256_min_pd(v(o), v(a));
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(v(a), v(a));
            l(_mm256_blendv_pd(m, v(o), nan))
        }
    }

    /// [`f64::max`] lane by lane, as [`min`]: `o > a ? o : a`, and `o`
    /// where `a` is NaN.
    #[inline(always)]
    pub(super) fn max(a: Lanes, o: Lanes) -> Lanes {
        // SAFETY: as above.
        unsafe {
            let m = _mm256_max_pd(v(o), v(a));
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(v(a), v(a));
            l(_mm256_blendv_pd(m, v(o), nan))
        }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod ops {
    use super::Lanes;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    macro_rules! lane_op {
        ($tr:ident, $f:ident, $op:tt) => {
            impl $tr for Lanes {
                type Output = Lanes;
                #[inline(always)]
                fn $f(self, o: Lanes) -> Lanes {
                    self.map2(o, |a, b| a $op b)
                }
            }
        };
    }
    lane_op!(Add, add, +);
    lane_op!(Sub, sub, -);
    lane_op!(Mul, mul, *);
    lane_op!(Div, div, /);

    impl Neg for Lanes {
        type Output = Lanes;
        #[inline(always)]
        fn neg(self) -> Lanes {
            self.map2(self, |a, _| -a)
        }
    }

    pub(super) fn min(a: Lanes, o: Lanes) -> Lanes {
        a.map2(o, f64::min)
    }

    pub(super) fn max(a: Lanes, o: Lanes) -> Lanes {
        a.map2(o, f64::max)
    }
}

impl Real for Lanes {
    type Mask = [bool; WIDTH];
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; WIDTH])
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        ops::min(self, o)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        ops::max(self, o)
    }
    #[inline(always)]
    fn greater(self, other: Self) -> [bool; WIDTH] {
        std::array::from_fn(|l| self.0[l] > other.0[l])
    }
    #[inline(always)]
    fn select(mask: [bool; WIDTH], yes: Self, no: Self) -> Self {
        let mut out = no.0;
        for l in 0..WIDTH {
            if mask[l] {
                out[l] = yes.0[l];
            }
        }
        Lanes(out)
    }
    #[inline(always)]
    fn any(mask: [bool; WIDTH]) -> bool {
        mask.contains(&true)
    }
}
