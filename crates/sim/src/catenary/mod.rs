//! The catenary: its validated geometry, the elements that make its
//! stiffness and mass matrices, its natural modes and their tabulated
//! shapes.

pub mod basis;
pub mod damping;
pub mod dropper;
pub mod eigen;
pub mod element;
pub mod geometry;
pub mod modes;
pub mod point_mass;
pub mod presag;
pub mod slack;
pub mod spec;
pub mod support;
pub mod wires;

pub use basis::ContactBasis;
pub use damping::Rayleigh;
pub use geometry::{Catenary, PointSpring, Wire};
pub use modes::{ModeInfo, Modes};
pub use point_mass::PointMass;
pub use support::SteadyArm;
