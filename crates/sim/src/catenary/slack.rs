//! Slack droppers: tension-only droppers near the pantographs.
//!
//! A dropper's tension is its static tension T₀ (from the pre-sag's static
//! state) plus its linear spring's change k·w, w = ψ·z the dropper's
//! elongation for modal displacements z, with ψ_i = φ_A,i(x_d) − φ_B,i(x_d)
//! (messenger minus contact-wire shape at the dropper). While T₀ + k·w < 0
//! the dropper would push: it carries nothing instead, which is the linear
//! model plus the pair of point forces −T on the contact wire and +T on the
//! messenger, i.e. the modal force T·ψ_i with T = min(T₀ + k·w, 0). It is
//! added to the modal equations like a contact force, in every RK4 stage.
//!
//! The rule that bounds the cost: only the droppers within
//! [`crate::Catenary::slack_within`] of a pantograph under the catenary at
//! a stage's time are candidates (one dot product and, while slack, one
//! multiply–add pass over the modes each); the others stay linear. The
//! test `the_window_holds_every_dropper_that_slackens`
//! (crates/sim/tests/slack.rs) checks the rule on the modern catenary at
//! 275 km/h against a window over the whole catenary: the contact force
//! differs by 0.2 N with a 20 m window, 0.0016 N with 60 m (about a span
//! each side, the setting to use): droppers away from the pantograph
//! slacken a little too, as the waves reach them.

use crate::catenary::basis::{aligned, blocks_for, Aligned, Block, LANES};
use crate::catenary::Modes;

/// The candidate droppers' data, in the order of [`crate::Catenary::droppers`].
#[derive(Debug, Clone)]
pub struct Slack {
    /// Candidate distance from a pantograph, m.
    pub within: f64,
    /// Dropper positions (ascending), m.
    pub positions: Vec<f64>,
    /// Static tensions T₀, N.
    pub tension: Vec<f64>,
    /// Stiffnesses k, N/m.
    pub stiffness: Vec<f64>,
    /// ψ of every dropper in blocks: dropper d's are `psi[d·nb..(d + 1)·nb]`.
    pub psi: Aligned<Block>,
    /// Blocks per dropper.
    pub blocks: usize,
}

impl Slack {
    /// The slack-dropper data of a catenary's modes, if it has them on.
    pub fn build(modes: &Modes) -> Option<Slack> {
        let within = modes.catenary.slack_within?;
        let tension = modes.dropper_tension.clone()?;
        let nb = blocks_for(modes.n_modes());
        let mut psi = aligned([0.0; LANES], nb * modes.catenary.droppers.len());
        for (d, dr) in modes.catenary.droppers.iter().enumerate() {
            for (i, v) in modes.dropper_shapes(dr.position).into_iter().enumerate() {
                psi[d * nb + i / LANES][i % LANES] = v;
            }
        }
        Some(Slack {
            within,
            positions: modes.catenary.droppers.iter().map(|d| d.position).collect(),
            tension,
            stiffness: modes
                .catenary
                .droppers
                .iter()
                .map(|d| d.stiffness)
                .collect(),
            psi,
            blocks: nb,
        })
    }

    /// Dropper `d`'s ψ in blocks.
    #[inline(always)]
    pub fn psi_of(&self, d: usize) -> &[Block] {
        &self.psi[d * self.blocks..(d + 1) * self.blocks]
    }

    /// The modal force coefficient of dropper `d` at elongation `w` (m):
    /// min(T₀ + k·w, 0), N (0 while it is taut).
    #[inline(always)]
    pub fn correction(&self, d: usize, w: f64) -> f64 {
        (self.tension[d] + self.stiffness[d] * w).min(0.0)
    }

    /// Writes the candidates for pantographs at `xs` (those under the
    /// catenary) into `out`, ascending and without repeats; returns their
    /// number. `out` has room for every dropper.
    pub fn candidates(&self, xs: impl Iterator<Item = f64>, out: &mut [usize]) -> usize {
        let mut n = 0;
        for x in xs {
            let lo = self.positions.partition_point(|&p| p < x - self.within);
            let hi = self.positions.partition_point(|&p| p <= x + self.within);
            for d in lo..hi {
                // Pantographs are few: a linear search keeps it allocation-free.
                if !out[..n].contains(&d) {
                    out[n] = d;
                    n += 1;
                }
            }
        }
        out[..n].sort_unstable();
        n
    }
}
