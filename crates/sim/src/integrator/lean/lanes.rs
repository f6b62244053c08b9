//! The lean step for [`WIDTH`] runs at once, one per lane of the vector
//! instructions ([`crate::lanes`]): runs of one plain two-mass pantograph
//! each (passive, or active without an actuator lag) on one path (a search's candidates, which differ only
//! in their pantographs). One run's step is a chain of dependent
//! operations with a fixed cost (the pantograph's four stages, the
//! contact, the sums' lanes folded) beside its pass over the modes; in
//! lanes the chain and the fixed cost are shared by the batch, and the
//! pass takes mode by mode each run's value in its lane, with the mode's
//! coefficients and shapes, which the runs share, read once.
//!
//! Each lane takes the same operations in the same order as its run alone
//! ([`Lean::begin`], [`Lean::complete`] and the AVX2 pass,
//! `super::super::onepass::avx2`): the formulas are the one [`Real`]
//! formula both use ([`TwoMassLaw::rates`], [`WireSums::wire`], the
//! contact law), the pass the same fused multiply–adds per mode, and
//! each sum over the modes is taken as alone, in four partial sums by the
//! mode's place in its block, added `(0 + 1) + (2 + 3)`. So each run's
//! numbers are its numbers alone, to the bit (the test
//! `batched_runs_match_single_runs`).
//!
//! [`LaneBatch`] holds the runs' state between steps; [`Lean::gather`]
//! and [`Lean::scatter`] move it from and back to the runs' own states
//! (and their carried sums), so a run can go on alone at any step.

use std::arch::x86_64::*;

use super::{along, rk4_update, Lean, LeanStep};
use crate::catenary::basis::{Aligned, Block, LANES};
use crate::contact::{compression_of, contact_force_of};
use crate::integrator::onepass::avx2::{displacements, rk4_values, Sums};
use crate::integrator::onepass::{Reduction, WireSums};
use crate::integrator::propagator::W;
use crate::lanes::{Lanes, Real, WIDTH};
use crate::pantograph::dynamics::TwoMassLaw;
use crate::pantograph::Stop;
use crate::system::System;

/// The most modes at which runs go in lanes. Where the pass over the
/// modes is nearly all of a step, the lanes gain nothing: measured on an
/// AMD EPYC (Zen 3; the baseline, time per run, four runs at once against
/// one alone, the modes' step in closed form) 0.15 against 0.30 ms at
/// M = 20, 0.35 against 0.48 ms at M = 60, 0.55 against 0.74 ms at
/// M = 100, 2.6 against 3.2 ms at M = 400, 3.2–3.3 against 4.1–4.2 ms
/// at M = 512 and 6.8 against 6.6 ms at M = 800. (With the stages'
/// RK4 on the modes, before the closed form, the lanes lost from about
/// M = 100 on: 3.2 against 2.7 ms at M = 400.)
pub(crate) const MAX_LANE_MODES: usize = 512;

/// The state of [`WIDTH`] runs between two lean steps, lane by lane.
pub(crate) struct LaneBatch {
    /// Modal displacements and velocities, mode by mode (padded to whole blocks).
    z: Aligned<Lanes>,
    zd: Aligned<Lanes>,
    /// The pantographs' states `y_1, ẏ_1, y_2, ẏ_2, y_s`.
    pant: [Lanes; 5],
    /// The sums over the modes at the step's start.
    sums: WireSums<Lanes>,
    /// Each run's stop.
    stops: [Stop; WIDTH],
    /// The pantographs' coefficients.
    law: TwoMassLaw<Lanes>,
}

/// The runs' contacts at a lean step's start (`None` off the catenary):
/// wire heights (m) and compressions (N), and the static wire height
/// under the pantographs (m; 0 without a pre-sag).
pub(crate) struct LaneContacts {
    pub(crate) contact: Option<(Lanes, Lanes)>,
    pub(crate) rest: f64,
    force: Lanes,
}

impl LaneBatch {
    /// Run `c`'s pantograph state.
    #[inline(always)]
    pub(crate) fn pant_lane(&self, c: usize) -> [f64; 5] {
        std::array::from_fn(|j| self.pant[j].0[c])
    }

    /// Run `c`'s displacement of mode `i`.
    #[inline(always)]
    pub(crate) fn modal(&self, i: usize, c: usize) -> f64 {
        self.z[i].0[c]
    }

    /// The runs' actuator forces at their present states, N (0 for passive
    /// pantographs).
    #[inline(always)]
    pub(crate) fn actuator(&self) -> Lanes {
        self.law.actuator(&self.pant)
    }

    /// Whether every value of the state is finite ([`crate::run::all_finite`]).
    pub(crate) fn all_finite(&self) -> bool {
        let all = self.z.iter().chain(self.zd.iter()).chain(&self.pant);
        all.map(|v| &v.0[..]).all(crate::run::all_finite)
    }

    /// The state's decayed values flushed to zero ([`crate::run::flush_decayed`]).
    pub(crate) fn flush_decayed(&mut self) {
        for v in self
            .z
            .iter_mut()
            .chain(self.zd.iter_mut())
            .chain(&mut self.pant)
        {
            crate::run::flush_decayed(&mut v.0);
        }
    }
}

impl Lean {
    /// Whether this run's steps may go in lanes with others' and gain by
    /// it: one plain two-mass pantograph (passive, or active without an
    /// actuator lag), nothing else in the state, and at most
    /// [`MAX_LANE_MODES`] modes.
    pub(crate) fn lanes_fit(&self, sys: &System, state_len: usize) -> bool {
        self.plain
            && sys.pantographs.len() == 1
            && sys.uniform_states == 5
            && state_len == self.off + 5
            && self.off == 2 * self.nb * LANES
            && self.nb * LANES <= MAX_LANE_MODES
    }

    /// Whether `other`'s steps read the same path the same way as this
    /// run's.
    pub(crate) fn same_path(&self, other: &Lean) -> bool {
        std::sync::Arc::ptr_eq(&self.path, &other.path)
            && (self.stride, self.width, self.nb, self.off)
                == (other.stride, other.width, other.nb, other.off)
            && self.rest == other.rest
    }

    /// The runs' states, carried sums and stops (`runs[c]`) as a batch
    /// (their pantographs' coefficients `law`), at a step's start after
    /// the first.
    pub(crate) fn gather(
        &self,
        runs: [(&[f64], &LeanStep, Stop); WIDTH],
        law: TwoMassLaw<Lanes>,
    ) -> LaneBatch {
        let n = self.nb * LANES;
        let mode = |i: usize| Lanes::from_fn(|c| runs[c].0[i]);
        LaneBatch {
            z: Aligned::from_iter(64, (0..n).map(mode)),
            zd: Aligned::from_iter(64, (n..2 * n).map(mode)),
            pant: std::array::from_fn(|j| mode(self.off + j)),
            sums: WireSums::gather(std::array::from_fn(|c| runs[c].1.red.sums(0))),
            stops: runs.map(|r| r.2),
            law,
        }
    }

    /// The batch back into the runs' states, carried sums and stops.
    pub(crate) fn scatter(
        &self,
        b: &LaneBatch,
        runs: [(&mut [f64], &mut LeanStep, &mut Stop); WIDTH],
    ) {
        let n = self.nb * LANES;
        for (c, (y, st, stop)) in runs.into_iter().enumerate() {
            for i in 0..n {
                y[i] = b.z[i].0[c];
                y[n + i] = b.zd[i].0[c];
            }
            for j in 0..5 {
                y[self.off + j] = b.pant[j].0[c];
            }
            st.red = Reduction::one(b.sums.lane(c));
            *stop = b.stops[c];
        }
    }

    /// [`Lean::begin`] of step `k` (> 0) for the batch: the contacts at
    /// its start.
    #[inline(always)]
    pub(crate) fn begin_lanes(&self, b: &LaneBatch, sys: &System, k: usize) -> LaneContacts {
        let pts = self.points(k);
        let rest = self.wire(pts, 0, 0, 0.0);
        let t = k as f64 * sys.time_step;
        if !sys.under_catenary(sys.position(0, t)) {
            let force = Lanes::splat(0.0);
            return LaneContacts {
                contact: None,
                rest,
                force,
            };
        }
        let y_cat = self.wire(pts, 0, 0, b.sums.start());
        let compression =
            compression_of(b.law.uplift_force, b.law.shoe_stiffness, b.pant[0], y_cat);
        let force = contact_force_of(compression);
        LaneContacts {
            contact: Some((y_cat, compression)),
            rest,
            force,
        }
    }

    /// [`Lean::complete`] of step `k` for the batch begun with `begun`
    /// (`systems`: the runs'): the stages, the pass over the modes and
    /// the stops.
    ///
    /// # Safety
    /// The processor must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn complete_lanes(
        &self,
        b: &mut LaneBatch,
        systems: [&System; WIDTH],
        k: usize,
        begun: &LaneContacts,
    ) {
        let sys = systems[0];
        let dt = sys.time_step;
        let under = self.under(sys, k, 1);
        let pts = self.points(k);
        let f = self.stages_lanes(b, dt, pts, begun, [under[0][0], under[1][0]]);
        // SAFETY: as this function's.
        unsafe { self.pass_lanes(b, sys, k, pts, &f) };
        if !under[1][0] {
            return;
        }
        // The stops at the step's end (`Lean::pass`).
        for c in 0..WIDTH {
            let pant = &systems[c].pantographs[0];
            if pant.stops.is_none() {
                continue;
            }
            let mut s = b.pant_lane(c);
            let start = b.sums.start().0[c];
            b.stops[c] = self.stop_at_end(pant, pts, 0, &mut s, start, b.stops[c]);
            for j in 0..5 {
                b.pant[j].0[c] = s[j];
            }
        }
    }

    /// [`Lean::plain_stages`] for the batch: the pantographs' four stages
    /// and their update; the stage forces (`[s][0]`; pantograph 0 only).
    #[inline(always)]
    fn stages_lanes(
        &self,
        b: &mut LaneBatch,
        dt: f64,
        pts: &[Block],
        begun: &LaneContacts,
        under: [bool; 2],
    ) -> [[Lanes; 2]; 4] {
        let zero = Lanes::splat(0.0);
        // (Loops, not array maps, in the step: those the compiler may
        // leave as calls.)
        let mut engaged = [false; WIDTH];
        for (e, s) in engaged.iter_mut().zip(&b.stops) {
            *e = *s != Stop::Free;
        }
        let y0 = b.pant;
        let mut f = [[zero; 2]; 4];
        f[0][0] = begun.force;
        let k1 = if begun.contact.is_some() {
            b.law.rates(&y0, f[0][0], b.law.actuator(&y0), engaged)
        } else {
            [zero; 5]
        };
        let half = Lanes::splat(0.5 * dt);
        let args = (&b.law, &b.sums, engaged, pts, dt);
        let k2 = self.lane_stage(args, 1, under[0], &along(&y0, half, &k1), &mut f);
        let k3 = self.lane_stage(args, 2, under[0], &along(&y0, half, &k2), &mut f);
        let whole = Lanes::splat(dt);
        let k4 = self.lane_stage(args, 3, under[1], &along(&y0, whole, &k3), &mut f);
        b.pant = rk4_update(&y0, [&k1, &k2, &k3, &k4], Lanes::splat(dt / 6.0));
        f
    }

    /// Stage `s` (1..=3) at the states `x`: the contact forces (into
    /// `f[s]`) and the rates (`Lean::plain_stage`).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn lane_stage(
        &self,
        (law, sums, engaged, pts, dt): (
            &TwoMassLaw<Lanes>,
            &WireSums<Lanes>,
            [bool; WIDTH],
            &[Block],
            f64,
        ),
        s: usize,
        under: bool,
        x: &[Lanes; 5],
        f: &mut [[Lanes; 2]; 4],
    ) -> [Lanes; 5] {
        let zero = Lanes::splat(0.0);
        if !under {
            f[s][0] = zero;
            return [zero; 5];
        }
        let modal = sums.wire(s, dt, f, 1);
        let y_cat = self.wire(pts, if s == 3 { 2 } else { 1 }, 0, modal);
        let compression = compression_of(law.uplift_force, law.shoe_stiffness, x[0], y_cat);
        let force = contact_force_of(compression);
        f[s][0] = force;
        law.rates(x, force, law.actuator(x), engaged)
    }

    /// The pass over the modes of step `k` for the batch with the stage
    /// forces `f` (`avx2::update` lane by lane) and the next step's sums.
    ///
    /// # Safety
    /// The processor must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn pass_lanes(
        &self,
        b: &mut LaneBatch,
        sys: &System,
        k: usize,
        pts: &[Block],
        f: &[[Lanes; 2]; 4],
    ) {
        let nb = self.nb;
        let view = |i: usize| &pts[i * self.stride..][..nb];
        let (p1, pm, pe, nm, ne) = (view(0), view(1), view(2), view(3), view(4));
        let co = &sys.propagator.blocks[..nb];
        let (wc, sag, cc) = (
            &sys.propagator.wire[..nb],
            &sys.propagator.sag[..nb],
            &sys.damping[..nb],
        );
        let (z, zd) = (&mut b.z[..nb * LANES], &mut b.zd[..nb * LANES]);
        // SAFETY (all the intrinsics): as this function's.
        unsafe {
            let scaled = sys.propagator.scales.scale(f, 1);
            let mut fv = [[_mm256_setzero_pd()]; 5];
            for (v, s) in fv.iter_mut().zip(&scaled) {
                v[0] = s[0].m256();
            }
            for blk in 0..nb {
                for l in 0..LANES {
                    let i = blk * LANES + l;
                    let mut c = [_mm256_setzero_pd(); 8];
                    for (j, cj) in c.iter_mut().enumerate() {
                        *cj = bc(&co[blk][j], l);
                    }
                    let wire = [bc(&wc[blk][W::S3ZD], l), bc(&wc[blk][W::S4ZD], l)];
                    let shapes = [[bc(&p1[blk], l)], [bc(&pm[blk], l)], [bc(&pe[blk], l)]];
                    let state = [z[i].m256(), zd[i].m256()];
                    let (zn, zdn) = rk4_values::<1>(&c, wire, &fv, shapes, state);
                    z[i] = Lanes::from_m256(zn);
                    zd[i] = Lanes::from_m256(zdn);
                }
            }
            // The next step's sums, each in four partial sums by the
            // mode's place in its block, each over the blocks in order (as
            // alone: `avx2::pass`).
            let mut parts = [Sums::new(), Sums::new(), Sums::new(), Sums::new()];
            let h2 = _mm256_set1_pd(0.5 * sys.propagator.h);
            for (l, s) in parts.iter_mut().enumerate() {
                for blk in 0..nb {
                    let i = blk * LANES + l;
                    let mut w = [_mm256_setzero_pd(); 4];
                    for (j, wj) in w.iter_mut().enumerate() {
                        *wj = bc(&wc[blk][j], l);
                    }
                    let zn = z[i].m256();
                    let d = displacements(zn, zd[i].m256(), &w, h2);
                    let (v1, vm, ve) = (bc(&pe[blk], l), bc(&nm[blk], l), bc(&ne[blk], l));
                    s.add(zn, &d, v1, vm, ve);
                }
            }
            let fold = |j: usize| {
                let (a, b) = (
                    _mm256_add_pd(parts[0].0[j], parts[1].0[j]),
                    _mm256_add_pd(parts[2].0[j], parts[3].0[j]),
                );
                Lanes::from_m256(_mm256_add_pd(a, b))
            };
            let products = match self.path.cross().get(k + 1) {
                Some(given) => *given,
                None => crate::integrator::one_shape_products(cc, sag, pe, nm, ne),
            };
            b.sums = WireSums::from_parts([fold(0), fold(1), fold(2), fold(3)], products);
        }
    }
}

/// Lane `l` of block `b` in every lane.
#[inline(always)]
unsafe fn bc(b: &Block, l: usize) -> __m256d {
    // SAFETY: the caller has AVX.
    unsafe { _mm256_broadcast_sd(&b[l]) }
}
