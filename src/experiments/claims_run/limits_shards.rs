//! `claims`' lowest-limits bisection, its longest study, split into shards for a Slurm job array
//! (docs/sweeps.md; the shard file: [`crate::experiments::shard_file`]). `claims --shard i/n`
//! bisects the recordings whose index is i mod n and writes their rows to [`LIMITS_SHARD_FILE`];
//! `claims --merge DIR...` reads the rows from the shards instead of bisecting, and runs every
//! other study and the verdicts as one process does: the same files, byte for byte (the Slurm test
//! compares them).
use std::path::{Path, PathBuf};

use super::payload::lowest_limits;
use super::{load, LOWEST_LIMITS_KG};
use crate::closed_loop::RunOptions;
use crate::demo::corpus::sha256_hex;
use crate::experiments::error::ExperimentError;
use crate::experiments::limits::{LowestLimit, BISECTION_RESOLUTION_NM};
use crate::experiments::shard_file::{read_shards, recordings_identity, write_shard, Expected, ShardFile};
use crate::phase_space::config::PsmConfig;

/// The file a shard writes in its folder.
pub const LIMITS_SHARD_FILE: &str = "limits-shard.cbor";
/// `format` of a shard file.
const FORMAT: &str = "psm-claims-limits-shard";
/// Its version.
const VERSION: u32 = 1;

/// The rows of one shard: each recording's name and lowest limit.
pub type LimitsShard = ShardFile<(String, LowestLimit)>;

/// The identity of the bisection: every recording's name and the sha256 of its bytes, the
/// payload, the imitation preset it fits and the bisection's resolution.
fn run_key(recordings: &[PathBuf]) -> Result<String, ExperimentError> {
    let named = recordings_identity(recordings)?;
    let identity = serde_json::json!({
        "recordings": named,
        "payload_kg": LOWEST_LIMITS_KG,
        "config": PsmConfig::scaption(),
        "resolution_nm": BISECTION_RESOLUTION_NM,
    });
    Ok(sha256_hex(identity.to_string().as_bytes()))
}

/// Shard `i` of `n` of the bisection over `recordings`: the lowest limits of those whose index is
/// i mod n, written to `out`/[`LIMITS_SHARD_FILE`].
pub fn run_limits_shard(
    recordings: &[PathBuf],
    (i, n): (usize, usize),
    out: &Path,
) -> Result<LimitsShard, ExperimentError> {
    let key = run_key(recordings)?;
    let mine: Vec<usize> = (0..recordings.len()).filter(|k| k % n == i).collect();
    let demos = mine.iter().map(|&k| load(&recordings[k])).collect::<Result<Vec<_>, _>>()?;
    let lowest = lowest_limits(&demos, &RunOptions::default())?;
    let rows = mine.into_iter().zip(lowest).collect();
    let shard =
        LimitsShard { format: FORMAT.into(), version: VERSION, key, shard: (i, n), units: recordings.len(), rows };
    write_shard(&shard, out, LIMITS_SHARD_FILE)?;
    Ok(shard)
}

/// The lowest limits of `recordings` read from the shards in `dirs` (each a shard's `--out`), in
/// recording order, after checking that they are this bisection's and hold every recording once.
pub fn merge_limits_shards(
    dirs: &[PathBuf],
    recordings: &[PathBuf],
) -> Result<Vec<(String, LowestLimit)>, ExperimentError> {
    let key = run_key(recordings)?;
    let expected = Expected { file: LIMITS_SHARD_FILE, format: FORMAT, version: VERSION, key: &key, unit: "recording" };
    read_shards(dirs, expected)
}
