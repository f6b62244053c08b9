//! Every integration test of pancat-lqr in one test binary: one file a module,
//! as each was its own binary before (one link, and the shared code compiled
//! once, instead of one per file: the test build's CPU time).
//! Run one file's tests with `cargo test -p pancat-lqr --test lqr FILE::`.

mod common;

#[path = "carex/main.rs"]
mod carex;
mod descriptor;
mod lumped;
mod output_weights;
mod riccati;
mod riccati_classes;
mod sdp;
mod structured;
mod system_file;
mod thesis;
