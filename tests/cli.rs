//! Every integration test of pancat in one test binary: one file a module,
//! as each was its own binary before (one link, and the shared code compiled
//! once, instead of one per file: the test build's CPU time).
//! Run one file's tests with `cargo test -p pancat --test cli FILE::`.

mod common;
mod hostile;

mod check;
mod cli_errors;
mod deploy;
mod figures;
mod hostile_bounds;
mod hostile_files;
mod hostile_outcomes;
mod issue18_inputs;
mod issue18_studies;
mod linear_export;
mod lqr_riccati;
mod lumped;
mod monte_carlo;
mod overrides;
mod readme;
mod shards;
mod studies;
