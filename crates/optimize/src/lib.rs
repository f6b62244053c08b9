//! # pancat-optimize — optimum pantographs and controller gains by simulation
//!
//! The thesis (Sections 3.4.5, 3.5, 3.6) tunes its pantographs by hand: a few
//! values of each parameter run through the time simulation. This crate does
//! the same search systematically. The pieces are kept apart, as in argmin:
//!
//! * **problem** — [`problem::Objective`]: a point in, an
//!   [`problem::Evaluation`] out; [`simulation::SimulationObjective`] turns a
//!   point into a system, runs it at each speed, and takes a contact-force
//!   metric (ΔF by default) plus a loss-of-contact penalty, combined over
//!   speeds by worst case or a (weighted) mean. A point the model rejects,
//!   or a run that becomes non-finite, is a *failed evaluation*
//!   ([`problem::FAILED_COST`]), never a panic.
//!   The base system is split once ([`base`]) so that each point copies
//!   and reads only the blocks its paths touch.
//! * **design space** — [`bounds::DesignSpace`]: named variables with
//!   bounds, and the sine map that lets Nelder–Mead search a box without
//!   clipping.
//! * **methods** — [`method::grid`] (full factorial, evaluated in parallel
//!   with rayon, deterministic) and [`method::nelder_mead`] (argmin), and the
//!   grid-then-simplex combination and multi-start Nelder–Mead
//!   ([`method::Method`]).
//! * **state** — [`state::Tracker`]: the history of evaluations, the best
//!   one and the counts; CSV output.
//! * **driver** — [`driver::minimize`] for any objective;
//!   [`study::Study`] reads an optimisation file ([`spec`]) and runs it,
//!   returning a [`report::StudyReport`].
//! * **shards** — [`shard`]: a grid or the starts of a multi-start search
//!   split over the tasks of a job array,
//!   and the merge that gives the single machine's report.
//!
//! ```no_run
//! use pancat_optimize::{progress::NoProgress, Study};
//! let study = Study::from_file("studies/optimize/passive-170.json".as_ref())?;
//! let outcome = study.run(&NoProgress)?;
//! println!("{}", outcome.report.to_text());
//! # Ok::<(), pancat_optimize::OptimizeError>(())
//! ```

pub mod base;
pub mod bounds;
pub mod driver;
pub mod error;
pub mod method;
pub mod problem;
pub mod progress;
pub mod report;
pub mod shard;
pub mod simulation;
pub mod spec;
pub mod state;
pub mod study;

pub use bounds::{DesignSpace, Variable};
pub use driver::{minimize, SearchOutcome};
pub use error::OptimizeError;
pub use method::{GridSettings, Method, MultiStartSettings, NelderMeadSettings};
pub use problem::{Evaluation, FnObjective, Objective};
pub use report::StudyReport;
pub use shard::{SearchShard, ShardId};
pub use spec::OptimisationSpec;
pub use study::{Study, StudyOutcome};
