//! A corpus run: every recording of a set (folders or files) as one case per payload, imitation
//! preset, PSM and DMP in the same MuJoCo loop, in parallel; `corpus.csv` (one row per
//! recording, payload and controller, every metric) and `corpus.md` (PSM against the DMP on the
//! same file: the figures of docs/results.md, the worst cases, per-subject figures).
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::case::{run_case, Case, RunSummary};
use super::stats::median;
use crate::closed_loop::metrics::{metric_cells, peak, METRIC_COLUMNS};
use crate::closed_loop::{Metrics, RunOptions};
use crate::demo::uiprmd::{read_any, ReadOptions};
use crate::io::csv_text;
use crate::mujoco::checks::CheckResult;
use crate::phase_space::config::PsmConfig;

/// The bounds a PSM run is held to against the DMP on the same recording (issue 12's "done when").
pub mod bounds {
    /// Peak |tau| at most this times the DMP's.
    pub const PEAK_TORQUE_RATIO: f64 = 1.25;
    /// Jerk RMS at most this times the DMP's.
    pub const JERK_RATIO: f64 = 3.0;
    /// Mean ||tau||^2 at most this times the DMP's.
    pub const MEAN_SQ_TORQUE_RATIO: f64 = 1.05;
    /// Mean time-free path error at most this [rad].
    pub const PATH_ERROR_RAD: f64 = 0.05;
}

/// The recordings named by `paths`: files as given, folders expanded to their UI-PRMD
/// (`.txt`, `.txt.gz`) and CSV files, sorted. An error names a path that is neither.
pub fn recordings(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|e| format!("--corpus {}: cannot list: {e}", p.display()))?;
            let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|f| f.is_file() && is_recording(f)).collect();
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

/// One recording's run: its name (file name), the case's payload and the row.
#[derive(Debug, Clone)]
pub struct CorpusRow {
    /// The recording's file name.
    pub recording: String,
    /// The PSM or DMP run.
    pub run: RunSummary,
}

/// Runs every recording at every payload (imitation preset), PSM and DMP, in parallel, with a
/// progress bar on a terminal. A recording that cannot be read is an error naming it.
pub fn run_corpus(files: &[PathBuf], payloads: &[f64], opts: &RunOptions) -> Result<Vec<CorpusRow>, String> {
    check_payloads(payloads)?;
    let mut cases = Vec::new();
    for f in files {
        let demo = read_any(f, &ReadOptions::default()).map_err(|e| e.to_string())?;
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("?").to_string();
        for &kg in payloads {
            cases.push((name.clone(), Case::new("scaption", demo.clone(), kg, None).map_err(|e| format!("--payload {kg}: {e}"))?));
        }
    }
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("corpus");
    bar.set_style(indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed} (eta {eta})").expect("valid template"));
    let rows: Vec<Vec<CorpusRow>> = cases
        .par_iter()
        .map(|(name, case)| {
            let rows = run_case(case, opts, None).into_iter().map(|run| CorpusRow { recording: name.clone(), run }).collect();
            bar.inc(1);
            rows
        })
        .collect();
    bar.finish_and_clear();
    Ok(rows.into_iter().flatten().collect())
}

/// `corpus.csv`: recording, payload, controller, fit status, then every metric.
pub fn corpus_csv(rows: &[CorpusRow]) -> String {
    let mut s = String::from("recording,payload_kg,controller,fit_status");
    for c in METRIC_COLUMNS {
        s.push(',');
        s.push_str(c);
    }
    s.push('\n');
    for r in rows {
        let mut cells = vec![csv_text(&r.recording), format!("{:?}", r.run.payload_kg), csv_text(&r.run.controller), csv_text(&r.run.fit.to_string())];
        cells.extend(metric_cells(r.run.metrics.as_ref()));
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// A PSM run beside the DMP run of the same recording and payload.
struct Pair<'a> {
    recording: &'a str,
    payload_kg: f64,
    psm: Option<&'a Metrics>,
    psm_fit: String,
    dmp: &'a Metrics,
}

impl Pair<'_> {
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
        if r[0] > bounds::PEAK_TORQUE_RATIO {
            f.push(format!("peak torque {:.2}x the DMP's", r[0]));
        }
        if r[1] > bounds::JERK_RATIO {
            f.push(format!("jerk {:.1}x", r[1]));
        }
        if r[2] > bounds::MEAN_SQ_TORQUE_RATIO {
            f.push(format!("mean ||tau||^2 {:.2}x", r[2]));
        }
        if p.path_error_mean_rad > bounds::PATH_ERROR_RAD {
            f.push(format!("path error {:.3} rad", p.path_error_mean_rad));
        }
        f
    }
}

/// PSM / DMP: peak torque, jerk RMS, mean ||tau||^2.
fn ratios(p: &Metrics, d: &Metrics) -> [f64; 3] {
    [peak(p) / peak(d), p.jerk_rms / d.jerk_rms, p.mean_sq_torque_norm / d.mean_sq_torque_norm]
}

fn pairs(rows: &[CorpusRow]) -> Vec<Pair<'_>> {
    let mut out = Vec::new();
    for dmp in rows.iter().filter(|r| r.run.controller == "dmp") {
        let Some(d) = dmp.run.metrics.as_ref() else { continue };
        let psm = rows.iter().find(|r| r.run.controller == "psm" && r.recording == dmp.recording && r.run.payload_kg == dmp.run.payload_kg);
        if let Some(psm) = psm {
            out.push(Pair { recording: &dmp.recording, payload_kg: dmp.run.payload_kg, psm: psm.run.metrics.as_ref(), psm_fit: psm.run.fit.to_string(), dmp: d });
        }
    }
    out
}

/// Median and largest of `v` ("-" when empty).
fn median_max(v: Vec<f64>, digits: usize) -> String {
    match median(&v) {
        None => "-".into(),
        Some(m) => format!("{m:.digits$} ({:.digits$})", v.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
    }
}

/// The table of figures over `pairs`.
fn figures(pairs: &[&Pair]) -> String {
    let psm: Vec<&Metrics> = pairs.iter().filter_map(|p| p.psm).collect();
    let dmp: Vec<&Metrics> = pairs.iter().map(|p| p.dmp).collect();
    let count = |ms: &[&Metrics], f: &dyn Fn(&Metrics) -> bool| ms.iter().filter(|m| f(m)).count();
    let r: Vec<[f64; 3]> = pairs.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
    let mut s = format!("| figure ({} runs) | PSM | DMP |\n|---|---|---|\n", pairs.len());
    s.push_str(&format!("| runs without a PSM run (fit failed) | {} | - |\n", pairs.len() - psm.len()));
    s.push_str(&format!("| runs with motor clamps (saturations > 0) | {} | {} |\n", count(&psm, &|m| m.saturations > 0), count(&dmp, &|m| m.saturations > 0)));
    s.push_str(&format!("| runs that never reach the goal | {} | {} |\n", count(&psm, &|m| m.time_to_goal_s.is_none()), count(&dmp, &|m| m.time_to_goal_s.is_none())));
    s.push_str(&format!("| peak abs torque / the DMP's on the same file, median (worst) | {} | 1 |\n", median_max(r.iter().map(|x| x[0]).collect(), 2)));
    s.push_str(&format!("| jerk RMS / the DMP's, median (worst) | {} | 1 |\n", median_max(r.iter().map(|x| x[1]).collect(), 1)));
    s.push_str(&format!("| mean squared torque norm / the DMP's, median (worst) | {} | 1 |\n", median_max(r.iter().map(|x| x[2]).collect(), 3)));
    let over = |ms: &[&Metrics]| count(ms, &|m| m.path_error_mean_rad > bounds::PATH_ERROR_RAD);
    s.push_str(&format!("| time-free path error > {} rad (mean) | {} runs | {} runs |\n", bounds::PATH_ERROR_RAD, over(&psm), over(&dmp)));
    s.push_str(&format!("| time-free path error, median (worst) [rad] | {} | {} |\n", median_max(psm.iter().map(|m| m.path_error_mean_rad).collect(), 4), median_max(dmp.iter().map(|m| m.path_error_mean_rad).collect(), 4)));
    s
}

/// The subject of a UI-PRMD file name (`m10_s04_e02_...` -> `s04`), or the whole name.
pub fn subject(recording: &str) -> String {
    recording.split('_').find(|p| p.len() == 3 && p.starts_with('s')).unwrap_or(recording).to_string()
}

/// The table of figures over every run (what `corpus.md` opens with, and `validate` writes into
/// docs/results.md).
pub fn corpus_figures(rows: &[CorpusRow]) -> String {
    let all = pairs(rows);
    let refs: Vec<&Pair> = all.iter().collect();
    figures(&refs)
}

/// `corpus.md`: the figures over every run, the runs that break a bound with what they break,
/// and the figures per subject.
pub fn corpus_md(rows: &[CorpusRow], payloads: &[f64]) -> String {
    let all = pairs(rows);
    let refs: Vec<&Pair> = all.iter().collect();
    let recordings: std::collections::BTreeSet<&str> = all.iter().map(|p| p.recording).collect();
    let kg = payloads.iter().map(|k| format!("{k}")).collect::<Vec<_>>().join(", ");
    let mut s = format!("# Corpus run (`cargo run --release --bin validate`)\n\nEvery recording ({} files) at {kg} kg, imitation preset (`scaption`), PSM and DMP in the same MuJoCo loop (docs/results.md). Bounds on a PSM run against the DMP on the same file: no motor clamp, goal reached, peak |tau| <= {}x, jerk RMS <= {}x, mean ||tau||^2 <= {}x, time-free path error <= {} rad; `validate` checks each. All figures per run: `corpus.csv`.\n\n", recordings.len(), bounds::PEAK_TORQUE_RATIO, bounds::JERK_RATIO, bounds::MEAN_SQ_TORQUE_RATIO, bounds::PATH_ERROR_RAD);
    s.push_str(&figures(&refs));
    let mut failing: Vec<(&Pair, Vec<String>)> = all.iter().map(|p| (p, p.failures())).filter(|(_, f)| !f.is_empty()).collect();
    failing.sort_by(|a, b| b.0.psm.map_or(usize::MAX, |m| m.saturations).cmp(&a.0.psm.map_or(usize::MAX, |m| m.saturations)).then(a.0.recording.cmp(b.0.recording)));
    s.push_str(&format!("\n## PSM runs outside the bounds: {} of {}\n\n", failing.len(), all.len()));
    if !failing.is_empty() {
        s.push_str("| recording | payload | what |\n|---|---|---|\n");
        for (p, f) in &failing {
            s.push_str(&format!("| {} | {} kg | {} |\n", p.recording, p.payload_kg, f.join("; ")));
        }
    }
    s.push_str("\n## Per subject\n\n");
    let mut by_subject: BTreeMap<String, Vec<&Pair>> = BTreeMap::new();
    for p in &all {
        by_subject.entry(subject(p.recording)).or_default().push(p);
    }
    s.push_str("| subject | runs | PSM outside the bounds | PSM clamps | peak ratio, median (worst) | mean ||tau||^2 ratio, median (worst) | PSM path error, median (worst) [rad] |\n|---|---|---|---|---|---|---|\n");
    for (subj, ps) in &by_subject {
        let r: Vec<[f64; 3]> = ps.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
        let outside = ps.iter().filter(|p| !p.failures().is_empty()).count();
        let clamps = ps.iter().filter(|p| p.psm.is_some_and(|m| m.saturations > 0)).count();
        let path: Vec<f64> = ps.iter().filter_map(|p| p.psm.map(|m| m.path_error_mean_rad)).collect();
        s.push_str(&format!("| {subj} | {} | {outside} | {clamps} | {} | {} | {} |\n", ps.len(), median_max(r.iter().map(|x| x[0]).collect(), 2), median_max(r.iter().map(|x| x[2]).collect(), 3), median_max(path, 4)));
    }
    s
}

/// The checks of a corpus run, one per bound, over every (recording, payload): each names the
/// worst run.
pub fn corpus_checks(rows: &[CorpusRow]) -> Vec<CheckResult> {
    let all = pairs(rows);
    let n = all.len();
    let name = |p: &Pair| format!("{} at {} kg", p.recording, p.payload_kg);
    let worst = |f: &dyn Fn(&Pair) -> f64| -> (f64, String) {
        all.iter().map(|p| (f(p), name(p))).fold((f64::NEG_INFINITY, "-".to_string()), |a, b| if b.0 > a.0 { b } else { a })
    };
    let unfitted = all.iter().filter(|p| p.psm.is_none()).map(&name).collect::<Vec<_>>();
    let mut out = vec![CheckResult::new("corpus: every PSM fit usable", unfitted.len() as f64, 0.0, n, "runs without a PSM run", unfitted.join(", "))];
    let fitted: Vec<&Pair> = all.iter().filter(|p| p.psm.is_some()).collect();
    fn m<'a>(p: &Pair<'a>) -> &'a Metrics {
        p.psm.expect("fitted")
    }
    let clamps = fitted.iter().map(|p| m(p).saturations).sum::<usize>();
    let clamped: Vec<String> = fitted.iter().filter(|p| m(p).saturations > 0).map(|p| name(p)).collect();
    out.push(CheckResult::new("corpus: PSM motor clamps", clamps as f64, 0.0, n, "clamped steps", clamped.join(", ")));
    let missed: Vec<String> = fitted.iter().filter(|p| m(p).time_to_goal_s.is_none()).map(|p| name(p)).collect();
    out.push(CheckResult::new("corpus: PSM runs that never reach the goal", missed.len() as f64, 0.0, n, "runs", missed.join(", ")));
    let ratio = |i: usize| move |p: &Pair| p.psm.map_or(f64::INFINITY, |pm| ratios(pm, p.dmp)[i]);
    let (w, at) = worst(&ratio(0));
    out.push(CheckResult::new("corpus: PSM peak |tau| / the DMP's", w, bounds::PEAK_TORQUE_RATIO, n, "ratio", at));
    let (w, at) = worst(&ratio(1));
    out.push(CheckResult::new("corpus: PSM jerk RMS / the DMP's", w, bounds::JERK_RATIO, n, "ratio", at));
    let (w, at) = worst(&ratio(2));
    out.push(CheckResult::new("corpus: PSM mean ||tau||^2 / the DMP's", w, bounds::MEAN_SQ_TORQUE_RATIO, n, "ratio", at));
    let (w, at) = worst(&|p: &Pair| p.psm.map_or(f64::INFINITY, |pm| pm.path_error_mean_rad));
    out.push(CheckResult::new("corpus: PSM time-free path error (mean)", w, bounds::PATH_ERROR_RAD, n, "rad", at));
    out
}
