//! A shard's identity: shard `index` of `count` ([`ShardId`], from
//! `--shard i/n` or the scheduler's environment), and the [`digest`] that
//! ties a shard file to its inputs.

use serde::{Deserialize, Serialize};

use crate::error::{invalid, OptimizeError};

/// The most shards a piece of work may be split into.
pub const MAX_SHARDS: usize = 100_000;

/// Shard `index` of `count` (0 ≤ index < count).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardId {
    /// Which shard, from 0.
    pub index: usize,
    /// How many shards in all.
    pub count: usize,
}

impl std::fmt::Display for ShardId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

fn shard_err(rule: impl Into<String>) -> OptimizeError {
    invalid("--shard", rule)
}

impl ShardId {
    /// A checked shard id.
    pub fn new(index: usize, count: usize) -> Result<Self, OptimizeError> {
        if count == 0 || count > MAX_SHARDS {
            return Err(shard_err(format!(
                "the shard count must be between 1 and {MAX_SHARDS}, got {count}"
            )));
        }
        if index >= count {
            return Err(shard_err(format!(
                "shard index {index} of {count}: indices count from 0 and must be below the count (0/{count} to {}/{count})",
                count - 1
            )));
        }
        Ok(ShardId { index, count })
    }

    /// Parses `I/N` (shard I of N, I from 0).
    pub fn parse(text: &str) -> Result<Self, OptimizeError> {
        let (i, n) = text.split_once('/').ok_or_else(|| {
            shard_err(format!(
                "expected I/N (shard I of N, I from 0, e.g. 0/16) or `auto`, got `{text}`"
            ))
        })?;
        let num = |s: &str, what: &str| -> Result<usize, OptimizeError> {
            s.trim().parse().map_err(|_| {
                shard_err(format!(
                    "the {what} in `{text}` is not a whole number (expected I/N, e.g. 0/16)"
                ))
            })
        };
        Self::new(num(i, "index")?, num(n, "count")?)
    }

    /// The shard from the scheduler's environment (`lookup` reads a
    /// variable), and a sentence saying which variables gave it:
    ///
    /// * Slurm job arrays: `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`,
    ///   and `SLURM_ARRAY_TASK_MIN` (default 0) and `SLURM_ARRAY_TASK_STEP`
    ///   (default 1): index = (ID − MIN) / STEP. `count`, if given, must
    ///   agree with `SLURM_ARRAY_TASK_COUNT`.
    /// * Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX`, with the count
    ///   from `count` (the Job's `completions`; Kubernetes does not put it
    ///   in the environment).
    pub fn from_env(
        lookup: impl Fn(&str) -> Option<String>,
        count: Option<usize>,
    ) -> Result<(Self, String), OptimizeError> {
        let var = |name: &str| -> Result<Option<usize>, OptimizeError> {
            match lookup(name) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| {
                    shard_err(format!(
                        "auto: {name}={v} is not a whole number (is the job array set up?)"
                    ))
                }),
            }
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
            let n = var("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                shard_err("auto: SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not")
            })?;
            if let Some(c) = count {
                if c != n {
                    return Err(shard_err(format!(
                        "auto: --shard-count {c} disagrees with SLURM_ARRAY_TASK_COUNT={n}"
                    )));
                }
            }
            let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            if id < min || (id - min) % step != 0 {
                return Err(shard_err(format!(
                    "auto: SLURM_ARRAY_TASK_ID={id} is not on the array's grid (SLURM_ARRAY_TASK_MIN={min}, step {step})"
                )));
            }
            let shard = Self::new((id - min) / step, n)?;
            let said = format!(
                "shard {shard} from Slurm (SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_COUNT={n}{})",
                if step > 1 {
                    format!(", SLURM_ARRAY_TASK_STEP={step}")
                } else {
                    String::new()
                }
            );
            return Ok((shard, said));
        }
        if let Some(i) = var("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or_else(|| {
                shard_err(
                    "auto: JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job) but the count is not: give --shard-count N (the Job's completions)",
                )
            })?;
            let shard = Self::new(i, n)?;
            let said = format!(
                "shard {shard} from Kubernetes (JOB_COMPLETION_INDEX={i}, --shard-count {n})"
            );
            return Ok((shard, said));
        }
        Err(shard_err(
            "auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give the shard as I/N",
        ))
    }

    /// The shard's file-name part, `shard-I-of-N` (I zero-padded to N's width).
    pub fn file_stem(&self) -> String {
        let w = (self.count - 1).to_string().len();
        format!("shard-{:0w$}-of-{}", self.index, self.count)
    }
}

/// 128 bits of two FNV-1a hashes of `bytes`, as 32 hex digits.
pub fn digest(bytes: &[u8]) -> String {
    let fnv = |basis: u64| {
        bytes.iter().fold(basis, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    format!(
        "{:016x}{:016x}",
        fnv(0xcbf2_9ce4_8422_2325),
        fnv(0x6c62_272e_07bb_0142)
    )
}
