//! The per-study cache of finished points, `results/<study>/.points.jsonl`.
//!
//! One JSON line per finished point: the key (a hash of the point's full
//! resolved system and analysis, of the pancat version, of the model
//! revision [`pancat_sim::MODEL_REVISION`], which a test ties to the golden
//! digest of the model's numbers, and of this cache's format), its outputs,
//! each stored as the bits of the `f64` so that a cached value is exactly
//! the computed one, and a check: a hash of the key and the outputs, so
//! that a line edited by hand (or torn) is not trusted but recomputed.
//! Lines are appended as points finish, so an interrupted run keeps what it
//! had done. The cache is an optimisation: it is not committed (see
//! `results/.gitignore`), `--fresh` ignores it, and the runner also
//! recomputes one cached point per run and drops the cache if it disagrees.

use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::spec::Outputs;

/// The cache's file name inside a study's results folder.
pub const CACHE_FILE: &str = ".points.jsonl";

/// Bumped whenever the meaning of cached outputs changes.
const CACHE_FORMAT: u32 = 2;

/// A finished point: its outputs, or the message of the error it met
/// ([`crate::error::StudyError::Point`] and the others, as text: it is what the
/// cache stores and the table shows).
pub type PointResult = Result<Outputs, String>;

#[derive(Serialize, Deserialize)]
struct Line {
    key: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    outputs: Option<BTreeMap<String, String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    /// [`line_check`] of the fields above.
    #[serde(default)]
    check: String,
}

/// The check of a cache line: 128 bits of FNV-1a over its key, outputs and
/// error, as written.
fn line_check(l: &Line) -> String {
    let text =
        serde_json::json!({ "key": l.key, "outputs": l.outputs, "error": l.error }).to_string();
    digest(text.as_bytes())
}

fn digest(bytes: &[u8]) -> String {
    let a = fnv1a(bytes, 0xcbf2_9ce4_8422_2325);
    let b = fnv1a(bytes, 0x6c62_272e_07bb_0142);
    format!("{a:016x}{b:016x}")
}

/// FNV-1a, 64 bits, from a chosen offset basis.
fn fnv1a(bytes: &[u8], basis: u64) -> u64 {
    let mut h = basis;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The cache key of a point: 128 bits of two FNV-1a hashes of the
/// canonical JSON (sorted keys) of its system and analysis.
pub fn point_key(system: &Value, analysis: &Value) -> String {
    let text = serde_json::json!({
        "format": CACHE_FORMAT,
        "version": env!("CARGO_PKG_VERSION"),
        "model_revision": pancat_sim::MODEL_REVISION,
        "system": system,
        "analysis": analysis,
    })
    .to_string();
    digest(text.as_bytes())
}

/// The finished points of one study, and the file they are appended to.
#[derive(Debug)]
pub struct PointCache {
    path: PathBuf,
    entries: HashMap<String, PointResult>,
    file: Mutex<Option<std::fs::File>>,
}

impl PointCache {
    /// Opens the cache at `path`: reads it, unless `fresh`, in which case
    /// it starts empty and the file is rewritten from scratch.
    ///
    /// A symbolic link at `path` is refused (an I/O error naming it): the
    /// cache is read and appended to in place, and writing through a link
    /// would change a file outside the results folder.
    pub fn open(path: &Path, fresh: bool) -> std::io::Result<Self> {
        refuse_link(path)?;
        let mut entries = HashMap::new();
        if !fresh {
            if let Ok(text) = std::fs::read_to_string(path) {
                for line in text.lines() {
                    let Ok(l) = serde_json::from_str::<Line>(line) else {
                        continue;
                    };
                    if l.check != line_check(&l) {
                        continue;
                    }
                    if let Some(r) = decode(l.outputs, l.error) {
                        entries.insert(l.key, r);
                    }
                }
            }
        }
        let cache = PointCache {
            path: path.to_path_buf(),
            entries,
            file: Mutex::new(None),
        };
        if fresh {
            cache.reset()?;
        }
        Ok(cache)
    }

    /// The cached result of a point, if any.
    pub fn get(&self, key: &str) -> Option<&PointResult> {
        self.entries.get(key)
    }

    /// Number of cached points.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Forgets every cached point and empties the file.
    pub fn clear(&mut self) -> std::io::Result<()> {
        self.entries.clear();
        self.reset()
    }

    fn reset(&self) -> std::io::Result<()> {
        refuse_link(&self.path)?;
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let f = std::fs::File::create(&self.path)?;
        *self.file.lock().unwrap_or_else(|e| e.into_inner()) = Some(f);
        Ok(())
    }

    /// Appends a finished point to the file (flushed at once).
    pub fn append(&self, key: &str, result: &PointResult) -> std::io::Result<()> {
        let mut line = Line {
            key: key.to_string(),
            outputs: result.as_ref().ok().map(|o| {
                o.iter()
                    .map(|(k, v)| (k.clone(), format!("{:016x}", v.to_bits())))
                    .collect()
            }),
            error: result.as_ref().err().cloned(),
            check: String::new(),
        };
        line.check = line_check(&line);
        let mut text = serde_json::to_string(&line).map_err(std::io::Error::other)?;
        text.push('\n');
        let mut guard = self.file.lock().unwrap_or_else(|e| e.into_inner());
        if guard.is_none() {
            if let Some(dir) = self.path.parent() {
                std::fs::create_dir_all(dir)?;
            }
            refuse_link(&self.path)?;
            // A torn last line (an interrupted run) gets its end of line first.
            let torn = std::fs::read(&self.path)
                .map(|b| b.last().is_some_and(|&c| c != b'\n'))
                .unwrap_or(false);
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&self.path)?;
            if torn {
                f.write_all(b"\n")?;
            }
            *guard = Some(f);
        }
        let f = guard.as_mut().expect("opened above");
        f.write_all(text.as_bytes())?;
        f.flush()
    }
}

/// An error if `path` is a symbolic link (a missing file is fine).
fn refuse_link(path: &Path) -> std::io::Result<()> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{} is a symbolic link: the point cache is not read or written through links (remove the link)",
                path.display()
            ),
        )),
        _ => Ok(()),
    }
}

fn decode(outputs: Option<BTreeMap<String, String>>, error: Option<String>) -> Option<PointResult> {
    match (outputs, error) {
        (Some(o), None) => {
            let mut out = Outputs::new();
            for (k, bits) in o {
                let b = u64::from_str_radix(&bits, 16).ok()?;
                out.insert(k, f64::from_bits(b));
            }
            Some(Ok(out))
        }
        (None, Some(e)) => Some(Err(e)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_torn_lines() {
        let dir = std::env::temp_dir().join(format!("pancat-cache-{}", std::process::id()));
        let path = dir.join(CACHE_FILE);
        let _ = std::fs::remove_dir_all(&dir);
        let c = PointCache::open(&path, false).unwrap();
        let mut o = Outputs::new();
        o.insert("delta_f".into(), 0.1 + 0.2);
        c.append("a", &Ok(o.clone())).unwrap();
        c.append("b", &Err("boom".into())).unwrap();
        drop(c);
        // A torn line, as an interrupted run leaves it.
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap();
        f.write_all(b"{\"key\":\"c\",\"outp").unwrap();
        drop(f);
        let c = PointCache::open(&path, false).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c.get("a"), Some(&Ok(o)));
        assert_eq!(c.get("b"), Some(&Err("boom".to_string())));
        c.append("d", &Err("x".into())).unwrap();
        drop(c);
        let c = PointCache::open(&path, false).unwrap();
        assert_eq!(c.len(), 3);
        // A line edited by hand (a value changed) is not trusted.
        let text = std::fs::read_to_string(&path).unwrap();
        let bits = format!("{:016x}", (0.1f64 + 0.2).to_bits());
        let edited = text.replace(&bits, &format!("{:016x}", 1.0f64.to_bits()));
        assert_ne!(text, edited);
        std::fs::write(&path, edited).unwrap();
        let c = PointCache::open(&path, false).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c.get("a"), None);
        let c = PointCache::open(&path, true).unwrap();
        assert!(c.is_empty());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "");
        let _ = std::fs::remove_dir_all(&dir);
        assert_ne!(
            point_key(&serde_json::json!(1), &serde_json::json!(2)),
            point_key(&serde_json::json!(2), &serde_json::json!(1))
        );
    }

    /// A link at the cache's path is refused, and its target left as it was.
    #[cfg(unix)]
    #[test]
    fn a_link_at_the_cache_path_is_refused() {
        let dir = std::env::temp_dir().join(format!("pancat-cache-link-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("elsewhere.txt");
        std::fs::write(&target, "keep me\n").unwrap();
        let path = dir.join(CACHE_FILE);
        let _ = std::fs::remove_file(&path);
        std::os::unix::fs::symlink(&target, &path).unwrap();
        for fresh in [false, true] {
            let err = PointCache::open(&path, fresh).unwrap_err();
            assert!(err.to_string().contains("symbolic link"), "{err}");
        }
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
