//! The RK4 stability limit of a system's model: the largest time step the
//! fixed-step integrator may take with these modes and pantographs
//! ([`stability_limit`]). It depends on the model only, not on the run
//! settings, so a [`super::System`] keeps it ([`Stability`]) and checks
//! every time step it is given against it. It is computed when first
//! needed: a bound on the model's eigenvalues, cheap to take, clears a
//! time step well inside the limit without it ([`Stability::check`]), and
//! a search builds a system per candidate.

use std::sync::OnceLock;

use crate::catenary::Modes;
use crate::error::SimError;
use crate::pantograph::assembly::Damping;
use crate::pantograph::Pantograph;

/// |R(z)| for RK4's amplification R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 at
/// z = r·e^{i·angle}, in complex arithmetic.
fn amplification(r: f64, angle: f64) -> f64 {
    let (x, y) = (r * angle.cos(), r * angle.sin());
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
}

/// Scan radius below which every ray of angle π/2 to π lies inside the RK4
/// stability region: the region's boundary is nearest the origin at about
/// 0.678π, 2.616 away (the test `radius_is_that_of_the_full_scan` checks
/// that skipping the scan's evaluations below this changes no radius).
const INSIDE_BELOW: f64 = 2.5;

/// Largest |z| with z in the RK4 stability region along the ray of angle
/// `angle` from the positive real axis (π/2 ≤ angle ≤ π): the first
/// crossing of |R| = 1 on a scan in steps of 0.01, then bisection to the
/// last bit. The scan's points below [`INSIDE_BELOW`] are inside, so they
/// are stepped over unevaluated; the bisection stops once it no longer
/// moves. Both give the values of the full scan and 60 halvings.
fn rk4_radius(angle: f64) -> f64 {
    let inside = |r: f64| amplification(r, angle) <= 1.0 + 1e-15;
    let mut lo = 1e-6;
    let mut hi = lo;
    while hi < INSIDE_BELOW {
        lo = hi;
        hi += 0.01;
    }
    while hi < 4.0 && inside(hi) {
        lo = hi;
        hi += 0.01;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            // No representable point between: every later halving repeats this.
            break;
        }
        if inside(mid) {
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

/// Pantograph `p`'s state matrix with its head on the shoe spring to a
/// point mass of inverse mass `inv_mass` (1/kg), standing for the wire
/// (see [`stability_limit`]).
fn on_the_wire(p: &Pantograph, inv_mass: f64) -> nalgebra::DMatrix<f64> {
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
    a
}

/// The largest stable RK4 step for pantograph `p` on a wire of inverse
/// effective mass `inv_mass` (1/kg) at the contact point (see
/// [`stability_limit`]), s, and whether the eigenvalue that sets it
/// is real.
fn pantograph_step_limit(p: &Pantograph, inv_mass: f64) -> (f64, bool, f64) {
    let a = on_the_wire(p, inv_mass);
    let Ok(eigenvalues) = crate::linear::eigenvalues(&a) else {
        // Every eigenvalue lies within the largest row sum of |A|.
        let bound = row_sum_norm(&a);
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

/// A model's stability limit, computed when first asked for, and a bound
/// on its eigenvalues that clears most time steps without it.
#[derive(Debug, Clone)]
pub(crate) struct Stability {
    /// An upper bound on |λ| over the eigenvalues whose rays the limit
    /// scans (1/s): the kept modes' and each pantograph's on the wire.
    bound: f64,
    limit: OnceLock<Limit>,
}

impl Stability {
    /// The bound for `modes` and `pantographs` ([`eigenvalue_bound`]);
    /// the limit is left for when it is needed.
    pub(super) fn new(modes: &Modes, pantographs: &[Pantograph]) -> Self {
        Stability {
            bound: eigenvalue_bound(modes, pantographs),
            limit: OnceLock::new(),
        }
    }

    /// The limit of the model of `modes` and `pantographs` (the ones this
    /// was made for).
    pub(super) fn limit(&self, modes: &Modes, pantographs: &[Pantograph]) -> &Limit {
        self.limit
            .get_or_init(|| stability_limit(modes, pantographs))
    }

    /// `time_step` (s) against the limit: cleared without the limit where
    /// `time_step` · bound < [`INSIDE_BELOW`] (every eigenvalue's h·λ then
    /// lies inside RK4's region, whose radius along each ray the limit
    /// scans is larger), else against the limit.
    pub(super) fn check(
        &self,
        time_step: f64,
        modes: &Modes,
        pantographs: &[Pantograph],
    ) -> Result<(), SimError> {
        if time_step * self.bound < INSIDE_BELOW {
            return Ok(());
        }
        super::checks::check_step(time_step, self.limit(modes, pantographs))
    }
}

/// An upper bound on the magnitude of every eigenvalue whose ray
/// [`stability_limit`] scans, 1/s (∞ where one cannot be had): each kept
/// mode's (ω, or ω(ζ + √(ζ² − 1)) for an overdamped Rayleigh mode, as
/// [`crate::catenary::damping::modal_step_limit`] takes it), and for each
/// pantograph the largest row sum of |A| for its matrix on the wire
/// ([`on_the_wire`]) balanced (a diagonal similarity, which keeps the
/// eigenvalues; a row-sum norm bounds every eigenvalue).
fn eigenvalue_bound(modes: &Modes, pantographs: &[Pantograph]) -> f64 {
    let n = modes.n_modes();
    let mut bound = match modes.catenary.rayleigh {
        None => modes.omega[n - 1],
        Some(r) => modes
            .omega
            .iter()
            .map(|&w| crate::catenary::damping::fastest_rate(w, r.ratio(w)))
            .fold(0.0, f64::max),
    };
    let inv_mass = modes.max_inverse_mass();
    for p in pantographs {
        let mut a = on_the_wire(p, inv_mass);
        if !a.iter().all(|v| v.is_finite()) {
            return f64::INFINITY;
        }
        nalgebra::linalg::balancing::balance_parlett_reinsch(&mut a);
        let norm = row_sum_norm(&a);
        if !norm.is_finite() {
            return f64::INFINITY;
        }
        bound = bound.max(norm);
    }
    bound
}

/// The largest row sum of |A| (a bound on every eigenvalue of A).
fn row_sum_norm(a: &nalgebra::DMatrix<f64>) -> f64 {
    a.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max)
}

/// A system's stability limit: the largest stable step (s) and what sets
/// it. The cause is put in words only when asked for ([`Limit::cause`]):
/// a search builds a system per candidate and almost never needs them.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Limit {
    /// The largest stable time step, s.
    pub(crate) step: f64,
    cause: Cause,
}

/// What sets a [`Limit`], with what its words need.
#[derive(Debug, Clone, PartialEq)]
enum Cause {
    /// The fastest kept mode, number `n` (from 1), at `omega` (rad/s).
    FastestMode { n: usize, omega: f64 },
    /// Kept mode `i` (from 0) at `omega`, with its Rayleigh damping ratio.
    RayleighMode { i: usize, omega: f64, ratio: f64 },
    /// Pantograph `p`'s actuator lag `lag` (s).
    ActuatorLag { p: usize, lag: f64 },
    /// Pantograph `p`'s series suspension joint.
    SeriesJoint { p: usize },
    /// Pantograph `p`'s contact spring and suspension: its fastest mode's
    /// rate (1/s), and its lightest mass (its name, kg).
    ContactSpring {
        p: usize,
        rate: f64,
        mass: String,
        m: f64,
    },
}

impl Limit {
    /// What sets the limit, in words.
    pub(crate) fn cause(&self) -> String {
        let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
        match &self.cause {
            Cause::FastestMode { n, omega } => {
                format!("the fastest kept mode (mode {n}, {:.2} Hz)", hz(*omega))
            }
            Cause::RayleighMode { i, omega, ratio } => format!(
                "kept mode {} ({:.2} Hz, Rayleigh damping ratio {ratio:.3})",
                i + 1,
                hz(*omega)
            ),
            Cause::ActuatorLag { p, lag } => {
                format!("pantographs[{p}]'s actuator lag (τ = {lag:e} s: its pole at −1/τ)")
            }
            Cause::SeriesJoint { p } => format!("pantographs[{p}]'s series suspension joint"),
            Cause::ContactSpring { p, rate, mass, m } => format!(
                "pantographs[{p}]'s contact spring and suspension (its fastest mode at {rate:.4e} 1/s; its lightest mass, {mass}, is {m:e} kg)"
            ),
        }
    }
}

/// The largest stable RK4 step for `modes` and `pantographs`, and what
/// sets it (see [`super::System::stability_limit`]).
pub(super) fn stability_limit(modes: &Modes, pantographs: &[Pantograph]) -> Limit {
    let zeta = modes.catenary.damping_ratio;
    let n = modes.n_modes();
    let w_max = modes.omega[n - 1];
    let mut best = match modes.catenary.rayleigh {
        None => Limit {
            step: rk4_step_limit(w_max, zeta),
            cause: Cause::FastestMode { n, omega: w_max },
        },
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
            let omega = modes.omega[i];
            Limit {
                step: limit,
                cause: Cause::RayleighMode {
                    i,
                    omega,
                    ratio: r.ratio(omega),
                },
            }
        }
    };
    // max over the grid of Σφ_i(x)²: the wire's inverse effective mass
    // at x, scanned once per set of modes.
    let inv_mass = modes.max_inverse_mass();
    for (i, p) in pantographs.iter().enumerate() {
        let (limit, real, rate) = pantograph_step_limit(p, inv_mass);
        if limit < best.step {
            let lag = p.actuator_lag();
            let cause =
                if real && p.has_lag() && (rate * lag - 1.0).abs() < 0.25 {
                    Cause::ActuatorLag { p: i, lag }
                } else if real && p.series.is_some() {
                    Cause::SeriesJoint { p: i }
                } else {
                    let (k, m) = p.masses().iter().copied().enumerate().fold(
                        (0, f64::INFINITY),
                        |a, (k, m)| if m < a.1 { (k, m) } else { a },
                    );
                    Cause::ContactSpring {
                        p: i,
                        rate,
                        mass: p
                            .mass_names()
                            .get(k)
                            .map_or("?", String::as_str)
                            .to_string(),
                        m,
                    }
                };
            best = Limit { step: limit, cause };
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The radius as first written: every scan point evaluated, 60 halvings.
    fn full_scan_radius(angle: f64) -> f64 {
        let inside = |r: f64| amplification(r, angle) <= 1.0 + 1e-15;
        let mut lo = 1e-6;
        let mut hi = lo;
        while hi < 4.0 && inside(hi) {
            lo = hi;
            hi += 0.01;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if inside(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The shipped systems at few modes, and each with a contact spring
    /// 10⁴ times as stiff (a limit that binds), as (modes, pantographs).
    fn models() -> Vec<(String, Modes, Vec<Pantograph>)> {
        let mut out = Vec::new();
        for name in crate::reference::system_names().unwrap() {
            let mut spec = crate::reference::system(&name).unwrap();
            spec.catenary.sine_terms = spec.catenary.sine_terms.min(30);
            let Ok(sys) = crate::System::from_spec(&spec) else {
                continue;
            };
            let modes = (**sys.modes()).clone();
            out.push((name.clone(), modes.clone(), sys.pantographs().to_vec()));
            for p in &mut spec.pantographs {
                p.shoe_stiffness *= 1e4;
            }
            let stiff: Vec<Pantograph> = spec
                .pantographs
                .iter()
                .map(|p| Pantograph::from_spec(p, "p").unwrap())
                .collect();
            out.push((format!("{name}, stiff contact"), modes, stiff));
        }
        assert!(out.len() >= 16, "{} models", out.len());
        out
    }

    #[test]
    fn the_bound_bounds_every_eigenvalue() {
        for (name, modes, pants) in models() {
            let bound = eigenvalue_bound(&modes, &pants);
            assert!(bound.is_finite() && bound > 0.0, "{name}: {bound}");
            assert!(modes.omega.iter().all(|&w| w <= bound), "{name}");
            for p in &pants {
                let a = on_the_wire(p, modes.max_inverse_mass());
                for l in crate::linear::eigenvalues(&a).unwrap() {
                    assert!(
                        l.norm() <= bound * (1.0 + 1e-12),
                        "{name}: |λ| = {} > {bound}",
                        l.norm()
                    );
                }
            }
        }
    }

    #[test]
    fn the_check_clears_exactly_the_steps_within_the_limit() {
        let mut bound_cleared = 0;
        for (name, modes, pants) in models() {
            let limit = stability_limit(&modes, &pants).step;
            for f in [0.01, 0.25, 0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0, 10.0] {
                let h = f * limit;
                let st = Stability::new(&modes, &pants);
                let checked = st.check(h, &modes, &pants);
                assert_eq!(checked.is_ok(), h <= limit, "{name}: h = {f} × limit");
                if st.limit.get().is_none() {
                    bound_cleared += 1;
                }
                // Asked for afterwards, the limit is the one computed at once.
                assert_eq!(st.limit(&modes, &pants), &stability_limit(&modes, &pants));
            }
        }
        // The bound clears the small steps of every model without the limit.
        assert!(bound_cleared >= 2 * models().len(), "{bound_cleared}");
    }

    #[test]
    fn the_thesis_systems_time_steps_are_cleared_without_the_limit() {
        for name in ["baseline", "ideal", "active", "three-mass"] {
            let spec = crate::reference::system(name).unwrap();
            let sys = crate::System::from_spec(&spec).unwrap();
            let st = Stability::new(sys.modes(), sys.pantographs());
            st.check(sys.time_step(), sys.modes(), sys.pantographs())
                .unwrap();
            assert!(st.limit.get().is_none(), "{name}");
        }
    }

    #[test]
    fn radius_is_that_of_the_full_scan() {
        let (a, b) = (std::f64::consts::FRAC_PI_2, std::f64::consts::PI);
        let n = 20_000;
        let mut nearest = f64::INFINITY;
        for i in 0..=n {
            let angle = a + (b - a) * i as f64 / n as f64;
            let r = rk4_radius(angle);
            assert_eq!(
                r.to_bits(),
                full_scan_radius(angle).to_bits(),
                "angle {angle}"
            );
            nearest = nearest.min(r);
        }
        // The margin the skipped scan relies on.
        assert!(nearest > INSIDE_BELOW + 0.1, "nearest boundary {nearest}");
        // Known values: the real-axis limit 2.7853 and the imaginary-axis 2√2.
        approx::assert_abs_diff_eq!(rk4_radius(b), 2.785293563405282, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(rk4_radius(a), 8f64.sqrt(), epsilon = 1e-9);
    }
}
