//! A corpus run: every recording of a set (folders or files) as one case per payload, imitation
//! preset, PSM and DMP in the same MuJoCo loop, in parallel; `corpus.csv` (one row per
//! recording, payload and controller, every metric) and `corpus.md` (PSM against the DMP on the
//! same file: the figures of docs/results.md, the worst cases, per-subject figures).
use super::run_key::Controller;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::case::{run_case, Case, RunSummary};
use super::stats::median;
use crate::closed_loop::metrics::{metric_cells, peak, METRIC_COLUMNS, START_WINDOW_S, STEP_SPAN_S};
use crate::closed_loop::{Metrics, RunOptions};
use crate::correspondence::Mapping;
use crate::demo::corpus::{part_of, Part, UiPrmdName};
use crate::demo::derive::{derived_recording, Derivation};
use crate::demo::uiprmd::ReadOptions;
use crate::io::csv_text;
use crate::mujoco::checks::CheckResult;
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
    /// Time to goal between these multiples of the demonstration's duration.
    pub const TIME_TO_GOAL: (f64, f64) = (0.85, 1.25);
    /// By-time tracking RMS over the demonstration's window at most this [rad].
    pub const TRACKING_RMS_RAD: f64 = 0.15;
}

/// The recordings named by `paths`: files as given, folders expanded to their UI-PRMD
/// (`.txt`, `.txt.gz`) and CSV files, sorted. An error names a path that is neither.
pub fn recordings(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|e| format!("--corpus {}: cannot list: {e}", p.display()))?;
            let mut files: Vec<PathBuf> =
                entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|f| f.is_file() && is_recording(f)).collect();
            files.sort();
            if files.is_empty() {
                return Err(format!("--corpus {}: no recordings (.txt, .txt.gz, .csv) in this folder", p.display()));
            }
            out.extend(files);
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(format!("--corpus {}: no such file or folder", p.display()));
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
pub fn check_payloads(payloads: &[f64]) -> Result<(), String> {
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
#[derive(Debug, Clone)]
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

/// Runs every recording at every payload, PSM and DMP, and each derived kind on its recordings,
/// in parallel, with a progress bar on a terminal. A recording that cannot be read (or derived) is
/// an error naming it.
pub fn run_corpus(files: &[PathBuf], spec: &CorpusSpec, opts: &RunOptions) -> Result<Vec<CorpusRow>, String> {
    check_payloads(&spec.payloads)?;
    let mut jobs: Vec<(PathBuf, Option<Derivation>)> =
        if spec.recorded { files.iter().map(|f| (f.clone(), None)).collect() } else { Vec::new() };
    for (kind, fs) in derived_files(files, &spec.derive, spec.derive_sample) {
        jobs.extend(fs.into_iter().map(|f| (f, Some(kind))));
    }
    let mut cases = Vec::new();
    for (f, kind) in &jobs {
        let demo = derived_recording(f, &ReadOptions::default(), *kind).map_err(|e| e.to_string())?;
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("?").to_string();
        for &kg in &spec.payloads {
            let config = spec.config.clone().with_payload(kg);
            config.validate().map_err(|e| format!("--payload {kg}: {e}"))?;
            let case = Case { mapping: spec.mapping, ..Case::with_config("scaption", demo.clone(), config) };
            cases.push((name.clone(), kind.map(|k| k.name()), case));
        }
    }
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
    Ok(rows.into_iter().flatten().collect())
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

/// A PSM run beside the DMP run of the same recording (as recorded or derived) and payload.
struct Pair<'a> {
    recording: &'a str,
    group: Group,
    payload_kg: f64,
    psm: Option<&'a Metrics>,
    psm_fit: String,
    dmp: &'a Metrics,
}

/// The PSM's figures against the DMP's on the same run, each bounded ([`bounds`]).
#[derive(Debug, Clone, Copy)]
struct Ratios {
    peak: f64,
    jerk: f64,
    mean_sq: f64,
    start_peak: f64,
    start_step: f64,
    end_peak: f64,
    end_step: f64,
}

fn ratios(p: &Metrics, d: &Metrics) -> Ratios {
    Ratios {
        peak: peak(p) / peak(d),
        jerk: p.jerk_rms / d.jerk_rms,
        mean_sq: p.mean_sq_torque_norm / d.mean_sq_torque_norm,
        start_peak: p.start_peak_nm / peak(d),
        start_step: p.start_step_nm / d.torque_change_nm,
        end_peak: p.end_peak_nm / peak(d),
        end_step: p.end_step_nm / d.torque_change_nm,
    }
}

/// Time to goal over the demonstration's own (when it came within the goal tolerance of its last
/// frame and stayed; infinite when the run never reaches the goal).
fn timing(m: &Metrics) -> f64 {
    m.time_to_goal_s.map_or(f64::INFINITY, |t| t / m.demo_time_to_goal_s)
}

/// Time to goal over the demonstration's duration.
fn timing_of_duration(m: &Metrics) -> f64 {
    m.time_to_goal_s.map_or(f64::INFINITY, |t| t / m.demo_duration_s)
}

impl Pair<'_> {
    fn name(&self) -> String {
        let derived = match &self.group {
            Group::Derived(k) => format!(" ~{k}"),
            Group::Recorded(_) => String::new(),
        };
        format!("{}{derived} at {} kg", self.recording, self.payload_kg)
    }

    /// What this PSM run breaks, in words (empty: nothing).
    fn failures(&self) -> Vec<String> {
        let Some(p) = self.psm else { return vec![format!("no run ({})", self.psm_fit)] };
        let mut f = Vec::new();
        if p.saturations > 0 {
            f.push(format!("{} motor clamps", p.saturations));
        }
        if p.time_to_goal_s.is_none() {
            f.push("goal never reached".into());
        }
        let r = ratios(p, self.dmp);
        let over = [
            (r.peak, bounds::PEAK_TORQUE_RATIO, "peak torque"),
            (r.jerk, bounds::JERK_RATIO, "jerk"),
            (r.mean_sq, bounds::MEAN_SQ_TORQUE_RATIO, "mean ||tau||^2"),
            (r.start_peak, bounds::START_END_RATIO, "start peak"),
            (r.start_step, bounds::START_END_RATIO, "start step"),
            (r.end_peak, bounds::START_END_RATIO, "end peak"),
            (r.end_step, bounds::START_END_RATIO, "end step"),
        ];
        for (v, b, what) in over {
            if v > b {
                f.push(format!("{what} {v:.2}x the DMP's"));
            }
        }
        if p.path_error_mean_rad > bounds::PATH_ERROR_RAD {
            f.push(format!("path error {:.3} rad", p.path_error_mean_rad));
        }
        let tg = timing(p);
        if p.time_to_goal_s.is_some() && !(bounds::TIME_TO_GOAL.0..=bounds::TIME_TO_GOAL.1).contains(&tg) {
            f.push(format!("time to goal {tg:.2}x the demonstration's"));
        }
        if p.tracking_rms_rad > bounds::TRACKING_RMS_RAD {
            f.push(format!("by-time tracking {:.3} rad", p.tracking_rms_rad));
        }
        f
    }
}

/// Each run's PSM row with the DMP row of the same recording, derived kind and payload, in the
/// order of the DMP rows: `(psm, dmp)`.
pub fn psm_dmp_rows(rows: &[CorpusRow]) -> Vec<(&CorpusRow, &CorpusRow)> {
    rows.iter()
        .filter(|r| r.run.controller == Controller::Dmp)
        .filter_map(|dmp| {
            rows.iter()
                .find(|r| {
                    r.run.controller == Controller::Psm
                        && r.recording == dmp.recording
                        && r.derived == dmp.derived
                        && r.run.payload_kg == dmp.run.payload_kg
                })
                .map(|psm| (psm, dmp))
        })
        .collect()
}

fn pairs(rows: &[CorpusRow]) -> Vec<Pair<'_>> {
    psm_dmp_rows(rows)
        .into_iter()
        .filter_map(|(psm, dmp)| {
            let d = dmp.run.metrics.as_ref()?;
            Some(Pair {
                recording: &dmp.recording,
                group: dmp.group(),
                payload_kg: dmp.run.payload_kg,
                psm: psm.run.metrics.as_ref(),
                psm_fit: psm.run.fit.to_string(),
                dmp: d,
            })
        })
        .collect()
}

/// Median and largest of `v` ("-" when empty).
fn median_max(v: Vec<f64>, digits: usize) -> String {
    match median(&v) {
        None => "-".into(),
        Some(m) => format!("{m:.digits$} ({:.digits$})", v.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
    }
}

/// Smallest, median and largest of `v` ("-" when empty).
fn range(v: Vec<f64>, digits: usize) -> String {
    match median(&v) {
        None => "-".into(),
        Some(m) => format!(
            "{:.digits$} / {m:.digits$} / {:.digits$}",
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        ),
    }
}

/// The table of figures over `pairs`.
fn figures(pairs: &[&Pair]) -> String {
    let psm: Vec<&Metrics> = pairs.iter().filter_map(|p| p.psm).collect();
    let dmp: Vec<&Metrics> = pairs.iter().map(|p| p.dmp).collect();
    let count = |ms: &[&Metrics], f: &dyn Fn(&Metrics) -> bool| ms.iter().filter(|m| f(m)).count();
    let r: Vec<Ratios> = pairs.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
    let col = |f: fn(&Ratios) -> f64| r.iter().map(f).collect::<Vec<_>>();
    let mut s = format!("| figure ({} runs) | PSM | DMP |\n|---|---|---|\n", pairs.len());
    s.push_str(&format!("| runs without a PSM run (fit failed) | {} | - |\n", pairs.len() - psm.len()));
    s.push_str(&format!(
        "| runs outside a bound | {} | - |\n",
        pairs.iter().filter(|p| !p.failures().is_empty()).count()
    ));
    s.push_str(&format!(
        "| runs with motor clamps (saturations > 0) | {} | {} |\n",
        count(&psm, &|m| m.saturations > 0),
        count(&dmp, &|m| m.saturations > 0)
    ));
    s.push_str(&format!(
        "| runs that never reach the goal | {} | {} |\n",
        count(&psm, &|m| m.time_to_goal_s.is_none()),
        count(&dmp, &|m| m.time_to_goal_s.is_none())
    ));
    s.push_str(&format!(
        "| peak abs torque / the DMP's on the same file, median (worst) | {} | 1 |\n",
        median_max(col(|x| x.peak), 2)
    ));
    s.push_str(&format!("| jerk RMS / the DMP's, median (worst) | {} | 1 |\n", median_max(col(|x| x.jerk), 1)));
    s.push_str(&format!(
        "| mean squared torque norm / the DMP's, median (worst) | {} | 1 |\n",
        median_max(col(|x| x.mean_sq), 3)
    ));
    s.push_str(&format!(
        "| start: peak abs torque over the first {} s / the DMP's peak anywhere, median (worst) | {} | - |\n",
        START_WINDOW_S,
        median_max(col(|x| x.start_peak), 2)
    ));
    s.push_str(&format!(
        "| start: largest torque change over {} s / the DMP's largest anywhere, median (worst) | {} | - |\n",
        STEP_SPAN_S,
        median_max(col(|x| x.start_step), 2)
    ));
    s.push_str(&format!(
        "| start: largest torque change over {} s [N m], median (worst) | {} | {} |\n",
        STEP_SPAN_S,
        median_max(psm.iter().map(|m| m.start_step_nm).collect(), 2),
        median_max(dmp.iter().map(|m| m.start_step_nm).collect(), 2)
    ));
    s.push_str(&format!(
        "| end: peak abs torque about the arrival / the DMP's peak anywhere, median (worst) | {} | - |\n",
        median_max(col(|x| x.end_peak), 2)
    ));
    s.push_str(&format!("| end: largest torque change over {} s about the arrival / the DMP's largest anywhere, median (worst) | {} | - |\n", STEP_SPAN_S, median_max(col(|x| x.end_step), 2)));
    s.push_str(&format!(
        "| largest torque change over {} s anywhere [N m], median (worst) | {} | {} |\n",
        STEP_SPAN_S,
        median_max(psm.iter().map(|m| m.torque_change_nm).collect(), 2),
        median_max(dmp.iter().map(|m| m.torque_change_nm).collect(), 2)
    ));
    s.push_str(&format!(
        "| time to goal / the demonstration's own time to goal, least / median / most | {} | {} |\n",
        range(psm.iter().map(|m| timing(m)).collect(), 2),
        range(dmp.iter().map(|m| timing(m)).collect(), 2)
    ));
    s.push_str(&format!(
        "| time to goal / the demonstration's duration, least / median / most | {} | {} |\n",
        range(psm.iter().map(|m| timing_of_duration(m)).collect(), 2),
        range(dmp.iter().map(|m| timing_of_duration(m)).collect(), 2)
    ));
    s.push_str(&format!(
        "| by-time tracking RMS over the demonstration's window, median (worst) [rad] | {} | {} |\n",
        median_max(psm.iter().map(|m| m.tracking_rms_rad).collect(), 4),
        median_max(dmp.iter().map(|m| m.tracking_rms_rad).collect(), 4)
    ));
    let over = |ms: &[&Metrics]| count(ms, &|m| m.path_error_mean_rad > bounds::PATH_ERROR_RAD);
    s.push_str(&format!(
        "| time-free path error > {} rad (mean) | {} runs | {} runs |\n",
        bounds::PATH_ERROR_RAD,
        over(&psm),
        over(&dmp)
    ));
    s.push_str(&format!(
        "| time-free path error, median (worst) [rad] | {} | {} |\n",
        median_max(psm.iter().map(|m| m.path_error_mean_rad).collect(), 4),
        median_max(dmp.iter().map(|m| m.path_error_mean_rad).collect(), 4)
    ));
    s
}

/// The subject of a UI-PRMD file name (`m10_s04_e02_...` -> `s04`), or the whole name.
pub fn subject(recording: &str) -> String {
    UiPrmdName::parse(recording).map_or_else(|| recording.to_string(), |n| n.subject)
}

/// The runs of `all` by group, in report order (tuning, evaluation, then each derived kind).
fn groups<'a, 'b>(all: &'b [Pair<'a>]) -> BTreeMap<Group, Vec<&'b Pair<'a>>> {
    let mut by: BTreeMap<Group, Vec<&Pair>> = BTreeMap::new();
    for p in all {
        by.entry(p.group.clone()).or_default().push(p);
    }
    by
}

/// The table of figures for each part of the split, over its runs as recorded.
fn part_figures(all: &[Pair]) -> String {
    let mut s = String::new();
    for (group, ps) in groups(all) {
        if let Group::Recorded(_) = group {
            s.push_str(&format!(
                "**{group}** ({} recordings):\n\n{}\n",
                ps.iter().map(|p| p.recording).collect::<std::collections::BTreeSet<_>>().len(),
                figures(&ps)
            ));
        }
    }
    s
}

/// The tables of figures for the tuning and the evaluation part, then the row per group (what
/// `validate` writes into docs/results.md).
pub fn corpus_figures(rows: &[CorpusRow]) -> String {
    let all = pairs(rows);
    format!("{}{}", part_figures(&all), group_table(&all))
}

/// One row per group (tuning, evaluation, each derived kind): runs, runs outside a bound and the
/// worst of each bounded figure.
fn group_table(all: &[Pair]) -> String {
    let mut s = String::from("| group | runs | outside a bound | clamps | goal missed | peak ratio, median (worst) | mean ||tau||^2 ratio, median (worst) | start step ratio, median (worst) | end step ratio, median (worst) | time to goal / the demonstration's, least / median / most | by-time tracking, median (worst) [rad] | path error, median (worst) [rad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (group, ps) in groups(all) {
        let psm: Vec<&Metrics> = ps.iter().filter_map(|p| p.psm).collect();
        let r: Vec<Ratios> = ps.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
        let col = |f: fn(&Ratios) -> f64| r.iter().map(f).collect::<Vec<_>>();
        s.push_str(&format!(
            "| {group} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            ps.len(),
            ps.iter().filter(|p| !p.failures().is_empty()).count(),
            psm.iter().filter(|m| m.saturations > 0).count(),
            psm.iter().filter(|m| m.time_to_goal_s.is_none()).count() + (ps.len() - psm.len()),
            median_max(col(|x| x.peak), 2),
            median_max(col(|x| x.mean_sq), 3),
            median_max(col(|x| x.start_step), 2),
            median_max(col(|x| x.end_step), 2),
            range(psm.iter().map(|m| timing(m)).collect(), 2),
            median_max(psm.iter().map(|m| m.tracking_rms_rad).collect(), 3),
            median_max(psm.iter().map(|m| m.path_error_mean_rad).collect(), 4),
        ));
    }
    s
}

/// `corpus.md`: the figures per part of the split and per derived kind, the runs that break a
/// bound with what they break, and the figures per subject (as recorded).
pub fn corpus_md(rows: &[CorpusRow], payloads: &[f64]) -> String {
    let all = pairs(rows);
    let recordings: std::collections::BTreeSet<&str> = all.iter().map(|p| p.recording).collect();
    let kg = payloads.iter().map(|k| format!("{k}")).collect::<Vec<_>>().join(", ");
    let mut s = format!(
        "# Corpus run (`cargo run --release --bin validate`)\n\nEvery recording ({} files) at {kg} kg, imitation preset (`scaption`), PSM and DMP in the same MuJoCo loop, both from rest at the demonstration's first pose (docs/results.md); the split into tuning and evaluation recordings and the derived kinds: data/ui-prmd/README.md. Bounds on a PSM run against the DMP on the same run: no motor clamp, goal reached, peak |tau| <= {}x, jerk RMS <= {}x, mean ||tau||^2 <= {}x, the start's and the end's peak <= {}x the DMP's peak anywhere in its run and their largest torque change over 20 ms <= {}x the DMP's sharpest change anywhere in its run, time-free path error <= {} rad, time to goal within {}-{} of the demonstration's own (when it came within 0.01 rad of its last frame and stayed), by-time tracking RMS <= {} rad; `validate` checks each. All figures per run: `corpus.csv`.\n\n## By group\n\n",
        recordings.len(),
        bounds::PEAK_TORQUE_RATIO,
        bounds::JERK_RATIO,
        bounds::MEAN_SQ_TORQUE_RATIO,
        bounds::START_END_RATIO,
        bounds::START_END_RATIO,
        bounds::PATH_ERROR_RAD,
        bounds::TIME_TO_GOAL.0,
        bounds::TIME_TO_GOAL.1,
        bounds::TRACKING_RMS_RAD,
    );
    s.push_str(&group_table(&all));
    s.push('\n');
    s.push_str(&part_figures(&all));
    let mut failing: Vec<(&Pair, Vec<String>)> =
        all.iter().map(|p| (p, p.failures())).filter(|(_, f)| !f.is_empty()).collect();
    failing.sort_by(|a, b| {
        b.0.psm
            .map_or(usize::MAX, |m| m.saturations)
            .cmp(&a.0.psm.map_or(usize::MAX, |m| m.saturations))
            .then(a.0.name().cmp(&b.0.name()))
    });
    s.push_str(&format!("\n## PSM runs outside the bounds: {} of {}\n\n", failing.len(), all.len()));
    if !failing.is_empty() {
        s.push_str("| run | group | what |\n|---|---|---|\n");
        for (p, f) in &failing {
            s.push_str(&format!("| {} | {} | {} |\n", p.name(), p.group, f.join("; ")));
        }
    }
    s.push_str("\n## Per subject (as recorded)\n\n");
    let mut by_subject: BTreeMap<String, Vec<&Pair>> = BTreeMap::new();
    for p in all.iter().filter(|p| matches!(p.group, Group::Recorded(_))) {
        by_subject.entry(subject(p.recording)).or_default().push(p);
    }
    s.push_str("| subject | runs | PSM outside the bounds | PSM clamps | peak ratio, median (worst) | mean ||tau||^2 ratio, median (worst) | PSM path error, median (worst) [rad] | PSM by-time tracking, median (worst) [rad] |\n|---|---|---|---|---|---|---|---|\n");
    for (subj, ps) in &by_subject {
        let r: Vec<Ratios> = ps.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
        let outside = ps.iter().filter(|p| !p.failures().is_empty()).count();
        let clamps = ps.iter().filter(|p| p.psm.is_some_and(|m| m.saturations > 0)).count();
        let path: Vec<f64> = ps.iter().filter_map(|p| p.psm.map(|m| m.path_error_mean_rad)).collect();
        let track: Vec<f64> = ps.iter().filter_map(|p| p.psm.map(|m| m.tracking_rms_rad)).collect();
        s.push_str(&format!(
            "| {subj} | {} | {outside} | {clamps} | {} | {} | {} | {} |\n",
            ps.len(),
            median_max(r.iter().map(|x| x.peak).collect(), 2),
            median_max(r.iter().map(|x| x.mean_sq).collect(), 3),
            median_max(path, 4),
            median_max(track, 3)
        ));
    }
    s
}

/// The checks of a corpus run, each naming the worst run. Gates (they fail `validate`): the
/// bounds of [`bounds`] that the method meets on the recordings as recorded (fit usable, no
/// motor clamp, goal reached, peak |tau|, jerk RMS, mean ||tau||^2, time-free path error), over
/// the runs as recorded. Open ([`CheckResult::open`]; reported with their verdict): the same bounds
/// over the derived recordings, and the start's and end's peaks and torque steps, the time to goal
/// and the by-time tracking over every run, which the method does not meet on every run yet.
pub fn corpus_checks(rows: &[CorpusRow]) -> Vec<CheckResult> {
    let all = pairs(rows);
    let (recorded, derived): (Vec<&Pair>, Vec<&Pair>) = all.iter().partition(|p| matches!(p.group, Group::Recorded(_)));
    let every: Vec<&Pair> = all.iter().collect();
    let mut out = gate_checks(&recorded, "corpus");
    if !derived.is_empty() {
        out.extend(gate_checks(&derived, "derived").into_iter().map(CheckResult::opened));
    }
    out.extend(open_checks(&every).into_iter().map(CheckResult::opened));
    out
}

/// The worst of `f` over `ps` and the run it is met on.
fn worst_of(ps: &[&Pair], f: &dyn Fn(&Pair) -> f64) -> (f64, String) {
    ps.iter().map(|p| (f(p), p.name())).fold((f64::NEG_INFINITY, "-".to_string()), |a, b| if b.0 > a.0 { b } else { a })
}

/// One of the [`Ratios`].
type RatioOf = fn(&Ratios) -> f64;

/// The ratio `f` of a run's PSM against its DMP (infinite without a PSM run).
fn ratio_of(f: RatioOf) -> impl Fn(&Pair) -> f64 {
    move |p: &Pair| p.psm.map_or(f64::INFINITY, |pm| f(&ratios(pm, p.dmp)))
}

/// The bounds that held before the start and timing figures were measured, over `ps`.
fn gate_checks(ps: &[&Pair], what: &str) -> Vec<CheckResult> {
    let n = ps.len();
    let unfitted = ps.iter().filter(|p| p.psm.is_none()).map(|p| p.name()).collect::<Vec<_>>();
    let mut out = vec![CheckResult::new(
        &format!("{what}: every PSM fit usable"),
        unfitted.len() as f64,
        0.0,
        n,
        "runs without a PSM run",
        unfitted.join(", "),
    )];
    let fitted: Vec<(&Pair, &Metrics)> = ps.iter().filter_map(|p| p.psm.map(|m| (*p, m))).collect();
    let clamps = fitted.iter().map(|(_, m)| m.saturations).sum::<usize>();
    let clamped: Vec<String> = fitted.iter().filter(|(_, m)| m.saturations > 0).map(|(p, _)| p.name()).collect();
    out.push(CheckResult::new(
        &format!("{what}: PSM motor clamps"),
        clamps as f64,
        0.0,
        n,
        "clamped steps",
        clamped.join(", "),
    ));
    let missed: Vec<String> =
        fitted.iter().filter(|(_, m)| m.time_to_goal_s.is_none()).map(|(p, _)| p.name()).collect();
    out.push(CheckResult::new(
        &format!("{what}: PSM runs that never reach the goal"),
        missed.len() as f64,
        0.0,
        n,
        "runs",
        missed.join(", "),
    ));
    let ratio_checks: [(&str, RatioOf, f64); 3] = [
        ("PSM peak |tau| / the DMP's", |r| r.peak, bounds::PEAK_TORQUE_RATIO),
        ("PSM jerk RMS / the DMP's", |r| r.jerk, bounds::JERK_RATIO),
        ("PSM mean ||tau||^2 / the DMP's", |r| r.mean_sq, bounds::MEAN_SQ_TORQUE_RATIO),
    ];
    for (name, f, bound) in ratio_checks {
        let (w, at) = worst_of(ps, &ratio_of(f));
        out.push(CheckResult::new(&format!("{what}: {name}"), w, bound, n, "ratio", at));
    }
    let (w, at) = worst_of(ps, &|p: &Pair| p.psm.map_or(f64::INFINITY, |pm| pm.path_error_mean_rad));
    out.push(CheckResult::new(
        &format!("{what}: PSM time-free path error (mean)"),
        w,
        bounds::PATH_ERROR_RAD,
        n,
        "rad",
        at,
    ));
    out
}

/// The start's and end's bounds, the time to goal and the by-time tracking, over `ps`.
fn open_checks(ps: &[&Pair]) -> Vec<CheckResult> {
    let n = ps.len();
    let mut out = Vec::new();
    let ratio_checks: [(&str, RatioOf); 4] = [
        ("PSM start peak |tau| / the DMP's peak", |r| r.start_peak),
        ("PSM start torque change (20 ms) / the DMP's largest", |r| r.start_step),
        ("PSM end peak |tau| / the DMP's peak", |r| r.end_peak),
        ("PSM end torque change (20 ms) / the DMP's largest", |r| r.end_step),
    ];
    for (name, f) in ratio_checks {
        let (w, at) = worst_of(ps, &ratio_of(f));
        out.push(CheckResult::new(&format!("every run: {name}"), w, bounds::START_END_RATIO, n, "ratio", at));
    }
    let (w, at) = worst_of(ps, &|p: &Pair| p.psm.map_or(f64::INFINITY, |pm| pm.tracking_rms_rad));
    out.push(CheckResult::new(
        "every run: PSM by-time tracking RMS over the demonstration",
        w,
        bounds::TRACKING_RMS_RAD,
        n,
        "rad",
        at,
    ));
    // Time to goal against the demonstration's own: the distance outside the band (0 inside).
    let (w, at) = worst_of(ps, &|p: &Pair| {
        p.psm.map_or(f64::INFINITY, |pm| {
            let r = timing(pm);
            (bounds::TIME_TO_GOAL.0 - r).max(r - bounds::TIME_TO_GOAL.1).max(0.0)
        })
    });
    out.push(CheckResult::new(
        &format!(
            "every run: PSM time to goal outside {}-{} of the demonstration's",
            bounds::TIME_TO_GOAL.0,
            bounds::TIME_TO_GOAL.1
        ),
        w,
        0.0,
        n,
        "ratio",
        at,
    ));
    out
}
