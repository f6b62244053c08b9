//! The base system split once for every evaluation: the parts a design
//! point never touches are read into a [`SystemSpec`] once; only the
//! top-level blocks that a parameter path (or a constraint) names are
//! kept as JSON, copied, set and read back at each point.
//!
//! Applying a point to the whole base JSON and reading it back
//! ([`crate::simulation::SimulationObjective::system_at`]'s plain way)
//! copies and parses the catenary, the run settings and every pantograph
//! on every evaluation, though they depend only on the study: about 48,000
//! instructions an evaluation on passive-170 (callgrind), where the
//! touched `pantographs` block alone is a fraction. The result is the same
//! [`SystemSpec`]: serde reads each block the same way on its own as
//! inside the whole, the untouched blocks come from the same JSON, and the
//! paths are set by the same [`pancat_sim::spec::set_path`] on the same subtrees.
//!
//! A path whose first segment is not one of [`SystemSpec`]'s fields (or
//! has none) makes no split: such a point goes the plain way and gets the
//! plain way's errors.

use serde_json::{Map, Value};

use pancat_sim::SystemSpec;

/// The top-level field of `SystemSpec` a path starts in, if it is one this
/// module reads on its own.
fn top_key(path: &str) -> Option<&str> {
    let end = path.find(['.', '[']).unwrap_or(path.len());
    let key = &path[..end];
    FIELDS.contains(&key).then_some(key)
}

/// `SystemSpec`'s fields, as named in JSON (see [`assign`]).
const FIELDS: [&str; 8] = [
    "name",
    "catenary",
    "pantographs",
    "speed_kmh",
    "duration",
    "time_step",
    "window",
    "statistics",
];

/// Reads `value` into the field `key` of `spec`.
fn assign(spec: &mut SystemSpec, key: &str, value: Value) -> Result<(), serde_json::Error> {
    use serde_json::from_value as read;
    match key {
        "name" => spec.name = read(value)?,
        "catenary" => spec.catenary = read(value)?,
        "pantographs" => spec.pantographs = read(value)?,
        "speed_kmh" => spec.speed_kmh = read(value)?,
        "duration" => spec.duration = read(value)?,
        "time_step" => spec.time_step = read(value)?,
        "window" => spec.window = read(value)?,
        "statistics" => spec.statistics = read(value)?,
        // Never reached: `top_key` admits only FIELDS.
        _ => {}
    }
    Ok(())
}

/// The split base (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SplitBase {
    /// The whole base, read once.
    spec: SystemSpec,
    /// The blocks the paths touch, as in the base (a block the base lacks
    /// is absent here too).
    touched: Map<String, Value>,
}

impl SplitBase {
    /// Splits `base` for the parameter and constraint `paths`; `None` when
    /// the base is not a valid system on its own or a path starts outside
    /// `SystemSpec`'s fields.
    pub fn new<'a>(base: &Value, paths: impl IntoIterator<Item = &'a str>) -> Option<Self> {
        let obj = base.as_object()?;
        let spec: SystemSpec = serde_json::from_value(base.clone()).ok()?;
        let keys = paths
            .into_iter()
            .map(top_key)
            .collect::<Option<Vec<&str>>>()?;
        // In the base's order, so that the blocks are read in the order
        // the whole would be.
        let touched = obj
            .iter()
            .filter(|(k, _)| keys.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Some(SplitBase { spec, touched })
    }

    /// A copy of the touched blocks, to set the paths in.
    pub fn touched(&self) -> Value {
        Value::Object(self.touched.clone())
    }

    /// The system with the touched blocks replaced by `touched` (after the
    /// paths were set in it), or serde's error.
    pub fn read(&self, touched: Value) -> Result<SystemSpec, serde_json::Error> {
        let mut spec = self.spec.clone();
        if let Value::Object(m) = touched {
            for (k, v) in m {
                assign(&mut spec, &k, v)?;
            }
        }
        Ok(spec)
    }
}
