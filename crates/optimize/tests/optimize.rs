//! Every integration test of pancat-optimize in one test binary: one file a module,
//! as each was its own binary before (one link, and the shared code compiled
//! once, instead of one per file: the test build's CPU time).
//! Run one file's tests with `cargo test -p pancat-optimize --test optimize FILE::`.

mod common;

mod cancel;
mod methods;
mod pantographs;
mod speculative;
mod split_base;
mod statistics;
mod study_file;
mod thesis;
