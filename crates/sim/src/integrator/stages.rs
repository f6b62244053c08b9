//! The stage-by-stage step: four passes over the modes, one per RK4
//! stage (see the parent module's docs), for what the one-pass step
//! ([`super::onepass`]) does not cover — slack droppers, three or more
//! pantographs, steps off the run's grid — and the pantographs' part of
//! every step (their stages, RK4 sums and stops), which both use.

// Lane loops index several arrays in step; indices say that most plainly.
#![allow(clippy::needless_range_loop)]

use super::{dot, dropper_stage, onepass, ModalScratch, PantScratch, Pass, Shapes};
use crate::arith::MulAdd;
use crate::catenary::basis::{Block, LANES};
use crate::contact;
use crate::pantograph::{Stop, MAX_STATES};
use crate::system::System;

/// What a stage works on: the state (modal part in blocks, the
/// pantographs' states) and the integrator's scratch.
pub(super) struct StageArgs<'a> {
    pub(super) sys: &'a System,
    pub(super) stops: &'a [Stop],
    pub(super) z: &'a mut [Block],
    pub(super) zd: &'a mut [Block],
    pub(super) pant_states: &'a mut [f64],
    pub(super) modal: &'a mut [ModalScratch],
    pub(super) pants: &'a mut [PantScratch],
    pub(super) force: &'a mut [f64],
    pub(super) wire: &'a mut [f64],
    pub(super) acc: &'a mut [Block],
    pub(super) dwire: &'a mut [f64],
    pub(super) dforce: &'a mut [f64],
    pub(super) dacc: &'a mut [Block],
    /// The step, s.
    pub(super) h: f64,
    pub(super) n_p: usize,
    pub(super) ns: usize,
}

/// One stage's passes over the modes and the pantographs: `shapes` are
/// this stage's, `next` the next stage's.
#[inline(always)]
pub(super) fn stage<F: MulAdd>(pass: Pass, st: &mut StageArgs, shapes: &Shapes, next: &Shapes) {
    let h = st.h;
    // The next stage's step (pantographs' textbook form), or h/6 last.
    let a = match pass {
        Pass::First | Pass::Second => 0.5 * h,
        Pass::Third => h,
        Pass::Last => h / 6.0,
    };
    let n_p = st.n_p;
    // With one or two pantographs, the partial sums are locals, which the
    // compiler keeps in registers.
    let mut local = [[0.0; LANES]; 2];
    let acc = if n_p <= 2 {
        &mut local[..n_p]
    } else {
        &mut st.acc[..n_p]
    };
    modal_pass::<F>(
        pass,
        st.sys,
        st.z,
        st.zd,
        st.modal,
        &st.force[..n_p],
        st.dforce,
        shapes,
        next,
        st.h,
        acc,
        st.wire,
        st.dacc,
        st.dwire,
    );
    pantograph_rk(pass, a, st.sys, st.pant_states, st.pants, n_p, st.ns);
    if pass != Pass::Last {
        dropper_stage(st.sys, next.point, st.dwire, st.dforce);
        pantograph_stage(
            st.sys, st.stops, next, st.wire, st.pants, st.force, None, n_p, st.ns,
        );
    }
}

/// The stops at the step's end, with the contact force from the end's shapes.
#[inline(always)]
pub(super) fn update_stops<F: MulAdd>(
    sys: &System,
    y: &mut [f64],
    stops: &mut [Stop],
    end: &Shapes,
    carried: Option<&onepass::Reduction>,
    n_p: usize,
) {
    let nb = end.nb;
    for (p, pant) in sys.pantographs[..n_p].iter().enumerate() {
        if pant.stops.is_none() || !end.under(p) {
            continue;
        }
        let z = y[..nb * LANES].as_chunks::<LANES>().0;
        let modal = match carried {
            Some(r) => r.start(p),
            None => dot::<F>(end.of(p), z),
        };
        let y_cat = end.wire(p, modal);
        let off = sys.pantograph_offset(p);
        let compression =
            contact::compression(pant.uplift_force, pant.shoe_stiffness, y[off], y_cat);
        let force = contact::contact_force(compression);
        let e = off + pant.n_states();
        stops[p] = pant.update_stops(&mut y[off..e], force, stops[p]);
    }
}

/// Evaluates every pantograph at its stage state (`scratch.stage`) with
/// the wire displacements `wire`: contact force and the derivatives
/// (`scratch.deriv`; zero, i.e. frozen, while a pantograph is not under the
/// catenary), and, if `contacts` is given, each (wire displacement,
/// compression).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn pantograph_stage(
    sys: &System,
    stops: &[Stop],
    shapes: &Shapes,
    wire: &[f64],
    scratch: &mut [PantScratch],
    force: &mut [f64],
    mut contacts: Option<&mut [Option<(f64, f64)>]>,
    n_p: usize,
    ns: usize,
) {
    let (stops, wire, scratch, force) = (
        &stops[..n_p],
        &wire[..n_p],
        &mut scratch[..n_p],
        &mut force[..n_p],
    );
    for (p, pant) in sys.pantographs[..n_p].iter().enumerate() {
        let s = &mut scratch[p];
        if !shapes.under(p) {
            if let Some(c) = contacts.as_deref_mut() {
                c[p] = None;
            }
            force[p] = 0.0;
            s.deriv = [0.0; MAX_STATES];
            continue;
        }
        let y_cat = shapes.wire(p, wire[p]);
        let compression =
            contact::compression(pant.uplift_force, pant.shoe_stiffness, s.stage[0], y_cat);
        if let Some(c) = contacts.as_deref_mut() {
            c[p] = Some((y_cat, compression));
        }
        force[p] = contact::contact_force(compression);
        let masses = if ns != 0 {
            (ns - 1) / 2
        } else {
            pant.n_masses()
        };
        pant.derivatives_n(&s.stage, force[p], stops[p], &mut s.deriv, masses);
    }
}

/// Where pantograph `p`'s states start among the pantographs' states, and
/// how many it has (`ns`: see [`super::Rk4::begin_n`]).
#[inline(always)]
pub(super) fn local_states(sys: &System, p: usize, ns: usize) -> (usize, usize) {
    if ns != 0 {
        (p * ns, ns)
    } else {
        (
            sys.pantograph_offset(p) - sys.pantograph_offset(0),
            sys.pantographs[p].n_states(),
        )
    }
}

/// The pantographs' part of a pass: RK4 sums, and the next stage's states
/// `y + a·k` (or, in the last pass, the update of `y` with `a` = h/6).
#[inline(always)]
pub(super) fn pantograph_rk(
    pass: Pass,
    a: f64,
    sys: &System,
    states: &mut [f64],
    scratch: &mut [PantScratch],
    n_p: usize,
    ns: usize,
) {
    for (p, s) in scratch[..n_p].iter_mut().enumerate() {
        let (from, len) = local_states(sys, p, ns);
        let y = &mut states[from..from + len];
        let k = &s.deriv[..len];
        match pass {
            Pass::First => s.sum[..len].copy_from_slice(k),
            Pass::Second => s.k2[..len].copy_from_slice(k),
            Pass::Third => {
                for j in 0..len {
                    s.sum[j] += 2.0 * (s.k2[j] + k[j]);
                }
            }
            Pass::Last => {
                for j in 0..len {
                    y[j] += a * (s.sum[j] + k[j]);
                }
            }
        }
        if pass != Pass::Last {
            for j in 0..len {
                s.stage[j] = y[j] + a * k[j];
            }
        }
    }
}

/// One stage's pass over the modes (see the module docs): the stage's
/// modal accelerations with this stage's contact forces `force` and
/// slack-dropper coefficients `dforce` (on `shapes`' candidates), their
/// share of the update, the next stage's modal state and its wire
/// displacements at `next` (into `wires`; lane-wise partial sums in `acc`)
/// and slack-dropper elongations (into `dwires`, sums in `dacc`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn modal_pass<F: MulAdd>(
    pass: Pass,
    sys: &System,
    z: &mut [Block],
    zd: &mut [Block],
    scratch: &mut [ModalScratch],
    force: &[f64],
    dforce: &[f64],
    shapes: &Shapes,
    next: &Shapes,
    h: f64,
    acc: &mut [Block],
    wires: &mut [f64],
    dacc: &mut [Block],
    dwires: &mut [f64],
) {
    let slack = sys.slack.as_ref();
    let (cands, next_cands) = (shapes.point.candidates(), next.point.candidates());
    let dacc = &mut dacc[..next_cands.len()];
    dacc.fill([0.0; LANES]);
    let n_p = acc.len();
    let nb = scratch.len();
    let (q, k, c) = (
        &sys.sag_force[..nb],
        &sys.stiffness[..nb],
        &sys.damping[..nb],
    );
    let (z, zd) = (&mut z[..nb], &mut zd[..nb]);
    let force = &force[..n_p];
    acc.fill([0.0; LANES]);
    // The update's weight of this stage's k, and the next stage's step.
    let (w, a) = match pass {
        Pass::First => (h / 6.0, 0.5 * h),
        Pass::Second => (h / 3.0, 0.5 * h),
        Pass::Third => (h / 3.0, h),
        Pass::Last => (h / 6.0, 0.0),
    };
    for b in 0..nb {
        // Everything is read into locals first and written back last, so
        // that the compiler sees no aliasing and keeps each block in one
        // vector register.
        let (zb, zdb, mut m) = (z[b], zd[b], scratch[b]);
        let (zs, zds) = match pass {
            Pass::First => (zb, zdb),
            _ => (m.z, m.zd),
        };
        // The stage's modal accelerations: q − ω²z − 2ζωż + Σ F_p φ_p.
        let mut accel = F::mul_add_block(neg(k[b]), zs, q[b]);
        accel = F::mul_add_block(neg(c[b]), zds, accel);
        for (p, &f) in force.iter().enumerate() {
            accel = F::scale_add(f, shapes.block(p, b), accel);
        }
        if let Some(sl) = slack {
            for (ci, &d) in cands.iter().enumerate() {
                accel = F::scale_add(dforce[ci], sl.psi[d * nb + b], accel);
            }
        }
        // k for z is the stage velocity, k for ż the acceleration.
        let (base_z, base_zd) = match pass {
            Pass::First => (zb, zdb),
            _ => (m.acc_z, m.acc_zd),
        };
        let acc_z = F::scale_add(w, zds, base_z);
        let acc_zd = F::scale_add(w, accel, base_zd);
        if pass == Pass::Last {
            z[b] = acc_z;
            zd[b] = acc_zd;
        } else {
            m.acc_z = acc_z;
            m.acc_zd = acc_zd;
            m.z = F::scale_add(a, zds, zb);
            m.zd = F::scale_add(a, accel, zdb);
            for (p, acc) in acc.iter_mut().enumerate() {
                *acc = F::mul_add_block(next.block(p, b), m.z, *acc);
            }
            if let Some(sl) = slack {
                for (ci, &d) in next_cands.iter().enumerate() {
                    dacc[ci] = F::mul_add_block(sl.psi[d * nb + b], m.z, dacc[ci]);
                }
            }
            scratch[b] = m;
        }
    }
    if pass != Pass::Last {
        for (acc, wire) in acc.iter().zip(wires.iter_mut()) {
            *wire = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
        for (acc, w) in dacc.iter().zip(dwires.iter_mut()) {
            *w = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        }
    }
}

#[inline(always)]
pub(super) fn neg(a: Block) -> Block {
    std::array::from_fn(|l| -a[l])
}
