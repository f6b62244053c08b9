//! Read access to a validated [`Pantograph`]'s description fields (the
//! fields themselves are private, so that a pantograph is made only by
//! [`Pantograph::from_spec`]). A new field of the description gets its
//! accessor here.

use super::{Form, LinkElements, Pantograph, Series, Stops};

impl Pantograph {
    /// Display name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file form it was given in.
    pub fn form(&self) -> Form {
        self.form
    }

    /// Shoe stiffness K_s, N/m.
    pub fn shoe_stiffness(&self) -> f64 {
        self.shoe_stiffness
    }

    /// Uplift force F_0, N.
    pub fn uplift_force(&self) -> f64 {
        self.uplift_force
    }

    /// The stops, if any.
    pub fn stops(&self) -> Option<Stops> {
        self.stops
    }

    /// The series suspension, if any.
    pub fn series(&self) -> Option<Series> {
        self.series
    }

    /// Position at t = 0, m.
    pub fn start_position(&self) -> f64 {
        self.start_position
    }

    /// Number of masses n.
    pub fn n_masses(&self) -> usize {
        self.n
    }

    /// Number of states, 2n + 1 (the last is the series joint y_s), and
    /// one more, the actuator force, with an actuator lag.
    pub fn n_states(&self) -> usize {
        2 * self.n + 1 + usize::from(self.has_lag())
    }

    /// The actuator lag τ, s (0: none).
    pub fn actuator_lag(&self) -> f64 {
        self.lag
    }

    /// The gain on the lagged actuator force (dimensionless; 0 without a lag).
    pub fn lag_gain(&self) -> f64 {
        self.lag_gain
    }

    /// Whether the actuator force is a lagged state (τ > 0).
    #[inline(always)]
    pub fn has_lag(&self) -> bool {
        self.lag > 0.0
    }

    /// The masses, head first, kg.
    pub fn masses(&self) -> &[f64] {
        &self.mass[..self.n]
    }

    /// The links: link i joins mass i to mass i + 1, the last joins the
    /// bottom mass to the ground.
    pub fn links(&self) -> &[LinkElements] {
        &self.links[..self.n]
    }

    /// The mass the actuator acts on.
    pub fn actuator_mass(&self) -> usize {
        self.actuator
    }

    /// The feedback gains (2n: displacement and velocity of each mass,
    /// head first; N/m, N·s/m), or `None` when passive.
    pub fn gains(&self) -> Option<&[f64]> {
        self.active.then(|| &self.gains[..2 * self.n])
    }

    /// Head mass, kg.
    pub fn head_mass(&self) -> f64 {
        self.mass[0]
    }
}
