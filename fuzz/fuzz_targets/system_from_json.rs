//! Bytes → UTF-8 → `SystemSpec::from_json` → `System::from_spec` → `simulate`.
//!
//! Every input must either be rejected with an error or run to an outcome;
//! a panic, a hang or a completed run with a non-finite metric is a bug.
//! To keep each input fast, the target caps a description before building
//! it (see [`cap`]).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pancat_sim::{simulate, RunOptions, RunStatus, System, SystemSpec};

const MAX_SINE_TERMS: usize = 40;
const MAX_STEPS: f64 = 2000.0;

/// Caps a description to a fast one: at most 40 sine terms and 2000 steps
/// (the duration is shortened to fit).
fn cap(spec: &mut SystemSpec) {
    let cat = &mut spec.catenary;
    cat.sine_terms = cat.sine_terms.min(MAX_SINE_TERMS);
    // Only a valid step is capped; a zero, negative or non-finite one must
    // still be rejected by the validation.
    if spec.time_step.is_finite()
        && spec.time_step > 0.0
        && spec.duration / spec.time_step > MAX_STEPS
    {
        spec.duration = MAX_STEPS * spec.time_step;
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut spec) = SystemSpec::from_json(text) else {
        return;
    };
    cap(&mut spec);
    let Ok(sys) = System::from_spec(&spec) else {
        return;
    };
    let Ok(report) = simulate(&sys, &RunOptions::default()) else {
        return;
    };
    if report.status == RunStatus::Completed {
        for m in &report.pantographs {
            assert!(
                m.all_finite(),
                "completed run with a non-finite metric: {m:?}"
            );
        }
    }
});
