//! A corpus run (`validate --corpus`, with or without `--plant`) split into shards and joined
//! again, for a Slurm job array (docs/sweeps.md). `--shard i/n` runs the cases of the run whose
//! index is i mod n ([`corpus_run::corpus_cases`]' order: recordings as recorded, then each derived
//! kind, each at every payload) and writes their rows, corpus and Monte Carlo, to `shard.cbor`
//! (CBOR: every f64 bit for bit, NaN and infinity included, which JSON cannot carry);
//! `--merge DIR...` with the same flags reads every shard, checks that each belongs to this run
//! (its key: the recordings' bytes, the spec and the plant) and that together they hold every case
//! exactly once, and writes the reports from the rows in case order: the files of the run in one
//! process, byte for byte (the Slurm test compares them).
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::default_run::{write_corpus_reports, write_plant_reports, CorpusReports};
use super::error::ExperimentError;
use super::studies::corpus_run::{self, CorpusRow, CorpusSpec};
use super::studies::plant_trials::{run_trials, TrialRow, TrialSpec};
use crate::closed_loop::RunOptions;
use crate::demo::corpus::{recording_name, sha256_hex};

/// The file a shard writes in its folder.
pub const SHARD_FILE: &str = "shard.cbor";
/// `format` of a shard file.
const FORMAT: &str = "psm-corpus-shard";
/// Its version.
const VERSION: u32 = 1;

/// What one shard ran and its rows.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CorpusShard {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The run's key: sha256 of its identity ([`run_key`]).
    pub key: String,
    /// This shard's index and the number of shards.
    pub shard: (usize, usize),
    /// Cases in the whole run.
    pub cases: usize,
    /// The cases this shard ran, by index in the run.
    pub runs: Vec<ShardCase>,
}

/// One case of a shard: its index in the run, its PSM and DMP rows, its draws of the plant.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardCase {
    /// Index of the case in [`corpus_run::corpus_cases`].
    pub index: usize,
    /// The corpus rows (PSM, DMP).
    pub rows: Vec<CorpusRow>,
    /// The Monte Carlo rows (draw by draw, PSM before DMP); empty without a plant.
    pub trials: Vec<TrialRow>,
}

/// The identity of a corpus run: every recording's name and the sha256 of its bytes, the
/// payloads, the configuration, the mapping, the derived kinds and their sample, and the plant.
fn run_key(files: &[PathBuf], spec: &CorpusSpec, plant: Option<&TrialSpec>) -> Result<String, ExperimentError> {
    let mut recordings = Vec::new();
    for f in files {
        let bytes = std::fs::read(f).map_err(|e| ExperimentError::run(f.display().to_string(), e.to_string()))?;
        recordings.push((recording_name(f), sha256_hex(&bytes)));
    }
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
    let runs = mine
        .into_iter()
        .zip(rows)
        .zip(trials)
        .map(|((index, rows), trials)| ShardCase { index, rows, trials })
        .collect();
    let shard = CorpusShard { format: FORMAT.into(), version: VERSION, key, shard: (i, n), cases: cases.len(), runs };
    let mut bytes = Vec::new();
    ciborium::into_writer(&shard, &mut bytes).expect("rows serialise to memory");
    // A field its type leaves out of its serialisation (`#[serde(skip)]`) would merge into other
    // files than one process writes: the rows must come back as they are.
    let back: Result<CorpusShard, _> = ciborium::from_reader(bytes.as_slice());
    if back.map(|b| format!("{b:?}")).ok() != Some(format!("{shard:?}")) {
        return Err(ExperimentError::run(
            format!("shard {i}/{n}"),
            "its rows do not come back from the shard file as they are (a field left out of their serialisation)",
        ));
    }
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    let path = out.join(SHARD_FILE);
    crate::io::write_atomic(&path, &bytes).map_err(ExperimentError::write(&path))?;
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
    let mut cases: Vec<Option<(ShardCase, PathBuf)>> = Vec::new();
    let mut total = None;
    for dir in dirs {
        let path = dir.join(SHARD_FILE);
        let bad = |m: String| ExperimentError::results(&path, m);
        let bytes = std::fs::read(&path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let shard: CorpusShard =
            ciborium::from_reader(bytes.as_slice()).map_err(|e| bad(format!("not a shard file: {e}")))?;
        if shard.format != FORMAT || shard.version != VERSION {
            return Err(bad(format!(
                "format {} version {}, expected {FORMAT} version {VERSION}",
                shard.format, shard.version
            )));
        }
        if shard.key != key {
            return Err(bad(
                "a shard of another run (other recordings, flags or plant): merge with the flags it ran with".into(),
            ));
        }
        if *total.get_or_insert(shard.cases) != shard.cases {
            return Err(bad(format!("{} cases, the other shards {}", shard.cases, total.unwrap_or(0))));
        }
        cases.resize_with(shard.cases, || None);
        for c in shard.runs {
            let index = c.index;
            match cases.get_mut(index) {
                Some(slot @ None) => *slot = Some((c, dir.clone())),
                Some(Some((_, first))) => {
                    return Err(bad(format!("case {index} is also in {}", first.display())));
                }
                None => return Err(bad(format!("case {index} of a run of {} cases", shard.cases))),
            }
        }
    }
    let missing: Vec<usize> = cases.iter().enumerate().filter(|(_, c)| c.is_none()).map(|(k, _)| k).collect();
    if !missing.is_empty() || cases.is_empty() {
        return Err(ExperimentError::run(
            "merge",
            format!(
                "cases {missing:?} of {} are in none of the shards given: run their shards and merge again",
                cases.len()
            ),
        ));
    }
    let cases: Vec<ShardCase> = cases.into_iter().flatten().map(|(c, _)| c).collect();
    let rows: Vec<CorpusRow> = cases.iter().flat_map(|c| c.rows.iter().cloned()).collect();
    let reports = write_corpus_reports(files, spec, &rows, out)?;
    if let Some(p) = plant {
        let trials: Vec<TrialRow> = cases.iter().flat_map(|c| c.trials.iter().cloned()).collect();
        write_plant_reports(&trials, p, out)?;
    }
    Ok(reports)
}
