//! The catenary: its validated geometry and its natural modes.

pub mod geometry;
pub mod modes;

pub use geometry::{Catenary, PointSpring, Wire};
pub use modes::{ModeInfo, Modes, ShapeTable};
