//! The validated catenary: wires, droppers, towers, steady arms and point
//! masses at their positions, its damping and its mode selection. Each
//! element is checked in its own file ([`super::element`] lists them); this
//! file expands the layout and puts the lists together.

use serde::Serialize;

use super::damping::Rayleigh;
use super::point_mass::PointMass;
use super::support::{Placed, SteadyArm};
use crate::error::{at_most, invalid, non_negative, positive, SimError};
use crate::spec::{
    CatenarySpec, DropperPlacement, ModeSelection, PointSpringSpec, SagReference, WireSpec,
};

/// A wire's properties (tension N, density kg/m, bending stiffness N·m²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Wire {
    /// Tension, N.
    pub tension: f64,
    /// Linear density, kg/m.
    pub density: f64,
    /// Bending stiffness, N·m².
    pub bending_stiffness: f64,
}

/// A point spring at a position (m) with a stiffness (N/m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointSpring {
    /// Position from the left end, m.
    pub position: f64,
    /// Stiffness, N/m.
    pub stiffness: f64,
}

/// A validated simple catenary.
///
/// Its fields are private (read them through the accessors): a catenary
/// is made only by [`Catenary::from_spec`], so every one has passed its
/// checks, and it is not deserialisable (read a [`CatenarySpec`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Catenary {
    /// Total length, m.
    pub(crate) length: f64,
    /// Messenger (upper wire, A).
    pub(crate) messenger: Wire,
    /// Contact wire (lower wire, B).
    pub(crate) contact_wire: Wire,
    /// Droppers, sorted by position.
    pub(crate) droppers: Vec<PointSpring>,
    /// Towers (messenger supports), sorted by position.
    pub(crate) towers: Vec<PointSpring>,
    /// Steady arms (contact-wire supports), sorted by position.
    pub(crate) steady_arms: Vec<SteadyArm>,
    /// Point masses on either wire (the layout's dropper and clamp masses
    /// included), the explicit ones first, then the layout's in order.
    pub(crate) point_masses: Vec<PointMass>,
    /// Sine terms per wire, M.
    pub(crate) sine_terms: usize,
    /// Modes kept.
    pub(crate) modes: ModeSelection,
    /// Modal damping ratio (0 with Rayleigh damping).
    pub(crate) damping_ratio: f64,
    /// Rayleigh damping, instead of the modal ratio.
    pub(crate) rayleigh: Option<Rayleigh>,
    /// Static contact-wire sag, m, at `sag_reference`.
    pub(crate) sag: f64,
    /// Where the sag is measured.
    pub(crate) sag_reference: SagReference,
    /// The pre-sag, instead of the sag.
    pub(crate) pre_sag: Option<super::presag::PreSag>,
    /// With slack droppers: the distance from a pantograph within which
    /// droppers may slacken, m (see [`crate::spec::SlackDroppersSpec`]).
    pub(crate) slack_within: Option<f64>,
}

/// Most memory the mode computation may take, bytes (4 GiB), as estimated
/// by [`mode_memory`].
pub const MAX_MODE_MEMORY: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;
/// Most point masses accepted (the layout's dropper and clamp masses included).
pub const MAX_POINT_MASSES: usize = 3 * MAX_POINT_SPRINGS;

/// The memory the mode computation of M sine terms takes at its peak,
/// bytes, when `kept` modes are tabulated: the dense 2M × 2M matrices (the
/// stiffness matrix, its mass-scaled copy, the eigen-solver's work and
/// eigenvectors, the Cholesky factor of K kept for static solutions; with
/// a full mass matrix, the mass matrix and its factor too) and the shape
/// table (32M + 1 grid points, the shapes and their slopes).
/// Calibrated against the peak resident memory of `pancat modes`
/// (docs/thesis.md has no such limit; README "Speed").
pub fn mode_memory(m_terms: usize, kept: usize, full_mass: bool) -> f64 {
    let n = 2.0 * m_terms as f64;
    let matrices = if full_mass { 9.0 } else { 6.0 };
    let table = (32.0 * m_terms.max(4) as f64 + 1.0) * 2.0 * (kept.div_ceil(4) * 4) as f64;
    8.0 * (matrices * n * n + table)
}

/// The modes a selection keeps out of 2M, where known before the solve
/// (0 for a frequency cut-off: its table is checked after the solve).
fn kept_bound(modes: ModeSelection, m_terms: usize) -> usize {
    match modes {
        ModeSelection::LowerHalf => m_terms,
        ModeSelection::All => 2 * m_terms,
        ModeSelection::MaxFrequencyHz(_) => 0,
    }
}

/// Refuses M when the mode computation would need more than
/// [`MAX_MODE_MEMORY`], with the estimate; `kept` is the number of modes
/// tabulated (or the most the selection can keep, before the solve).
pub(crate) fn check_memory(
    field: &str,
    m_terms: usize,
    kept: usize,
    full_mass: bool,
    before_solve: bool,
) -> Result<(), SimError> {
    let need = mode_memory(m_terms, kept, full_mass);
    if need <= MAX_MODE_MEMORY {
        return Ok(());
    }
    let gib = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
    let what = match (kept, before_solve) {
        (0, _) => "its 2M × 2M matrices alone".to_string(),
        (k, true) => format!("with up to {k} modes tabulated"),
        (k, false) => format!("with the {k} modes it keeps tabulated"),
    };
    // The largest M that fits with the same share of its modes kept.
    let share = kept as f64 / m_terms as f64;
    let fits_at =
        |m: usize| mode_memory(m, (share * m as f64).ceil() as usize, full_mass) <= MAX_MODE_MEMORY;
    let (mut lo, mut hi) = (1usize, m_terms);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if fits_at(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let fits = lo;
    Err(invalid(
        field,
        format!(
            "M = {m_terms} sine terms {what} needs about {:.1} GiB for the mode computation, more than the {:.0} GiB allowed (about M = {fits} fits with the same share of modes kept)",
            gib(need),
            gib(MAX_MODE_MEMORY)
        ),
    ))
}
/// Longest catenary accepted, m.
pub const MAX_LENGTH: f64 = 1e5;
/// Smallest wire density accepted, kg/m.
pub const MIN_DENSITY: f64 = 1e-6;
/// Most droppers and towers accepted, together.
pub const MAX_POINT_SPRINGS: usize = 10_000;

fn wire(spec: &WireSpec, field: &str) -> Result<Wire, SimError> {
    positive(&format!("{field}.tension"), spec.tension)?;
    positive(&format!("{field}.density"), spec.density)?;
    if spec.density < MIN_DENSITY {
        return Err(invalid(
            format!("{field}.density"),
            format!(
                "must be at least {MIN_DENSITY:e} kg/m, got {:e}",
                spec.density
            ),
        ));
    }
    non_negative(
        &format!("{field}.bending_stiffness"),
        spec.bending_stiffness,
    )?;
    Ok(Wire {
        tension: spec.tension,
        density: spec.density,
        bending_stiffness: spec.bending_stiffness,
    })
}

fn springs(
    list: &[PointSpringSpec],
    length: f64,
    field: &str,
) -> Result<Vec<PointSpring>, SimError> {
    list.iter()
        .enumerate()
        .map(|(i, s)| {
            let f = format!("{field}[{i}]");
            if !(s.position.is_finite() && s.position > 0.0 && s.position < length) {
                return Err(invalid(
                    format!("{f}.position"),
                    format!(
                        "must lie inside the catenary (0 < position < length = {length} m), got {}",
                        s.position
                    ),
                ));
            }
            positive(&format!("{f}.stiffness"), s.stiffness)?;
            Ok(PointSpring {
                position: s.position,
                stiffness: s.stiffness,
            })
        })
        .collect()
}

impl Catenary {
    /// A catenary from a catenary description, or from a system
    /// description's `catenary` (an object that has one), JSON; errors name
    /// the field (`catenary.…` for a system).
    pub fn from_json_or_system(text: &str) -> Result<Self, SimError> {
        let value: serde_json::Value = serde_json::from_str(text)?;
        if value.get("catenary").is_some() {
            let system = crate::spec::SystemSpec::from_json(text)?;
            Catenary::from_spec(&system.catenary, "catenary")
        } else {
            Catenary::from_spec(&crate::spec::CatenarySpec::from_json(text)?, "")
        }
    }

    /// Checks a description and expands its layout. `field` is its path
    /// (`catenary`, or empty for a stand-alone catenary file).
    pub fn from_spec(spec: &CatenarySpec, field: &str) -> Result<Self, SimError> {
        let f = |name: &str| {
            if field.is_empty() {
                name.to_string()
            } else {
                format!("{field}.{name}")
            }
        };
        positive(&f("length"), spec.length)?;
        at_most(&f("length"), spec.length, MAX_LENGTH, "m")?;
        let length = spec.length;
        let messenger = wire(&spec.messenger, &f("messenger"))?;
        let contact_wire = wire(&spec.contact_wire, &f("contact_wire"))?;
        if spec.sine_terms == 0 {
            return Err(invalid(f("sine_terms"), "must be >= 1, got 0"));
        }
        let full_mass = !spec.point_masses.is_empty()
            || spec.steady_arms.iter().any(|s| s.mass != 0.0)
            || spec.layout.as_ref().is_some_and(|l| {
                l.dropper_mass != 0.0
                    || l.clamp_masses.is_some()
                    || l.steady_arm.as_ref().is_some_and(|s| s.mass != 0.0)
            });
        check_memory(
            &f("sine_terms"),
            spec.sine_terms,
            kept_bound(spec.modes, spec.sine_terms),
            full_mass,
            true,
        )?;
        if let ModeSelection::MaxFrequencyHz(hz) = spec.modes {
            positive(&f("modes.max_frequency_hz"), hz)?;
        }
        let (damping_ratio, rayleigh) =
            super::damping::from_spec(spec.damping_ratio, spec.rayleigh_damping.as_ref(), f)?;
        non_negative(&f("sag"), spec.sag)?;
        at_most(
            &f("sag"),
            spec.sag,
            0.1 * spec.length,
            "m (a tenth of the length)",
        )?;
        let mut droppers = springs(&spec.droppers, length, &f("droppers"))?;
        let mut towers: Vec<Placed<PointSpring>> = springs(&spec.towers, length, &f("towers"))?
            .into_iter()
            .enumerate()
            .map(|(i, t)| Placed {
                position: t.position,
                item: t,
                field: f(&format!("towers[{i}].position")),
                what: f(&format!("towers[{i}]")),
                explicit: true,
            })
            .collect();
        let mut arms = super::support::steady_arms(&spec.steady_arms, length, &f("steady_arms"))?;
        let mut point_masses =
            super::point_mass::from_specs(&spec.point_masses, length, &f("point_masses"))?;
        if let Some(layout) = &spec.layout {
            if layout.spans == 0 {
                return Err(invalid(f("layout.spans"), "must be >= 1, got 0"));
            }
            if layout.spans > MAX_POINT_SPRINGS {
                return Err(invalid(
                    f("layout.spans"),
                    format!("must be at most {MAX_POINT_SPRINGS}, got {}", layout.spans),
                ));
            }
            if layout.droppers_per_span > MAX_POINT_SPRINGS / layout.spans {
                return Err(invalid(
                    f("layout.droppers_per_span"),
                    format!(
                        "{} spans of {} droppers exceed the {MAX_POINT_SPRINGS} droppers accepted",
                        layout.spans, layout.droppers_per_span
                    ),
                ));
            }
            positive(&f("layout.dropper_stiffness"), layout.dropper_stiffness)?;
            positive(&f("layout.tower_stiffness"), layout.tower_stiffness)?;
            let span = length / layout.spans as f64;
            let layout_towers: Vec<f64> = (1..layout.spans).map(|j| j as f64 * span).collect();
            for &position in &layout_towers {
                towers.push(Placed {
                    position,
                    item: PointSpring {
                        position,
                        stiffness: layout.tower_stiffness,
                    },
                    field: f("layout.tower_stiffness"),
                    what: format!("the layout's tower at {position} m"),
                    explicit: false,
                });
            }
            if let Some(arm) = &layout.steady_arm {
                arms.extend(super::support::layout_steady_arms(
                    arm,
                    &layout_towers,
                    &f("layout.steady_arm"),
                )?);
            }
            let first_layout_dropper = droppers.len();
            let n = layout.droppers_per_span;
            if let Some(offsets) = &layout.dropper_offsets {
                if offsets.len() != n {
                    return Err(invalid(
                        f("layout.dropper_offsets"),
                        format!(
                            "gives {} positions for droppers_per_span = {n}",
                            offsets.len()
                        ),
                    ));
                }
                for (k, o) in offsets.iter().enumerate() {
                    if !(o.is_finite() && *o > 0.0 && *o < span) {
                        return Err(invalid(
                            f(&format!("layout.dropper_offsets[{k}]")),
                            format!("must lie inside the span (0 < offset < {span} m), got {o}"),
                        ));
                    }
                }
            }
            for j in 0..layout.spans {
                for k in 0..n {
                    let offset = match (&layout.dropper_offsets, layout.dropper_placement) {
                        (Some(o), _) => o[k] / span,
                        (None, DropperPlacement::Centred) => (k as f64 + 0.5) / n as f64,
                        (None, DropperPlacement::AtSpacingStart) => k as f64 / n as f64,
                    };
                    let position = (j as f64 + offset) * span;
                    // A dropper at the catenary's fixed end has no effect.
                    if position > 0.0 && position < length {
                        droppers.push(PointSpring {
                            position,
                            stiffness: layout.dropper_stiffness,
                        });
                    }
                }
            }
            let positions: Vec<f64> = droppers[first_layout_dropper..]
                .iter()
                .map(|d| d.position)
                .collect();
            point_masses.extend(super::dropper::layout_masses(
                layout,
                &positions,
                &f("layout"),
            )?);
        }
        if point_masses.len() > MAX_POINT_MASSES {
            return Err(invalid(
                f("point_masses"),
                format!(
                    "{} point masses (the layout's dropper and clamp masses included) exceed the {MAX_POINT_MASSES} accepted",
                    point_masses.len()
                ),
            ));
        }
        let springs_count = droppers.len() + towers.len() + arms.len();
        if springs_count > MAX_POINT_SPRINGS {
            let what = if arms.is_empty() {
                "droppers and towers"
            } else {
                "droppers, towers and steady arms"
            };
            return Err(invalid(
                f("droppers"),
                format!("{springs_count} {what} exceed the {MAX_POINT_SPRINGS} accepted"),
            ));
        }
        droppers.sort_by(|a, b| a.position.total_cmp(&b.position));
        let pre_sag = match &spec.pre_sag {
            Some(p) => Some(super::presag::from_spec(
                p,
                spec.sag,
                !droppers.is_empty(),
                f,
            )?),
            None => None,
        };
        let slack_within = match &spec.slack_droppers {
            Some(sd) if sd.enabled => {
                positive(&f("slack_droppers.within"), sd.within)?;
                if pre_sag.is_none() {
                    return Err(invalid(
                        f("slack_droppers"),
                        "needs pre_sag: the droppers' static tensions come from it",
                    ));
                }
                Some(sd.within)
            }
            Some(sd) => {
                positive(&f("slack_droppers.within"), sd.within)?;
                None
            }
            None => None,
        };
        let towers = super::support::sorted_distinct(towers, length, "messenger")?;
        let steady_arms = super::support::sorted_distinct(arms, length, "contact wire")?;
        Ok(Catenary {
            length,
            messenger,
            contact_wire,
            droppers,
            towers,
            steady_arms,
            point_masses,
            sine_terms: spec.sine_terms,
            modes: spec.modes,
            damping_ratio,
            rayleigh,
            sag: spec.sag,
            sag_reference: spec.sag_reference,
            pre_sag,
            slack_within,
        })
    }

    /// Total length, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Messenger (upper wire, A).
    pub fn messenger(&self) -> Wire {
        self.messenger
    }

    /// Contact wire (lower wire, B).
    pub fn contact_wire(&self) -> Wire {
        self.contact_wire
    }

    /// Droppers, sorted by position.
    pub fn droppers(&self) -> &[PointSpring] {
        &self.droppers
    }

    /// Towers (messenger supports), sorted by position.
    pub fn towers(&self) -> &[PointSpring] {
        &self.towers
    }

    /// Steady arms (contact-wire supports), sorted by position.
    pub fn steady_arms(&self) -> &[SteadyArm] {
        &self.steady_arms
    }

    /// Point masses on either wire (the layout's dropper and clamp masses
    /// included), the explicit ones first, then the layout's in order.
    pub fn point_masses(&self) -> &[PointMass] {
        &self.point_masses
    }

    /// Sine terms per wire, M.
    pub fn sine_terms(&self) -> usize {
        self.sine_terms
    }

    /// Modes kept.
    pub fn modes(&self) -> ModeSelection {
        self.modes
    }

    /// Modal damping ratio (0 with Rayleigh damping).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }

    /// Rayleigh damping, instead of the modal ratio.
    pub fn rayleigh(&self) -> Option<Rayleigh> {
        self.rayleigh
    }

    /// Static contact-wire sag, m, at `sag_reference`.
    pub fn sag(&self) -> f64 {
        self.sag
    }

    /// Where the sag is measured.
    pub fn sag_reference(&self) -> SagReference {
        self.sag_reference
    }

    /// The pre-sag, instead of the sag.
    pub fn pre_sag(&self) -> Option<super::presag::PreSag> {
        self.pre_sag
    }

    /// With slack droppers: the distance from a pantograph within which
    /// droppers may slacken, m (see [`crate::spec::SlackDroppersSpec`]).
    pub fn slack_within(&self) -> Option<f64> {
        self.slack_within
    }

    /// Wave speed sqrt(ΣT / Σρ), m/s (Section 1.2.2, with the square root of docs/thesis.md).
    pub fn wave_speed(&self) -> f64 {
        ((self.messenger.tension + self.contact_wire.tension)
            / (self.messenger.density + self.contact_wire.density))
            .sqrt()
    }

    /// The position where the sag is measured for [`SagReference::Midspan`]:
    /// the middle of the span (between towers or fixed ends) that holds the
    /// catenary's midpoint; where a tower stands at the midpoint, the span
    /// that starts there. m.
    pub fn midspan(&self) -> f64 {
        let half = 0.5 * self.length;
        let mut start = 0.0;
        let mut end = self.length;
        for t in &self.towers {
            if t.position <= half + 1e-9 * self.length {
                start = t.position;
            } else {
                end = t.position;
                break;
            }
        }
        0.5 * (start + end)
    }

    /// The largest distance between consecutive supports of the contact wire
    /// (droppers and the fixed ends), m: the length the sine series must resolve.
    pub fn largest_dropper_spacing(&self) -> f64 {
        let mut last = 0.0;
        let mut widest: f64 = 0.0;
        for d in &self.droppers {
            widest = widest.max(d.position - last);
            last = d.position;
        }
        widest.max(self.length - last)
    }

    /// The smallest distance between consecutive droppers or fixed ends, m.
    pub fn smallest_dropper_spacing(&self) -> f64 {
        let mut last = 0.0;
        let mut narrowest = f64::INFINITY;
        for d in &self.droppers {
            narrowest = narrowest.min(d.position - last);
            last = d.position;
        }
        narrowest.min(self.length - last)
    }
}
