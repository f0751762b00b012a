//! A corpus run (`validate --corpus`, with or without `--plant`) split into shards and joined
//! again, for a Slurm job array (docs/sweeps.md; the shard file: [`super::shard_file`]).
//! `--shard i/n` runs the cases of the run whose index is i mod n ([`corpus_run::corpus_cases`]'
//! order: recordings as recorded, then each derived kind, each at every payload) and writes their
//! rows, corpus and Monte Carlo, to `shard.cbor`; `--merge DIR...` with the same flags reads every
//! shard, checks that each belongs to this run (its key: the recordings' bytes, the spec and the
//! plant) and that together they hold every case exactly once, and writes the reports from the
//! rows in case order: the files of the run in one process, byte for byte (the Slurm test
//! compares them).
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::default_run::{write_corpus_reports, write_plant_reports, CorpusReports};
use super::error::ExperimentError;
use super::shard_file::{read_shards, recordings_identity, write_shard, Expected, ShardFile};
use super::studies::corpus_run::{self, CorpusRow, CorpusSpec};
use super::studies::plant_trials::{run_trials, TrialRow, TrialSpec};
use crate::closed_loop::RunOptions;
use crate::demo::corpus::sha256_hex;

/// The file a shard writes in its folder.
pub const SHARD_FILE: &str = "shard.cbor";
/// `format` of a shard file.
const FORMAT: &str = "psm-corpus-shard";
/// Its version.
const VERSION: u32 = 2;

/// What one shard ran: its cases, each with its rows.
pub type CorpusShard = ShardFile<ShardCase>;

/// One case of a shard (its index in [`corpus_run::corpus_cases`] beside it in the file): its PSM
/// and DMP rows, its draws of the plant.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardCase {
    /// The corpus rows (PSM, DMP).
    pub rows: Vec<CorpusRow>,
    /// The Monte Carlo rows (draw by draw, PSM before DMP); empty without a plant.
    pub trials: Vec<TrialRow>,
}

/// The identity of a corpus run: every recording's name and the sha256 of its bytes, the
/// payloads, the configuration, the mapping, the derived kinds and their sample, and the plant.
fn run_key(files: &[PathBuf], spec: &CorpusSpec, plant: Option<&TrialSpec>) -> Result<String, ExperimentError> {
    let recordings = recordings_identity(files)?;
    let identity = serde_json::json!({
        "recordings": recordings,
        "payloads": spec.payloads,
        "config": spec.config,
        "mapping": spec.mapping,
        "derive": spec.derive.iter().map(|d| d.name()).collect::<Vec<_>>(),
        "derive_sample": spec.derive_sample,
        "recorded": spec.recorded,
        "plant": plant.map(|p| serde_json::json!({
            "plant": p.plant, "draws": p.draws(), "seed": p.seed, "believed_kg": p.believed_kg,
        })),
    });
    Ok(sha256_hex(identity.to_string().as_bytes()))
}

/// Shard `i` of `n` of the corpus run of `files` (as [`corpus_run::recordings`] gives them) under
/// `spec`, with the Monte Carlo on `plant` if given: its cases run and `out/shard.cbor` written.
pub fn run_shard(
    files: &[PathBuf],
    spec: &CorpusSpec,
    plant: Option<&TrialSpec>,
    (i, n): (usize, usize),
    out: &Path,
) -> Result<CorpusShard, ExperimentError> {
    let key = run_key(files, spec, plant)?;
    let cases = corpus_run::corpus_cases(files, spec)?;
    let mine: Vec<usize> = (0..cases.len()).filter(|k| k % n == i).collect();
    let selected: Vec<_> = mine.iter().map(|&k| cases[k].clone()).collect();
    let opts = RunOptions::default();
    let rows = corpus_run::run_corpus_cases(&selected, &opts);
    let trials = match plant {
        Some(p) => {
            let cases: Vec<_> = selected.iter().map(|(_, _, c)| c.clone()).collect();
            let rows = run_trials(&cases, p, &opts, &|| {})?;
            // Two rows (PSM, DMP) per draw of each case: no corpus case has a reference.
            let per_case = 2 * p.draws();
            if rows.len() != per_case * cases.len() {
                return Err(ExperimentError::run(
                    format!("shard {i}/{n}"),
                    format!("{} Monte Carlo rows for {} cases of {per_case}", rows.len(), cases.len()),
                ));
            }
            rows.chunks(per_case).map(<[TrialRow]>::to_vec).collect()
        }
        None => vec![Vec::new(); selected.len()],
    };
    let rows = mine
        .into_iter()
        .zip(rows)
        .zip(trials)
        .map(|((index, rows), trials)| (index, ShardCase { rows, trials }))
        .collect();
    let shard = CorpusShard { format: FORMAT.into(), version: VERSION, key, shard: (i, n), units: cases.len(), rows };
    write_shard(&shard, out, SHARD_FILE)?;
    Ok(shard)
}

/// Reads the shards in `dirs` (each a shard's `--out`) of the run of `files` under `spec` (and
/// `plant`), checks that they are this run's and hold every case once, and writes the corpus
/// reports (and, with `plant`, `plant.csv` and `plant.md`) under `out` as one process would.
pub fn merge_shards(
    dirs: &[PathBuf],
    files: &[PathBuf],
    spec: &CorpusSpec,
    plant: Option<&TrialSpec>,
    out: &Path,
) -> Result<CorpusReports, ExperimentError> {
    let key = run_key(files, spec, plant)?;
    let expected = Expected { file: SHARD_FILE, format: FORMAT, version: VERSION, key: &key, unit: "case" };
    let cases: Vec<ShardCase> = read_shards(dirs, expected)?;
    let rows: Vec<CorpusRow> = cases.iter().flat_map(|c| c.rows.iter().cloned()).collect();
    let reports = write_corpus_reports(files, spec, &rows, out)?;
    if let Some(p) = plant {
        let trials: Vec<TrialRow> = cases.iter().flat_map(|c| c.trials.iter().cloned()).collect();
        write_plant_reports(&trials, p, out)?;
    }
    Ok(reports)
}
