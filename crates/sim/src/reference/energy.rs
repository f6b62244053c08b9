//! Energy balance: a standing two-mass pantograph on an undamped catenary
//! with no damper anywhere ([`standing_undamped`]) is a conservative
//! system, so its total energy ([`energy`]) must stay what it was at the
//! start, to [`ENERGY_TOLERANCE`], while energy is exchanged between the
//! wire and the pantograph.

use crate::spec::SystemSpec;
use crate::system::System;

/// Largest drift of the total energy allowed over the run, relative to
/// the initial energy (or 1 J when that is smaller): RK4's dissipation at
/// 0.1 ms over 2 s.
pub const ENERGY_TOLERANCE: f64 = 1e-8;

/// `spec` (a system with a two-mass first pantograph, e.g. the thesis's
/// baseline) made conservative and standing: catenary damping 0, speed 0,
/// 0.1 ms steps for 2 s, the window from 0 s, the first pantograph's head
/// and frame dampers 0 and its start at 80 m.
pub fn standing_undamped(mut spec: SystemSpec) -> SystemSpec {
    spec.catenary.damping_ratio = Some(0.0);
    spec.speed_kmh = 0.0;
    spec.time_step = 1e-4;
    spec.duration = 2.0;
    spec.window.start = 0.0;
    let p = &mut spec.pantographs[0];
    p.head_damping = 0.0;
    p.frame_damping = 0.0;
    p.start_position = 80.0;
    spec
}

/// Total energy (J) of state `y` of a system built from
/// [`standing_undamped`]:
/// E = Σ ½(ż² + ω²z²) + ½M_h v_h² + ½M_f v_f² + ½K_h (y_h − y_f)² − F_0 y_h + G(y_h − y_cat),
/// with G(d) = (F_0 + K_s d)²/(2K_s) in contact, 0 otherwise (the contact
/// law's potential). Allocates; not for the hot loop.
pub fn energy(sys: &System, y: &[f64]) -> f64 {
    let n = sys.n_modes();
    let p = &sys.pantographs()[0];
    let mut phi = vec![0.0; n];
    let compression = sys.contact(0, 0.0, y, &mut phi).map_or(0.0, |c| c.1);
    let cat: f64 = (0..n)
        .map(|i| {
            let velocity = y[sys.padded_modes() + i];
            0.5 * (velocity.powi(2) + sys.modes().omega()[i].powi(2) * y[i].powi(2))
        })
        .sum();
    let s = &y[sys.pantograph_offset(0)..];
    let g = if compression > 0.0 {
        compression.powi(2) / (2.0 * p.shoe_stiffness())
    } else {
        0.0
    };
    cat + 0.5 * p.masses()[0] * s[1].powi(2)
        + 0.5 * p.masses()[1] * s[3].powi(2)
        + 0.5 * p.links()[0].stiffness * (s[0] - s[2]).powi(2)
        - p.uplift_force() * s[0]
        + g
}
