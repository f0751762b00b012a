//! A corpus run: every recording of a set (folders or files) as one case per payload, imitation
//! preset, PSM and DMP in the same MuJoCo loop, in parallel; `corpus.csv` (one row per
//! recording, payload and controller, every metric) and `corpus.md` (PSM against the DMP on the
//! same file: the figures of docs/results.md, the worst cases, per-subject figures).
use std::path::{Path, PathBuf};

use rayon::prelude::*;

mod checks;
mod pairs;
mod tables;

pub use checks::corpus_checks;
pub use pairs::psm_dmp_rows;
pub use tables::{corpus_figures, corpus_md, runs_outside, RunsOutside};

use crate::closed_loop::metric_cells::{metric_cells, METRIC_COLUMNS};
use crate::closed_loop::RunOptions;
use crate::correspondence::Mapping;
use crate::demo::corpus::{part_of, Part};
use crate::demo::derive::{derived_recording, Derivation};
use crate::demo::recording::ReadOptions;
use crate::error::ConfigError;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{run_case, Case, RunSummary};
use crate::io::csv_text;
use crate::phase_space::config::PsmConfig;

/// The bounds a PSM run is held to against the DMP on the same recording (docs/results.md, "The corpus").
pub mod bounds {
    /// Peak |tau| at most this times the DMP's.
    pub const PEAK_TORQUE_RATIO: f64 = 1.25;
    /// Jerk RMS at most this times the DMP's.
    pub const JERK_RATIO: f64 = 3.0;
    /// Mean ||tau||^2 at most this times the DMP's.
    pub const MEAN_SQ_TORQUE_RATIO: f64 = 1.05;
    /// Mean time-free path error at most this [rad].
    pub const PATH_ERROR_RAD: f64 = 0.05;
    /// The start's and the end's peak |tau| at most this times the DMP's peak anywhere in its run,
    /// and their largest torque change over 20 ms at most this times the sharpest change the DMP
    /// makes anywhere in its run (the DMP's own start and end windows are no scale: its torque
    /// at the hanging arm's start and goal is a few N m of gravity).
    pub const START_END_RATIO: f64 = 1.25;
    /// Time to goal between these multiples of the demonstration's achievable time to goal
    /// (`closed_loop::achievable`).
    pub const TIME_TO_GOAL: (f64, f64) = (0.85, 1.25);
    /// By-time tracking RMS over the demonstration's window at most this [rad].
    pub const TRACKING_RMS_RAD: f64 = 0.15;
}

/// The recordings named by `paths`: files as given, folders expanded to their UI-PRMD
/// (`.txt`, `.txt.gz`) and CSV files, sorted. An error names a path that is neither.
pub fn recordings(paths: &[PathBuf]) -> Result<Vec<PathBuf>, ExperimentError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(ExperimentError::read(p))?;
            let mut files: Vec<PathBuf> =
                entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|f| f.is_file() && is_recording(f)).collect();
            files.sort();
            if files.is_empty() {
                return Err(ExperimentError::flag(
                    format!("--corpus {}", p.display()),
                    "no recordings (.txt, .txt.gz, .csv) in this folder",
                ));
            }
            out.extend(files);
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(ExperimentError::flag(format!("--corpus {}", p.display()), "no such file or folder"));
        }
    }
    Ok(out)
}

fn is_recording(p: &Path) -> bool {
    let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
    name.ends_with(".txt") || name.ends_with(".txt.gz") || name.ends_with(".csv")
}

/// Every payload of a corpus run checked (0-10 kg), the error naming `--payload`: before any
/// recording is read or any folder made.
pub fn check_payloads(payloads: &[f64]) -> Result<(), ExperimentError> {
    for &kg in payloads {
        PsmConfig::scaption().with_flags(Some(kg), None)?;
    }
    Ok(())
}

/// What a corpus run runs: the payloads, the configuration (the imitation preset unless a study
/// sets fields of it), the mapping, and the derived recordings beside the recordings as recorded.
#[derive(Debug, Clone)]
pub struct CorpusSpec {
    /// Payloads [kg], one case per recording and payload.
    pub payloads: Vec<f64>,
    /// The PSM configuration every case starts from (its payload is set per case).
    pub config: PsmConfig,
    /// How the recordings are mapped onto the robot.
    pub mapping: Mapping,
    /// Derived kinds run beside the recordings as recorded (`demo::derive`).
    pub derive: Vec<Derivation>,
    /// How many recordings each derived kind runs on (a seeded sample, [`DERIVED_SAMPLE_SEED`]);
    /// `None`: every recording.
    pub derive_sample: Option<usize>,
    /// Whether the recordings run as recorded too (false: the derived kinds only).
    pub recorded: bool,
}

impl CorpusSpec {
    /// The imitation preset at `payloads`, the default mapping, no derived recordings.
    pub fn new(payloads: &[f64]) -> CorpusSpec {
        CorpusSpec {
            payloads: payloads.to_vec(),
            config: PsmConfig::scaption(),
            mapping: Mapping::Paper,
            derive: Vec::new(),
            derive_sample: None,
            recorded: true,
        }
    }
}

/// The seed of the sample of recordings a derived kind runs on in the default `validate`.
pub const DERIVED_SAMPLE_SEED: u64 = 20261218;

/// One run of a corpus: the recording's file name, its part of the split, the derived kind (none
/// for the recording as recorded), the PSM or DMP run.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CorpusRow {
    /// The recording's file name.
    pub recording: String,
    /// Its part of the declared split.
    pub part: Part,
    /// The derived kind's name (`None`: as recorded).
    pub derived: Option<String>,
    /// The PSM or DMP run.
    pub run: RunSummary,
}

impl CorpusRow {
    /// The group a report gives figures for: the part of a recording as recorded, or the
    /// derived kind.
    pub fn group(&self) -> Group {
        match &self.derived {
            Some(k) => Group::Derived(k.clone()),
            None => Group::Recorded(self.part),
        }
    }
}

/// What a report gives figures for, in report order: the tuning part, the evaluation part (runs
/// as recorded), then each derived kind by name.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    /// Recordings as recorded, of this part of the split.
    Recorded(Part),
    /// Recordings derived by the kind of this name (`demo::derive::Derivation::name`).
    Derived(String),
}

impl std::fmt::Display for Group {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Group::Recorded(part) => write!(f, "{part}"),
            Group::Derived(kind) => write!(f, "derived: {kind}"),
        }
    }
}

/// The recordings each derived kind runs on: every one, or a seeded sample of `n` per kind
/// (drawn anew for each kind, so that the kinds cover different recordings).
fn derived_files(files: &[PathBuf], kinds: &[Derivation], sample: Option<usize>) -> Vec<(Derivation, Vec<PathBuf>)> {
    use rand::seq::SliceRandom;
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(DERIVED_SAMPLE_SEED);
    kinds
        .iter()
        .map(|k| {
            let mut f = files.to_vec();
            if let Some(n) = sample {
                f.shuffle(&mut rng);
                f.truncate(n);
                f.sort();
            }
            (*k, f)
        })
        .collect()
}

/// The cases of a corpus run: per recording (as recorded and each derived kind of `spec`) and
/// payload, the recording's file name, its derived kind's name and the case (imitation preset
/// with `spec`'s fields, the mapping of `spec`). An error names the recording or the payload.
pub fn corpus_cases(
    files: &[PathBuf],
    spec: &CorpusSpec,
) -> Result<Vec<(String, Option<String>, Case)>, ExperimentError> {
    check_payloads(&spec.payloads)?;
    let mut jobs: Vec<(PathBuf, Option<Derivation>)> =
        if spec.recorded { files.iter().map(|f| (f.clone(), None)).collect() } else { Vec::new() };
    for (kind, fs) in derived_files(files, &spec.derive, spec.derive_sample) {
        jobs.extend(fs.into_iter().map(|f| (f, Some(kind))));
    }
    let mut cases = Vec::new();
    for (f, kind) in &jobs {
        let demo = derived_recording(f, &ReadOptions::default(), *kind)?;
        let name = crate::demo::corpus::recording_name(f);
        for &kg in &spec.payloads {
            let config = spec.config.clone().with_payload(kg);
            config.validate().map_err(|source| ConfigError::Flag { flag: format!("--payload {kg}"), source })?;
            let case = Case { mapping: spec.mapping, ..Case::with_config("scaption", demo.clone(), config) };
            cases.push((name.clone(), kind.map(|k| k.name()), case));
        }
    }
    Ok(cases)
}

/// Runs every recording at every payload, PSM and DMP, and each derived kind on its recordings,
/// in parallel, with a progress bar on a terminal. A recording that cannot be read (or derived) is
/// an error naming it.
pub fn run_corpus(files: &[PathBuf], spec: &CorpusSpec, opts: &RunOptions) -> Result<Vec<CorpusRow>, ExperimentError> {
    let cases = corpus_cases(files, spec)?;
    Ok(run_corpus_cases(&cases, opts).into_iter().flatten().collect())
}

/// The rows of each of `cases` (of [`corpus_cases`]), PSM and DMP, in the cases' order; in
/// parallel, with a progress bar on a terminal.
pub fn run_corpus_cases(cases: &[(String, Option<String>, Case)], opts: &RunOptions) -> Vec<Vec<CorpusRow>> {
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("corpus");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed} (eta {eta})")
            .expect("valid template"),
    );
    let rows: Vec<Vec<CorpusRow>> = cases
        .par_iter()
        .map(|(name, derived, case)| {
            let part = part_of(name);
            let rows = run_case(case, opts)
                .into_iter()
                .map(|run| CorpusRow { recording: name.clone(), part, derived: derived.clone(), run })
                .collect();
            bar.inc(1);
            rows
        })
        .collect();
    bar.finish_and_clear();
    rows
}

/// `corpus.csv`: recording, payload, controller, fit status, then every metric.
pub fn corpus_csv(rows: &[CorpusRow]) -> String {
    let mut s = String::from("recording,part,derived,payload_kg,controller,fit_status");
    for c in METRIC_COLUMNS {
        s.push(',');
        s.push_str(c);
    }
    s.push('\n');
    for r in rows {
        let mut cells = vec![
            csv_text(&r.recording),
            r.part.to_string(),
            csv_text(r.derived.as_deref().unwrap_or("")),
            format!("{:?}", r.run.payload_kg),
            csv_text(r.run.controller.as_str()),
            csv_text(&r.run.fit.to_string()),
        ];
        cells.extend(metric_cells(r.run.metrics.as_ref()));
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}
