//! A built system: the catenary's modes, the pantographs and the run
//! settings, validated once and ready to step.
//!
//! The simulation state is one flat vector
//! `[z_1..z_N, 0.., ż_1..ż_N, 0.., (y_1, ẏ_1, …, y_n, ẏ_n, y_s) per pantograph]`:
//! modal displacements (mass-normalised, so z has units m·√kg) and
//! velocities, each padded with zeros to a whole number of
//! [`LANES`]-mode blocks ([`System::padded_modes`] entries), then each
//! pantograph's 2n + 1 states (m, m/s; [`crate::pantograph`]) from
//! [`System::pantograph_offset`]. The
//! right-hand side ([`System::derivatives`]) costs O(N) per pantograph in
//! contact.

use std::sync::Arc;

use crate::catenary::basis::{blocks_for, dot, Block, LANES};
use crate::catenary::{Catenary, Modes};
use crate::contact;
use crate::error::{invalid, positive, SimError};
use crate::pantograph::assembly::Damping;
use crate::pantograph::{Pantograph, Stop};
use crate::spec::SystemSpec;

pub use crate::shapes::ContactShapes;

/// A validated, ready-to-run system.
#[derive(Debug, Clone)]
pub struct System {
    /// Display name.
    pub name: String,
    /// The catenary's modes (shareable between systems with the same catenary).
    pub modes: Arc<Modes>,
    /// The pantographs.
    pub pantographs: Vec<Pantograph>,
    /// Train speed, m/s.
    pub speed: f64,
    /// Run length, s.
    pub duration: f64,
    /// Time step, s.
    pub time_step: f64,
    /// Metrics window (start, optional end), s after each pantograph reaches the catenary.
    pub window: (f64, Option<f64>),
    /// Legal but suspicious settings, in words.
    pub warnings: Vec<String>,
    /// Number of RK4 steps.
    pub steps: usize,
    /// The filtered statistics' settings (used when a run asks for them),
    /// or why the default settings do not fit this system (an explicit
    /// `statistics` object that does not fit is refused instead).
    pub statistics: Result<crate::statistics::StatisticsSettings, String>,
    /// Per mode, in blocks: ω_i², 2ζω_i and the sag load's modal force ω_i² z_sag,i.
    pub(crate) stiffness: Vec<Block>,
    pub(crate) damping: Vec<Block>,
    pub(crate) sag_force: Vec<Block>,
    /// Where each pantograph's states start, and (last) the state's length.
    offsets: Vec<usize>,
    /// The number of states of every pantograph when they all have the
    /// same, else 0.
    pub(crate) uniform_states: usize,
    /// Tension-only droppers near the pantographs, if the catenary has them.
    pub slack: Option<crate::catenary::slack::Slack>,
}

/// Fastest train accepted, km/h.
pub const MAX_SPEED_KMH: f64 = 1000.0;
/// Most pantographs a system may have (each adds its states and contact to every step).
pub const MAX_PANTOGRAPHS: usize = 100;
/// Most RK4 steps a run may take.
pub const MAX_STEPS: usize = 100_000_000;

/// When a pantograph starting at `x0` (m) at `speed` (m/s) is under a
/// catenary of `length` (m) during a run of `duration` (s): (entry, exit), s.
pub fn time_under_catenary(x0: f64, speed: f64, length: f64, duration: f64) -> (f64, f64) {
    if speed == 0.0 {
        return (0.0, duration);
    }
    let entry = (-x0 / speed).max(0.0);
    let exit = ((length - x0) / speed).min(duration);
    (entry, exit)
}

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
/// [`System::stability_limit`]), s, and whether the eigenvalue that sets it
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

impl System {
    /// Validates a description and computes the catenary's modes.
    pub fn from_spec(spec: &SystemSpec) -> Result<Self, SimError> {
        let modes = Arc::new(Modes::from_spec(&spec.catenary, "catenary")?);
        Self::with_modes(spec, modes)
    }

    /// Validates a description whose catenary has already been solved:
    /// `modes` must belong to the same catenary (checked).
    pub fn with_modes(spec: &SystemSpec, modes: Arc<Modes>) -> Result<Self, SimError> {
        let catenary = Catenary::from_spec(&spec.catenary, "catenary")?;
        if catenary != modes.catenary {
            return Err(invalid(
                "catenary",
                "the modes supplied were computed for a different catenary",
            ));
        }
        if spec.pantographs.len() > MAX_PANTOGRAPHS {
            return Err(invalid(
                "pantographs",
                format!(
                    "at most {MAX_PANTOGRAPHS} pantographs, got {}",
                    spec.pantographs.len()
                ),
            ));
        }
        crate::error::non_negative("speed_kmh", spec.speed_kmh)?;
        crate::error::at_most("speed_kmh", spec.speed_kmh, MAX_SPEED_KMH, "km/h")?;
        positive("duration", spec.duration)?;
        positive("time_step", spec.time_step)?;
        let steps = (spec.duration / spec.time_step).round();
        if steps > MAX_STEPS as f64 {
            return Err(SimError::Resource(format!(
                "duration / time_step = {steps:e} steps, more than the {MAX_STEPS:e} a run may take"
            )));
        }
        if spec.time_step > spec.duration {
            return Err(invalid(
                "time_step",
                format!(
                    "must not exceed the duration ({} s), got {}",
                    spec.duration, spec.time_step
                ),
            ));
        }
        if spec.pantographs.is_empty() {
            return Err(invalid("pantographs", "must list at least one pantograph"));
        }
        let length = catenary.length;
        let speed = spec.speed_kmh / 3.6;
        let pantographs = spec
            .pantographs
            .iter()
            .enumerate()
            .map(|(i, p)| Pantograph::from_spec(p, &format!("pantographs[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let (start, end) = (spec.window.start, spec.window.end);
        if !(start.is_finite() && start >= 0.0) {
            return Err(invalid(
                "window.start",
                format!("must be >= 0, got {start}"),
            ));
        }
        if let Some(e) = end {
            if !(e.is_finite() && e > start) {
                return Err(invalid(
                    "window.end",
                    format!("must be greater than window.start ({start} s), got {e}"),
                ));
            }
        }
        for (i, p) in pantographs.iter().enumerate() {
            if speed == 0.0 && p.start_position < 0.0 {
                return Err(invalid(
                    format!("pantographs[{i}].start_position"),
                    format!(
                        "a standing pantograph (speed_kmh = 0) must be under the catenary (0 to {length} m), got {}",
                        p.start_position
                    ),
                ));
            }
            if p.start_position >= length {
                return Err(invalid(
                    format!("pantographs[{i}].start_position"),
                    format!(
                        "must be before the catenary's end ({length} m), got {}",
                        p.start_position
                    ),
                ));
            }
            let (entry, exit) = time_under_catenary(p.start_position, speed, length, spec.duration);
            if entry >= spec.duration {
                return Err(invalid(
                    format!("pantographs[{i}].start_position"),
                    format!(
                        "{} m behind the catenary, it arrives at {entry:.4} s, after the run ends ({} s)",
                        -p.start_position, spec.duration
                    ),
                ));
            }
            let from = entry + start;
            let to = end.map_or(exit, |e| (entry + e).min(exit));
            if from >= to {
                return Err(invalid(
                    "window.start",
                    format!(
                        "the window starts at {from:.4} s, after the end ({to:.4} s) of pantographs[{i}]'s time under the catenary in this run (it is there from {entry:.4} s to {exit:.4} s)"
                    ),
                ));
            }
        }
        let statistics = match crate::statistics::StatisticsSettings::from_spec(spec, &catenary) {
            Err(e) if spec.statistics.is_some() => return Err(e),
            other => other.map_err(|e| e.to_string()),
        };
        let zeta = catenary.damping_ratio;
        let stiffness: Vec<f64> = modes.omega.iter().map(|w| w * w).collect();
        let damping: Vec<f64> = match catenary.rayleigh {
            // ΓᵀCΓ = αI + βΩ² (crate::catenary::damping).
            Some(r) => modes
                .omega
                .iter()
                .map(|w| r.alpha + r.beta * w * w)
                .collect(),
            None => modes.omega.iter().map(|w| 2.0 * zeta * w).collect(),
        };
        let sag_force: Vec<f64> = stiffness
            .iter()
            .zip(&modes.sag_displacement)
            .map(|(k, z)| k * z)
            .collect();
        let blocks = |v: &[f64]| {
            let mut b = vec![[0.0; LANES]; blocks_for(v.len())];
            for (i, x) in v.iter().enumerate() {
                b[i / LANES][i % LANES] = *x;
            }
            b
        };
        let (stiffness, damping, sag_force) =
            (blocks(&stiffness), blocks(&damping), blocks(&sag_force));
        let steps = steps as usize;
        let first = 2 * blocks_for(modes.n_modes()) * LANES;
        let offsets: Vec<usize> = std::iter::once(first)
            .chain(pantographs.iter().scan(first, |o, p| {
                *o += p.n_states();
                Some(*o)
            }))
            .collect();
        let ns = pantographs[0].n_states();
        let uniform_states = if pantographs.iter().all(|p| p.n_states() == ns) {
            ns
        } else {
            0
        };
        let modes_for_slack = modes.clone();
        let mut sys = System {
            name: spec.name.clone().unwrap_or_else(|| "system".into()),
            modes,
            pantographs,
            speed,
            duration: spec.duration,
            time_step: spec.time_step,
            window: (start, end),
            warnings: Vec::new(),
            steps,
            statistics,
            stiffness,
            damping,
            sag_force,
            offsets,
            uniform_states,
            slack: crate::catenary::slack::Slack::build(&modes_for_slack),
        };
        let (max_step, cause) = sys.stability_limit();
        if spec.time_step > max_step {
            return Err(SimError::TimeStep {
                time_step: spec.time_step,
                max_step,
                cause,
            });
        }
        sys.warnings = sys.collect_warnings();
        Ok(sys)
    }

    /// Number of kept modes N.
    pub fn n_modes(&self) -> usize {
        self.modes.n_modes()
    }

    /// Number of modal entries in each half of the state: N rounded up to
    /// whole blocks of [`LANES`] (the extra entries stay zero).
    pub fn padded_modes(&self) -> usize {
        blocks_for(self.n_modes()) * LANES
    }

    /// Where pantograph `p`'s states ([`Pantograph::n_states`] of them)
    /// start in the state vector.
    #[inline(always)]
    pub fn pantograph_offset(&self, p: usize) -> usize {
        self.offsets[p]
    }

    /// Length of the flat state vector.
    pub fn state_len(&self) -> usize {
        self.offsets[self.pantographs.len()]
    }

    /// The largest stable RK4 step and what sets it.
    ///
    /// Two limits: the fastest kept mode with its damping (exact RK4
    /// region), and for each pantograph the eigenvalues of its assembled
    /// system ([`Pantograph::state_matrix`]: feedback folded in, one-way
    /// dampers as if acting, the series joint) with the head on the shoe
    /// spring to a point mass standing for the wire where it is most
    /// flexible (1 / max_x Σφ_i(x)², the wire's effective mass there): each
    /// eigenvalue λ allows h ≤ r(arg λ) / |λ|, r the radius of the RK4
    /// region along that ray (the imaginary axis's for an unstable λ).
    pub fn stability_limit(&self) -> (f64, String) {
        let zeta = self.modes.catenary.damping_ratio;
        let n = self.n_modes();
        let w_max = self.modes.omega[n - 1];
        let mut best = match self.modes.catenary.rayleigh {
            None => (
                rk4_step_limit(w_max, zeta),
                format!(
                    "the fastest kept mode (mode {n}, {:.2} Hz)",
                    w_max / (2.0 * std::f64::consts::PI)
                ),
            ),
            Some(r) => {
                // Every mode has its own ratio; the tightest limit wins.
                let (i, limit) = self
                    .modes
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
                        self.modes.omega[i] / (2.0 * std::f64::consts::PI),
                        r.ratio(self.modes.omega[i])
                    ),
                )
            }
        };
        // max over the grid of Σφ_i(x)²: the wire's inverse effective mass
        // at x, scanned once per set of modes.
        let inv_mass = self.modes.max_inverse_mass();
        for (i, p) in self.pantographs.iter().enumerate() {
            let (limit, real, rate) = pantograph_step_limit(p, inv_mass);
            if limit < best.0 {
                let lag = p.actuator_lag();
                let cause = if real && p.has_lag() && (rate * lag - 1.0).abs() < 0.25 {
                    format!("pantographs[{i}]'s actuator lag (τ = {lag:e} s: its pole at −1/τ)")
                } else if real && p.series.is_some() {
                    format!("pantographs[{i}]'s series suspension joint")
                } else {
                    let (k, m) = p.masses().iter().copied().enumerate().fold(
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

    fn collect_warnings(&self) -> Vec<String> {
        let cat = &self.modes.catenary;
        let mut w = Vec::new();
        let wave = cat.wave_speed();
        if self.speed > 0.7 * wave {
            w.push(format!(
                "speed_kmh: {:.1} km/h is {:.0}% of the wave speed ({:.1} km/h); above 70% the model's results are doubtful",
                self.speed * 3.6,
                100.0 * self.speed / wave,
                wave * 3.6
            ));
        }
        let resolution = cat.length / cat.sine_terms as f64;
        if !cat.droppers.is_empty() {
            let spacing = cat.smallest_dropper_spacing();
            if resolution > 0.5 * spacing {
                w.push(format!(
                    "catenary.sine_terms: M = {} resolves half-waves of {:.2} m, not much finer than the {:.2} m dropper spacing; results depend on M (see `pancat simulate --convergence`)",
                    cat.sine_terms, resolution, spacing
                ));
            }
        }
        for (i, p) in self.pantographs.iter().enumerate() {
            if let Some(st) = p.stops {
                if st.upper > 0.2 || st.lower < -0.2 {
                    w.push(format!(
                        "pantographs[{i}].stops: a travel beyond 0.2 m (the lumped model's range of validity) will hardly ever engage"
                    ));
                }
            }
        }
        w
    }

    /// Position of pantograph `p` at time `t`, m.
    #[inline(always)]
    pub fn position(&self, p: usize, t: f64) -> f64 {
        self.pantographs[p].start_position + self.speed * t
    }

    /// Whether a position lies under the catenary.
    #[inline(always)]
    pub fn under_catenary(&self, x: f64) -> bool {
        x >= 0.0 && x <= self.modes.catenary.length
    }

    /// The initial state: catenary at rest in its static (sagged) shape,
    /// pantographs in static equilibrium (all their displacements zero).
    /// With a pre-sag, each pantograph starts raised or lowered as a whole
    /// to the wire's static height where it starts (where it meets the
    /// catenary, for one behind it: the fixed end, 0), so that its shoe
    /// starts compressed by its uplift force alone.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut y = vec![0.0; self.state_len()];
        y[..self.n_modes()].copy_from_slice(&self.modes.sag_displacement);
        if self.modes.has_static_profile() {
            for (p, pant) in self.pantographs.iter().enumerate() {
                let x = pant.start_position.max(0.0);
                let rest = self.modes.static_profile(x);
                let off = self.offsets[p];
                // Displacements y_1..y_n and the series joint y_s.
                for i in (0..2 * pant.n_masses()).step_by(2) {
                    y[off + i] = rest;
                }
                y[off + 2 * pant.n_masses()] = rest;
            }
        }
        y
    }

    /// Contact-wire displacement at pantograph `p`'s position and its
    /// compression force, for state `y` at time `t`; the kept modes' shapes
    /// there are written into `phi` (length N). `None` while the pantograph
    /// is not under the catenary. The shapes are evaluated exactly, as the
    /// integrator does ([`crate::catenary::ContactBasis::at`]); allocates, so
    /// not for the hot loop.
    pub fn contact(&self, p: usize, t: f64, y: &[f64], phi: &mut [f64]) -> Option<(f64, f64)> {
        let x = self.position(p, t);
        if !self.under_catenary(x) {
            return None;
        }
        let n = self.n_modes();
        let (shapes, rest) = self.modes.basis().at(x);
        phi[..n].copy_from_slice(&shapes);
        let y_cat = dot(&shapes, &y[..n]) + rest;
        let s = &y[self.pantograph_offset(p)..];
        let pant = &self.pantographs[p];
        Some((
            y_cat,
            contact::compression(pant.uplift_force, pant.shoe_stiffness, s[0], y_cat),
        ))
    }

    /// The right-hand side dy/dt for state `y`, with the mode shapes at the
    /// pantographs' positions at that time in `shapes` (see
    /// [`ContactShapes::fill`]). `stops` holds each pantograph's stop state;
    /// each pantograph's (wire displacement, compression) is written into
    /// `contacts` (`None` while it is not under the catenary). Allocation-free;
    /// O(N) per pantograph.
    ///
    /// This is the model's right-hand side written plainly; the integrator
    /// ([`crate::integrator::Rk4`]) evaluates the same expressions, fused
    /// into its passes over the modes, and a test checks that its steps
    /// are bit for bit those of textbook RK4 on this function.
    pub fn derivatives(
        &self,
        y: &[f64],
        stops: &[Stop],
        shapes: &ContactShapes,
        out: &mut [f64],
        contacts: &mut [Option<(f64, f64)>],
    ) {
        let n = self.padded_modes();
        let (z, zd) = (&y[..n], &y[n..2 * n]);
        // Pantographs first: their contact forces enter the modal equations.
        let (modal, pantographs) = out.split_at_mut(2 * n);
        for (p, pant) in self.pantographs.iter().enumerate() {
            let (from, to) = (self.offsets[p] - 2 * n, self.offsets[p + 1] - 2 * n);
            let d = &mut pantographs[from..to];
            let Some(phi) = shapes.of(p) else {
                contacts[p] = None;
                d.fill(0.0);
                continue;
            };
            let s = &y[self.offsets[p]..self.offsets[p + 1]];
            let y_cat = shapes.wire(p, dot(phi, z));
            let compression =
                contact::compression(pant.uplift_force, pant.shoe_stiffness, s[0], y_cat);
            contacts[p] = Some((y_cat, compression));
            pant.derivatives(s, contact::contact_force(compression), stops[p], d);
        }
        let (q, k, c) = (
            self.sag_force.as_flattened(),
            self.stiffness.as_flattened(),
            self.damping.as_flattened(),
        );
        let (dz, dzd) = modal.split_at_mut(n);
        dz.copy_from_slice(zd);
        for i in 0..n {
            dzd[i] = q[i] - k[i] * z[i] - c[i] * zd[i];
        }
        // Each pantograph in contact pushes on the wire with F·φ_i(x).
        for (p, c) in contacts.iter().enumerate() {
            if let (Some((_, compression)), Some(phi)) = (c, shapes.of(p)) {
                let force = contact::contact_force(*compression);
                for i in 0..n {
                    dzd[i] += force * phi[i];
                }
            }
        }
        // Each slack dropper among the candidates adds T·ψ_i (T < 0).
        if let Some(sl) = &self.slack {
            for &d in shapes.candidates() {
                let psi = sl.psi_of(d).as_flattened();
                let f = sl.correction(d, dot(psi, z));
                for i in 0..n {
                    dzd[i] += f * psi[i];
                }
            }
        }
    }
}
