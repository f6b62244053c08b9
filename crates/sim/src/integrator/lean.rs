//! The driver's steps for one or two pantographs without slack droppers
//! on a path held whole (the thesis's systems, the second-pantograph
//! studies and every search over them): the one-pass step
//! ([`super::onepass`]) with what is fixed for the run — the path's
//! shapes, the layout, whether there is a pre-sag — looked up once
//! ([`Lean`]) instead of at every step, and no test of what cannot happen
//! on the run's own grid (a step off it, a path held a chunk at a time).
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
//! The four-run step in lanes (`lean/lanes.rs`) takes its formulas from
//! the same [`crate::lanes::Real`] functions (the two-mass right-hand side,
//! the wire heights, the contact law) and its pass from the AVX2 pass's
//! operations: a change to the pass must be made there too, or
//! `Lean::lanes_fit` must refuse what it does not take (the test
//! `batched_runs_match_single_runs` compares every run's report).

use std::sync::Arc;

use super::onepass::{self, update_one, update_two, Reduction};
use super::stages::pantograph_rk;
use super::{modal_view, reduce_one, PantScratch, Pass, Rk4};
use crate::arith::MulAdd;
use crate::catenary::basis::{Block, LANES};
use crate::contact;
use crate::lanes::Real;
use crate::pantograph::{Pantograph, Stop, MAX_STATES};
use crate::path::{point_time, PathShapes};
use crate::system::System;

#[cfg(target_arch = "x86_64")]
mod lanes;

/// The most pantographs the lean steps take (the one-pass step's).
const MAX_P: usize = 2;

/// What is fixed for a run of lean steps (from [`Rk4::lean`]).
pub(crate) struct Lean {
    path: Arc<PathShapes>,
    /// Blocks per path point, blocks per pantograph, blocks of modes.
    stride: usize,
    width: usize,
    nb: usize,
    /// Whether the path's points carry the static shape (a pre-sag).
    rest: bool,
    /// Where the pantographs' states start in the state vector.
    off: usize,
    /// Whether every pantograph is a plain two-mass one: then their stages
    /// are values ([`Lean::plain_stages`]).
    plain: bool,
    /// How many blocks past the next step's shapes the step after reads
    /// its own (two path points on), for the pass to prefetch them; 0 (no
    /// prefetch) on a path of at most [`PREFETCH_FROM`] bytes.
    ahead: usize,
}

/// The size of a path (bytes) past which the lean step prefetches its
/// shapes a step ahead ([`super::onepass::update_one`]): measured on an AMD
/// EPYC (Zen 3; alternating runs), a run with M = 400 (a 19 MB path) steps
/// 20 % faster with it, M = 100 (4.8 MB) the same, M = 20 (1 MB) 3 %
/// slower.
const PREFETCH_FROM: usize = 8 << 20;

impl Lean {
    /// The wire height at pantograph `p` for a modal part `modal` at point
    /// `i` of a step's window `pts` (the static shape added with a pre-sag).
    #[inline(always)]
    /// (A run's or, lane by lane, a batch's: the static shape is theirs.)
    fn wire<T: Real>(&self, pts: &[Block], i: usize, p: usize, modal: T) -> T {
        if self.rest {
            modal + T::splat(pts[i * self.stride + (p + 1) * self.width - 1][0])
        } else {
            modal
        }
    }

    /// Pantograph `p`'s stop after a step that ended with its states `s`,
    /// the modal part `start` of the wire height there (the next step's
    /// start) and the stop `stop` ([`Pantograph::update_stops`] with the
    /// contact force there).
    #[inline(always)]
    fn stop_at_end(
        &self,
        pant: &Pantograph,
        pts: &[Block],
        p: usize,
        s: &mut [f64],
        start: f64,
        stop: Stop,
    ) -> Stop {
        let y_cat = self.wire(pts, 2, p, start);
        let compression = contact::compression(pant.uplift_force, pant.shoe_stiffness, s[0], y_cat);
        pant.update_stops(s, contact::contact_force(compression), stop)
    }

    /// Pantograph `p`'s shapes at point `i` of `pts`.
    #[inline(always)]
    fn view<'a>(&self, pts: &'a [Block], i: usize, p: usize) -> &'a [Block] {
        &pts[i * self.stride + p * self.width..][..self.nb]
    }
}

impl Rk4 {
    /// The lean steps' fixed data for `sys` (this integrator's system),
    /// or `None` where the general step must run: more than two
    /// pantographs, slack droppers, fewer than two steps, or a path held a
    /// chunk at a time.
    pub(crate) fn lean(&self, sys: &System) -> Option<Lean> {
        let n_p = sys.pantographs.len();
        if n_p == 0 || n_p > MAX_P || sys.slack.is_some() || sys.steps < 2 {
            return None;
        }
        let path = self.path.whole().filter(|_| self.path.fits(sys))?;
        let large = std::mem::size_of_val(path.data()) > PREFETCH_FROM;
        Some(Lean {
            ahead: if large { 2 * self.path.stride() } else { 0 },
            path,
            stride: self.path.stride(),
            width: self.width,
            nb: self.modal.len(),
            rest: sys.modes.has_static_profile(),
            off: sys.pantograph_offset(0),
            plain: sys.pantographs.iter().all(Pantograph::is_plain_two_mass),
        })
    }
}

/// `y + a·k`, element by element (the RK4 stage state).
#[inline(always)]
fn along<T: Real>(y: &[T; 5], a: T, k: &[T; 5]) -> [T; 5] {
    let mut out = *y;
    for j in 0..5 {
        out[j] = y[j] + a * k[j];
    }
    out
}

/// The RK4 update `y0 + a (k1 + 2 (k2 + k3) + k4)` (a = h/6).
#[inline(always)]
fn rk4_update<T: Real>(y0: &[T; 5], k: [&[T; 5]; 4], a: T) -> [T; 5] {
    let mut out = *y0;
    for j in 0..5 {
        let sum = k[0][j] + T::splat(2.0) * (k[1][j] + k[2][j]);
        out[j] = y0[j] + a * (sum + k[3][j]);
    }
    out
}

/// What a lean step carries from its first half to its second and on to
/// the next step: the pantographs' stages, the stage forces and the dot
/// products over the modes. The driver keeps it as a local (so the
/// compiler may keep it in registers) and hands it back to the
/// integrator with [`Lean::hand_over`].
#[derive(Clone, Copy)]
pub(crate) struct LeanStep {
    pant: [PantScratch; MAX_P],
    /// Stage s's contact force of pantograph p at `f[s][p]`, N.
    f: [[f64; 2]; 4],
    red: Reduction,
    /// Each pantograph's static wire height at the step's start, m.
    rest: [f64; MAX_P],
    /// Whether each pantograph is under the catenary at the step's start.
    under: [bool; MAX_P],
}

impl Default for LeanStep {
    fn default() -> Self {
        LeanStep {
            pant: [PantScratch::default(); MAX_P],
            f: [[0.0; 2]; 4],
            red: Reduction::default(),
            rest: [0.0; MAX_P],
            under: [false; MAX_P],
        }
    }
}

impl LeanStep {
    /// Pantograph `p`'s static wire height at the last begun step's start
    /// (0 without a pre-sag), m: [`Rk4::rest`].
    #[inline(always)]
    pub(crate) fn rest(&self, p: usize) -> f64 {
        self.rest[p]
    }
}

impl Lean {
    /// [`Rk4::begin_n`] at the driver's step `k` (t = k·h) for `k` up to
    /// `steps − 2` (so the path holds the next step's points), from step 0
    /// on with the same `st`; `n_p` pantographs of `ns` states each
    /// (constants where the caller has them). Writes each pantograph's
    /// (wire displacement, compression) at t into `contacts` (`None` off
    /// the catenary).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn begin<F: MulAdd>(
        &self,
        st: &mut LeanStep,
        sys: &System,
        k: usize,
        y: &[f64],
        stops: &[Stop],
        n_p: usize,
        ns: usize,
        contacts: &mut [Option<(f64, f64)>],
    ) {
        let (s, nb, j) = (self.stride, self.nb, 2 * k);
        let pts = &self.path.data()[j * s..(j + 5) * s];
        if k == 0 {
            let (z, zd) = y[..2 * nb * LANES].split_at(nb * LANES);
            let (z, zd) = (z.as_chunks::<LANES>().0, zd.as_chunks::<LANES>().0);
            let view = |i: usize, p: usize| self.view(pts, i, p);
            st.red = match n_p {
                1 => reduce_one::<F>(&modal_view(sys, nb, view, [0, 1, 2]), z, zd),
                _ => onepass::reduce::<F, 2>(&modal_view(sys, nb, view, [0, 1, 2]), z, zd),
            };
        }
        let t = k as f64 * sys.time_step;
        for p in 0..n_p {
            st.rest[p] = self.wire(pts, 0, p, 0.0);
            let pant = &sys.pantographs[p];
            let sc = &mut st.pant[p];
            let from = self.off + p * ns;
            sc.stage[..ns].copy_from_slice(&y[from..from + ns]);
            st.under[p] = sys.under_catenary(sys.position(p, t));
            if !st.under[p] {
                st.f[0][p] = 0.0;
                sc.deriv = [0.0; MAX_STATES];
                contacts[p] = None;
                continue;
            }
            let y_cat = self.wire(pts, 0, p, st.red.start(p));
            let compression =
                contact::compression(pant.uplift_force, pant.shoe_stiffness, sc.stage[0], y_cat);
            let force = contact::contact_force(compression);
            st.f[0][p] = force;
            // (Plain pantographs' first stages are taken with the others.)
            if !self.plain {
                pant.derivatives_n(&sc.stage, force, stops[p], &mut sc.deriv, (ns - 1) / 2);
            }
            contacts[p] = Some((y_cat, compression));
        }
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
        n_p: usize,
        ns: usize,
    ) {
        let under = self.under(sys, k, n_p);
        let dt = sys.time_step;
        let pts = self.points(k);
        let pant_states = &mut y[self.off..];
        if self.plain && ns == 5 {
            self.plain_stages(st, sys, pant_states, stops, pts, n_p, under);
        } else {
            // Written out stage by stage, so that each is compiled for its pass.
            let args = (sys, &mut *pant_states, &*stops, pts, n_p, ns);
            self.stage(st, args, Pass::First, under[0]);
            let args = (sys, &mut *pant_states, &*stops, pts, n_p, ns);
            self.stage(st, args, Pass::Second, under[0]);
            let args = (sys, &mut *pant_states, &*stops, pts, n_p, ns);
            self.stage(st, args, Pass::Third, under[1]);
            let pants = &mut st.pant[..n_p];
            pantograph_rk(Pass::Last, dt / 6.0, sys, pant_states, pants, n_p, ns);
        }
        let nb = self.nb;
        let (modal, _) = y.split_at_mut(self.off);
        let (z, zd) = modal.split_at_mut(nb * LANES);
        let (z, zd) = (z.as_chunks_mut::<LANES>().0, zd.as_chunks_mut::<LANES>().0);
        let view = |i: usize, p: usize| self.view(pts, i, p);
        let ahead = self.ahead;
        // With the next step's shapes given, the next step's sums come back.
        let carried = match n_p {
            1 => {
                let m = modal_view::<1>(sys, nb, view, [0, 1, 2]);
                let next = Some(([view(3, 0)], [view(4, 0)]));
                let shapes = self.path.cross().get(k + 1).copied();
                update_one::<F>(&m, next, z, zd, dt, &st.f, shapes, ahead, &mut st.red)
            }
            _ => {
                let m = modal_view::<2>(sys, nb, view, [0, 1, 2]);
                let next = Some(([view(3, 0), view(3, 1)], [view(4, 0), view(4, 1)]));
                let shapes = self.path.cross_two().get(k + 1);
                update_two::<F>(&m, next, z, zd, dt, &st.f, shapes, ahead, &mut st.red)
            }
        };
        if !carried {
            return;
        }
        // The stops at the step's end (`update_stops` with the carried sums).
        for (p, pant) in sys.pantographs[..n_p].iter().enumerate() {
            if pant.stops.is_none() || !under[1][p] {
                continue;
            }
            let off = self.off + p * ns;
            let s = &mut y[off..off + pant.n_states()];
            stops[p] = self.stop_at_end(pant, pts, p, s, st.red.start(p), stops[p]);
        }
    }

    /// Whether each pantograph is under the catenary at step `k`'s middle
    /// (`[0][p]`) and end (`[1][p]`).
    #[inline(always)]
    fn under(&self, sys: &System, k: usize, n_p: usize) -> [[bool; MAX_P]; 2] {
        let mut under = [[false; MAX_P]; 2];
        for p in 0..n_p {
            for (i, u) in under.iter_mut().enumerate() {
                u[p] =
                    sys.under_catenary(sys.position(p, point_time(2 * k + 1 + i, sys.time_step)));
            }
        }
        under
    }

    /// Step `k`'s window of the path: its start, middle and end and the
    /// next step's middle and end.
    #[inline(always)]
    fn points(&self, k: usize) -> &[Block] {
        let s = self.stride;
        &self.path.data()[2 * k * s..(2 * k + 5) * s]
    }

    /// Plain two-mass pantographs' four stages and their update of
    /// `states` (theirs at the step's start), with the stages as values:
    /// what `pantograph_rk` and the stages do, in the same order, without
    /// the round trips through memory (a wide load of values just stored
    /// one by one waits for them to reach the cache). `under[i][p]`:
    /// whether pantograph p is under the catenary at the step's middle
    /// (i = 0) and end (1).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn plain_stages(
        &self,
        st: &mut LeanStep,
        sys: &System,
        states: &mut [f64],
        stops: &[Stop],
        pts: &[Block],
        n_p: usize,
        under: [[bool; MAX_P]; 2],
    ) {
        let dt = sys.time_step;
        let mut y0 = [[0.0; 5]; MAX_P];
        let mut k1 = [[0.0; 5]; MAX_P];
        for p in 0..n_p {
            let Some(y) = states
                .get(5 * p..5 * p + 5)
                .and_then(|y| y.first_chunk::<5>())
            else {
                return;
            };
            y0[p] = *y;
            if st.under[p] {
                k1[p] = sys.pantographs[p].two_mass_rates(&y0[p], st.f[0][p], stops[p]);
            }
        }
        // Each stage of every pantograph before the next stage of any: a
        // stage's wire heights use the earlier stages' forces of both.
        let mut k2 = [[0.0; 5]; MAX_P];
        for p in 0..n_p {
            let x = along(&y0[p], 0.5 * dt, &k1[p]);
            k2[p] = self.plain_stage(st, sys, stops, pts, p, n_p, 1, under[0][p], &x);
        }
        let mut k3 = [[0.0; 5]; MAX_P];
        for p in 0..n_p {
            let x = along(&y0[p], 0.5 * dt, &k2[p]);
            k3[p] = self.plain_stage(st, sys, stops, pts, p, n_p, 2, under[0][p], &x);
        }
        let mut k4 = [[0.0; 5]; MAX_P];
        for p in 0..n_p {
            let x = along(&y0[p], dt, &k3[p]);
            k4[p] = self.plain_stage(st, sys, stops, pts, p, n_p, 3, under[1][p], &x);
        }
        let a = dt / 6.0;
        for p in 0..n_p {
            let y = rk4_update(&y0[p], [&k1[p], &k2[p], &k3[p], &k4[p]], a);
            states[5 * p..5 * p + 5].copy_from_slice(&y);
        }
    }

    /// A plain pantograph `p`'s stage `stage` (1..=3) at its state `x`: the
    /// contact force (into `st`) and the derivatives.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn plain_stage(
        &self,
        st: &mut LeanStep,
        sys: &System,
        stops: &[Stop],
        pts: &[Block],
        p: usize,
        n_p: usize,
        stage: usize,
        under: bool,
        x: &[f64; 5],
    ) -> [f64; 5] {
        if !under {
            st.f[stage][p] = 0.0;
            return [0.0; 5];
        }
        let pant = &sys.pantographs[p];
        let point = if stage == 3 { 2 } else { 1 };
        let modal = st.red.wire(p, stage, sys.time_step, &st.f, n_p);
        let y_cat = self.wire(pts, point, p, modal);
        let compression = contact::compression(pant.uplift_force, pant.shoe_stiffness, x[0], y_cat);
        let force = contact::contact_force(compression);
        st.f[stage][p] = force;
        pant.two_mass_rates(x, force, stops[p])
    }

    /// One of a step's stages 2 to 4, after `pass` (not the last), for
    /// every pantograph: the RK4 sums and stage states, then each contact
    /// force and the derivatives there (`under[p]`: whether pantograph p
    /// is under the catenary). `args`: the system, the pantographs' states,
    /// the stops, the step's shapes, and the counts of pantographs and of
    /// states of each.
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn stage(
        &self,
        st: &mut LeanStep,
        (sys, pant_states, stops, pts, n_p, ns): (
            &System,
            &mut [f64],
            &[Stop],
            &[Block],
            usize,
            usize,
        ),
        pass: Pass,
        under: [bool; MAX_P],
    ) {
        let dt = sys.time_step;
        let (stage, a, point) = match pass {
            Pass::First => (1, 0.5 * dt, 1),
            Pass::Second => (2, 0.5 * dt, 1),
            _ => (3, dt, 2),
        };
        pantograph_rk(pass, a, sys, pant_states, &mut st.pant[..n_p], n_p, ns);
        for p in 0..n_p {
            let sc = &mut st.pant[p];
            let force = if under[p] {
                let pant = &sys.pantographs[p];
                let modal = st.red.wire(p, stage, dt, &st.f, n_p);
                let y_cat = self.wire(pts, point, p, modal);
                let compression = contact::compression(
                    pant.uplift_force,
                    pant.shoe_stiffness,
                    sc.stage[0],
                    y_cat,
                );
                let force = contact::contact_force(compression);
                pant.derivatives_n(&sc.stage, force, stops[p], &mut sc.deriv, (ns - 1) / 2);
                force
            } else {
                sc.deriv = [0.0; MAX_STATES];
                0.0
            };
            st.f[stage][p] = force;
        }
    }

    /// Hands the run over to the general step at step `k` (the lean steps
    /// took 0..k): the integrator gets the dot products `st` carries, as
    /// the general step would have left them.
    pub(crate) fn hand_over(&self, st: &LeanStep, rk4: &mut Rk4, k: usize) {
        rk4.red = st.red;
        rk4.red_at = (k > 0).then_some(2 * k);
    }
}
