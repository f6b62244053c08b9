//! The driver's steps for one pantograph without slack droppers on a path
//! held whole (the thesis's systems and every search over them): the
//! one-pass step ([`super::onepass`]) with what is fixed for the run —
//! the path's shapes, the layout, whether there is a pre-sag — looked up
//! once ([`Lean`]) instead of at every step, and no test of what cannot
//! happen on the run's own grid (a step off it, a second pantograph, a
//! path held a chunk at a time).
//!
//! [`Lean::begin`] and [`Lean::complete`] are [`Rk4::begin_n`] and
//! [`Rk4::complete_n`] for that case: the same operations in the same
//! order, so the same bits (the test `lean_and_general_steps_agree_to_the_bit`
//! in `tests/integrator.rs` compares whole runs). What a step carries to
//! the next is a [`LeanStep`], a local of the driver's loop (so the
//! compiler may keep it in registers); [`Lean::hand_over`] gives it back
//! to the integrator, as the general step would have left it, so that the
//! general step can take over at any step. A plain two-mass pantograph's
//! stages are values ([`Lean::plain_stages`], with
//! [`crate::Pantograph::two_mass_rates`]); any other pantograph's go
//! through [`crate::Pantograph::derivatives`] as in the general step.
//!
//! A new kind of element that the pantograph's stages or the modal pass
//! must see belongs in the functions both steps call
//! ([`crate::Pantograph::derivatives`] and, for the plain two-mass form,
//! [`crate::Pantograph::two_mass_rates`] — or make
//! [`crate::Pantograph::is_plain_two_mass`] refuse a pantograph that has
//! it — and [`super::onepass`]); one that changes what a step does at a
//! point (like slack droppers) must make [`Rk4::lean`] refuse the system.

use std::sync::Arc;

use super::onepass::update_one_inline;
use super::onepass::Reduction;
use super::stages::pantograph_rk;
use super::{modal_view, reduce_one, PantScratch, Pass, Rk4};
use crate::arith::MulAdd;
use crate::catenary::basis::{Block, LANES};
use crate::contact;
use crate::pantograph::{Stop, MAX_STATES};
use crate::path::{point_time, PathShapes};
use crate::system::System;

/// What is fixed for a run of lean steps (from [`Rk4::lean`]).
pub(crate) struct Lean {
    path: Arc<PathShapes>,
    /// Blocks per path point, blocks per pantograph, blocks of modes.
    stride: usize,
    width: usize,
    nb: usize,
    /// Whether the path's points carry the static shape (a pre-sag).
    rest: bool,
    /// Where the pantograph's states start in the state vector.
    off: usize,
    /// Whether the pantograph is a plain two-mass one: then its stages are
    /// values ([`Lean::plain_stages`]).
    plain: bool,
}

impl Lean {
    /// The static wire height at point `i` of a step's window (`pts`), m.
    #[inline(always)]
    fn stat(&self, pts: &[Block], i: usize) -> f64 {
        pts[i * self.stride + self.width - 1][0]
    }

    /// The wire height for a modal part `modal` at point `i` of `pts`.
    #[inline(always)]
    fn wire(&self, pts: &[Block], i: usize, modal: f64) -> f64 {
        if self.rest {
            modal + self.stat(pts, i)
        } else {
            modal
        }
    }
}

impl Rk4 {
    /// The lean steps' fixed data for `sys` (this integrator's system),
    /// or `None` where the general step must run: more than one
    /// pantograph, slack droppers, fewer than two steps, or a path held a
    /// chunk at a time.
    pub(crate) fn lean(&self, sys: &System) -> Option<Lean> {
        if sys.pantographs.len() != 1 || sys.slack.is_some() || sys.steps < 2 {
            return None;
        }
        let path = self.path.whole().filter(|_| self.path.fits(sys))?;
        Some(Lean {
            path,
            stride: self.path.stride(),
            width: self.width,
            nb: self.modal.len(),
            rest: sys.modes.has_static_profile(),
            off: sys.pantograph_offset(0),
            plain: sys.pantographs[0].is_plain_two_mass(),
        })
    }
}

/// `y + a·k`, element by element (the RK4 stage state).
#[inline(always)]
fn along(y: &[f64; 5], a: f64, k: &[f64; 5]) -> [f64; 5] {
    std::array::from_fn(|j| y[j] + a * k[j])
}

/// What a lean step carries from its first half to its second and on to
/// the next step: the pantograph's stages, the stage forces and the dot
/// products over the modes. The driver keeps it as a local (so the
/// compiler may keep it in registers) and hands it back to the
/// integrator with [`Lean::hand_over`].
#[derive(Clone, Copy)]
pub(crate) struct LeanStep {
    pant: PantScratch,
    /// Stage s's contact force at `f[s][0]`, N.
    f: [[f64; 2]; 4],
    red: Reduction,
    /// The static wire height at the step's start, m.
    rest: f64,
    /// Whether the pantograph is under the catenary at the step's start.
    under: bool,
}

impl Default for LeanStep {
    fn default() -> Self {
        LeanStep {
            pant: PantScratch::default(),
            f: [[0.0; 2]; 4],
            red: Reduction::default(),
            rest: 0.0,
            under: false,
        }
    }
}

impl LeanStep {
    /// The static wire height at the last begun step's start (0 without a
    /// pre-sag), m: [`Rk4::rest`].
    #[inline(always)]
    pub(crate) fn rest(&self) -> f64 {
        self.rest
    }
}

impl Lean {
    /// [`Rk4::begin_n`] at the driver's step `k` (t = k·h) for `k` up to
    /// `steps − 2` (so the path holds the next step's points), from step 0
    /// on with the same `st`, and `ns` the pantograph's number of states:
    /// the pantograph's (wire displacement, compression) at t, `None` off
    /// the catenary.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn begin<F: MulAdd>(
        &self,
        st: &mut LeanStep,
        sys: &System,
        k: usize,
        y: &[f64],
        stops: &[Stop],
        ns: usize,
    ) -> Option<(f64, f64)> {
        let (s, nb, j) = (self.stride, self.nb, 2 * k);
        let pts = &self.path.data()[j * s..(j + 5) * s];
        if k == 0 {
            let (z, zd) = y[..2 * nb * LANES].split_at(nb * LANES);
            let (z, zd) = (z.as_chunks::<LANES>().0, zd.as_chunks::<LANES>().0);
            let view = |i: usize, _p: usize| &pts[i * s..][..nb];
            st.red = reduce_one::<F>(&modal_view(sys, nb, view, [0, 1, 2]), z, zd);
        }
        let t = k as f64 * sys.time_step;
        st.rest = self.wire(pts, 0, 0.0);
        let pant = &sys.pantographs[0];
        let sc = &mut st.pant;
        sc.stage[..ns].copy_from_slice(&y[self.off..self.off + ns]);
        st.under = sys.under_catenary(sys.position(0, t));
        if !st.under {
            st.f[0][0] = 0.0;
            sc.deriv = [0.0; MAX_STATES];
            return None;
        }
        let y_cat = self.wire(pts, 0, st.red.start(0));
        let compression =
            contact::compression(pant.uplift_force, pant.shoe_stiffness, sc.stage[0], y_cat);
        let force = contact::contact_force(compression);
        st.f[0][0] = force;
        // (A plain pantograph's first stage is taken with the others.)
        if !self.plain {
            pant.derivatives_n(&sc.stage, force, stops[0], &mut sc.deriv, (ns - 1) / 2);
        }
        Some((y_cat, compression))
    }

    /// [`Rk4::complete_n`] for the step begun by [`Lean::begin`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn complete<F: MulAdd>(
        &self,
        st: &mut LeanStep,
        sys: &System,
        k: usize,
        y: &mut [f64],
        stops: &mut [Stop],
        ns: usize,
    ) {
        let (s, nb, j) = (self.stride, self.nb, 2 * k);
        let dt = sys.time_step;
        let pts = &self.path.data()[j * s..(j + 5) * s];
        let under = |i: usize| sys.under_catenary(sys.position(0, point_time(j + i, dt)));
        let (under_mid, under_end) = (under(1), under(2));
        let pant = &sys.pantographs[0];
        let (modal, pant_states) = y.split_at_mut(self.off);
        let (z, zd) = modal.split_at_mut(nb * LANES);
        let (z, zd) = (z.as_chunks_mut::<LANES>().0, zd.as_chunks_mut::<LANES>().0);
        match pant_states.first_chunk_mut::<5>() {
            Some(y) if self.plain => {
                self.plain_stages(st, sys, y, stops[0], pts, under_mid, under_end)
            }
            _ => {
                // Written out stage by stage, so that each is compiled for its pass.
                self.stage(st, sys, pant_states, stops, pts, Pass::First, ns, under_mid);
                self.stage(
                    st,
                    sys,
                    pant_states,
                    stops,
                    pts,
                    Pass::Second,
                    ns,
                    under_mid,
                );
                self.stage(st, sys, pant_states, stops, pts, Pass::Third, ns, under_end);
                let pants = std::slice::from_mut(&mut st.pant);
                pantograph_rk(Pass::Last, dt / 6.0, sys, pant_states, pants, 1, ns);
            }
        }
        let view = |i: usize, _p: usize| &pts[i * s..][..nb];
        let m = modal_view::<1>(sys, nb, view, [0, 1, 2]);
        let next = Some(([view(3, 0)], [view(4, 0)]));
        let shapes = self.path.cross().get(k + 1).copied();
        // With the next step's shapes given, the next step's sums come back.
        if !update_one_inline::<F>(&m, next, z, zd, dt, &st.f, shapes, &mut st.red) {
            return;
        }
        let r = &st.red;
        // The stops at the step's end (`update_stops` with the carried sums).
        if pant.stops.is_some() && under_end {
            let off = self.off;
            let y_cat = self.wire(pts, 2, r.start(0));
            let compression =
                contact::compression(pant.uplift_force, pant.shoe_stiffness, y[off], y_cat);
            let force = contact::contact_force(compression);
            let e = off + pant.n_states();
            stops[0] = pant.update_stops(&mut y[off..e], force, stops[0]);
        }
    }

    /// A plain two-mass pantograph's four stages and its update of `y`
    /// (its states at the step's start), with the stages as values: what
    /// `pantograph_rk` and the stages do, in the same order, without the
    /// round trips through memory (a wide load of values just stored one
    /// by one waits for them to reach the cache).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn plain_stages(
        &self,
        st: &mut LeanStep,
        sys: &System,
        y: &mut [f64; 5],
        stop: Stop,
        pts: &[Block],
        under_mid: bool,
        under_end: bool,
    ) {
        let dt = sys.time_step;
        let pant = &sys.pantographs[0];
        let y0 = *y;
        let k1 = if st.under {
            pant.two_mass_rates(&y0, st.f[0][0], stop)
        } else {
            [0.0; 5]
        };
        let k2 = self.plain_stage(
            st,
            pant,
            stop,
            pts,
            1,
            under_mid,
            &along(&y0, 0.5 * dt, &k1),
            dt,
        );
        let k3 = self.plain_stage(
            st,
            pant,
            stop,
            pts,
            2,
            under_mid,
            &along(&y0, 0.5 * dt, &k2),
            dt,
        );
        let sum: [f64; 5] = std::array::from_fn(|j| k1[j] + 2.0 * (k2[j] + k3[j]));
        let k4 = self.plain_stage(st, pant, stop, pts, 3, under_end, &along(&y0, dt, &k3), dt);
        let a = dt / 6.0;
        *y = std::array::from_fn(|j| y0[j] + a * (sum[j] + k4[j]));
    }

    /// A plain pantograph's stage `stage` (1..=3) at its state `x`: the
    /// contact force (into `st`) and the derivatives.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn plain_stage(
        &self,
        st: &mut LeanStep,
        pant: &crate::Pantograph,
        stop: Stop,
        pts: &[Block],
        stage: usize,
        under: bool,
        x: &[f64; 5],
        dt: f64,
    ) -> [f64; 5] {
        if !under {
            st.f[stage][0] = 0.0;
            return [0.0; 5];
        }
        let point = if stage == 3 { 2 } else { 1 };
        let modal = st.red.wire(0, stage, dt, &st.f, 1);
        let y_cat = self.wire(pts, point, modal);
        let compression = contact::compression(pant.uplift_force, pant.shoe_stiffness, x[0], y_cat);
        let force = contact::contact_force(compression);
        st.f[stage][0] = force;
        pant.two_mass_rates(x, force, stop)
    }

    /// One of a step's stages 2 to 4, after `pass` (not the last): the
    /// pantograph's RK4 sums and stage state, then its contact force and
    /// derivatives there (`under`: whether it is under the catenary).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &self,
        st: &mut LeanStep,
        sys: &System,
        pant_states: &mut [f64],
        stops: &[Stop],
        pts: &[Block],
        pass: Pass,
        ns: usize,
        under: bool,
    ) {
        let dt = sys.time_step;
        let (stage, a, point) = match pass {
            Pass::First => (1, 0.5 * dt, 1),
            Pass::Second => (2, 0.5 * dt, 1),
            _ => (3, dt, 2),
        };
        pantograph_rk(
            pass,
            a,
            sys,
            pant_states,
            std::slice::from_mut(&mut st.pant),
            1,
            ns,
        );
        let sc = &mut st.pant;
        let force = if under {
            let pant = &sys.pantographs[0];
            let modal = st.red.wire(0, stage, dt, &st.f, 1);
            let y_cat = self.wire(pts, point, modal);
            let compression =
                contact::compression(pant.uplift_force, pant.shoe_stiffness, sc.stage[0], y_cat);
            let force = contact::contact_force(compression);
            pant.derivatives_n(&sc.stage, force, stops[0], &mut sc.deriv, (ns - 1) / 2);
            force
        } else {
            sc.deriv = [0.0; MAX_STATES];
            0.0
        };
        st.f[stage][0] = force;
    }

    /// Hands the run over to the general step at step `k` (the lean steps
    /// took 0..k): the integrator gets the dot products `st` carries, as
    /// the general step would have left them.
    pub(crate) fn hand_over(&self, st: &LeanStep, rk4: &mut Rk4, k: usize) {
        rk4.red = st.red;
        rk4.red_at = (k > 0).then_some(2 * k);
    }
}
