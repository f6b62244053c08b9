//! What the right-hand side needs from the catenary at the pantographs'
//! positions at one time ([`ContactShapes`]): the kept modes' contact-wire
//! shapes there, the static wire height there (pre-sag only) and the
//! slack-dropper candidates near them, evaluated exactly
//! ([`crate::catenary::ContactBasis`]). Re-exported as
//! [`crate::system::ContactShapes`]. (The integrator takes the same values
//! from the run's path instead: [`crate::path`].)

use crate::catenary::basis::{aligned, blocks_for, Aligned, Block, LANES};
use crate::system::System;

/// The kept modes' contact-wire shapes φ_i at every pantograph's position at
/// one time: what the right-hand side needs from the catenary.
#[derive(Debug, Clone)]
pub struct ContactShapes {
    blocks: usize,
    /// Blocks per pantograph: the shapes, then (pre-sag) the static shape.
    width: usize,
    phi: Aligned<Block>,
    under: Vec<bool>,
    has_rest: bool,
    sines: Vec<f64>,
    /// The slack-dropper candidates at this time (the first `n_cands`).
    cands: Vec<usize>,
    n_cands: usize,
}

impl ContactShapes {
    /// Storage for `sys`'s pantographs and modes.
    pub fn new(sys: &System) -> Self {
        let blocks = blocks_for(sys.n_modes());
        let width = sys.modes.basis().width();
        ContactShapes {
            blocks,
            width,
            phi: aligned([0.0; LANES], sys.pantographs.len() * width),
            under: vec![false; sys.pantographs.len()],
            has_rest: sys.modes.has_static_profile(),
            sines: vec![0.0; sys.modes.basis().scratch_len()],
            cands: vec![0; sys.slack.as_ref().map_or(0, |s| s.positions.len())],
            n_cands: 0,
        }
    }

    /// Looks the shapes up at every pantograph's position at time `t`.
    pub fn fill(&mut self, sys: &System, t: f64) {
        self.fill_n(sys, t, self.under.len());
    }

    /// [`ContactShapes::fill`] for a system of `n_p` pantographs.
    #[inline(always)]
    pub(crate) fn fill_n(&mut self, sys: &System, t: f64, n_p: usize) {
        let w = self.width;
        for (p, under) in self.under[..n_p].iter_mut().enumerate() {
            let x = sys.position(p, t);
            *under = sys.under_catenary(x);
            if *under {
                sys.modes
                    .basis()
                    .eval_at(x, &mut self.sines, &mut self.phi[p * w..(p + 1) * w]);
            }
        }
        if let Some(sl) = &sys.slack {
            let xs = (0..n_p)
                .filter(|&p| self.under[p])
                .map(|p| sys.position(p, t));
            self.n_cands = sl.candidates(xs, &mut self.cands);
        }
    }

    /// Sets pantograph `p`'s shapes to `phi` (the kept modes' φ_i at its
    /// position, length N) and its static wire displacement to `rest`
    /// (m; used with a pre-sag), or marks it off the catenary (`None`):
    /// for reference models that evaluate the shapes their own way.
    pub fn set(&mut self, p: usize, values: Option<(&[f64], f64)>) {
        let w = self.width;
        self.under[p] = values.is_some();
        if let Some((phi, rest)) = values {
            let out = &mut self.phi[p * w..(p + 1) * w];
            out.fill([0.0; LANES]);
            for (i, v) in phi.iter().enumerate() {
                out[i / LANES][i % LANES] = *v;
            }
            if self.has_rest {
                out[w - 1][0] = rest;
            }
        }
    }

    /// The slack-dropper candidates at this time (indices into the
    /// catenary's droppers, ascending).
    #[inline(always)]
    pub fn candidates(&self) -> &[usize] {
        &self.cands[..self.n_cands]
    }

    /// The wire's displacement at pantograph `p` for the modal part
    /// `modal` (Σφz): with a pre-sag, plus the static shape there
    /// ([`crate::catenary::Modes::static_profile`]); otherwise `modal` itself.
    #[inline(always)]
    pub fn wire(&self, p: usize, modal: f64) -> f64 {
        if self.has_rest {
            modal + self.phi[(p + 1) * self.width - 1][0]
        } else {
            modal
        }
    }

    /// The shapes at pantograph `p` (padded to [`System::padded_modes`]
    /// entries), if it is under the catenary.
    #[inline(always)]
    pub fn of(&self, p: usize) -> Option<&[f64]> {
        self.under[p].then(|| self.blocks_of(p).as_flattened())
    }

    /// Pantograph `p`'s shapes in blocks, whether or not it is under the
    /// catenary (then they are stale but finite, and its contact force is 0).
    #[inline(always)]
    pub(crate) fn blocks_of(&self, p: usize) -> &[Block] {
        &self.phi[p * self.width..p * self.width + self.blocks]
    }
}
