//! The chain's equations of motion: what the integrator steps.
//!
//! For state `s = [y_1, ẏ_1, …, y_n, ẏ_n, y_s]` and contact force F_c:
//!
//! ```text
//! L_i     = link i's force on mass i (i < n − 1; LinkElements::force_between)
//! L_{n−1} = F_act − (ground link; LinkElements::force_to_ground) − K_sf (y_n − y_s)
//!           (actuator and series suspension on the bottom mass)
//! m_1 ÿ_1 = (F_0 − F_c) + L_0
//! m_j ÿ_j = L_j − L_{j−1}                                  (j > 1)
//!           (ÿ_j: the net force times 1/m_j, stored once per pantograph)
//! B_sf ẏ_s = K_sf (y_a − y_s)                              (a: the mass it holds;
//!           ẏ_s as (K_sf / B_sf)(y_a − y_s), the rate stored once)
//! τ Ḟ_act = F_cmd − F_act,  F_cmd = −(Σ g_k x_k + g_F F_act)  (actuator lag only)
//! ```
//!
//! plus F_act and the series spring on the mass they attach to when that is
//! not the bottom one. With a stop engaged on link k, masses k and k + 1
//! move as one body. The sums are written in the order of the original
//! two-mass code, so that a two-mass pantograph's numbers are unchanged to
//! the bit; absent parts (no feedback, no series suspension) enter as exact
//! zeros. Every function takes
//! the number of masses `n` as an argument: callers that know it as a
//! constant (the integrator's specialisations) get loops the compiler
//! unrolls.

// Loops over masses index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use super::element::LinkLaw;
use super::{Pantograph, Stop, MAX_MASSES};
use crate::lanes::{Lanes, Real, WIDTH};

/// A plain two-mass pantograph's right-hand side
/// ([`Pantograph::two_mass_rates`]) over any [`Real`]: one pantograph's,
/// or several runs' lane by lane ([`crate::lanes`]), with its frame
/// feedback's actuator force ([`TwoMassLaw::actuator`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct TwoMassLaw<T> {
    head: LinkLaw<T>,
    frame: LinkLaw<T>,
    series_k: T,
    series_rate: T,
    /// Whether there is a series suspension (the same in every lane).
    pub(crate) has_series: bool,
    /// F_0, N.
    pub(crate) uplift_force: T,
    /// K_s, N/m.
    pub(crate) shoe_stiffness: T,
    inv_mass: [T; 2],
    total_mass: T,
    /// Whether the pantograph is active (the same in every lane), and its
    /// gains on y_1, ẏ_1, y_2, ẏ_2 (0 when passive).
    active: bool,
    gains: [T; 4],
}

impl<T: Real> TwoMassLaw<T> {
    /// The actuator force F_act = −Σ g_k s_k of an active pantograph at
    /// the state `s` (0 when passive), N: [`Pantograph::actuator_force`]'s
    /// operations in its order.
    #[inline(always)]
    pub(crate) fn actuator(&self, s: &[T; 5]) -> T {
        if !self.active {
            return T::splat(0.0);
        }
        let g = &self.gains;
        let mut acc = g[0] * s[0];
        for k in 1..4 {
            acc = acc + g[k] * s[k];
        }
        -acc
    }

    /// The rates at the state `s` (`y_1, ẏ_1, y_2, ẏ_2, y_s`) under the
    /// contact force `contact_force` (N) and the actuator force `act` (N),
    /// with a stop `engaged` or not: the same operations on the same
    /// values in the same order as [`Pantograph::derivatives`] for such a
    /// pantograph.
    #[inline(always)]
    pub(crate) fn rates(&self, s: &[T; 5], contact_force: T, act: T, engaged: T::Mask) -> [T; 5] {
        let l0 = self.head.force_between(s[0] - s[2], s[1] - s[3]);
        // The series spring on the frame (K_sf = 0 without one).
        let l1 = self.frame.force_to_ground(act, s[2], s[3]) - self.series_k * (s[2] - s[4]);
        let head_external = self.uplift_force - contact_force;
        let mut out = [
            s[1],
            (head_external + l0) * self.inv_mass[0],
            s[3],
            (l1 - l0) * self.inv_mass[1],
            if self.has_series {
                self.series_rate * (s[2] - s[4])
            } else {
                T::splat(0.0)
            },
        ];
        if T::any(engaged) {
            // A two-mass pantograph's stops are on its one inner link.
            let a = (head_external + l1) / self.total_mass;
            out[1] = T::select(engaged, a, out[1]);
            out[3] = T::select(engaged, a, out[3]);
        }
        out
    }
}

impl TwoMassLaw<Lanes> {
    /// Lane `c` is `laws[c]`, or `None` where they differ in whether they
    /// have a series suspension or are active.
    #[inline(always)]
    pub(crate) fn gather(laws: &[TwoMassLaw<f64>; WIDTH]) -> Option<Self> {
        let (has_series, active) = (laws[0].has_series, laws[0].active);
        if laws
            .iter()
            .any(|l| l.has_series != has_series || l.active != active)
        {
            return None;
        }
        macro_rules! l {
            ($($f:tt)+) => {
                Lanes::from_fn(|c| laws[c].$($f)+)
            };
        }
        Some(TwoMassLaw {
            head: LinkLaw::gather(std::array::from_fn(|c| laws[c].head)),
            frame: LinkLaw::gather(std::array::from_fn(|c| laws[c].frame)),
            series_k: l!(series_k),
            series_rate: l!(series_rate),
            has_series,
            uplift_force: l!(uplift_force),
            shoe_stiffness: l!(shoe_stiffness),
            inv_mass: [l!(inv_mass[0]), l!(inv_mass[1])],
            total_mass: l!(total_mass),
            active,
            gains: [l!(gains[0]), l!(gains[1]), l!(gains[2]), l!(gains[3])],
        })
    }
}

impl Pantograph {
    /// The actuator force F_act for a state `s`, N (0 when passive; the
    /// lagged state with an actuator lag).
    #[inline(always)]
    pub fn actuator_force(&self, s: &[f64]) -> f64 {
        if self.has_lag() {
            s[2 * self.n + 1]
        } else if self.active {
            self.feedback_n(s, self.n)
        } else {
            0.0
        }
    }

    /// −Σ g_k s_k over the 2n mass states (zero gains when passive).
    #[inline(always)]
    fn feedback_n(&self, s: &[f64], n: usize) -> f64 {
        let mut acc = self.gains[0] * s[0];
        for k in 1..2 * n {
            acc += self.gains[k] * s[k];
        }
        -acc
    }

    /// The link forces L_i on their upper masses (the bottom one's
    /// including the actuator and series spring when they act there), and
    /// the actuator force.
    #[inline(always)]
    fn link_forces(&self, s: &[f64], n: usize) -> ([f64; MAX_MASSES], f64) {
        let mut l = [0.0; MAX_MASSES];
        for i in 0..n - 1 {
            l[i] =
                self.links[i].force_between(s[2 * i] - s[2 * i + 2], s[2 * i + 1] - s[2 * i + 3]);
        }
        let b = n - 1;
        // Passive: 0 (the original code summed zero gains, −Σ 0·x = ±0; the
        // sign of a zero never reaches the state: same bits).
        let act = if self.has_lag() {
            s[2 * n + 1]
        } else if self.active {
            self.feedback_n(s, n)
        } else {
            0.0
        };
        let start = if self.actuator == b { act } else { 0.0 };
        let k = if self.series_mass == b {
            self.series_k
        } else {
            0.0
        };
        l[b] = self.links[b].force_to_ground(start, s[2 * b], s[2 * b + 1])
            - k * (s[2 * b] - s[2 * n]);
        (l, act)
    }

    /// Actuator and series-spring force on mass `j` when they attach to a
    /// mass other than the bottom one.
    #[inline(always)]
    fn upper_force(&self, s: &[f64], n: usize, j: usize, act: f64) -> f64 {
        let a = if self.actuator == j { act } else { 0.0 };
        let k = if self.series_mass == j {
            self.series_k
        } else {
            0.0
        };
        a - k * (s[2 * j] - s[2 * n])
    }

    /// The net force on each mass (free motion), N.
    #[inline(always)]
    fn net_forces(
        &self,
        s: &[f64],
        l: &[f64; MAX_MASSES],
        act: f64,
        head_external: f64,
        n: usize,
    ) -> [f64; MAX_MASSES] {
        let mut force = [0.0; MAX_MASSES];
        force[0] = head_external + l[0];
        for j in 1..n {
            force[j] = l[j] - l[j - 1];
        }
        if self.upper_attachments {
            for j in 0..n - 1 {
                force[j] += self.upper_force(s, n, j, act);
            }
        }
        force
    }

    /// For a stop on link k: the forces on masses k and k + 1 other than
    /// the link's own, and the link's force L_k, N.
    #[inline(always)]
    fn pair_forces(
        &self,
        s: &[f64],
        l: &[f64; MAX_MASSES],
        act: f64,
        head_external: f64,
        n: usize,
        k: usize,
    ) -> (f64, f64) {
        let mut upper = if k == 0 { head_external } else { -l[k - 1] };
        let mut lower = l[k + 1];
        if self.upper_attachments {
            upper += self.upper_force(s, n, k, act);
            if k + 1 < n - 1 {
                lower += self.upper_force(s, n, k + 1, act);
            }
        }
        (upper, lower)
    }

    /// Time derivative of the pantograph state `s` for a contact force
    /// `contact_force` (N). `engaged` is the stop in contact, if any: then
    /// the two masses of its link move as one body. Writes
    /// [`Pantograph::n_states`] values into `out`.
    #[inline(always)]
    pub fn derivatives(&self, s: &[f64], contact_force: f64, engaged: Stop, out: &mut [f64]) {
        self.derivatives_n(s, contact_force, engaged, out, self.n);
    }

    /// [`Pantograph::derivatives`] for a chain of `n` masses (`n` must be
    /// [`Pantograph::n_masses`]; a constant where the caller has one).
    #[inline(always)]
    pub(crate) fn derivatives_n(
        &self,
        s: &[f64],
        contact_force: f64,
        engaged: Stop,
        out: &mut [f64],
        n: usize,
    ) {
        let (l, act) = self.link_forces(s, n);
        let head_external = self.uplift_force - contact_force;
        let force = self.net_forces(s, &l, act, head_external, n);
        for j in 0..n {
            out[2 * j] = s[2 * j + 1];
            out[2 * j + 1] = force[j] * self.inv_mass[j];
        }
        if engaged != Stop::Free {
            let k = self.stops.map_or(0, |st| st.link);
            let (upper, lower) = self.pair_forces(s, &l, act, head_external, n, k);
            let a = (upper + lower) / (self.mass[k] + self.mass[k + 1]);
            out[2 * k + 1] = a;
            out[2 * k + 3] = a;
        }
        // Without a series suspension y_s stays 0 (no division spent on it).
        out[2 * n] = if self.series.is_some() {
            self.series_rate * (s[2 * self.series_mass] - s[2 * n])
        } else {
            0.0
        };
        // The lagged actuator force follows the command (no such state
        // without a lag).
        if self.has_lag() {
            let f = s[2 * n + 1];
            let command = self.feedback_n(s, n) - self.lag_gain * f;
            out[2 * n + 1] = (command - f) / self.lag;
        }
    }

    /// Whether the pantograph is a plain two-mass one: no actuator lag,
    /// and the actuator (if it is active) and the series suspension (if
    /// any) on the frame. Then [`Pantograph::two_mass_rates`] may
    /// stand for [`Pantograph::derivatives`].
    pub(crate) fn is_plain_two_mass(&self) -> bool {
        self.n == 2 && !self.has_lag() && !self.upper_attachments
    }

    /// [`Pantograph::derivatives`] for a plain two-mass pantograph
    /// ([`Pantograph::is_plain_two_mass`]; the thesis's) at the state `s`,
    /// as a value: the same operations on the same values in the same
    /// order, less the tests of what such a pantograph cannot have. The
    /// test `lean_and_general_steps_agree_to_the_bit` compares whole runs.
    #[inline(always)]
    pub(crate) fn two_mass_rates(
        &self,
        s: &[f64; 5],
        contact_force: f64,
        engaged: Stop,
    ) -> [f64; 5] {
        let law = self.two_mass_law();
        law.rates(s, contact_force, law.actuator(s), engaged != Stop::Free)
    }

    /// A plain two-mass pantograph's coefficients as a [`TwoMassLaw`].
    #[inline(always)]
    pub(crate) fn two_mass_law(&self) -> TwoMassLaw<f64> {
        TwoMassLaw {
            head: self.links[0].law(),
            frame: self.links[1].law(),
            series_k: self.series_k,
            series_rate: self.series_rate,
            has_series: self.series.is_some(),
            uplift_force: self.uplift_force,
            shoe_stiffness: self.shoe_stiffness,
            inv_mass: [self.inv_mass[0], self.inv_mass[1]],
            total_mass: self.mass[0] + self.mass[1],
            active: self.active,
            gains: [self.gains[0], self.gains[1], self.gains[2], self.gains[3]],
        }
    }

    /// Applies the stop logic at a step boundary (Appendix B): when the
    /// travel of the stopped link passes a stop, the stop engages with a
    /// plastic impact (common velocity, momentum kept, travel set to the
    /// limit); an engaged stop releases when the force it must carry
    /// changes sign. Returns the new stop state.
    pub fn update_stops(&self, s: &mut [f64], contact_force: f64, engaged: Stop) -> Stop {
        let Some(st) = self.stops else {
            return Stop::Free;
        };
        let k = st.link;
        let (i, j) = (2 * k, 2 * k + 2);
        let (mh, mf) = (self.mass[k], self.mass[k + 1]);
        let mt = mh + mf;
        match engaged {
            Stop::Free => {
                let d = s[i] - s[j];
                let (limit, stop) = if d > st.upper {
                    (st.upper, Stop::Upper)
                } else if d < st.lower {
                    (st.lower, Stop::Lower)
                } else {
                    return Stop::Free;
                };
                let ycm = (mh * s[i] + mf * s[j]) / mt;
                let vcm = (mh * s[i + 1] + mf * s[j + 1]) / mt;
                s[i] = ycm + mf / mt * limit;
                s[j] = ycm - mh / mt * limit;
                s[i + 1] = vcm;
                s[j + 1] = vcm;
                stop
            }
            Stop::Lower | Stop::Upper => {
                // Force the stop exerts on the upper mass:
                // λ = m_k a − (its other forces + the link's force).
                let n = self.n;
                let (l, act) = self.link_forces(s, n);
                let head_external = self.uplift_force - contact_force;
                let (upper, lower) = self.pair_forces(s, &l, act, head_external, n, k);
                let a = (upper + lower) / mt;
                let lambda = mh * a - upper - l[k];
                // The upper stop can only pull the upper mass down (λ ≤ 0), the lower only push it up.
                let holds = match engaged {
                    Stop::Upper => lambda <= 0.0,
                    _ => lambda >= 0.0,
                };
                if holds {
                    engaged
                } else {
                    Stop::Free
                }
            }
        }
    }
}
