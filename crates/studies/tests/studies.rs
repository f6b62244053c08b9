//! Every integration test of pancat-studies in one test binary: one file a module,
//! as each was its own binary before (one link, and the shared code compiled
//! once, instead of one per file: the test build's CPU time).
//! Run one file's tests with `cargo test -p pancat-studies --test studies FILE::`.

mod cancel;
mod module_graph;
mod runner;
