//! Helpers shared by the optimiser's integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use pancat_optimize::Study;

/// The path of a study file shipped under `studies/optimize/`.
pub fn study_file(name: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../studies/optimize"
    ))
    .join(name)
}

/// A study file of `studies/optimize/`, read and checked.
pub fn study(name: &str) -> Study {
    Study::from_file(&study_file(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs `f` in a rayon pool of `threads` threads.
pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}
