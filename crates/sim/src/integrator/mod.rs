//! Classical fixed-step RK4, arranged around the structure of the model.
//!
//! [`Rk4`] holds only scratch space, sized once for a [`System`]; it steps a
//! plain state vector (layout in [`crate::system`]) in place and never
//! allocates.
//!
//! # How a step is organised
//! The catenary's modal equations are linear and uncoupled, apart from the
//! contact forces F_p φ_i(x_p) that the pantographs apply. So what a stage
//! needs from the N modes is one number per pantograph, the wire
//! displacement Σ φ_i z_i at its contact point. For one or two pantographs
//! without slack droppers every stage's wire displacement is one dot
//! product per pantograph taken at the step's start (the shapes with the
//! stage's displacement in closed form) plus the earlier stages' forces on
//! products of shapes alone, which the path holds, so the
//! pantographs' four stages are solved first and then **one** pass over the
//! modes (four at a time, in [`Block`]s) forms the update and the next
//! step's dot products (`integrator/onepass.rs`). The update there is RK4
//! in closed form (`integrator/propagator.rs`): for a linear oscillator
//! one RK4 step is a fixed linear map of the step's start and of the four
//! stages' forcings, computed once per time step: its forcing weights are
//! the stages' displacement coefficients the dot products use anyway, so a
//! mode reads eight coefficients of its own and two of those, and takes 13
//! multiply–adds for one pantograph with no chain of dependent stages,
//! against 25 in a chain of four (model revision 6). Slack droppers,
//! three or more pantographs and steps off the run's grid take the
//! stage-by-stage passes instead (`integrator/stages.rs`): one pass per stage, which
//! evaluates the stage's modal accelerations, adds them into the update,
//! forms the next stage's modal state and accumulates its wire
//! displacements. Either way a step is O(N) per pantograph, with a fixed
//! cost for the pantographs' stages.
//!
//! The driver's own steps for one or two pantographs (`integrator/lean.rs`:
//! the thesis's systems, every search over them) are the one-pass step
//! with what is fixed for the run looked up once, plain two-mass
//! pantographs' stages kept as values, the products of shapes alone
//! taken from the path ([`crate::path`]), and the pass over the modes as
//! AVX2 intrinsics for two pantographs too (`integrator/onepass/pair.rs`):
//! the same operations in the same order, so the same bits as the step
//! here (the test `lean_and_general_steps_agree_to_the_bit`). A step's
//! speed there is set both by its instruction count (about 1,070 at
//! M = 20; on an Intel core with AVX-512 they ran at about five per cycle,
//! and leaving out the contact monitor's sixty or so made the step 6 %
//! faster; on an AMD Zen 3, leaving out its 79 made it 4 % faster) and by
//! its chain of dependent operations (contact force → acceleration → next
//! stage → the next step's first wire height), so it avoids divisions on
//! that chain (the pantograph multiplies by 1/m) and round trips through
//! memory. On a path too large for the caches the pass prefetches the
//! step after the next's shapes (`integrator/onepass/avx2.rs`,
//! `prefetch`).
//!
//! Four such runs of a search (one plain two-mass pantograph each, all
//! passive or all active without an actuator lag, on one path) can step
//! together, one per lane of the AVX2 instructions
//! (`integrator/lean/lanes.rs`, driven by [`crate::run::simulate_batch`]):
//! the pantographs' stages and the contact once for the four, the pass
//! mode by mode with each run in its lane, each lane the same operations
//! in the same order as its run alone.
//!
//! The mode shapes at the stages' positions are not interpolated: they are
//! the sine series evaluated exactly at the points of the run's path,
//! before the run or a chunk at a time as it proceeds ([`crate::path`]). A
//! step called off the run's time grid evaluates them where it is.
//!
//! The arithmetic is RK4 on [`System::derivatives`], rearranged: the
//! stage-by-stage passes accumulate `y + h/6·k1 + h/3·k2 + h/3·k3 + h/6·k4`
//! stage by stage (so no k is kept), the one pass takes the modes' step in
//! closed form, and every multiply–add is fused where the processor has
//! FMA ([`crate::arith`]). Both agree with textbook RK4 to rounding: the
//! test `fused_steps_match_textbook_rk4` checks 1e-10 of each state's
//! scale over 3000 steps, in every branch of the step; with the closed
//! form the thesis systems' histories lie within 1e-12 to 2e-10 of their
//! scale of the recorded golden digest (`tests/golden.rs`, which holds them
//! to 1e-9).
//!
//! Discrete events are handled at step boundaries: the head–frame stops
//! engage and release there ([`crate::pantograph::Pantograph::update_stops`]);
//! the contact law is continuous and is evaluated inside every stage (see
//! [`crate::contact`] for why that is accurate enough).

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use crate::arith::MulAdd;
use crate::catenary::basis::{aligned, blocks_for, Aligned, Block, LANES};
use crate::pantograph::{Stop, MAX_STATES};
use crate::path::{point_time, PathCursor};
use crate::system::System;

mod lean;
mod onepass;

pub(crate) use lean::{Lean, LeanStep};
mod points;
pub(crate) mod propagator;
mod stages;

use onepass::{modal_view, reduce_one, update_one};
#[cfg(target_arch = "x86_64")]
pub(crate) use onepass::{one_shape_products, two_shape_products};
use points::{dropper_stage, slack_droppers, Shapes, StagePoint};

use stages::{local_states, pantograph_rk, pantograph_stage, stage, update_stops, StageArgs};

/// One pantograph's states or their derivatives (the first
/// [`crate::Pantograph::n_states`] entries are used).
type Pant = [f64; MAX_STATES];

/// Per block of modes: the stage's modal displacements and velocities, and
/// the step's update accumulated so far, for z and ż.
#[derive(Debug, Clone, Copy, Default)]
struct ModalScratch {
    z: Block,
    zd: Block,
    acc_z: Block,
    acc_zd: Block,
}

/// The same for one pantograph (textbook form: few states).
#[derive(Debug, Clone, Copy)]
struct PantScratch {
    stage: Pant,
    deriv: Pant,
    sum: Pant,
    k2: Pant,
}

/// Which RK4 stage a pass evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pass {
    First,
    Second,
    Third,
    Last,
}

/// Scratch space for RK4 on one system: use one `Rk4` per system.
#[derive(Debug, Clone)]
pub struct Rk4 {
    modal: Vec<ModalScratch>,
    pants: Vec<PantScratch>,
    /// Contact force of each pantograph at the current stage, N.
    force: Vec<f64>,
    /// Wire displacement at each pantograph at the current stage, m.
    wire: Vec<f64>,
    /// Static wire displacement at each pantograph at the step's start, m.
    rest: Vec<f64>,
    /// Lane-wise partial sums of the next stage's wire displacements.
    acc: Aligned<Block>,
    contacts: Vec<Option<(f64, f64)>>,
    /// Start, middle and end of the step.
    points: [StagePoint; 3],
    path: PathCursor,
    /// The step's path point (start), or `None` off the run's time grid:
    /// then `own` holds the three points' shapes.
    at: Option<usize>,
    own: Aligned<Block>,
    own_sines: Vec<f64>,
    width: usize,
    /// Slack-dropper candidates (in the order of the stage's
    /// candidates): elongation, modal force coefficient, and the
    /// lane-wise partial sums of the next stage's elongations.
    dwire: Vec<f64>,
    dforce: Vec<f64>,
    dacc: Aligned<Block>,
    /// The one-pass step's dot products ([`onepass`]) and the path point
    /// whose step they are for.
    red: onepass::Reduction,
    red_at: Option<usize>,
    /// Each stage's contact forces (one-pass step), N.
    stage_forces: [[f64; 2]; 4],
}

impl Default for PantScratch {
    fn default() -> Self {
        PantScratch {
            stage: [0.0; MAX_STATES],
            deriv: [0.0; MAX_STATES],
            sum: [0.0; MAX_STATES],
            k2: [0.0; MAX_STATES],
        }
    }
}

/// The specialisations of the step: (pantographs, states of each), where
/// the compiler gets both as constants and unrolls the loops over them.
/// Two-mass (5 states) and three-mass (7) pantographs, one or two of them;
/// anything else runs the general code.
macro_rules! dispatch {
    ($sys:expr, $n_p:expr, |$p:ident, $ns:ident| $body:expr) => {
        match ($n_p, $sys.uniform_states) {
            (1, 5) => {
                let ($p, $ns) = (1, 5);
                $body
            }
            (2, 5) => {
                let ($p, $ns) = (2, 5);
                $body
            }
            (1, 7) => {
                let ($p, $ns) = (1, 7);
                $body
            }
            (2, 7) => {
                let ($p, $ns) = (2, 7);
                $body
            }
            (n, _) => {
                let ($p, $ns) = (n, 0);
                $body
            }
        }
    };
}
pub(crate) use dispatch;

/// Σ a_i b_i over blocks (lane-wise partial sums, then the lanes in a fixed order).
#[inline(always)]
fn dot<F: MulAdd>(a: &[Block], b: &[Block]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; LANES];
    for i in 0..n {
        acc = F::mul_add_block(a[i], b[i], acc);
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

impl Rk4 {
    /// Allocates scratch for `system` (and takes its path's shapes from
    /// its modes' cache, evaluating them if they are not there).
    pub fn new(system: &System) -> Self {
        let p = system.pantographs.len();
        let width = system.modes.basis().width();
        Rk4 {
            modal: vec![ModalScratch::default(); blocks_for(system.n_modes())],
            pants: vec![PantScratch::default(); p],
            force: vec![0.0; p],
            wire: vec![0.0; p],
            rest: vec![0.0; p],
            acc: aligned([0.0; LANES], p),
            contacts: vec![None; p],
            points: std::array::from_fn(|_| StagePoint::new(system)),
            path: PathCursor::new(system),
            at: None,
            own: aligned([0.0; LANES], 3 * p * width),
            own_sines: vec![0.0; system.modes.basis().scratch_len()],
            width,
            dwire: vec![0.0; slack_droppers(system)],
            dforce: vec![0.0; slack_droppers(system)],
            dacc: aligned([0.0; LANES], slack_droppers(system)),
            red: onepass::Reduction::default(),
            red_at: None,
            stage_forces: [[0.0; 2]; 4],
        }
    }

    /// Advances `y` from time `t` by `dt`, with the stop states `stops`
    /// (updated at the end of the step).
    pub fn step(&mut self, sys: &System, t: f64, dt: f64, y: &mut [f64], stops: &mut [Stop]) {
        if crate::arith::has_fma() {
            // SAFETY: the processor has what `step_fused` is compiled for.
            unsafe { self.step_fused(sys, t, dt, y, stops) }
        } else {
            self.step_with::<crate::arith::Plain>(sys, t, dt, y, stops)
        }
    }

    /// [`Rk4::step`] in two halves: the first stage at (`t`, `y`), which
    /// returns each pantograph's (wire displacement, compression) at `t`
    /// (`None` off the catenary); then [`Rk4::complete`] with the same
    /// arguments.
    pub fn begin(
        &mut self,
        sys: &System,
        t: f64,
        y: &[f64],
        stops: &[Stop],
    ) -> &[Option<(f64, f64)>] {
        if crate::arith::has_fma() {
            // SAFETY: the processor has what `begin_fused` is compiled for.
            unsafe { self.begin_fused(sys, t, y, stops) }
        } else {
            let n_p = self.force.len();
            self.begin_n::<crate::arith::Plain>(sys, t, y, stops, n_p, 0, false)
        }
    }

    /// The rest of the step begun by [`Rk4::begin`].
    pub fn complete(&mut self, sys: &System, t: f64, dt: f64, y: &mut [f64], stops: &mut [Stop]) {
        if crate::arith::has_fma() {
            // SAFETY: the processor has what `complete_fused` is compiled for.
            unsafe { self.complete_fused(sys, t, dt, y, stops) }
        } else {
            let n_p = self.force.len();
            self.complete_n::<crate::arith::Plain>(sys, t, dt, y, stops, n_p, 0)
        }
    }

    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    unsafe fn begin_fused(
        &mut self,
        sys: &System,
        t: f64,
        y: &[f64],
        stops: &[Stop],
    ) -> &[Option<(f64, f64)>] {
        let n_p = self.force.len();
        self.begin_n::<crate::arith::Fused>(sys, t, y, stops, n_p, 0, false)
    }

    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    unsafe fn complete_fused(
        &mut self,
        sys: &System,
        t: f64,
        dt: f64,
        y: &mut [f64],
        stops: &mut [Stop],
    ) {
        let n_p = self.force.len();
        self.complete_n::<crate::arith::Fused>(sys, t, dt, y, stops, n_p, 0)
    }

    #[cfg_attr(target_arch = "x86_64", target_feature(enable = "avx2,fma"))]
    unsafe fn step_fused(
        &mut self,
        sys: &System,
        t: f64,
        dt: f64,
        y: &mut [f64],
        stops: &mut [Stop],
    ) {
        self.step_with::<crate::arith::Fused>(sys, t, dt, y, stops)
    }

    #[inline(always)]
    fn step_with<F: MulAdd>(
        &mut self,
        sys: &System,
        t: f64,
        dt: f64,
        y: &mut [f64],
        stops: &mut [Stop],
    ) {
        // The general code (the driver's loop has the specialisations).
        let n_p = self.force.len();
        self.begin_n::<F>(sys, t, y, stops, n_p, 0, false);
        self.complete_n::<F>(sys, t, dt, y, stops, n_p, 0);
    }

    /// The static wire displacement at pantograph `p` at the last
    /// step's start (the last [`Rk4::begin`] or driver step; 0 without a pre-sag), m.
    #[inline(always)]
    pub fn rest(&self, p: usize) -> f64 {
        self.rest[p]
    }

    /// The path point of time `t` with the system's time step, if `t` is
    /// on the run's grid (k·h, exactly as the driver computes it).
    #[inline(always)]
    fn grid_point(sys: &System, t: f64) -> Option<usize> {
        let h = sys.time_step;
        let k = (t / h).round();
        (k >= 0.0 && k as usize <= sys.steps && k * h == t).then(|| 2 * k as usize)
    }

    /// The shapes of stage point `i` (0 start, 1 middle, 2 end) of this step.
    #[inline(always)]
    fn phi<'a>(
        path: &'a [Block],
        own: &'a [Block],
        at: Option<usize>,
        stride: usize,
        i: usize,
    ) -> &'a [Block] {
        match at {
            Some(_) => &path[i * stride..(i + 1) * stride],
            None => &own[i * stride..(i + 1) * stride],
        }
    }

    /// Evaluates the shapes of stage point `i` at time `t` into `own`.
    #[inline(always)]
    fn own_point<F: MulAdd>(&mut self, sys: &System, i: usize, t: f64, n_p: usize) {
        let w = self.width;
        let basis = sys.modes.basis();
        let l = sys.modes.catenary.length;
        for p in 0..n_p {
            let x = sys.position(p, t).clamp(0.0, l);
            let o = (i * n_p + p) * w;
            basis.eval_group::<F>(&[x], &mut self.own_sines, &mut self.own[o..o + w]);
        }
    }

    /// First stage of a step from (`t`, `y`): evaluates the contacts and
    /// the pantographs' derivatives, and returns each pantograph's (wire
    /// displacement, compression) at `t`, which the driver records as the
    /// sample at `t` without evaluating it again. Must be followed by
    /// [`Rk4::complete_n`] with the same arguments. `n_p` and `ns`: the
    /// system's number of pantographs and their number of states (0: each
    /// its own), constants where the caller has them. `carried`: `y` is
    /// exactly what the last [`Rk4::complete_n`] left (the driver's loop),
    /// so the dot products that pass computed for this step hold.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn begin_n<F: MulAdd>(
        &mut self,
        sys: &System,
        t: f64,
        y: &[f64],
        stops: &[Stop],
        n_p: usize,
        ns: usize,
        carried: bool,
    ) -> &[Option<(f64, f64)>] {
        self.at =
            Self::grid_point(sys, t).filter(|&j| j + 2 <= 2 * sys.steps && self.path.fits(sys));
        if !carried {
            self.red_at = None;
        }
        if self.at.is_none() {
            self.own_point::<F>(sys, 0, t, n_p);
        }
        self.points[0].set(sys, t, n_p);
        let stride = self.path.stride();
        let at = self.at;
        let path = match at {
            Some(j) => self.path.step_points::<F>(sys, j).unwrap_or(&[]),
            None => &[],
        };
        let nb = self.modal.len();
        let shapes = Shapes {
            phi: Self::phi(path, &self.own, at, stride, 0),
            width: self.width,
            nb,
            rest: sys.modes.has_static_profile(),
            point: &self.points[0],
        };
        let (z, zd) = y[..2 * nb * LANES].split_at(nb * LANES);
        let (z, zd) = (z.as_chunks::<LANES>().0, zd.as_chunks::<LANES>().0);
        let one_pass = at.is_some() && sys.slack.is_none() && n_p <= 2;
        if one_pass {
            let j = at.unwrap_or(0);
            if self.red_at != Some(j) {
                let view = |i: usize, p: usize| &path[i * stride + p * self.width..][..nb];
                self.red = match n_p {
                    1 => reduce_one::<F>(&modal_view(sys, nb, view, [0, 1, 2]), z, zd),
                    _ => onepass::reduce::<F, 2>(&modal_view(sys, nb, view, [0, 1, 2]), z, zd),
                };
                self.red_at = Some(j);
            }
            for p in 0..n_p {
                self.wire[p] = self.red.start(p);
            }
        } else {
            for (p, wire) in self.wire[..n_p].iter_mut().enumerate() {
                *wire = dot::<F>(shapes.of(p), z);
            }
        }
        for p in 0..n_p {
            self.rest[p] = shapes.wire(p, 0.0);
        }
        if let Some(sl) = &sys.slack {
            for (c, &d) in shapes.point.candidates().iter().enumerate() {
                self.dwire[c] = dot::<F>(sl.psi_of(d), z);
            }
            dropper_stage(sys, shapes.point, &self.dwire, &mut self.dforce);
        }
        let off = sys.pantograph_offset(0);
        for (p, scratch) in self.pants[..n_p].iter_mut().enumerate() {
            let (from, len) = local_states(sys, p, ns);
            scratch.stage[..len].copy_from_slice(&y[off + from..off + from + len]);
        }
        pantograph_stage(
            sys,
            stops,
            &shapes,
            &self.wire,
            &mut self.pants,
            &mut self.force,
            Some(&mut self.contacts),
            n_p,
            ns,
        );
        &self.contacts
    }

    /// The rest of the step: the stage-1 modal pass, the other three
    /// stages and the update of `y` to `t + dt`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn complete_n<F: MulAdd>(
        &mut self,
        sys: &System,
        t: f64,
        dt: f64,
        y: &mut [f64],
        stops: &mut [Stop],
        n_p: usize,
        ns: usize,
    ) {
        if self.at.is_some() && dt != sys.time_step {
            // Not the run's step: the start's shapes were the path's, the
            // others are evaluated where they are.
            self.at = None;
            self.own_point::<F>(sys, 0, t, n_p);
        }
        let (t_mid, t_end) = match self.at {
            Some(j) => (point_time(j + 1, dt), point_time(j + 2, dt)),
            None => (t + 0.5 * dt, t + dt),
        };
        if self.at.is_none() {
            self.own_point::<F>(sys, 1, t_mid, n_p);
            self.own_point::<F>(sys, 2, t_end, n_p);
        }
        self.points[1].set(sys, t_mid, n_p);
        self.points[2].set(sys, t_end, n_p);
        let nb = self.modal.len();
        let stride = self.path.stride();
        let at = self.at;
        let path = match at {
            Some(j) => self.path.step_points::<F>(sys, j).unwrap_or(&[]),
            None => &[],
        };
        let rest = sys.modes.has_static_profile();
        let (own, points, width) = (&self.own, &self.points, self.width);
        let shapes: [Shapes; 3] = std::array::from_fn(|i| Shapes {
            phi: Self::phi(path, own, at, stride, i),
            width,
            nb,
            rest,
            point: &points[i],
        });
        let one_pass = at.is_some() && self.red_at == at && sys.slack.is_none() && n_p <= 2;
        let mut end_wire = None;
        {
            let (modal, pant_states) = y.split_at_mut(sys.pantograph_offset(0));
            let (z, zd) = modal.split_at_mut(nb * LANES);
            let (z, zd) = (z.as_chunks_mut::<LANES>().0, zd.as_chunks_mut::<LANES>().0);
            if one_pass {
                let j = at.unwrap_or(0);
                let f = &mut self.stage_forces;
                f[0][..n_p].copy_from_slice(&self.force[..n_p]);
                let steps = [
                    (Pass::First, 0.5 * dt, &shapes[1]),
                    (Pass::Second, 0.5 * dt, &shapes[1]),
                    (Pass::Third, dt, &shapes[2]),
                ];
                for (s, (pass, a, next)) in steps.into_iter().enumerate() {
                    pantograph_rk(pass, a, sys, pant_states, &mut self.pants, n_p, ns);
                    for p in 0..n_p {
                        self.wire[p] = self.red.wire(p, s + 1, dt, f, n_p);
                    }
                    pantograph_stage(
                        sys,
                        stops,
                        next,
                        &self.wire,
                        &mut self.pants,
                        &mut self.force,
                        None,
                        n_p,
                        ns,
                    );
                    f[s + 1][..n_p].copy_from_slice(&self.force[..n_p]);
                }
                pantograph_rk(
                    Pass::Last,
                    dt / 6.0,
                    sys,
                    pant_states,
                    &mut self.pants,
                    n_p,
                    ns,
                );
                let view = |i: usize, p: usize| &path[i * stride + p * width..][..nb];
                let has_next = path.len() >= 5 * stride;
                let next = match n_p {
                    1 => {
                        let m = modal_view::<1>(sys, nb, view, [0, 1, 2]);
                        let nx = has_next.then(|| ([view(3, 0)], [view(4, 0)]));
                        let mut r = onepass::Reduction::default();
                        update_one::<F>(&m, nx, z, zd, dt, f, None, 0, &mut r).then_some(r)
                    }
                    _ => {
                        let m = modal_view::<2>(sys, nb, view, [0, 1, 2]);
                        let nx =
                            has_next.then(|| ([view(3, 0), view(3, 1)], [view(4, 0), view(4, 1)]));
                        onepass::update::<F, 2>(&m, nx, z, zd, dt, f)
                    }
                };
                match next {
                    Some(r) => {
                        self.red = r;
                        self.red_at = Some(j + 2);
                        end_wire = Some(r);
                    }
                    None => self.red_at = None,
                }
            } else {
                self.red_at = None;
                let mut st = StageArgs {
                    sys,
                    stops,
                    z,
                    zd,
                    pant_states,
                    modal: &mut self.modal,
                    pants: &mut self.pants,
                    force: &mut self.force,
                    wire: &mut self.wire,
                    acc: &mut self.acc,
                    dwire: &mut self.dwire,
                    dforce: &mut self.dforce,
                    dacc: &mut self.dacc,
                    h: dt,
                    n_p,
                    ns,
                };
                // Written out stage by stage so that each pass is compiled for its stage.
                stage::<F>(Pass::First, &mut st, &shapes[0], &shapes[1]);
                stage::<F>(Pass::Second, &mut st, &shapes[1], &shapes[1]);
                stage::<F>(Pass::Third, &mut st, &shapes[1], &shapes[2]);
                stage::<F>(Pass::Last, &mut st, &shapes[2], &shapes[2]);
            }
        }
        update_stops::<F>(sys, y, stops, &shapes[2], end_wire.as_ref(), n_p);
    }
}
