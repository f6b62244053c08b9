//! Reference problems with their known answers, shared by the tests, the
//! benchmarks and the examples (as diffsol's test models carry their own
//! solution): each problem is a constructor for its description and,
//! beside it, the answer it must give, as a function or a constant, with
//! the tolerance the answer is known to.
//!
//! * [`taut`]: bare taut wires (the sine series' exact case): natural
//!   frequencies f_n = n/(2L)·√(T/ρ), the static stiffness under a point
//!   load T L / (a (L − a)), and a point mass's frequency equation.
//! * [`energy`]: a standing pantograph on an undamped catenary, whose
//!   total energy the run must keep.
//! * [`oscillators`]: closed forms of damped oscillators (a mode's free
//!   decay, a base-excited mass, a chain of masses on the shoe spring).
//! * [`thesis`]: the thesis's published numbers (Table 3.3, the
//!   loss-of-contact speed, the aluminium catenary) with the tolerances we
//!   meet them to.
//! * [`variants`]: variants of the shipped systems that exercise every
//!   branch of the integrator (a second pantograph with stops, sag, a mode
//!   count that is not a multiple of the block).
//! * [`system`]: the system descriptions shipped under the repository's
//!   `studies/systems/` (the thesis's baseline among them).
//!
//! A new problem is one function building its description and one giving
//! its answer (with the answer's source and tolerance in its docs), in the
//! file of its family; the answer must come from outside the model (a
//! closed form, a published table, a conservation law), never from a run.
//!
//! These read the repository's files: a copy of this crate built outside
//! the repository has no `studies/systems/`, and [`system`] says so.

pub mod energy;
pub mod oscillators;
pub mod taut;
pub mod thesis;
pub mod variants;

use crate::error::{invalid, SimError};
use crate::spec::SystemSpec;

/// The folder of the shipped system descriptions: the repository's
/// `studies/systems/`, as seen from this crate's sources.
pub const SYSTEMS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../studies/systems");

/// The shipped system description `name` (`"baseline"` reads
/// `studies/systems/baseline.json`), parsed; an error naming the file when
/// it cannot be read or parsed.
pub fn system(name: &str) -> Result<SystemSpec, SimError> {
    SystemSpec::from_json(&system_text(name)?)
}

/// The shipped system description `name` as JSON (to change before it is
/// read: [`crate::spec::set_path`]).
pub fn system_json(name: &str) -> Result<serde_json::Value, SimError> {
    Ok(serde_json::from_str(&system_text(name)?)?)
}

/// The text of `studies/systems/{name}.json`.
fn system_text(name: &str) -> Result<String, SimError> {
    let path = format!("{SYSTEMS_DIR}/{name}.json");
    std::fs::read_to_string(&path).map_err(|e| invalid("system", format!("{path}: {e}")))
}

/// The names of the shipped system descriptions ([`system`]), sorted.
pub fn system_names() -> Result<Vec<String>, SimError> {
    let entries = std::fs::read_dir(SYSTEMS_DIR)
        .map_err(|e| invalid("system", format!("{SYSTEMS_DIR}: {e}")))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            name.strip_suffix(".json").map(str::to_string)
        })
        .collect();
    names.sort();
    Ok(names)
}
