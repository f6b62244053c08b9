//! Ties [`pancat_sim::MODEL_REVISION`] to the model's numbers: the digest
//! of the full histories of the thesis systems (as in
//! `examples/golden.rs`, with a hash that does not depend on the
//! toolchain) must be the last entry of `MODEL_DIGESTS`, and that entry's
//! revision must be `MODEL_REVISION`. When a change moves the numbers on
//! purpose, append `(MODEL_REVISION + 1, <the digest this test prints>)`
//! to `MODEL_DIGESTS` and bump `MODEL_REVISION`: study caches of the old
//! model are then recomputed.

use pancat_sim::revision::{MODEL_DIGESTS, MODEL_REVISION};
use pancat_sim::{simulate, RunOptions, System, SystemSpec};

fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

fn load(f: &str) -> SystemSpec {
    pancat_sim::reference::system(f.strip_suffix(".json").unwrap()).unwrap()
}

/// The systems of the golden digest: baseline and aluminium at three
/// speeds, and two pantographs (one with stops) on a sagged catenary with
/// M = 23; from revision 3 also the ideal pantograph (series suspension,
/// air-cylinder), the active one (feedback) and the three-mass one.
fn cases() -> Vec<SystemSpec> {
    let mut cases = Vec::new();
    for f in ["baseline.json", "aluminium.json"] {
        for v in [135.0, 170.0, 185.0] {
            let mut s = load(f);
            s.speed_kmh = v;
            cases.push(s);
        }
    }
    cases.push(pancat_sim::reference::variants::two_pantographs_sagged(
        load("baseline.json"),
    ));
    for f in ["ideal.json", "active.json", "three-mass.json"] {
        cases.push(load(f));
    }
    cases
}

fn model_digest() -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for spec in cases() {
        let sys = System::from_spec(&spec).unwrap();
        let opts = RunOptions {
            history_every: Some(1),
            ..Default::default()
        };
        let r = simulate(&sys, &opts).unwrap();
        for s in &r.history.as_ref().unwrap().samples {
            for v in [
                s.t,
                s.x,
                s.y_cat,
                s.y_head,
                s.y_frame,
                s.f_contact,
                s.f_actuator,
            ] {
                fnv1a(&mut h, &v.to_bits().to_le_bytes());
            }
        }
        for m in &r.pantographs {
            fnv1a(&mut h, &m.delta_f.to_bits().to_le_bytes());
        }
    }
    h
}

#[test]
fn model_revision_matches_the_golden_digest() {
    let (revision, digest) = *MODEL_DIGESTS.last().expect("at least one revision");
    assert_eq!(
        revision, MODEL_REVISION,
        "the last entry of MODEL_DIGESTS must be the current MODEL_REVISION"
    );
    for w in MODEL_DIGESTS.windows(2) {
        assert!(w[0].0 < w[1].0, "revisions must increase: {w:?}");
        assert_ne!(w[0].1, w[1].1, "a new revision needs a new digest: {w:?}");
    }
    if !pancat_sim::arith::has_fma() {
        eprintln!("skipped: the digests are recorded on processors with FMA (this one has none)");
        return;
    }
    let actual = model_digest();
    assert_eq!(
        actual,
        digest,
        "the model's numbers changed (golden digest {actual:#018x}, revision {MODEL_REVISION} has {digest:#018x}): \
         if on purpose, append ({}, {actual:#018x}) to MODEL_DIGESTS, bump MODEL_REVISION, say so in the commit and regenerate results/",
        MODEL_REVISION + 1
    );
}
