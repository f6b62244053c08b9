//! Read access to a validated [`Pantograph`]'s description fields (the
//! fields themselves are private, so that a pantograph is made only by
//! [`Pantograph::from_spec`]). A new field of the description gets its
//! accessor here.

use super::{Form, Pantograph, Series, Stops};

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
}
