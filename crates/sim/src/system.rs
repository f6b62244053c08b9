//! A built system: the catenary's modes and the pantographs (the model),
//! and the run settings ([`RunSettings`]), validated together and ready to
//! step.
//!
//! The fields are private: a system is built from a description
//! ([`System::from_spec`], [`System::with_modes`]) and changed only
//! through methods that check the change against the same rules
//! ([`System::set_run_settings`], [`System::set_speed_kmh`],
//! [`System::set_pantographs`]: the number of steps, the pantographs'
//! positions within the run, the window, the statistics and the RK4
//! stability limit), so every system that exists has passed them. The
//! model's derived values (the modes' stiffness and damping in blocks, the
//! stability limit, the slack droppers) are computed once and kept across
//! such changes: a new speed costs no mode or eigenvalue computation.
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

use crate::catenary::basis::{aligned, blocks_for, dot, Aligned, Block, LANES};
use crate::catenary::slack::Slack;
use crate::catenary::Modes;
use crate::contact;
use crate::error::{invalid, SimError};
use crate::pantograph::{Pantograph, Stop};
use crate::spec::SystemSpec;
use crate::statistics::StatisticsSettings;

pub use crate::shapes::ContactShapes;
pub use settings::RunSettings;
pub use stability::rk4_step_limit;

mod checks;
mod settings;
mod stability;

use checks::{check, too_many_pantographs, Checked};

/// A validated, ready-to-run system (see the module docs).
///
/// Its settings change only through the checked methods:
///
/// ```
/// # fn main() -> Result<(), pancat_sim::SimError> {
/// let spec = pancat_sim::reference::system("baseline")?;
/// let mut sys = pancat_sim::System::from_spec(&spec)?;
/// sys.set_speed_kmh(150.0)?;
/// let too_long = sys.run_settings().clone().with_time_step(1.0);
/// assert!(sys.set_run_settings(too_long).is_err()); // past the RK4 limit
/// assert_eq!(sys.time_step(), spec.time_step);
/// # Ok(())
/// # }
/// ```
///
/// and not by writing its fields:
///
/// ```compile_fail
/// # let spec = pancat_sim::reference::system("baseline").unwrap();
/// let mut sys = pancat_sim::System::from_spec(&spec).unwrap();
/// sys.time_step = 1.0; // private
/// ```
#[derive(Debug, Clone)]
pub struct System {
    /// Display name.
    pub(crate) name: String,
    /// The catenary's modes (shareable between systems with the same catenary).
    pub(crate) modes: Arc<Modes>,
    /// The pantographs.
    pub(crate) pantographs: Vec<Pantograph>,
    /// The run settings as given; `speed` to `statistics` below are
    /// derived from them (by [`System::apply`] only).
    run: RunSettings,
    /// Train speed, m/s.
    pub(crate) speed: f64,
    /// Run length, s.
    pub(crate) duration: f64,
    /// Time step, s.
    pub(crate) time_step: f64,
    /// Metrics window (start, optional end), s after each pantograph reaches the catenary.
    pub(crate) window: (f64, Option<f64>),
    /// Number of RK4 steps.
    pub(crate) steps: usize,
    /// The filtered statistics' settings (used when a run asks for them),
    /// or why the default settings do not fit this system (an explicit
    /// `statistics` object that does not fit is refused instead).
    pub(crate) statistics: Result<StatisticsSettings, String>,
    /// Legal but suspicious settings, in words.
    pub(crate) warnings: Vec<String>,
    /// Per mode, in blocks: ω_i², 2ζω_i and the sag load's modal force ω_i² z_sag,i.
    pub(crate) stiffness: Aligned<Block>,
    pub(crate) damping: Aligned<Block>,
    pub(crate) sag_force: Aligned<Block>,
    /// RK4's step in closed form for these modes at `time_step` (set with
    /// it, by [`System::apply`]).
    pub(crate) propagator: crate::integrator::propagator::Propagator,
    /// Where each pantograph's states start, and (last) the state's length.
    offsets: Vec<usize>,
    /// The number of states of every pantograph when they all have the
    /// same, else 0.
    pub(crate) uniform_states: usize,
    /// Tension-only droppers near the pantographs, if the catenary has them.
    pub(crate) slack: Option<Slack>,
    /// The model's largest stable RK4 step, s, and what sets it (computed
    /// when first needed).
    stability: stability::Stability,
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

/// Where each pantograph's states start (and, last, the state's length),
/// and the number of states of every pantograph when they all have the
/// same, else 0.
fn layout(modes: &Modes, pantographs: &[Pantograph]) -> (Vec<usize>, usize) {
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
    (offsets, uniform_states)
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
        if !modes.belong_to(&spec.catenary, "catenary")? {
            return Err(invalid(
                "catenary",
                "the modes supplied were computed for a different catenary",
            ));
        }
        too_many_pantographs(spec.pantographs.len())?;
        let run = RunSettings::from_spec(spec);
        run.check()?;
        if spec.pantographs.is_empty() {
            return Err(invalid("pantographs", "must list at least one pantograph"));
        }
        let pantographs = spec
            .pantographs
            .iter()
            .enumerate()
            .map(|(i, p)| Pantograph::from_spec(p, &format!("pantographs[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let name = spec.name.clone().unwrap_or_else(|| "system".into());
        Self::assemble(name, modes, pantographs, run)
    }

    /// Checks `run` against the model and computes the derived values.
    fn assemble(
        name: String,
        modes: Arc<Modes>,
        pantographs: Vec<Pantograph>,
        run: RunSettings,
    ) -> Result<Self, SimError> {
        let checked = check(&modes, &pantographs, &run)?;
        let stability = stability::Stability::new(&modes, &pantographs);
        stability.check(run.time_step(), &modes, &pantographs)?;
        let zeta = modes.catenary.damping_ratio;
        let stiffness: Vec<f64> = modes.omega.iter().map(|w| w * w).collect();
        let damping: Vec<f64> = match modes.catenary.rayleigh {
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
            let mut b = aligned([0.0; LANES], blocks_for(v.len()));
            for (i, x) in v.iter().enumerate() {
                b[i / LANES][i % LANES] = *x;
            }
            b
        };
        let (offsets, uniform_states) = layout(&modes, &pantographs);
        let slack = Slack::build(&modes);
        let mut sys = System {
            name,
            stiffness: blocks(&stiffness),
            damping: blocks(&damping),
            sag_force: blocks(&sag_force),
            propagator: Default::default(),
            modes,
            pantographs,
            speed: run.speed(),
            duration: run.duration(),
            time_step: run.time_step(),
            window: run.window(),
            run: run.clone(),
            steps: 0,
            statistics: Err(String::new()),
            warnings: Vec::new(),
            offsets,
            uniform_states,
            slack,
            stability,
        };
        sys.apply(run, checked);
        Ok(sys)
    }

    /// Takes checked run settings: the derived fields and the warnings.
    fn apply(&mut self, run: RunSettings, checked: Checked) {
        self.speed = run.speed();
        self.duration = run.duration();
        self.time_step = run.time_step();
        if self.propagator.h != self.time_step {
            self.propagator = crate::integrator::propagator::Propagator::new(
                &self.stiffness,
                &self.damping,
                &self.sag_force,
                self.time_step,
            );
        }
        self.window = run.window();
        self.steps = checked.steps;
        self.statistics = checked.statistics;
        self.run = run;
        self.warnings = collect_warnings(&self.modes, &self.pantographs, self.speed);
    }

    /// Runs this model with other settings, checked as a description's are
    /// (errors name the description's field: `time_step`, `speed_kmh`,
    /// `window.start`, `pantographs[i].start_position`, `statistics...`;
    /// a step past the stability limit is [`SimError::TimeStep`]). On an
    /// error the system is unchanged. Computes no modes or eigenvalues.
    pub fn set_run_settings(&mut self, run: RunSettings) -> Result<(), SimError> {
        let checked = check(&self.modes, &self.pantographs, &run)?;
        self.stability
            .check(run.time_step(), &self.modes, &self.pantographs)?;
        self.apply(run, checked);
        Ok(())
    }

    /// Runs this model at another speed, km/h (see
    /// [`System::set_run_settings`]).
    pub fn set_speed_kmh(&mut self, speed_kmh: f64) -> Result<(), SimError> {
        self.set_run_settings(self.run.clone().with_speed_kmh(speed_kmh))
    }

    /// Replaces the pantographs (each validated by
    /// [`Pantograph::from_spec`]), checked with the run settings as a
    /// description's are, the stability limit recomputed for them. On an
    /// error the system is unchanged. The catenary's modes are kept.
    pub fn set_pantographs(&mut self, pantographs: Vec<Pantograph>) -> Result<(), SimError> {
        let checked = check(&self.modes, &pantographs, &self.run)?;
        let stability = stability::Stability::new(&self.modes, &pantographs);
        stability.check(self.run.time_step(), &self.modes, &pantographs)?;
        let (offsets, uniform_states) = layout(&self.modes, &pantographs);
        self.pantographs = pantographs;
        self.offsets = offsets;
        self.uniform_states = uniform_states;
        self.stability = stability;
        self.apply(self.run.clone(), checked);
        Ok(())
    }

    /// Display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The catenary's modes (shareable: [`System::with_modes`]).
    pub fn modes(&self) -> &Arc<Modes> {
        &self.modes
    }

    /// The pantographs, in the description's order.
    pub fn pantographs(&self) -> &[Pantograph] {
        &self.pantographs
    }

    /// The run settings (checked against this model).
    pub fn run_settings(&self) -> &RunSettings {
        &self.run
    }

    /// Train speed, m/s.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Run length, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// RK4 time step, s.
    pub fn time_step(&self) -> f64 {
        self.time_step
    }

    /// Metrics window (start, optional end), s after each pantograph
    /// reaches the catenary.
    pub fn window(&self) -> (f64, Option<f64>) {
        self.window
    }

    /// Number of RK4 steps of a run.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The filtered statistics' settings (used when a run asks for them),
    /// or why the default settings do not fit this system (an explicit
    /// `statistics` object that does not fit is refused when the system is
    /// built).
    pub fn statistics(&self) -> Result<&StatisticsSettings, &str> {
        self.statistics.as_ref().map_err(String::as_str)
    }

    /// Legal but suspicious settings, in words.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Tension-only droppers near the pantographs, if the catenary has them.
    pub fn slack(&self) -> Option<&Slack> {
        self.slack.as_ref()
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

    /// The largest stable RK4 step (s) and what sets it, computed once per
    /// model, when first asked for (building a system checks its time step
    /// against a bound on the model's eigenvalues first, and computes the
    /// limit only where the bound does not clear it).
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
        let limit = self.stability.limit(&self.modes, &self.pantographs);
        (limit.step, limit.cause())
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

/// Legal but suspicious settings of a model at `speed` (m/s), in words.
fn collect_warnings(modes: &Modes, pantographs: &[Pantograph], speed: f64) -> Vec<String> {
    let cat = &modes.catenary;
    let mut w = Vec::new();
    let wave = cat.wave_speed();
    if speed > 0.7 * wave {
        w.push(format!(
            "speed_kmh: {:.1} km/h is {:.0}% of the wave speed ({:.1} km/h); above 70% the model's results are doubtful",
            speed * 3.6,
            100.0 * speed / wave,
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
    for (i, p) in pantographs.iter().enumerate() {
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
