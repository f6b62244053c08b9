//! The thesis's published numbers for its baseline and aluminium systems
//! (`studies/systems/baseline.json`, `aluminium.json`, at the thesis's
//! settings: docs/thesis.md), with the tolerances our runs meet them to.
//! The tolerances are the agreement measured when the model was checked
//! against the thesis, not a fit: the model is never tuned to these.

/// One row of Table 3.3 (the baseline against speed): the largest contact-
/// wire uplift's time (s), location (m) and size (m), and the contact-force
/// variation ΔF (N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table33Row {
    /// Train speed, km/h.
    pub speed_kmh: f64,
    /// Time of the largest uplift, s.
    pub time: f64,
    /// Location of the largest uplift, m.
    pub position: f64,
    /// Size of the largest uplift, m.
    pub displacement: f64,
    /// Contact-force variation (max − min in the window), N.
    pub delta_f: f64,
}

/// Table 3.3.
pub const TABLE_3_3: [Table33Row; 3] = [
    Table33Row {
        speed_kmh: 135.0,
        time: 0.864,
        position: 32.4,
        displacement: 0.090,
        delta_f: 54.7,
    },
    Table33Row {
        speed_kmh: 150.0,
        time: 0.839,
        position: 35.0,
        displacement: 0.094,
        delta_f: 87.5,
    },
    Table33Row {
        speed_kmh: 170.0,
        time: 0.788,
        position: 37.2,
        displacement: 0.100,
        delta_f: 130.0,
    },
];

/// Relative tolerances on Table 3.3's columns (the whole row's fields, as
/// fractions of the thesis's values): ΔF and the uplift's size 5 %, its
/// time and location 3 %.
pub const TABLE_3_3_TOLERANCE: Table33Row = Table33Row {
    speed_kmh: 0.0,
    time: 0.03,
    position: 0.03,
    displacement: 0.05,
    delta_f: 0.05,
};

/// The thesis's loss-of-contact onset for the baseline, km/h.
pub const LOSS_OF_CONTACT_KMH: f64 = 175.0;

/// The band (km/h) in which our baseline's onset must lie: contact kept at
/// its lower end, lost at its upper end.
pub const LOSS_OF_CONTACT_BAND: (f64, f64) = (172.0, 180.0);

/// The aluminium catenary at 170 km/h: the thesis's ΔF (N), and the
/// relative tolerance we meet it to.
pub const ALUMINIUM_170_DELTA_F: (f64, f64) = (63.0, 0.08);

/// Whether `ours` is within the relative `tolerance` of the thesis's
/// value `thesis`: |ours / thesis − 1| ≤ tolerance.
pub fn within(ours: f64, thesis: f64, tolerance: f64) -> bool {
    (ours / thesis - 1.0).abs() <= tolerance
}
