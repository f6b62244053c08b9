//! The user's description of a system, as read from JSON.
//!
//! These structs are the file format: every field is documented with its
//! unit (SI throughout, except `speed_kmh`, whose unit is in its name),
//! unknown fields are rejected, and optional fields have the defaults named
//! in their documentation. Nothing here is checked beyond its JSON type:
//! the rules live in one place, when the model is built
//! ([`crate::Catenary::from_spec`], [`crate::Pantograph::from_spec`],
//! [`crate::System::from_spec`]).

use serde::{Deserialize, Serialize};

use crate::error::SimError;

mod overrides;

pub use overrides::{apply_overrides, get_path, json_with_overrides, set_path};

pub use crate::catenary::spec::{
    ClampMassesSpec, PointMassSpec, PreSagSpec, RayleighSpec, SlackDroppersSpec,
    SteadyArmLayoutSpec, SteadyArmSpec, WireName,
};

/// A whole system: one catenary, one or more pantographs, and the run settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// Optional name, echoed in reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The overhead line.
    pub catenary: CatenarySpec,
    /// The pantographs running under it (at least one), all at the same speed.
    pub pantographs: Vec<PantographSpec>,
    /// Train speed, km/h, 0 to 1000 (0: a standing pantograph, e.g. for a static or shaker test).
    pub speed_kmh: f64,
    /// Run length, s. Default 3.0.
    #[serde(default = "default_duration")]
    pub duration: f64,
    /// RK4 time step, s. Default 0.001.
    #[serde(default = "default_time_step")]
    pub time_step: f64,
    /// Evaluation window of the contact-force metrics.
    #[serde(default)]
    pub window: WindowSpec,
    /// Filtered contact-force statistics (EN 50317 / EN 50318 style, see
    /// [`crate::statistics`]). Default none: a run computes them only when
    /// asked ([`crate::RunOptions::statistics`]), then with the defaults
    /// of [`StatisticsSpec`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub statistics: Option<StatisticsSpec>,
}

fn default_duration() -> f64 {
    3.0
}
fn default_time_step() -> f64 {
    1e-3
}

/// The part of each pantograph's run over which its metrics are taken.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowSpec {
    /// Start, s after the pantograph reaches the catenary. Default 0.5 (the
    /// thesis discards the transient at the fixed end).
    #[serde(default = "default_window_start")]
    pub start: f64,
    /// End, s after the pantograph reaches the catenary; `null` (default) means
    /// until the run ends or the pantograph leaves the catenary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
}

fn default_window_start() -> f64 {
    0.5
}

impl Default for WindowSpec {
    fn default() -> Self {
        WindowSpec {
            start: default_window_start(),
            end: None,
        }
    }
}

/// How the filtered contact-force statistics are taken
/// ([`crate::statistics`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatisticsSpec {
    /// Cut-off of the 4th-order Butterworth low-pass filter applied forward
    /// and backward to the whole contact-force record, Hz; above 0 and below
    /// the Nyquist frequency 1 / (2 time_step). Default 20 (EN 50317).
    #[serde(default = "default_lowpass_hz")]
    pub lowpass_hz: f64,
    /// The part of the record the statistics cover. Default: the system's
    /// `window`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<StatisticsWindowSpec>,
    /// Width of the bins of the filtered force's histogram, N, > 0. Default 10.
    #[serde(default = "default_histogram_bin")]
    pub histogram_bin: f64,
}

fn default_lowpass_hz() -> f64 {
    20.0
}
fn default_histogram_bin() -> f64 {
    10.0
}

impl Default for StatisticsSpec {
    fn default() -> Self {
        StatisticsSpec {
            lowpass_hz: default_lowpass_hz(),
            window: None,
            histogram_bin: default_histogram_bin(),
        }
    }
}

/// The window of the statistics: in time, in positions along the line, or
/// as a run of whole spans. JSON: an object with one of the keys `time`,
/// `positions`, `spans`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum StatisticsWindowSpec {
    /// In time, as the system's `window`: s after each pantograph reaches
    /// the catenary.
    Time(WindowSpec),
    /// While the pantograph is between two positions along the catenary, m.
    Positions(PositionWindowSpec),
    /// While the pantograph is in spans `from` to `to` (numbered from 1 at
    /// x = 0; a span runs from one support, a tower or a fixed end, to the
    /// next), e.g. the central spans 3 to 8 of 10.
    Spans(SpanWindowSpec),
}

/// A window between two positions, m (0 ≤ from < to ≤ the catenary's length).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PositionWindowSpec {
    /// First position, m.
    pub from: f64,
    /// Last position, m.
    pub to: f64,
}

/// A window of whole spans, `from` to `to` inclusive, numbered from 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpanWindowSpec {
    /// First span (≥ 1).
    pub from: usize,
    /// Last span (≥ from, at most the number of spans).
    pub to: usize,
}

/// One wire (messenger or contact wire).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WireSpec {
    /// Tension, N.
    pub tension: f64,
    /// Linear density, kg/m.
    pub density: f64,
    /// Bending stiffness EI, N·m². Default 0.
    #[serde(default)]
    pub bending_stiffness: f64,
}

/// A point spring: a dropper (messenger to contact wire) or a tower
/// (messenger to ground).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpringSpec {
    /// Position along the catenary from its left end, m.
    pub position: f64,
    /// Stiffness, N/m.
    pub stiffness: f64,
}

/// Where the droppers sit within each dropper spacing of a [`LayoutSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DropperPlacement {
    /// At (k + ½)·span/n from the span's start (the thesis's tables).
    #[default]
    Centred,
    /// At k·span/n, k = 0..n-1: the first dropper of each span at its tower.
    AtSpacingStart,
}

/// The common layout: `spans` equal spans over the whole length, towers at
/// the interior span ends (the catenary's ends are fixed), and
/// `droppers_per_span` equally spaced droppers in each span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayoutSpec {
    /// Number of equal spans.
    pub spans: usize,
    /// Droppers in each span.
    pub droppers_per_span: usize,
    /// Stiffness of every dropper, N/m.
    pub dropper_stiffness: f64,
    /// Stiffness of every tower, N/m.
    pub tower_stiffness: f64,
    /// Dropper placement within its spacing. Default `centred`.
    #[serde(default)]
    pub dropper_placement: DropperPlacement,
    /// The droppers' positions within every span, m from the span's start
    /// (`droppers_per_span` of them, each inside the span), instead of
    /// `dropper_placement`. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dropper_offsets: Option<Vec<f64>>,
    /// Mass of every dropper, kg (≥ 0), lumped half on each wire at the
    /// dropper. Default 0.
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub dropper_mass: f64,
    /// The clamps fixing every dropper to its wires. Default none (0 kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clamp_masses: Option<ClampMassesSpec>,
    /// A steady arm on the contact wire at every tower. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_arm: Option<SteadyArmLayoutSpec>,
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

/// Which of the 2M modes of the sine-series model are simulated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ModeSelection {
    /// The lowest M of the 2M modes (the thesis: the upper half are artefacts
    /// of the truncated series). The default.
    #[default]
    LowerHalf,
    /// All 2M modes.
    All,
    /// Every mode up to this natural frequency, Hz.
    MaxFrequencyHz(f64),
}

/// A simple catenary: messenger, contact wire, droppers and towers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatenarySpec {
    /// Optional name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Total length L, m (both wires fixed at 0 and L).
    pub length: f64,
    /// The upper wire (wire A of the thesis).
    pub messenger: WireSpec,
    /// The lower wire (wire B), the one the pantographs touch.
    pub contact_wire: WireSpec,
    /// A generated layout of towers and droppers; combined with the explicit
    /// lists below. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub layout: Option<LayoutSpec>,
    /// Droppers at explicit positions. Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub droppers: Vec<PointSpringSpec>,
    /// Towers at explicit positions. Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub towers: Vec<PointSpringSpec>,
    /// Contact-wire supports (steady arms) at explicit positions, added to
    /// the layout's. Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub steady_arms: Vec<SteadyArmSpec>,
    /// Point masses on either wire (clamps, fittings). Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub point_masses: Vec<PointMassSpec>,
    /// Number of sine terms M per wire, at least 1 and at most what the
    /// memory limit of the mode computation allows
    /// ([`crate::catenary::geometry::MAX_MODE_MEMORY`]; about M = 2000 with
    /// the lower half of the modes kept). The model has 2M degrees of freedom.
    pub sine_terms: usize,
    /// Modes kept for the simulation. Default `lower_half`.
    #[serde(default)]
    pub modes: ModeSelection,
    /// Modal damping ratio ξ of every mode, in [0, 1). Default 0.02
    /// (Table 3.2) unless `rayleigh_damping` is given (then it must be left out).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// Rayleigh damping C = α M + β K instead of the modal ratio. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rayleigh_damping: Option<RayleighSpec>,
    /// Static sag of the contact wire under its gravity load, m, at the point
    /// named by `sag_reference`. Default 0 (no sag).
    #[serde(default)]
    pub sag: f64,
    /// Where `sag` is measured. Default `midspan`.
    #[serde(default)]
    pub sag_reference: SagReference,
    /// A pre-sagged contact wire under true gravity, instead of `sag`.
    /// Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pre_sag: Option<PreSagSpec>,
    /// Tension-only droppers near the pantographs (needs `pre_sag`).
    /// Default none: every dropper a linear spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slack_droppers: Option<SlackDroppersSpec>,
}

/// Where a catenary's sag is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SagReference {
    /// At the middle of the span that holds the catenary's midpoint (x = L/2
    /// for an odd number of equal spans): the thesis's A.68, "G's value is
    /// determined such that the sag at midspan corresponds to a desired value".
    #[default]
    Midspan,
    /// Wherever the contact wire hangs lowest.
    Maximum,
}

/// The modal damping ratio when neither `damping_ratio` nor
/// `rayleigh_damping` is given (Table 3.2).
pub const DEFAULT_DAMPING_RATIO: f64 = 0.02;

/// Travel limits on one link between two masses (Appendix B's head–frame
/// stops), as limits on the upper mass's displacement minus the lower
/// one's (y_head − y_frame for the two-mass form), measured from the
/// static position, m.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StopsSpec {
    /// Lowest relative displacement (< 0), m.
    pub lower: f64,
    /// Highest relative displacement (> 0), m.
    pub upper: f64,
    /// The link they limit: link i joins mass i to mass i + 1 (head = 0);
    /// it must join two masses, not a mass to the ground. Default 0 (head
    /// to the mass below it: the two-mass form's head–frame stops).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub link: usize,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// The air-cylinder suspension: a spring from a mass in series with a
/// damper to ground (Fig. 2.5). It adds one state, the spring–damper joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SeriesSuspensionSpec {
    /// Series spring, N/m.
    pub stiffness: f64,
    /// Series damper, N·s/m.
    pub damping: f64,
    /// The mass it holds (head = 0). Default: the bottom mass (the frame
    /// of the two-mass form).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<usize>,
}

/// Full-state feedback through the actuator,
/// F_act = −(c1·y_head + c2·ẏ_head + c3·y_frame + c4·ẏ_frame) for the
/// two-mass form, or F_act = −Σ_k g_k·x_k (g = `gains`) over the states
/// x = [y_1, ẏ_1, y_2, ẏ_2, …] of a chain (head first): give either
/// `c1`…`c4` or `gains`. The actuator acts on the mass named by
/// `lumped.actuator_mass` (the frame of the two-mass form).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FeedbackSpec {
    /// Gain on head displacement, N/m.
    #[serde(default)]
    pub c1: f64,
    /// Gain on head velocity, N·s/m.
    #[serde(default)]
    pub c2: f64,
    /// Gain on frame displacement, N/m.
    #[serde(default)]
    pub c3: f64,
    /// Gain on frame velocity, N·s/m.
    #[serde(default)]
    pub c4: f64,
    /// Gains on every mass's displacement and velocity, head first
    /// (2 per mass: N/m, N·s/m), instead of `c1`…`c4`. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<Vec<f64>>,
    /// Actuator lag τ, s (≥ 0): the actuator force F_act follows the
    /// command of the gains with dF_act/dt = (F_cmd − F_act)/τ, one more
    /// state of the pantograph. Default 0: the force is the command.
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub lag: f64,
    /// Gain on the actuator force itself (dimensionless), for a command
    /// F_cmd = −(Σ g_k x_k + lag_gain·F_act) (what a full-state design of
    /// the lagged model gives). Needs `lag` > 0. Default 0.
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub lag_gain: f64,
}

/// A lumped pantograph: a chain of masses whose first mass is the head.
/// Link i joins mass i to mass i + 1; the last link joins the bottom mass
/// to the ground. Each link carries a spring, a (two-way) damper and a
/// one-way damper (acting only while the upper end moves down relative to
/// the lower one), in parallel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LumpedSpec {
    /// Masses, head first, kg (2 to 6 of them, each > 0).
    pub masses: Vec<f64>,
    /// Link stiffnesses, N/m, one per mass (≥ 0).
    pub stiffnesses: Vec<f64>,
    /// Link dampings, N·s/m, one per mass (≥ 0). Default all 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dampings: Option<Vec<f64>>,
    /// One-way link dampings, N·s/m, one per mass (≥ 0). Default all 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub one_way_dampings: Option<Vec<f64>>,
    /// The mass the actuator acts on (head = 0). Default: the bottom mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_mass: Option<usize>,
}

/// A pantograph: the two-mass form of Appendix B (`head_mass`,
/// `frame_mass`, `head_stiffness` and the optional head/frame keys), or a
/// chain of masses (`lumped`, with the two-mass keys left out). The other
/// keys apply to both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PantographSpec {
    /// Optional name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Head mass M_h, kg (two-mass form; required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_mass: Option<f64>,
    /// Frame mass M_f, kg (two-mass form; required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame_mass: Option<f64>,
    /// Shoe (contact strip) stiffness K_s, N/m.
    pub shoe_stiffness: f64,
    /// Head spring K_h between head and frame, N/m (two-mass form; required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_stiffness: Option<f64>,
    /// Head damper B_h between head and frame, N·s/m. Default 0 (two-mass form: with `lumped` it must be 0).
    #[serde(default)]
    pub head_damping: f64,
    /// Frame spring K_f to ground, N/m. Default 0 (two-mass form: with `lumped` it must be 0).
    #[serde(default)]
    pub frame_stiffness: f64,
    /// Frame damper B_f to ground, N·s/m. Default 0 (two-mass form: with `lumped` it must be 0).
    #[serde(default)]
    pub frame_damping: f64,
    /// Static uplift force F_0 on the frame, N.
    pub uplift_force: f64,
    /// Extra head–frame damping acting only while the head moves down
    /// relative to the frame (away from the wire), N·s/m. Default 0
    /// (two-mass form: with `lumped` it must be 0).
    #[serde(default)]
    pub head_one_way_damping: f64,
    /// Extra frame-to-ground damping acting only while the frame moves down, N·s/m. Default 0 (two-mass form: with `lumped` it must be 0).
    #[serde(default)]
    pub frame_one_way_damping: f64,
    /// Head–frame stops. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stops: Option<StopsSpec>,
    /// Air-cylinder (series spring–damper) suspension. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_suspension: Option<SeriesSuspensionSpec>,
    /// Active frame actuator. Default none (passive).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feedback: Option<FeedbackSpec>,
    /// Position along the catenary at t = 0, m. Default 0. A negative value
    /// puts the pantograph behind the catenary's start: it takes no part
    /// until it reaches it.
    #[serde(default)]
    pub start_position: f64,
    /// A chain of masses instead of the two-mass keys. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lumped: Option<LumpedSpec>,
}

impl SystemSpec {
    /// Parses a system description from JSON text.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        Ok(serde_json::from_str(text)?)
    }
}

impl PantographSpec {
    /// Parses a pantograph description from JSON text.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        Ok(serde_json::from_str(text)?)
    }
}

impl CatenarySpec {
    /// Parses a catenary description from JSON text.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        Ok(serde_json::from_str(text)?)
    }
}
