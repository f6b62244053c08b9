//! The catenary's natural modes from the sine-series energies.
//!
//! Each wire's displacement is a sine series of M terms (A.9). The
//! catenary's elements ([`super::element`]) give the stiffness matrix `K`
//! (the potential energy, A.43) and the mass matrix `M` (the kinetic
//! energy, A.15: diagonal `ρL/2` for bare wires, full once point masses
//! are added); the generalised eigenproblem `K Γ = ω² M Γ` is solved in
//! [`super::eigen`]. Mode shapes are mass-normalised (ΓᵀMΓ = 1, so every
//! modal mass is 1 kg in these units), and the kept modes' contact-wire
//! sine coefficients are laid out for the integrator's exact evaluation of
//! their shapes (see [`ContactBasis`]).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::basis::{zeros, ContactBasis};
use super::eigen::{modal_eigen, StiffnessFactor};
use super::element::{assemble, sin_cos_series, sines, MassMatrix};
use super::geometry::{check_memory, Catenary};
use crate::error::{invalid, SimError};
use crate::spec::{ModeSelection, SagReference};

/// The natural modes of a catenary, ready for simulation.
///
/// Its fields are private (read them through the accessors): modes come
/// only from [`Modes::from_spec`] or [`Modes::compute`], so a
/// [`crate::System`] given shared modes ([`crate::System::with_modes`],
/// which checks that they belong to the description's catenary) gets them
/// as computed.
#[derive(Debug, Clone)]
pub struct Modes {
    /// The catenary they belong to.
    pub(crate) catenary: Catenary,
    /// Natural frequencies of the kept modes, rad/s, ascending.
    pub(crate) omega: Vec<f64>,
    /// Natural frequencies of all 2M modes, rad/s, ascending.
    pub(crate) all_omega: Vec<f64>,
    /// Mass-normalised amplitudes of the kept modes: column i is
    /// [A_i1..A_iM, B_i1..B_iM] (messenger terms, then contact-wire terms).
    pub(crate) amplitudes: DMatrix<f64>,
    /// Static modal displacements under the sag load (zero without sag).
    pub(crate) sag_displacement: Vec<f64>,
    /// The gravity-like load per unit wire mass that gives the requested sag, m/s².
    pub(crate) sag_load: f64,
    basis: ContactBasis,
    /// K's Cholesky factor, for the static solutions. Computed with the
    /// modes, not on first use: it is also the check that K is positive
    /// definite in double precision, and [`Modes::static_stiffness`] has
    /// no error to return. On K's independent blocks it costs under a
    /// tenth of the eigen-solve (thread CPU time, baseline M = 400: 2.2
    /// against 29 ms; modern catenary: 1.6 against 11 ms).
    stiffness: StiffnessFactor,
    /// Whether the catenary has a pre-sag (a static profile).
    static_profile: bool,
    /// With a pre-sag: the static state, generalised coordinates (m).
    static_state: Option<DVector<f64>>,
    /// With a pre-sag: each dropper's static tension, N (in the order of
    /// [`Catenary::droppers`]).
    pub(crate) dropper_tension: Option<Vec<f64>>,
    /// max over a grid of Σφ_i(x)², computed once on first use
    /// ([`Modes::max_inverse_mass`]).
    max_inverse_mass: std::sync::OnceLock<f64>,
    /// The description the catenary was read from, when the modes came
    /// from one ([`Modes::from_spec`]): [`crate::System::with_modes`]
    /// compares a system's catenary block with it before it reads the
    /// block again.
    spec: Option<crate::spec::CatenarySpec>,
    /// The shapes along recent runs' paths ([`crate::path`]).
    pub(crate) paths: crate::path::PathCache,
}

/// The stiffness matrix of A.43 and the mass matrix (diagonal for bare
/// wires, A.15), assembled from the catenary's elements.
pub fn energy_matrices(cat: &Catenary) -> (DMatrix<f64>, MassMatrix) {
    let (k, mass, _) = assemble(cat);
    (k, mass)
}

/// The error for a stiffness matrix that is not positive definite in
/// double precision, naming the inputs that make it so: the stiffest point
/// spring against the wires' own stiffness of the first sine term
/// (T π² / 2L, N/m, the smaller of the two wires), which a tiny length or
/// tension or a huge dropper or tower stiffness drives apart.
fn not_positive_definite(cat: &Catenary) -> SimError {
    let l = cat.length;
    let wire = |w: &super::Wire| w.tension * std::f64::consts::PI.powi(2) / (2.0 * l);
    let (wire_name, wire_k) = if wire(&cat.messenger) <= wire(&cat.contact_wire) {
        ("messenger", wire(&cat.messenger))
    } else {
        ("contact_wire", wire(&cat.contact_wire))
    };
    let spring = cat
        .droppers
        .iter()
        .map(|d| ("dropper", d.stiffness))
        .chain(cat.towers.iter().map(|t| ("tower", t.stiffness)))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let detail = match spring {
        Some((kind, k)) => format!(
            "the stiffest {kind} ({} N/m) is {:.1e} times the {wire_name}'s own stiffness for the first sine term (T π²/2L = {:.3e} N/m, with length = {} m and {wire_name}.tension = {} N)",
            crate::error::fmt_value(k),
            k / wire_k,
            wire_k,
            crate::error::fmt_value(l),
            crate::error::fmt_value(if wire_name == "messenger" { cat.messenger.tension } else { cat.contact_wire.tension }),
        ),
        None => format!(
            "with length = {} m and {wire_name}.tension = {} N",
            crate::error::fmt_value(l),
            crate::error::fmt_value(if wire_name == "messenger" { cat.messenger.tension } else { cat.contact_wire.tension }),
        ),
    };
    SimError::Numerical(format!(
        "catenary: the stiffness matrix is not positive definite in double precision: {detail}; use a longer catenary, higher tensions or softer droppers and towers"
    ))
}

impl Modes {
    /// The one way from a catenary description to its modes: checks it
    /// ([`Catenary::from_spec`], errors naming fields under `field`) and
    /// solves it ([`Modes::compute`]). The system, the optimiser's cache,
    /// the studies' cache and the frequency response's `auto` spring all
    /// come here.
    pub fn from_spec(spec: &crate::spec::CatenarySpec, field: &str) -> Result<Self, SimError> {
        let mut modes = Self::compute(&Catenary::from_spec(spec, field)?)?;
        modes.spec = Some(spec.clone());
        Ok(modes)
    }

    /// Whether these modes belong to the catenary `spec` describes: the
    /// same block as the one they were read from, or else one that reads
    /// as an equal catenary (`field`: its path, for the error if it breaks
    /// a rule).
    pub(crate) fn belong_to(
        &self,
        spec: &crate::spec::CatenarySpec,
        field: &str,
    ) -> Result<bool, SimError> {
        if self.spec.as_ref() == Some(spec) {
            return Ok(true);
        }
        Ok(Catenary::from_spec(spec, field)? == self.catenary)
    }

    /// Solves the eigenproblem, selects the kept modes, tabulates their
    /// shapes and computes the sag state.
    pub fn compute(cat: &Catenary) -> Result<Self, SimError> {
        let m_terms = cat.sine_terms;
        let l = cat.length;
        let (k, mass, point_load) = assemble(cat);
        let (eigenvalues, eigenvectors) = modal_eigen(&k, &mass, m_terms)?;
        let full_mass = matches!(mass, MassMatrix::Full(_));
        drop(mass);
        let mut order: Vec<usize> = (0..2 * m_terms).collect();
        order.sort_by(|&a, &b| eigenvalues[a].total_cmp(&eigenvalues[b]));
        if eigenvalues.iter().any(|v| !v.is_finite()) || eigenvalues[order[0]] <= 0.0 {
            return Err(not_positive_definite(cat));
        }
        let all_omega: Vec<f64> = order.iter().map(|&i| eigenvalues[i].sqrt()).collect();
        let kept = match cat.modes {
            ModeSelection::LowerHalf => m_terms,
            ModeSelection::All => 2 * m_terms,
            ModeSelection::MaxFrequencyHz(hz) => {
                let n = all_omega
                    .iter()
                    .take_while(|w| **w <= 2.0 * std::f64::consts::PI * hz)
                    .count();
                if n == 0 {
                    return Err(invalid(
                        "catenary.modes.max_frequency_hz",
                        format!(
                            "keeps no mode: the lowest natural frequency is {:.4} Hz, got {hz}",
                            all_omega[0] / (2.0 * std::f64::consts::PI)
                        ),
                    ));
                }
                n
            }
        };
        check_memory("catenary.sine_terms", m_terms, kept, full_mass, false)?;
        let mut amplitudes = zeros(2 * m_terms, kept);
        for (col, &i) in order.iter().take(kept).enumerate() {
            let v = eigenvectors.column(i);
            // Sign convention: the largest contact-wire term positive.
            let mut best = 0.0f64;
            for r in 0..m_terms {
                let a = v[m_terms + r];
                if a.abs() > best.abs() {
                    best = a;
                }
            }
            let sign = if best < 0.0 { -1.0 } else { 1.0 };
            for r in 0..2 * m_terms {
                amplitudes[(r, col)] = sign * v[r];
            }
        }
        let omega = all_omega[..kept].to_vec();
        let basis = ContactBasis::new(&amplitudes, m_terms, l, None);
        let stiffness =
            StiffnessFactor::new(&k, m_terms).ok_or_else(|| not_positive_definite(cat))?;
        drop(k);
        let mut modes = Modes {
            catenary: cat.clone(),
            omega,
            all_omega,
            amplitudes,
            sag_displacement: vec![0.0; kept],
            sag_load: 0.0,
            basis,
            stiffness,
            static_profile: false,
            static_state: None,
            dropper_tension: None,
            max_inverse_mass: std::sync::OnceLock::new(),
            paths: Default::default(),
            spec: None,
        };
        if let Some(p) = &cat.pre_sag {
            // The static state is exact (all 2M terms), not a modal sum:
            // the modes describe the motion about it (sag_displacement
            // stays 0) and the pantographs see the wire at
            // static_profile(x) + Σφz.
            let (y, tensions) = super::presag::static_state(cat, p, &point_load, &modes.stiffness)?;
            modes.dropper_tension = Some(tensions);
            let rest: Vec<f64> = (0..m_terms).map(|r| y[m_terms + r]).collect();
            modes.basis = ContactBasis::new(&modes.amplitudes, m_terms, l, Some(&rest));
            modes.sag_load = p.gravity;
            modes.static_profile = true;
            modes.static_state = Some(y);
            return Ok(modes);
        }
        let point_load = (full_mass || point_load.iter().any(|v| *v != 0.0)).then_some(point_load);
        modes.set_sag(cat.sag, point_load.as_ref())?;
        Ok(modes)
    }

    /// The static contact-wire displacement at `x` (m) added to the modal
    /// displacement where a pantograph touches the wire, and that the
    /// metrics measure uplift from: with a pre-sag, the exact static shape
    /// (the sine series of all M contact-wire terms, evaluated as the
    /// integrator does: [`ContactBasis`]); otherwise 0 (the thesis's
    /// undeflected wire; its `sag` is a modal state instead). Allocates;
    /// not for the hot loop.
    pub fn static_profile(&self, x: f64) -> f64 {
        if !self.static_profile {
            return 0.0;
        }
        self.basis.at(x.clamp(0.0, self.catenary.length)).1
    }

    /// Every kept mode's messenger shape minus its contact-wire shape at
    /// `x`, φ_A,i(x) − φ_B,i(x), by direct summation (a dropper's
    /// elongation per unit modal displacement), m.
    pub fn dropper_shapes(&self, x: f64) -> Vec<f64> {
        let m_terms = self.catenary.sine_terms;
        let s = sines(m_terms, self.catenary.length, x);
        (0..self.n_modes())
            .map(|i| {
                (0..m_terms)
                    .map(|m| (self.amplitudes[(m, i)] - self.amplitudes[(m_terms + m, i)]) * s[m])
                    .sum()
            })
            .collect()
    }

    /// The static displacement of the contact wire (`contact_wire` true)
    /// or the messenger at `x`, m, by direct summation of the sine series
    /// (exact; not for the hot loop): with a pre-sag, its static state;
    /// otherwise 0.
    pub fn static_displacement(&self, x: f64, contact_wire: bool) -> f64 {
        let Some(y) = &self.static_state else {
            return 0.0;
        };
        let m = self.catenary.sine_terms;
        let off = if contact_wire { m } else { 0 };
        let s = sines(m, self.catenary.length, x);
        (0..m).map(|r| y[off + r] * s[r]).sum()
    }

    /// Whether the catenary has a static profile ([`Modes::static_profile`] ≠ 0).
    #[inline(always)]
    pub fn has_static_profile(&self) -> bool {
        self.static_profile
    }

    /// The static state under a downward load per unit mass scaled to give
    /// the contact wire the sag `sag` (m): the wires' weight integrated
    /// exactly, plus the point masses' weights `point_load` (the
    /// generalised force per unit load, [`super::element::Element::add_load`]).
    fn set_sag(&mut self, sag: f64, point_load: Option<&DVector<f64>>) -> Result<(), SimError> {
        use std::f64::consts::PI;
        let m_terms = self.catenary.sine_terms;
        let l = self.catenary.length;
        let (ra, rb) = (
            self.catenary.messenger.density,
            self.catenary.contact_wire.density,
        );
        // Modal force of a unit downward load per unit mass: −∫ρφ dx.
        let unit: Vec<f64> = (0..self.n_modes())
            .map(|i| {
                let q: f64 = (1..=m_terms)
                    .filter(|m| m % 2 == 1)
                    .map(|m| {
                        let integral = 2.0 * l / (m as f64 * PI);
                        (ra * self.amplitudes[(m - 1, i)]
                            + rb * self.amplitudes[(m_terms + m - 1, i)])
                            * integral
                    })
                    .sum();
                let q = match point_load {
                    Some(f) => q - self.amplitudes.column(i).dot(f),
                    None => q,
                };
                -q / (self.omega[i] * self.omega[i])
            })
            .collect();
        let depth = match self.catenary.sag_reference {
            SagReference::Midspan => {
                -self.contact_wire_displacement(&unit, self.catenary.midspan())
            }
            SagReference::Maximum => {
                // The contact wire's sine terms under the unit load, then
                // the deepest point over a grid of 32 points per shortest
                // half-wave (the sines from one period of sin(πr/cells)).
                let terms =
                    self.amplitudes.rows(m_terms, m_terms) * DVector::from_column_slice(&unit);
                let cells = 32 * m_terms.max(4);
                let period = 2 * cells;
                let wave: Vec<f64> = (0..period)
                    .map(|r| (PI * r as f64 / cells as f64).sin())
                    .collect();
                let mut deepest = 0.0f64;
                for j in 0..=cells {
                    let (mut r, mut y) = (0usize, 0.0);
                    for t in terms.iter() {
                        r = (r + j) % period;
                        y += t * wave[r];
                    }
                    deepest = deepest.max(-y);
                }
                deepest
            }
        };
        let scale = if sag == 0.0 {
            0.0
        } else if depth > 0.0 {
            sag / depth
        } else {
            return Err(invalid(
                "catenary.sag",
                format!(
                    "the contact wire does not sag under gravity at x = {:.3} m (a support?), so no load gives a sag of {sag} m there; use \"sag_reference\": \"maximum\"",
                    self.catenary.midspan()
                ),
            ));
        };
        self.sag_load = scale;
        self.sag_displacement = unit.iter().map(|z| z * scale).collect();
        Ok(())
    }

    /// The catenary they belong to.
    pub fn catenary(&self) -> &Catenary {
        &self.catenary
    }

    /// Natural frequencies of the kept modes, rad/s, ascending.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Natural frequencies of all 2M modes, rad/s, ascending.
    pub fn all_omega(&self) -> &[f64] {
        &self.all_omega
    }

    /// Mass-normalised amplitudes of the kept modes: column i is
    /// [A_i1..A_iM, B_i1..B_iM] (messenger terms, then contact-wire terms).
    pub fn amplitudes(&self) -> &DMatrix<f64> {
        &self.amplitudes
    }

    /// Static modal displacements under the sag load (zero without sag),
    /// m·√kg.
    pub fn sag_displacement(&self) -> &[f64] {
        &self.sag_displacement
    }

    /// The gravity-like load per unit wire mass that gives the requested
    /// sag, m/s².
    pub fn sag_load(&self) -> f64 {
        self.sag_load
    }

    /// With a pre-sag: each dropper's static tension, N (in the order of
    /// [`Catenary::droppers`]).
    pub fn dropper_tension(&self) -> Option<&[f64]> {
        self.dropper_tension.as_deref()
    }

    /// Number of kept modes N.
    pub fn n_modes(&self) -> usize {
        self.omega.len()
    }

    /// The kept modes' contact-wire sine coefficients, laid out for
    /// evaluating their shapes ([`ContactBasis`]).
    pub fn basis(&self) -> &ContactBasis {
        &self.basis
    }

    /// The contact wire's largest inverse effective mass, 1/kg: the
    /// maximum of Σφ_i(x)² over a grid of 32 points per shortest sine
    /// half-wave (what a point force on the wire accelerates it by, per N;
    /// [`ContactBasis::max_sum_of_squares`]). It depends on the modes only,
    /// so it is computed once and kept (the RK4 limit of every system built
    /// on these modes needs it: a sweep or a search shares it).
    pub fn max_inverse_mass(&self) -> f64 {
        *self
            .max_inverse_mass
            .get_or_init(|| self.basis.max_sum_of_squares(&self.amplitudes))
    }

    /// Contact-wire displacement at `x` for modal displacements `z`, by
    /// direct summation of the sine series (exact; not for the hot loop), m.
    pub fn contact_wire_displacement(&self, z: &[f64], x: f64) -> f64 {
        self.wire_displacement(z, x, self.catenary.sine_terms)
    }

    /// Every kept mode's contact-wire shape φ_i(x) at `x`, by direct
    /// summation of the sine series (exact; the same sums as
    /// [`Modes::contact_wire_displacement`]), m per unit modal displacement.
    pub fn contact_wire_shapes(&self, x: f64) -> Vec<f64> {
        let m_terms = self.catenary.sine_terms;
        let s = sines(m_terms, self.catenary.length, x);
        (0..self.n_modes())
            .map(|i| {
                (0..m_terms)
                    .map(|m| self.amplitudes[(m_terms + m, i)] * s[m])
                    .sum()
            })
            .collect()
    }

    /// Messenger displacement at `x` for modal displacements `z`, m.
    pub fn messenger_displacement(&self, z: &[f64], x: f64) -> f64 {
        self.wire_displacement(z, x, 0)
    }

    fn wire_displacement(&self, z: &[f64], x: f64, offset: usize) -> f64 {
        let m_terms = self.catenary.sine_terms;
        let s = sines(m_terms, self.catenary.length, x);
        let mut y = 0.0;
        for (i, zi) in z.iter().enumerate() {
            let phi: f64 = (0..m_terms)
                .map(|m| self.amplitudes[(offset + m, i)] * s[m])
                .sum();
            y += zi * phi;
        }
        y
    }

    /// Static stiffness of the contact wire to a point load at `x`, N/m,
    /// from the full 2M-term stiffness matrix (all modes: a static solution).
    /// Infinite at the fixed ends.
    pub fn static_stiffness(&self, x: f64) -> f64 {
        let m_terms = self.catenary.sine_terms;
        let s = sines(m_terms, self.catenary.length, x);
        let mut f = DVector::<f64>::zeros(2 * m_terms);
        for m in 0..m_terms {
            f[m_terms + m] = s[m];
        }
        let g = self.stiffness.solve(&f);
        let y: f64 = (0..m_terms).map(|m| g[m_terms + m] * s[m]).sum();
        if y > 0.0 {
            1.0 / y
        } else {
            f64::INFINITY
        }
    }

    /// Mean of the static stiffness over `[from, to]` sampled at `points`
    /// evenly spaced interior points (midpoint rule), N/m.
    pub fn mean_static_stiffness(&self, from: f64, to: f64, points: usize) -> f64 {
        let n = points.max(1);
        (0..n)
            .map(|i| self.static_stiffness(from + (i as f64 + 0.5) / n as f64 * (to - from)))
            .sum::<f64>()
            / n as f64
    }

    /// Per kept mode: frequency (Hz) and modal mass (kg) for the shape scaled
    /// to a largest displacement of 1 m on either wire.
    pub fn report(&self) -> Vec<ModeInfo> {
        let m_terms = self.catenary.sine_terms;
        let points = 16 * m_terms + 1;
        let mut grid = zeros(points + 1, m_terms);
        let (mut s, mut c) = (vec![0.0; m_terms], vec![0.0; m_terms]);
        for j in 0..=points {
            sin_cos_series(
                std::f64::consts::PI * j as f64 / points as f64,
                &mut s,
                &mut c,
            );
            grid.row_mut(j).copy_from_slice(&s);
        }
        // Shapes of every mode on the grid, one matrix product per wire.
        let messenger = &grid * self.amplitudes.rows(0, m_terms);
        let contact = &grid * self.amplitudes.rows(m_terms, m_terms);
        (0..self.n_modes())
            .map(|i| {
                let a = messenger.column(i).amax();
                let b = contact.column(i).amax();
                let peak = a.max(b);
                ModeInfo {
                    index: i + 1,
                    frequency_hz: self.omega[i] / (2.0 * std::f64::consts::PI),
                    modal_mass: 1.0 / (peak * peak),
                    contact_wire_share: b / peak,
                }
            })
            .collect()
    }
}

/// One mode as reported to the user.
#[derive(Debug, Clone, Serialize)]
pub struct ModeInfo {
    /// Mode number, 1-based.
    pub index: usize,
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Modal mass for the shape scaled to a largest displacement of 1 m, kg.
    pub modal_mass: f64,
    /// Largest contact-wire displacement over the largest displacement of either wire.
    pub contact_wire_share: f64,
}
