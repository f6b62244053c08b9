//! The pantograph: one description of a lumped chain of masses, from
//! which everything else about it is derived.
//!
//! A [`Pantograph`] is a chain of n masses (2 ≤ n ≤ [`MAX_MASSES`]) whose
//! first mass is the **head** (the contact node: it touches the wire
//! through the shoe spring K_s, [`crate::contact`]). Link i joins mass i
//! to mass i + 1; the last link joins the bottom mass to the ground. Each
//! link carries the elements of [`element`] (spring, damper, one-way
//! damper). Attached to named parts of the chain:
//!
//! * the **stops** limit one link between two masses (`stops.link`,
//!   default 0): when its travel passes a limit the two masses move as one
//!   body (a plastic impact), until the force the stop carries changes sign;
//! * the **series (air-cylinder) suspension** holds one mass
//!   (`series_suspension.mass`, default the bottom one): a spring from it
//!   to a joint, a damper from the joint to the ground, one extra state;
//! * the **actuator** acts on one mass (`lumped.actuator_mass`, default the
//!   bottom one) with full-state feedback F_act = −Σ g_k x_k; with an
//!   actuator lag τ > 0 (`feedback.lag`) the force is a state of its own
//!   that follows that command, dF_act/dt = (F_cmd − F_act)/τ, with
//!   F_cmd = −(Σ g_k x_k + g_F F_act) (`feedback.lag_gain` g_F, default 0);
//! * the uplift force F_0 acts on the head's static equilibrium.
//!
//! The two-mass pantograph of Appendix B is the chain of two: head and
//! frame, link 0 = head spring/damper/one-way damper, link 1 = frame
//! spring/damper/one-way damper to ground; its file keys (`head_mass`, ...)
//! are read into exactly that chain ([`Pantograph::from_spec`]).
//!
//! Coordinates are displacements from the static equilibrium in which the
//! pantograph presses on an undeflected wire with its uplift force,
//! positive upward, m. The state of a pantograph is
//! `[y_1, ẏ_1, …, y_n, ẏ_n, y_s]` (head first; y_s, the series joint, stays
//! 0 without a series suspension): [`Pantograph::n_states`] = 2n + 1; with an
//! actuator lag the actuator force F_act (N) follows as state 2n + 1
//! (2n + 2 states; without a lag there is no such state, so a pantograph
//! without one steps exactly as before). From
//! this description are derived the right-hand side the integrator steps
//! ([`dynamics`]), the mass, damping and stiffness matrices, the linear
//! model and the RK4 step limit ([`assembly`]), and the state, mass and
//! gain names ([`Pantograph::state_names`], [`Pantograph::gain_names`]).
//!
//! For the two-mass form the equations are those of Appendix B:
//!
//! ```text
//! M_h ÿ_h = F_0 − F_c − B_h (ẏ_h − ẏ_f) − K_h (y_h − y_f) − B_h1 min(ẏ_h − ẏ_f, 0)
//! M_f ÿ_f = F_act + B_h (ẏ_h − ẏ_f) + K_h (y_h − y_f) + B_h1 min(ẏ_h − ẏ_f, 0)
//!           − B_f ẏ_f − B_f1 min(ẏ_f, 0) − K_f y_f − K_sf (y_f − y_s)
//! B_sf ẏ_s = K_sf (y_f − y_s)                       (air-cylinder suspension only)
//! F_act = −(C1 y_h + C2 ẏ_h + C3 y_f + C4 ẏ_f)      (active pantograph only)
//! ```
//!
//! (The thesis's Appendix B prints B_h (ẏ_h + ẏ_f) for the series case: a
//! misprint, see `docs/thesis.md`.) A new kind of link element is added in
//! [`element`] alone (its module docs say what it must provide).

mod accessors;
pub mod assembly;
pub mod dynamics;
pub mod element;

use serde::{Deserialize, Serialize};

use crate::error::{invalid, non_negative, positive, SimError};
use crate::spec::{LumpedSpec, PantographSpec};
pub use element::LinkElements;

/// Most masses in a chain.
pub const MAX_MASSES: usize = 6;

/// Most states of one pantograph (2 per mass, the series joint and the
/// actuator-lag state).
pub const MAX_STATES: usize = 2 * MAX_MASSES + 2;

/// Number of state variables of a two-mass pantograph
/// (y_h, ẏ_h, y_f, ẏ_f, y_s).
pub const PANTOGRAPH_STATES: usize = 5;

/// Stops on one link between two masses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stops {
    /// The link (joining mass `link` to mass `link + 1`).
    pub link: usize,
    /// Lowest relative displacement (< 0), m.
    pub lower: f64,
    /// Highest relative displacement (> 0), m.
    pub upper: f64,
}

/// The series (air-cylinder) suspension.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Series {
    /// The mass it holds.
    pub mass: usize,
    /// Series spring, N/m.
    pub stiffness: f64,
    /// Series damper, N·s/m.
    pub damping: f64,
}

/// Which file form a pantograph was written in (it names the states).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Form {
    /// `head_mass`, `frame_mass`, ...: states y_h, v_h, y_f, v_f.
    TwoMass,
    /// `lumped`: states y_1, v_1, y_2, v_2, ... (head = 1).
    Lumped,
}

/// A validated pantograph (see the module docs).
///
/// Its fields are private: a pantograph is made only by
/// [`Pantograph::from_spec`], so every one has passed its checks, and it is
/// not deserialisable (read a [`PantographSpec`] instead):
///
/// ```compile_fail
/// let p: pancat_sim::Pantograph = serde_json::from_str("{}").unwrap();
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pantograph {
    /// Display name.
    pub(crate) name: String,
    /// The file form it was given in.
    pub(crate) form: Form,
    /// Shoe stiffness K_s, N/m.
    pub(crate) shoe_stiffness: f64,
    /// Uplift force F_0, N.
    pub(crate) uplift_force: f64,
    /// The stops, if any.
    pub(crate) stops: Option<Stops>,
    /// The series suspension, if any.
    pub(crate) series: Option<Series>,
    /// Position at t = 0, m.
    pub(crate) start_position: f64,
    n: usize,
    mass: [f64; MAX_MASSES],
    /// 1/m of each mass, 1/kg (the right-hand side multiplies by it: a
    /// division's latency sat on the step's critical path).
    #[serde(skip)]
    inv_mass: [f64; MAX_MASSES],
    links: [LinkElements; MAX_MASSES],
    actuator: usize,
    /// Feedback gains (zeros past 2n, and all zeros when passive).
    gains: [f64; 2 * MAX_MASSES],
    active: bool,
    /// Actuator lag τ, s (0: none, the force is the command).
    lag: f64,
    /// Gain on the lagged actuator force (dimensionless; 0 without a lag).
    lag_gain: f64,
    /// The series suspension's spring and damper, (0, 1) without one: the
    /// right-hand side always evaluates its term (see [`dynamics`]).
    series_k: f64,
    series_b: f64,
    /// K_sf / B_sf, 1/s (0 without a series suspension): the joint's rate,
    /// a product in the right-hand side instead of a division.
    #[serde(skip)]
    series_rate: f64,
    series_mass: usize,
    /// Whether the actuator or the series suspension acts on a mass other
    /// than the bottom one (then the right-hand side adds them there).
    upper_attachments: bool,
}

impl Pantograph {
    /// Checks a description; `field` is its path for error messages
    /// (e.g. `pantographs[1]`).
    pub fn from_spec(spec: &PantographSpec, field: &str) -> Result<Self, SimError> {
        let f = |name: &str| {
            if field.is_empty() {
                name.to_string()
            } else {
                format!("{field}.{name}")
            }
        };
        positive(&f("shoe_stiffness"), spec.shoe_stiffness)?;
        positive(&f("uplift_force"), spec.uplift_force)?;
        crate::error::finite(&f("start_position"), spec.start_position)?;
        let (form, masses, links, actuator) = match &spec.lumped {
            None => {
                let (masses, links) = two_mass_chain(spec, &f)?;
                (Form::TwoMass, masses, links, 1)
            }
            Some(l) => {
                for (key, v) in [
                    ("head_mass", spec.head_mass),
                    ("frame_mass", spec.frame_mass),
                    ("head_stiffness", spec.head_stiffness),
                ] {
                    if v.is_some() {
                        return Err(two_mass_key_with_lumped(&f(key)));
                    }
                }
                for (key, v) in [
                    ("head_damping", spec.head_damping),
                    ("frame_stiffness", spec.frame_stiffness),
                    ("frame_damping", spec.frame_damping),
                    ("head_one_way_damping", spec.head_one_way_damping),
                    ("frame_one_way_damping", spec.frame_one_way_damping),
                ] {
                    if v != 0.0 {
                        return Err(two_mass_key_with_lumped(&f(key)));
                    }
                }
                let (masses, links) = lumped_chain(l, &f)?;
                let n = masses.len();
                let actuator = l.actuator_mass.unwrap_or(n - 1);
                check_index(&f("lumped.actuator_mass"), actuator, n, "mass")?;
                (Form::Lumped, masses, links, actuator)
            }
        };
        let n = masses.len();
        let stops = match &spec.stops {
            None => None,
            Some(s) => {
                if !(s.lower.is_finite() && s.lower < 0.0) {
                    return Err(invalid(
                        f("stops.lower"),
                        format!("must be < 0, got {}", s.lower),
                    ));
                }
                if !(s.upper.is_finite() && s.upper > 0.0) {
                    return Err(invalid(
                        f("stops.upper"),
                        format!("must be > 0, got {}", s.upper),
                    ));
                }
                if s.link + 1 >= n {
                    return Err(invalid(
                        f("stops.link"),
                        format!(
                            "must name a link between two masses (0 to {}: link i joins mass i to mass i + 1; link {} joins the bottom mass to the ground), got {}",
                            n - 2,
                            n - 1,
                            s.link
                        ),
                    ));
                }
                Some(Stops {
                    link: s.link,
                    lower: s.lower,
                    upper: s.upper,
                })
            }
        };
        let series = match &spec.series_suspension {
            None => None,
            Some(s) => {
                positive(&f("series_suspension.stiffness"), s.stiffness)?;
                positive(&f("series_suspension.damping"), s.damping)?;
                let mass = s.mass.unwrap_or(n - 1);
                check_index(&f("series_suspension.mass"), mass, n, "mass")?;
                Some(Series {
                    mass,
                    stiffness: s.stiffness,
                    damping: s.damping,
                })
            }
        };
        let mut gains = [0.0; 2 * MAX_MASSES];
        let (mut lag, mut lag_gain) = (0.0, 0.0);
        let active = match &spec.feedback {
            None => false,
            Some(g) => {
                non_negative(&f("feedback.lag"), g.lag)?;
                crate::error::finite(&f("feedback.lag_gain"), g.lag_gain)?;
                if g.lag_gain != 0.0 && g.lag == 0.0 {
                    return Err(invalid(
                        f("feedback.lag_gain"),
                        "is a gain on the lagged actuator force: it needs `feedback.lag` > 0 s",
                    ));
                }
                (lag, lag_gain) = (g.lag, g.lag_gain);
                let named = [("c1", g.c1), ("c2", g.c2), ("c3", g.c3), ("c4", g.c4)];
                for (name, v) in named {
                    crate::error::finite(&f(&format!("feedback.{name}")), v)?;
                }
                match &g.gains {
                    None if form == Form::Lumped => {
                        return Err(invalid(
                            f("feedback.gains"),
                            format!(
                                "a lumped pantograph's feedback is a list of {} gains (displacement and velocity of each mass, head first); c1…c4 are for the two-mass form",
                                2 * n
                            ),
                        ))
                    }
                    None => {
                        for (k, (_, v)) in named.iter().enumerate() {
                            gains[k] = *v;
                        }
                    }
                    Some(list) => {
                        if let Some((name, _)) = named.iter().find(|(_, v)| *v != 0.0) {
                            return Err(invalid(
                                f(&format!("feedback.{name}")),
                                "give either c1…c4 or `gains`, not both",
                            ));
                        }
                        if list.len() != 2 * n {
                            return Err(invalid(
                                f("feedback.gains"),
                                format!(
                                    "needs {} gains (displacement and velocity of each of the {n} masses, head first), got {}",
                                    2 * n,
                                    list.len()
                                ),
                            ));
                        }
                        for (k, &v) in list.iter().enumerate() {
                            crate::error::finite(&f(&format!("feedback.gains[{k}]")), v)?;
                            gains[k] = v;
                        }
                    }
                }
                true
            }
        };
        let mut mass = [0.0; MAX_MASSES];
        mass[..n].copy_from_slice(&masses);
        let mut link_array = [LinkElements::default(); MAX_MASSES];
        link_array[..n].copy_from_slice(&links);
        let (series_k, series_b, series_mass) = match series {
            Some(s) => (s.stiffness, s.damping, s.mass),
            None => (0.0, 1.0, n - 1),
        };
        Ok(Pantograph {
            name: spec.name.clone().unwrap_or_else(|| {
                if field.is_empty() {
                    "pantograph".into()
                } else {
                    field.to_string()
                }
            }),
            form,
            shoe_stiffness: spec.shoe_stiffness,
            uplift_force: spec.uplift_force,
            stops,
            series,
            start_position: spec.start_position,
            n,
            mass,
            inv_mass: std::array::from_fn(|j| if j < n { 1.0 / mass[j] } else { 0.0 }),
            links: link_array,
            actuator,
            gains,
            active,
            lag,
            lag_gain,
            series_k,
            series_b,
            series_rate: series_k / series_b,
            series_mass,
            upper_attachments: actuator != n - 1 || series_mass != n - 1,
        })
    }

    /// Names of the masses: `head`, `frame` (two-mass form) or `head`,
    /// `mass 2`, ... (lumped).
    pub fn mass_names(&self) -> Vec<String> {
        (0..self.n)
            .map(|i| match (self.form, i) {
                (_, 0) => "head".to_string(),
                (Form::TwoMass, _) => "frame".to_string(),
                (Form::Lumped, _) => format!("mass {}", i + 1),
            })
            .collect()
    }

    /// Names of the states in order: `y_h, v_h, y_f, v_f, y_s` (two-mass
    /// form) or `y_1, v_1, ..., y_n, v_n, y_s` (lumped), and `f_act` (the
    /// actuator force) last with an actuator lag.
    pub fn state_names(&self) -> Vec<String> {
        let mut names: Vec<String> = (0..self.n)
            .flat_map(|i| {
                let tag = match self.form {
                    Form::TwoMass => ["h", "f"][i].to_string(),
                    Form::Lumped => (i + 1).to_string(),
                };
                [format!("y_{tag}"), format!("v_{tag}")]
            })
            .collect();
        names.push("y_s".into());
        if self.has_lag() {
            names.push("f_act".into());
        }
        names
    }

    /// Names of the feedback gains in order: `c1`…`c4` (two-mass form) or
    /// `gains[0]`…`gains[2n−1]` (lumped), as the file writes them.
    pub fn gain_names(&self) -> Vec<String> {
        (0..2 * self.n)
            .map(|k| match self.form {
                Form::TwoMass => format!("c{}", k + 1),
                Form::Lumped => format!("gains[{k}]"),
            })
            .collect()
    }

    /// The feedback block of a file for `gains` (2n entries): `c1`…`c4`
    /// for the two-mass form, a `gains` list for a lumped one.
    /// With an actuator lag the block keeps `lag` (and no `lag_gain`: see
    /// [`Pantograph::design_feedback_json`] for a design's full gain).
    pub fn feedback_json(&self, gains: &[f64]) -> serde_json::Value {
        let mut v = match self.form {
            Form::TwoMass if gains.len() == 4 => serde_json::json!({
                "c1": gains[0], "c2": gains[1], "c3": gains[2], "c4": gains[3]
            }),
            _ => serde_json::json!({ "gains": gains }),
        };
        if self.has_lag() {
            v["lag"] = serde_json::json!(self.lag);
        }
        v
    }

    /// The feedback block for a full-state gain on the linear model's
    /// states ([`crate::linear::LinearModel`]: 2 per mass, then y_s with a
    /// series suspension, then F_act with an actuator lag): the masses'
    /// gains, and the gain on F_act as `lag_gain`. The simulator feeds back
    /// no y_s, so a non-zero gain on it is [`SimError::Invalid`] naming
    /// `gains`, as is a gain of the wrong length.
    pub fn design_feedback_json(&self, gains: &[f64]) -> Result<serde_json::Value, SimError> {
        let masses = 2 * self.n;
        let series = usize::from(self.series.is_some());
        let want = masses + series + usize::from(self.has_lag());
        if gains.len() != want {
            return Err(invalid(
                "gains",
                format!(
                    "needs {want} gains (one per state of the linear model), got {}",
                    gains.len()
                ),
            ));
        }
        if series == 1 && gains[masses] != 0.0 {
            return Err(invalid(
                "gains",
                format!(
                    "the simulator feeds back the masses' displacements and velocities (and a lagged actuator force) only; the gain on y_s is {:.4}",
                    gains[masses]
                ),
            ));
        }
        let mut v = self.feedback_json(&gains[..masses]);
        if self.has_lag() && gains[want - 1] != 0.0 {
            v["lag_gain"] = serde_json::json!(gains[want - 1]);
        }
        Ok(v)
    }
}

fn two_mass_key_with_lumped(field: &str) -> SimError {
    invalid(
        field,
        "belongs to the two-mass form; with `lumped` give the chain's masses and links there",
    )
}

fn check_index(field: &str, i: usize, n: usize, what: &str) -> Result<(), SimError> {
    if i >= n {
        return Err(invalid(
            field,
            format!("must name a {what} of the chain (0 to {}), got {i}", n - 1),
        ));
    }
    Ok(())
}

/// The chain of the two-mass keys: head and frame, link 0 head–frame,
/// link 1 frame–ground.
fn two_mass_chain(
    spec: &PantographSpec,
    f: &impl Fn(&str) -> String,
) -> Result<(Vec<f64>, Vec<LinkElements>), SimError> {
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            invalid(
                f(key),
                format!("missing field `{key}` (the two-mass form needs head_mass, frame_mass and head_stiffness; a chain of masses is given as `lumped`)"),
            )
        })
    };
    let head_mass = need("head_mass", spec.head_mass)?;
    let frame_mass = need("frame_mass", spec.frame_mass)?;
    let head_stiffness = need("head_stiffness", spec.head_stiffness)?;
    positive(&f("head_mass"), head_mass)?;
    positive(&f("frame_mass"), frame_mass)?;
    non_negative(&f("head_stiffness"), head_stiffness)?;
    non_negative(&f("head_damping"), spec.head_damping)?;
    non_negative(&f("frame_stiffness"), spec.frame_stiffness)?;
    non_negative(&f("frame_damping"), spec.frame_damping)?;
    non_negative(&f("head_one_way_damping"), spec.head_one_way_damping)?;
    non_negative(&f("frame_one_way_damping"), spec.frame_one_way_damping)?;
    Ok((
        vec![head_mass, frame_mass],
        vec![
            LinkElements {
                stiffness: head_stiffness,
                damping: spec.head_damping,
                one_way_damping: spec.head_one_way_damping,
            },
            LinkElements {
                stiffness: spec.frame_stiffness,
                damping: spec.frame_damping,
                one_way_damping: spec.frame_one_way_damping,
            },
        ],
    ))
}

/// The chain of a `lumped` block.
fn lumped_chain(
    l: &LumpedSpec,
    f: &impl Fn(&str) -> String,
) -> Result<(Vec<f64>, Vec<LinkElements>), SimError> {
    let n = l.masses.len();
    if !(2..=MAX_MASSES).contains(&n) {
        return Err(invalid(
            f("lumped.masses"),
            format!("needs 2 to {MAX_MASSES} masses (head first), got {n}"),
        ));
    }
    for (i, &m) in l.masses.iter().enumerate() {
        positive(&f(&format!("lumped.masses[{i}]")), m)?;
    }
    element::check_length(&f("lumped.stiffnesses"), &l.stiffnesses, n)?;
    if let Some(d) = &l.dampings {
        element::check_length(&f("lumped.dampings"), d, n)?;
    }
    if let Some(d) = &l.one_way_dampings {
        element::check_length(&f("lumped.one_way_dampings"), d, n)?;
    }
    let links = (0..n)
        .map(|i| {
            let link = LinkElements::from_lists(
                i,
                &l.stiffnesses,
                l.dampings.as_deref(),
                l.one_way_dampings.as_deref(),
            );
            link.check(|list| f(&format!("lumped.{list}[{i}]")))?;
            Ok(link)
        })
        .collect::<Result<Vec<_>, SimError>>()?;
    Ok((l.masses.clone(), links))
}

/// Which stop, if any, is engaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Stop {
    /// The masses move freely.
    #[default]
    Free,
    /// The lower stop (the link at its lowest travel).
    Lower,
    /// The upper stop.
    Upper,
}
