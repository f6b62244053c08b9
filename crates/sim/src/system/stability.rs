//! The RK4 stability limit of a system's model: the largest time step the
//! fixed-step integrator may take with these modes and pantographs
//! ([`stability_limit`]). It depends on the model only, not on the run
//! settings, so a [`super::System`] computes it once per model and checks
//! every time step it is given against it.

use crate::catenary::Modes;
use crate::pantograph::assembly::Damping;
use crate::pantograph::Pantograph;

/// Largest |z| with z in the RK4 stability region along the ray of angle
/// `angle` from the positive real axis (π/2 ≤ angle ≤ π), by bisection.
fn rk4_radius(angle: f64) -> f64 {
    let amplification = |r: f64| {
        let (x, y) = (r * angle.cos(), r * angle.sin());
        // R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, evaluated in complex arithmetic.
        let (mut re, mut im) = (1.0, 0.0);
        let (mut pr, mut pi) = (1.0, 0.0);
        for k in 1..=4 {
            let nr = (pr * x - pi * y) / k as f64;
            let ni = (pr * y + pi * x) / k as f64;
            pr = nr;
            pi = ni;
            re += pr;
            im += pi;
        }
        (re * re + im * im).sqrt()
    };
    // The first crossing of |R| = 1 beyond the origin.
    let mut lo = 1e-6;
    let mut hi = lo;
    while hi < 4.0 && amplification(hi) <= 1.0 + 1e-15 {
        lo = hi;
        hi += 0.01;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if amplification(mid) <= 1.0 + 1e-15 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The largest stable RK4 step for a damped oscillator of natural
/// frequency `omega` (rad/s) and damping ratio `zeta` (< 1), s.
pub fn rk4_step_limit(omega: f64, zeta: f64) -> f64 {
    let angle = std::f64::consts::PI - zeta.clamp(0.0, 1.0).acos();
    rk4_radius(angle) / omega
}

/// The largest stable RK4 step for pantograph `p` on a wire of inverse
/// effective mass `inv_mass` (1/kg) at the contact point (see
/// [`stability_limit`]), s, and whether the eigenvalue that sets it
/// is real.
fn pantograph_step_limit(p: &Pantograph, inv_mass: f64) -> (f64, bool, f64) {
    let a0 = p.state_matrix(p.shoe_stiffness, Damping::Largest, true);
    let ns = a0.nrows();
    let mut a = nalgebra::DMatrix::<f64>::zeros(ns + 2, ns + 2);
    a.view_mut((0, 0), (ns, ns)).copy_from(&a0);
    // The wire point [y_w, ẏ_w] on the other end of the shoe spring.
    let ks = p.shoe_stiffness;
    a[(ns, ns + 1)] = 1.0;
    a[(ns + 1, ns)] = -ks * inv_mass;
    a[(ns + 1, 0)] = ks * inv_mass;
    a[(1, ns)] = ks / p.head_mass();
    let Ok(eigenvalues) = crate::linear::eigenvalues(&a) else {
        // Every eigenvalue lies within the largest row sum of |A|.
        let bound = a.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max);
        return (2.5 / bound, false, bound);
    };
    let largest = eigenvalues.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut best = (f64::INFINITY, false, 0.0);
    // The RK4 region's radius lies between 2.0 and 3.5 in the left half-plane:
    // only eigenvalues within that ratio of the largest can set the limit.
    for l in eigenvalues
        .iter()
        .filter(|l| l.im >= 0.0 && l.norm() > 0.0 && l.norm() >= largest * 2.0 / 3.5)
    {
        let angle = l.im.atan2(l.re).max(std::f64::consts::FRAC_PI_2);
        let limit = rk4_radius(angle) / l.norm();
        if limit < best.0 {
            best = (limit, l.im.abs() <= 1e-9 * l.norm(), l.norm());
        }
    }
    best
}

/// The largest stable RK4 step (s) for `modes` and `pantographs`, and what
/// sets it (see [`super::System::stability_limit`]).
pub(super) fn stability_limit(modes: &Modes, pantographs: &[Pantograph]) -> (f64, String) {
    let zeta = modes.catenary.damping_ratio;
    let n = modes.n_modes();
    let w_max = modes.omega[n - 1];
    let mut best = match modes.catenary.rayleigh {
        None => (
            rk4_step_limit(w_max, zeta),
            format!(
                "the fastest kept mode (mode {n}, {:.2} Hz)",
                w_max / (2.0 * std::f64::consts::PI)
            ),
        ),
        Some(r) => {
            // Every mode has its own ratio; the tightest limit wins.
            let (i, limit) = modes
                .omega
                .iter()
                .map(|&w| crate::catenary::damping::modal_step_limit(w, r.ratio(w)))
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |a, (i, l)| if l < a.1 { (i, l) } else { a },
                );
            (
                limit,
                format!(
                    "kept mode {} ({:.2} Hz, Rayleigh damping ratio {:.3})",
                    i + 1,
                    modes.omega[i] / (2.0 * std::f64::consts::PI),
                    r.ratio(modes.omega[i])
                ),
            )
        }
    };
    // max over the grid of Σφ_i(x)²: the wire's inverse effective mass
    // at x, scanned once per set of modes.
    let inv_mass = modes.max_inverse_mass();
    for (i, p) in pantographs.iter().enumerate() {
        let (limit, real, rate) = pantograph_step_limit(p, inv_mass);
        if limit < best.0 {
            let lag = p.actuator_lag();
            let cause = if real && p.has_lag() && (rate * lag - 1.0).abs() < 0.25 {
                format!("pantographs[{i}]'s actuator lag (τ = {lag:e} s: its pole at −1/τ)")
            } else if real && p.series.is_some() {
                format!("pantographs[{i}]'s series suspension joint")
            } else {
                let (k, m) =
                    p.masses()
                        .iter()
                        .copied()
                        .enumerate()
                        .fold(
                            (0, f64::INFINITY),
                            |a, (k, m)| if m < a.1 { (k, m) } else { a },
                        );
                format!(
                    "pantographs[{i}]'s contact spring and suspension (its fastest mode at {rate:.4e} 1/s; its lightest mass, {}, is {m:e} kg)",
                    p.mass_names().get(k).map_or("?", String::as_str)
                )
            };
            best = (limit, cause);
        }
    }
    best
}
