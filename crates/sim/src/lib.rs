//! # pancat-sim — the time-domain modal core of pancat
//!
//! A pantograph–catenary model after the 1984 MIT thesis *Modeling and
//! Simulation of Pantograph-Catenary Systems* (reference, errata and the
//! settings it leaves unstated: `docs/thesis.md` at the repository root):
//!
//! * a simple catenary (messenger + contact wire as sine series, droppers and
//!   towers as point springs, sag, modal damping) reduced to its natural
//!   modes ([`catenary`]), and the elements real lines add: steady arms,
//!   dropper, clamp and point masses (the generalised eigenproblem),
//!   Rayleigh damping, a pre-sag and tension-only droppers;
//! * pantographs as lumped chains of masses (the thesis's two-mass
//!   pantograph among them) with one-way dampers, stops, an air-cylinder
//!   suspension and actuator feedback, one assembled description from
//!   which the rest is derived ([`pantograph`]);
//! * a unilateral contact ([`contact`]);
//! * fixed-step RK4 ([`integrator`]) driven by [`run::simulate`], with
//!   contact-force metrics computed on the fly ([`metrics`]) and optional
//!   histories and wire shapes ([`trace`]);
//! * filtered contact-force statistics (EN 50317 / EN 50318), their limits
//!   and verdicts ([`statistics`]);
//! * the pantograph as a linear system and its frequency response ([`linear`]);
//! * reference problems with their known answers, shared by the tests,
//!   benchmarks and examples ([`mod@reference`]).
//!
//! Data flows one way: JSON → [`spec`] → validated model
//! ([`Catenary`], [`Pantograph`]) → [`System`] (modes computed once and
//! shareable) → [`integrator`] → [`metrics`]/[`trace`] → [`RunReport`].
//! SI units throughout. The validated types keep their fields private: a
//! system's model and its [`RunSettings`] change only through checked
//! methods ([`System::set_run_settings`], [`System::set_pantographs`]).

//!
//! ## Using it from Rust
//!
//! Build a system from its JSON description (the format of
//! `studies/systems/*.json`), run it, read the metrics:
//!
//! ```
//! use pancat_sim::{simulate, RunOptions, System, SystemSpec};
//!
//! let json = include_str!("../../../studies/systems/baseline.json");
//! let mut spec = SystemSpec::from_json(json)?; // parse: unknown fields are errors
//! spec.speed_kmh = 150.0;
//! let system = System::from_spec(&spec)?; // validate once, compute the modes
//! let report = simulate(&system, &RunOptions::default())?;
//! let head = &report.pantographs[0];
//! println!("ΔF = {:.1} N, mean {:.1} N", head.delta_f, head.mean_force);
//! assert!(head.delta_f > 80.0 && head.delta_f < 100.0); // Table 3.3: 87.5 N
//! # Ok::<(), pancat_sim::SimError>(())
//! ```

pub mod analysis;
pub mod arith;
pub mod catenary;
pub mod contact;
pub mod error;
pub mod input;
pub mod integrator;
pub(crate) mod lanes;
pub mod linear;
pub mod metrics;
pub mod observe;
pub mod pantograph;
pub mod path;
pub mod reference;
pub mod revision;
pub mod run;
pub mod shapes;
pub mod spec;
pub mod statistics;
pub mod system;
pub mod trace;

pub use analysis::{loss_of_contact_speed, LossOfContact, LossOfContactSearch, OnsetStatus};
pub use catenary::{Catenary, ModeInfo, Modes};
pub use error::SimError;
pub use metrics::{ContactMetrics, SeparationClasses};
pub use pantograph::Pantograph;
pub use revision::MODEL_REVISION;
pub use run::{convergence, simulate, simulate_batch, RunOptions, RunReport, RunStatus};
pub use spec::{CatenarySpec, PantographSpec, StatisticsSpec, SystemSpec};
pub use statistics::{ContactStatistics, Limits, Statistic};
pub use system::{RunSettings, System};
