//! `claims`' per-recording studies, most of its wall time, split into shards for a Slurm job array
//! (docs/sweeps.md; the shard file: [`crate::experiments::shard_file`]): the lowest-limits
//! bisection, the ablation (the method as printed against each repair) and the corpus claims'
//! runs under the plant the controller does not know. `claims --shard i/n` runs them on the
//! recordings whose index is i mod n and writes their rows to [`RECORDING_SHARD_FILE`];
//! `claims --merge DIR...` reads the rows from the shards instead of running them, and runs every
//! other study and the verdicts as one process does: the same files, byte for byte (the Slurm test
//! compares them).
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::payload::lowest_limits;
use super::plant::plant_corpus_rows;
use super::{load, LOWEST_LIMITS_KG, PLANT, PLANT_DRAWS, PLANT_PAYLOADS_KG, PLANT_SEED};
use crate::closed_loop::RunOptions;
use crate::demo::corpus::sha256_hex;
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::limits::{LowestLimit, BISECTION_RESOLUTION_NM};
use crate::experiments::shard_file::{read_shards, recordings_identity, write_shard, Expected, ShardFile};
use crate::experiments::studies::ablation::{self, AblationRun, ABLATION_KG};
use crate::experiments::studies::plant_trials::TrialRow;
use crate::phase_space::config::PsmConfig;

/// The file a shard writes in its folder.
pub const RECORDING_SHARD_FILE: &str = "recording-shard.cbor";
/// `format` of a shard file.
const FORMAT: &str = "psm-claims-recording-shard";
/// Its version.
const VERSION: u32 = 1;

/// The per-recording studies of one recording.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecordingStudies {
    /// The recording's name.
    pub name: String,
    /// Its lowest limit at 1 kg.
    pub lowest: LowestLimit,
    /// Its ablation runs, variant by variant.
    pub ablation: Vec<AblationRun>,
    /// Its runs under the plant, payload by payload, draw by draw.
    pub plant: Vec<TrialRow>,
}

/// The rows of one shard: each recording's studies.
pub type RecordingShard = ShardFile<RecordingStudies>;

/// The identity of the studies: every recording's name and the sha256 of its bytes, the
/// bisection's payload, preset and resolution, the ablation's variants and payload, and the plant
/// with its payloads, draws and seed.
fn run_key(recordings: &[PathBuf]) -> Result<String, ExperimentError> {
    let named = recordings_identity(recordings)?;
    let variants: Vec<(&str, PsmConfig)> = ablation::variants().into_iter().map(|(n, _, c)| (n, c)).collect();
    let identity = serde_json::json!({
        "recordings": named,
        "payload_kg": LOWEST_LIMITS_KG,
        "config": PsmConfig::scaption(),
        "resolution_nm": BISECTION_RESOLUTION_NM,
        "ablation": { "payload_kg": ABLATION_KG, "variants": variants },
        "plant": { "name": PLANT, "payloads_kg": PLANT_PAYLOADS_KG, "draws": PLANT_DRAWS, "seed": PLANT_SEED },
    });
    Ok(sha256_hex(identity.to_string().as_bytes()))
}

/// The per-recording studies of `demos` here, in recording order: what a shard runs on its
/// recordings and one process on all of them; two recordings of one file name are an error before
/// any run ([`unique_names`]).
pub fn recording_studies(
    demos: &[(String, Demonstration)],
    opts: &RunOptions,
    stage: &dyn Fn(&str),
) -> Result<Vec<RecordingStudies>, ExperimentError> {
    unique_names(demos)?;
    stage(&format!("the method as printed against each repair ({} recordings)", demos.len()));
    let runs = ablation::ablation(demos, ABLATION_KG, opts);
    stage(&format!("lowest feasible limits ({} recordings, bisection)", demos.len()));
    let lowest = lowest_limits(demos, opts)?;
    stage(&format!(
        "the corpus claims under the `{PLANT}` plant ({} recordings x {PLANT_PAYLOADS_KG:?} kg, {PLANT_DRAWS} draws each)",
        demos.len()
    ));
    let plant = plant_corpus_rows(demos, opts)?;
    Ok(lowest
        .into_iter()
        .map(|(name, lowest)| RecordingStudies {
            ablation: runs.iter().filter(|r| r.recording == name).cloned().collect(),
            plant: plant.iter().filter(|r| r.recording == name).cloned().collect(),
            name,
            lowest,
        })
        .collect())
}

/// Every recording of `demos` under a file name of its own: the per-recording studies' rows are
/// named by it (in their files and where the other studies look them up), so two recordings of
/// one name would mix; an error naming both.
pub fn unique_names(demos: &[(String, Demonstration)]) -> Result<(), ExperimentError> {
    for (k, (name, d)) in demos.iter().enumerate() {
        if let Some((_, other)) = demos[..k].iter().find(|(n, _)| n == name) {
            return Err(ExperimentError::flag(
                "--corpus",
                format!(
                    "{} and {} share the file name {name}, which names the claims' rows: give each recording once, under names of its own",
                    other.source.display(),
                    d.source.display()
                ),
            ));
        }
    }
    Ok(())
}

/// Shard `i` of `n` of the per-recording studies over `recordings`: those whose index is i mod n,
/// written to `out`/[`RECORDING_SHARD_FILE`].
pub fn run_recording_shard(
    recordings: &[PathBuf],
    (i, n): (usize, usize),
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<RecordingShard, ExperimentError> {
    let key = run_key(recordings)?;
    let mine: Vec<usize> = (0..recordings.len()).filter(|k| k % n == i).collect();
    let demos = mine.iter().map(|&k| load(&recordings[k])).collect::<Result<Vec<_>, _>>()?;
    let studies = recording_studies(&demos, &RunOptions::default(), stage)?;
    let rows = mine.into_iter().zip(studies).collect();
    let shard =
        RecordingShard { format: FORMAT.into(), version: VERSION, key, shard: (i, n), units: recordings.len(), rows };
    write_shard(&shard, out, RECORDING_SHARD_FILE)?;
    Ok(shard)
}

/// The per-recording studies of `recordings` read from the shards in `dirs` (each a shard's
/// `--out`), in recording order, after checking that they are these studies' and hold every
/// recording once.
pub fn merge_recording_shards(
    dirs: &[PathBuf],
    recordings: &[PathBuf],
) -> Result<Vec<RecordingStudies>, ExperimentError> {
    let key = run_key(recordings)?;
    let expected =
        Expected { file: RECORDING_SHARD_FILE, format: FORMAT, version: VERSION, key: &key, unit: "recording" };
    read_shards(dirs, expected)
}
