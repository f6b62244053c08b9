//! The catenary: its validated geometry, its natural modes and their
//! tabulated shapes.

pub mod geometry;
pub mod modes;
pub mod table;

pub use geometry::{Catenary, PointSpring, Wire};
pub use modes::{ModeInfo, Modes};
pub use table::ShapeTable;
