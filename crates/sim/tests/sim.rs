//! Every integration test of pancat-sim but the allocation counts, in one
//! test binary: one file a module, as each was its own binary before (one
//! link, and the shared code compiled once, instead of one per file: the
//! test build's CPU time). The allocation counts (`no_alloc*.rs`) stay
//! binaries of their own: each installs a counting global allocator.
//! Run one file's tests with `cargo test -p pancat-sim --test sim FILE::`.

mod common;

mod actuator_lag;
mod analysis;
mod bad_elements;
mod batch;
mod decay;
mod eigen;
mod elements;
mod exact_shapes;
mod golden;
mod integrator;
mod linear;
mod lumped;
mod observers;
mod physics;
mod presag;
mod proptest;
mod revision;
mod run_settings;
mod slack;
mod statistics;
mod thesis;
mod validation;
