//! Where a stage is: whether each pantograph is under the catenary and
//! which droppers near it may slacken ([`StagePoint`]), and the shapes the
//! stage reads ([`Shapes`]). A new kind of stage-dependent quantity (one
//! that depends on where the pantographs are, not on the state) belongs
//! here, set once per stage point by [`StagePoint::set`].

use crate::catenary::basis::Block;
use crate::system::System;

/// Where a stage's pantographs are: whether each is under the catenary,
/// and the slack-dropper candidates near them.
#[derive(Debug, Clone)]
pub(super) struct StagePoint {
    under: Vec<bool>,
    cands: Vec<usize>,
    n_cands: usize,
}

impl StagePoint {
    pub(super) fn new(sys: &System) -> Self {
        StagePoint {
            under: vec![false; sys.pantographs.len()],
            cands: vec![0; slack_droppers(sys)],
            n_cands: 0,
        }
    }

    #[inline(always)]
    pub(super) fn set(&mut self, sys: &System, t: f64, n_p: usize) {
        for (p, u) in self.under[..n_p].iter_mut().enumerate() {
            *u = sys.under_catenary(sys.position(p, t));
        }
        if let Some(sl) = &sys.slack {
            let under = &self.under;
            let xs = (0..n_p).filter(|&p| under[p]).map(|p| sys.position(p, t));
            self.n_cands = sl.candidates(xs, &mut self.cands);
        }
    }

    #[inline(always)]
    pub(super) fn candidates(&self) -> &[usize] {
        &self.cands[..self.n_cands]
    }
}

/// A stage's shapes: every pantograph's `width` blocks (the kept modes'
/// `nb`, then with a pre-sag the static shape's block), and where it is.
#[derive(Clone, Copy)]
pub(super) struct Shapes<'a> {
    pub(super) phi: &'a [Block],
    pub(super) width: usize,
    pub(super) nb: usize,
    pub(super) rest: bool,
    pub(super) point: &'a StagePoint,
}

impl Shapes<'_> {
    #[inline(always)]
    pub(super) fn of(&self, p: usize) -> &[Block] {
        &self.phi[p * self.width..p * self.width + self.nb]
    }

    #[inline(always)]
    pub(super) fn block(&self, p: usize, b: usize) -> Block {
        self.phi[p * self.width + b]
    }

    /// The wire at pantograph `p` for the modal part `modal`.
    #[inline(always)]
    pub(super) fn wire(&self, p: usize, modal: f64) -> f64 {
        if self.rest {
            modal + self.phi[(p + 1) * self.width - 1][0]
        } else {
            modal
        }
    }

    #[inline(always)]
    pub(super) fn under(&self, p: usize) -> bool {
        self.point.under[p]
    }
}

/// Number of droppers that may slacken (0 without slack droppers).
pub(super) fn slack_droppers(system: &System) -> usize {
    system.slack.as_ref().map_or(0, |s| s.positions.len())
}

/// The modal force coefficients of the slack-dropper candidates of
/// `point` at elongations `dwire`.
#[inline(always)]
pub(super) fn dropper_stage(sys: &System, point: &StagePoint, dwire: &[f64], dforce: &mut [f64]) {
    if let Some(sl) = &sys.slack {
        for (c, &d) in point.candidates().iter().enumerate() {
            dforce[c] = sl.correction(d, dwire[c]);
        }
    }
}
