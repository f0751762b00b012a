//! Sweep studies: a grid over fields of the PSM configuration (payload, torque limit, cut
//! points, polynomial order, weights, gains, ...), each case fitted afresh and run closed-loop
//! in MuJoCo with PSM and DMP (the PSM adapts to its payload and limit; the DMP does not), the
//! validation metrics collected. Cases run in parallel (rayon; every run makes its own MuJoCo
//! data), each is keyed by a hash of its full configuration and written atomically to
//! `DIR/cases/<key>.json`, so a rerun skips finished cases, `--shard i/n` runs a slice, and
//! `merge` joins shards exactly. `sweep.csv`, plots and `report.md` are made from the case
//! files, in grid order, whatever the thread count or sharding. docs/sweeps.md.
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sha2::{Digest, Sha256};

pub mod grid;
pub mod outputs;

pub use crate::closed_loop::metric_cells::METRIC_COLUMNS;
pub use grid::{apply, cases, parse_set, parse_shard, parse_values, valid_keys};
pub use outputs::write_outputs;

use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::task::Task;
use crate::experiments::{run_case, Case, RunSummary};
use crate::io::write_atomic;
use crate::phase_space::config::PsmConfig;

/// Format name and version of a case file.
pub const CASE_FORMAT: &str = "psm-sweep-case";
/// See [`CASE_FORMAT`]. Version 2: typed rows (the fit's outcome as a tagged object).
pub const CASE_VERSION: u32 = 2;

/// What can go wrong with a sweep; each names the argument, file or key and what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// `--set` names no field of the configuration.
    #[error("--set {key}: no such config field; valid keys: {valid}")]
    UnknownKey {
        /// The key given.
        key: String,
        /// Every valid key, comma-separated.
        valid: String,
    },
    /// A value list or range that cannot be read.
    #[error("--set {arg}: {message}")]
    BadValues {
        /// The argument.
        arg: String,
        /// What is wrong and what is expected.
        message: String,
    },
    /// A case's configuration fails validation.
    #[error("case {values}: {message}")]
    BadCase {
        /// The case's swept values.
        values: String,
        /// The validation error.
        message: String,
    },
    /// `--shard` that cannot be read.
    #[error("--shard {0}: expected i/n with 0 <= i < n (e.g. 0/4, the Slurm array index and the array size)")]
    BadShard(String),
    /// What the experiments layer below refused (a recording, a configuration, a flag, a file).
    #[error(transparent)]
    Experiment(#[from] crate::experiments::ExperimentError),
    /// Files that cannot be read, written, or merged.
    #[error("{path}: {message}")]
    File {
        /// The file or directory.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// One swept field and its values (JSON numbers, booleans, or null for "none").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The config key, as [`valid_keys`] lists it (e.g. `payload_kg`, `weights.wp[1]`).
    pub key: String,
    /// Its values, in the order given.
    pub values: Vec<Value>,
}

/// Everything that defines a sweep: the demonstration (by content), the base configuration and
/// the axes. Shards of one sweep share its [`Spec::id`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Spec {
    /// The motion's name (`scaption`, `pour`, ...), as in `validate`.
    pub motion: String,
    /// The demonstration's name for reports (file name or `synthetic:<motion>`).
    pub demo_name: String,
    /// SHA-256 of the demonstration's samples (its identity in case keys: shards on machines
    /// with different paths still merge).
    pub demo_sha256: String,
    /// Robot arm.
    pub arm: String,
    /// The configuration every case starts from.
    pub base: PsmConfig,
    /// The axes, outermost first; the grid is their Cartesian product.
    pub axes: Vec<Axis>,
    /// Seconds run after the nominal end of each motion.
    pub settle_s: f64,
    /// The task the runs are judged on (the pour maps the hand), if any.
    #[serde(default)]
    pub task: Option<Task>,
}

/// One case of the grid.
#[derive(Debug, Clone)]
pub struct CaseSpec {
    /// Position in the grid (row order of `sweep.csv`).
    pub index: usize,
    /// The swept values, one per axis.
    pub values: Vec<Value>,
    /// The full configuration.
    pub config: PsmConfig,
    /// SHA-256 (hex) of the case's full definition: demonstration, arm, configuration, options.
    pub key: String,
}

/// A finished case as written to `cases/<key>.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseFile {
    /// [`CASE_FORMAT`].
    pub format: String,
    /// [`CASE_VERSION`].
    pub version: u32,
    /// The sweep it belongs to ([`Spec::id`]).
    pub sweep: String,
    /// The case's key.
    pub key: String,
    /// Position in the grid.
    pub index: usize,
    /// Axis keys and the case's values.
    pub values: Vec<(String, Value)>,
    /// The full configuration.
    pub config: PsmConfig,
    /// The PSM and DMP runs.
    pub rows: Vec<RunSummary>,
}

/// `spec.json` of a sweep directory.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SpecFile {
    /// [`Spec::id`].
    pub sweep: String,
    /// The sweep.
    pub spec: Spec,
}

pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(digest: &[u8]) -> String {
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a demonstration's samples (t, the three markers and the hand's, as f64 bits).
pub fn demo_sha256(d: &Demonstration) -> String {
    let mut h = Sha256::new();
    for (k, t) in d.t.iter().enumerate() {
        h.update(t.to_le_bytes());
        let hand = d.hand.as_ref().map(|m| [&m.radial[k], &m.ulnar[k], &m.finger[k]]);
        for p in [&d.shoulder[k], &d.elbow[k], &d.wrist[k]].into_iter().chain(hand.into_iter().flatten()) {
            for v in p.iter() {
                h.update(v.to_le_bytes());
            }
        }
    }
    h.update(d.arm.to_string().as_bytes());
    hex(&h.finalize())
}

impl Spec {
    /// The sweep's identity: SHA-256 of its whole definition.
    pub fn id(&self) -> String {
        sha256_hex(serde_json::to_string(self).expect("serialisable").as_bytes())
    }
}

/// Run options every case uses.
pub(crate) fn options(spec: &Spec) -> RunOptions {
    RunOptions { settle_s: spec.settle_s, ..RunOptions::default() }
}

fn case_path(out: &Path, key: &str) -> PathBuf {
    out.join("cases").join(format!("{key}.json"))
}

/// A finished case file of this sweep, if `path` holds one (a half-written or foreign file is
/// not one: the case runs again).
fn read_case(path: &Path, sweep: &str, key: &str) -> Option<CaseFile> {
    let text = std::fs::read_to_string(path).ok()?;
    let c: CaseFile = serde_json::from_str(&text).ok()?;
    (c.format == CASE_FORMAT && c.version == CASE_VERSION && c.sweep == sweep && c.key == key).then_some(c)
}

/// Runs one case: fit under its config, PSM and DMP in MuJoCo.
fn run_one(spec: &Spec, demo: &Demonstration, case: &CaseSpec) -> CaseFile {
    let cfg = &case.config;
    let c = Case::with_config(&spec.motion, demo.clone(), cfg.clone());
    let c = match spec.task {
        Some(t) => c.with_task(t),
        None => c,
    };
    let rows = run_case(&c, &options(spec));
    CaseFile {
        format: CASE_FORMAT.into(),
        version: CASE_VERSION,
        sweep: spec.id(),
        key: case.key.clone(),
        index: case.index,
        values: spec.axes.iter().zip(&case.values).map(|(a, v)| (a.key.clone(), v.clone())).collect(),
        config: cfg.clone(),
        rows,
    }
}

/// What a sweep did.
#[derive(Debug, Clone, Default)]
pub struct Tally {
    /// Cases in the grid.
    pub grid: usize,
    /// Cases of this shard.
    pub shard: usize,
    /// Cases found finished and skipped.
    pub skipped: usize,
    /// Cases run now.
    pub ran: usize,
}

/// Runs the sweep's cases of `shard` (i, n: cases with index % n == i) on `threads` threads,
/// skipping cases already in `out/cases/`, then writes `sweep.csv`, plots and `report.md` from
/// every case of this sweep found in `out/cases/`. A progress bar when stderr is a terminal.
pub fn run(
    spec: &Spec,
    demo: &Demonstration,
    out: &Path,
    threads: usize,
    shard: (usize, usize),
) -> Result<Tally, SweepError> {
    let all = cases(spec)?;
    let sweep = spec.id();
    // The grid's finished cases, read once: they are skipped, and with the new ones make the outputs.
    let mut found: BTreeMap<usize, CaseFile> =
        all.iter().filter_map(|c| read_case(&case_path(out, &c.key), &sweep, &c.key).map(|f| (c.index, f))).collect();
    let mine: Vec<&CaseSpec> = all.iter().filter(|c| c.index % shard.1 == shard.0).collect();
    let todo: Vec<&CaseSpec> = mine.iter().copied().filter(|c| !found.contains_key(&c.index)).collect();
    std::fs::create_dir_all(out.join("cases")).map_err(|e| file_error(&out.join("cases"), e))?;
    write_json(&out.join("spec.json"), &SpecFile { sweep: sweep.clone(), spec: spec.clone() })?;
    let bar = indicatif::ProgressBar::new(todo.len() as u64).with_message("sweep cases");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed} (eta {eta})")
            .expect("valid template"),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| file_error(Path::new("thread pool"), e))?;
    let ran: Vec<Result<CaseFile, SweepError>> = pool.install(|| {
        todo.par_iter()
            .map(|case| {
                let file = run_one(spec, demo, case);
                let r = write_json(&case_path(out, &case.key), &file).map(|()| file);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    for file in ran {
        let file = file?;
        found.insert(file.index, file);
    }
    let found: Vec<CaseFile> = found.into_values().collect();
    write_outputs(out, &spec.axes, &found, spec.base.constraints.torque_limit)?;
    Ok(Tally { grid: all.len(), shard: mine.len(), skipped: mine.len() - todo.len(), ran: todo.len() })
}

/// A file error naming the path.
pub(crate) fn file_error(path: &Path, message: impl ToString) -> SweepError {
    SweepError::File { path: path.display().to_string(), message: message.to_string() }
}

/// Writes `bytes` to `path` atomically (temporary file, rename).
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    write_atomic(path, bytes).map_err(|e| file_error(path, e))
}

/// Writes `value` as pretty JSON to `path` atomically, keys sorted (through `serde_json::Value`).
fn write_json(path: &Path, value: &impl Serialize) -> Result<(), SweepError> {
    let value = serde_json::to_value(value).expect("serialisable");
    write_file(path, serde_json::to_string_pretty(&value).expect("serialisable").as_bytes())
}

/// Joins the case files of `dirs` (shards of one sweep) into `out`: every case once (the same
/// key twice must be the same case), then `sweep.csv`, plots and report. Returns the number of
/// cases and how many of the grid are missing.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(usize, usize), SweepError> {
    let mut by_key: BTreeMap<String, CaseFile> = BTreeMap::new();
    let mut sweep: Option<SpecFile> = None;
    for dir in dirs {
        let spec_path = dir.join("spec.json");
        let text = std::fs::read_to_string(&spec_path)
            .map_err(|e| file_error(&spec_path, format!("{e} (not a sweep directory?)")))?;
        let spec: SpecFile = serde_json::from_str(&text).map_err(|e| file_error(&spec_path, e))?;
        let id = spec.sweep.clone();
        match &sweep {
            None => sweep = Some(spec),
            Some(first) if first.sweep != id => {
                return Err(file_error(
                    dir,
                    format!("belongs to sweep {id}, not {}: only shards of one sweep merge", first.sweep),
                ))
            }
            _ => {}
        }
        let cases_dir = dir.join("cases");
        let entries = std::fs::read_dir(&cases_dir).map_err(|e| file_error(&cases_dir, e))?;
        let mut names: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        names.sort();
        for p in names {
            let key = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
            let Some(c) = read_case(&p, &id, &key) else { continue };
            if let Some(prev) = by_key.get(&key) {
                if serde_json::to_string(prev).ok() != serde_json::to_string(&c).ok() {
                    return Err(file_error(&p, "the same case key with different results in two shards"));
                }
            }
            by_key.insert(key, c);
        }
    }
    let spec = sweep.ok_or_else(|| file_error(Path::new("merge"), "no directories given"))?;
    let axes = spec.spec.axes.clone();
    let limit = spec.spec.base.constraints.torque_limit;
    let grid: usize = axes.iter().map(|a| a.values.len()).product();
    let mut found: Vec<CaseFile> = by_key.into_values().collect();
    found.sort_by_key(|c| c.index);
    for c in &found {
        write_json(&case_path(out, &c.key), c)?;
    }
    write_json(&out.join("spec.json"), &spec)?;
    write_outputs(out, &axes, &found, limit)?;
    Ok((found.len(), grid - found.len()))
}
