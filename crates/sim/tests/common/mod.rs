//! Reference models shared by the integration tests.
#![allow(dead_code)]

use pancat_sim::SystemSpec;

/// The thesis's system files shipped under `studies/systems/`.
pub fn system(name: &str) -> SystemSpec {
    let path = format!(
        "{}/../../studies/systems/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    SystemSpec::from_json(&text).unwrap()
}

/// A bare taut-wire catenary (no droppers, towers or bending) of `m` sine terms.
pub fn taut_wires(m: usize) -> serde_json::Value {
    serde_json::json!({
        "length": 100.0,
        "messenger": {"tension": 9000.0, "density": 0.3},
        "contact_wire": {"tension": 12000.0, "density": 1.0},
        "sine_terms": m,
        "modes": "all",
        "damping_ratio": 0.0
    })
}
