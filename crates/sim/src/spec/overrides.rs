//! Setting values inside a JSON description by path
//! (`pantographs[0].head_damping`): how studies and optimisations name their
//! parameters, and what `--set PATH=VALUE` and the Python package's
//! `overrides` do. The result is read by the same serde structs as a file,
//! so an override is validated exactly like the file.

use crate::error::{invalid, SimError};

/// Sets the value at `path` inside a JSON description, e.g.
/// `pantographs[0].head_damping` or `catenary.sag`. Objects along the path
/// are created when missing (so an optional block such as
/// `pantographs[0].series_suspension.damping` can be set); array indices
/// must exist. This is how studies and optimisations name their parameters.
pub fn set_path(
    root: &mut serde_json::Value,
    path: &str,
    value: serde_json::Value,
) -> Result<(), SimError> {
    let bad = |rule: &str| invalid(path, rule.to_string());
    let mut node = root;
    let mut parts = path.split('.').peekable();
    if path.is_empty() {
        return Err(bad("empty parameter path"));
    }
    while let Some(part) = parts.next() {
        let (key, indices) = split_indices(part).ok_or_else(|| bad("malformed path segment"))?;
        if !key.is_empty() {
            if node.is_null() {
                *node = serde_json::Value::Object(Default::default());
            }
            let obj = node
                .as_object_mut()
                .ok_or_else(|| bad(&format!("`{key}` is not inside an object")))?;
            let last = parts.peek().is_none() && indices.is_empty();
            if last {
                obj.insert(key.to_string(), value);
                return Ok(());
            }
            node = obj
                .entry(key.to_string())
                .or_insert(serde_json::Value::Null);
        }
        for (n, idx) in indices.iter().enumerate() {
            let arr = node
                .as_array_mut()
                .ok_or_else(|| bad(&format!("`{key}` is not an array")))?;
            let len = arr.len();
            let slot = arr
                .get_mut(*idx)
                .ok_or_else(|| bad(&format!("index {idx} out of range (length {len})")))?;
            if parts.peek().is_none() && n + 1 == indices.len() {
                *slot = value;
                return Ok(());
            }
            node = slot;
        }
    }
    Err(bad("path does not name a value"))
}

/// Applies command-line overrides `PATH=VALUE` (the CLI's `--set`) to a
/// JSON description before it is read, so that an override is validated
/// exactly as the same value written in the file would be. `PATH` has the
/// syntax of [`set_path`]; `VALUE` is JSON (`80`, `true`, `[1, 2]`,
/// `{"lower": -0.1, "upper": 0.1}`, `"text"`), or else taken as a string.
/// Overrides apply in order; a later one wins.
pub fn apply_overrides(root: &mut serde_json::Value, overrides: &[String]) -> Result<(), SimError> {
    for o in overrides {
        let (path, text) = o.split_once('=').ok_or_else(|| {
            invalid(
                "--set",
                format!("`{o}` is not PATH=VALUE (e.g. catenary.sine_terms=80)"),
            )
        })?;
        let path = path.trim();
        let text = text.trim();
        if text.is_empty() {
            return Err(invalid(path, "--set gives no value after `=`"));
        }
        let value = serde_json::from_str(text)
            .unwrap_or_else(|_| serde_json::Value::String(text.to_string()));
        set_path(root, path, value)?;
    }
    Ok(())
}

/// Parses JSON text and applies [`apply_overrides`] to it.
pub fn json_with_overrides(
    text: &str,
    overrides: &[String],
) -> Result<serde_json::Value, SimError> {
    let mut v: serde_json::Value = serde_json::from_str(text)?;
    apply_overrides(&mut v, overrides)?;
    Ok(v)
}

/// Reads the number at `path` (same syntax as [`set_path`]), if present.
pub fn get_path<'a>(root: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    let mut node = root;
    for part in path.split('.') {
        let (key, indices) = split_indices(part)?;
        if !key.is_empty() {
            node = node.get(key)?;
        }
        for idx in indices {
            node = node.get(idx)?;
        }
    }
    Some(node)
}

fn split_indices(part: &str) -> Option<(&str, Vec<usize>)> {
    let key_end = part.find('[').unwrap_or(part.len());
    let key = &part[..key_end];
    let mut rest = &part[key_end..];
    let mut indices = Vec::new();
    while !rest.is_empty() {
        let close = rest.find(']')?;
        if !rest.starts_with('[') {
            return None;
        }
        indices.push(rest[1..close].trim().parse().ok()?);
        rest = &rest[close + 1..];
    }
    Some((key, indices))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::SystemSpec;
    use serde_json::json;

    #[test]
    fn set_and_get_paths() {
        let mut v = json!({"pantographs": [{"head_mass": 9.1}], "catenary": {"sag": 0.0}});
        set_path(&mut v, "pantographs[0].head_mass", json!(7.0)).unwrap();
        set_path(&mut v, "catenary.sag", json!(0.08)).unwrap();
        set_path(
            &mut v,
            "pantographs[0].series_suspension.damping",
            json!(250.0),
        )
        .unwrap();
        assert_eq!(get_path(&v, "pantographs[0].head_mass"), Some(&json!(7.0)));
        assert_eq!(get_path(&v, "catenary.sag"), Some(&json!(0.08)));
        assert_eq!(
            get_path(&v, "pantographs[0].series_suspension.damping"),
            Some(&json!(250.0))
        );
        assert!(set_path(&mut v, "pantographs[3].head_mass", json!(1.0)).is_err());
        assert!(set_path(&mut v, "catenary.sag.x", json!(1.0)).is_err());
    }

    #[test]
    fn overrides_apply_in_order_and_are_validated_like_the_file() {
        let text = include_str!("../../../../studies/systems/baseline.json");
        let sets = [
            "catenary.sine_terms=40".to_string(),
            "pantographs[0].stops={\"lower\": -0.1, \"upper\": 0.1}".to_string(),
            "name=renamed baseline".to_string(),
            "catenary.sine_terms=30".to_string(),
        ];
        let v = json_with_overrides(text, &sets).unwrap();
        let spec: SystemSpec = serde_json::from_value(v).unwrap();
        assert_eq!(spec.catenary.sine_terms, 30);
        assert_eq!(spec.name.as_deref(), Some("renamed baseline"));
        // An unknown field is refused by the format, as in the file.
        let v = json_with_overrides(text, &["catenary.sine_termz=40".to_string()]).unwrap();
        let e = serde_json::from_value::<SystemSpec>(v)
            .unwrap_err()
            .to_string();
        assert!(e.contains("sine_termz"), "{e}");
        // Malformed overrides name the rule.
        let e = json_with_overrides(text, &["catenary.sine_terms".to_string()]).unwrap_err();
        assert!(e.to_string().contains("PATH=VALUE"), "{e}");
        let e = json_with_overrides(text, &["pantographs[4].head_mass=1".to_string()]).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
    }
}
