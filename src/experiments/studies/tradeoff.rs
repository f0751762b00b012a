//! The trade-off between imitation and torque (the paper's experiment 2, measured): the PSM
//! fitted under a family of configurations from pure imitation to torque-dominant, each run
//! against the DMP; the pour preset is chosen from the curve ([`choose`]).
//!
//! The family is [`PsmConfig::trade_off`]: C2 and C3 of both subproblems at `weight` times
//! `config::TORQUE_WEIGHTS` against C1 and C4 at 1; `weight` 0 is pure imitation, a large one
//! torque-dominant.
use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Metrics, Rig, RunOptions};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm_reported, run_case, run_case_fitted, run_of, Case, RunSummary, Target};
use crate::experiments::run::run_key::Controller;
use crate::experiments::run::task::Task;
use crate::phase_space::config::PsmConfig;
use crate::robot::Payload;

/// The weights swept, from pure imitation (0) to torque-dominant.
pub const WEIGHTS: [f64; 11] = [0.0, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 0.1, 1.0, 10.0];

/// One row of a trade-off table: a weight, over one or more recordings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The weight of the optimising terms (module docs).
    pub weight: f64,
    /// PSM mean ||tau||^2 [N^2 m^2] (the mean over the recordings).
    pub psm_msq: f64,
    /// DMP mean ||tau||^2 [N^2 m^2] (the same recordings).
    pub dmp_msq: f64,
    /// PSM time-free end-effector path error, mean [m].
    pub ee_path_error_mean_m: f64,
    /// PSM commanded jerk RMS [rad/s^3].
    pub jerk_rms: f64,
    /// The fit's own squared torque (C2: the model's ||tau||^2 at the fit's samples along the
    /// learned motion, eq. 11 or full model as configured), per sample, the mean over the
    /// recordings [N^2 m^2]: what the optimisation sees, beside what MuJoCo measures (`psm_msq`).
    pub fit_msq: f64,
    /// The share of the recordings whose PSM run did the task: the pour measure
    /// (`experiments::task`) on the pour; reaching the goal on scaption, which has no task beyond
    /// its path. Fits that fail count as failures.
    pub task_success: f64,
    /// Recordings whose fit failed (no run).
    pub failed: usize,
}

impl Row {
    /// The PSM's saving in mean squared torque against the DMP, 1 - psm / dmp.
    pub fn saving(&self) -> f64 {
        1.0 - self.psm_msq / self.dmp_msq
    }
}

/// The weight-0 row (pure imitation) of a trade-off CSV written by [`csv`] (`text`, read from
/// `path`): its PSM's and DMP's mean ||tau||^2 [N^2 m^2]. An error names the file and says to run
/// `tradeoff`.
pub fn weight_zero(text: &str, path: &Path) -> Result<(f64, f64), ExperimentError> {
    let bad =
        |m: &str| ExperimentError::results(path, format!("{m}; run `cargo run --release --bin tradeoff` to write it"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).ok_or_else(|| bad(&format!("no `{name}` column")));
    let (w, p, d) = (col("weight")?, col("psm_msq")?, col("dmp_msq")?);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |k: usize| cells.get(k).and_then(|c| c.parse::<f64>().ok());
        if num(w) == Some(0.0) {
            return num(p).zip(num(d)).ok_or_else(|| bad("the weight-0 row's torques are not numbers"));
        }
    }
    Err(bad("no weight-0 row"))
}

/// The runs of one weight on `demos` at `payload_kg`, `task` judged where given.
fn at_weight(weight: f64, demos: &[Demonstration], payload_kg: f64, task: Option<Task>, motion: &str) -> Row {
    let runs: Vec<(Vec<RunSummary>, Option<f64>)> = demos
        .par_iter()
        .map(|d| {
            let case = Case {
                preset: Some(format!("tradeoff-{weight}")),
                ..Case::with_config(motion, d.clone(), PsmConfig::trade_off(weight).with_payload(payload_kg))
            };
            let case = match task {
                Some(t) => case.with_task(t),
                None => case,
            };
            let Ok(rig) = Rig::yumi(case.demo.arm, Payload::new(payload_kg)) else {
                return (run_case(&case, &RunOptions::default()), None);
            };
            let (fitted, report) = fit_psm_reported(&case.config, &rig.model, &Target::of(&case, &rig.model));
            (
                run_case_fitted(&case, &RunOptions::default(), Some(&fitted)).rows,
                report.as_ref().map(fit_torque_per_sample),
            )
        })
        .collect();
    let fit_msqs: Vec<f64> = runs.iter().filter_map(|(_, m)| *m).collect();
    let runs: Vec<Vec<RunSummary>> = runs.into_iter().map(|(r, _)| r).collect();
    let metric = |rows: &[RunSummary], c: Controller| run_of(rows, c).and_then(|r| r.metrics.clone());
    let pairs: Vec<(Option<Metrics>, Metrics, bool)> = runs
        .iter()
        .map(|rows| {
            let psm = run_of(rows, Controller::Psm);
            let done = match (task, psm) {
                (Some(_), Some(r)) => r.task.as_ref().is_some_and(|t| t.success),
                (None, Some(r)) => r.metrics.as_ref().is_some_and(|m| m.time_to_goal_s.is_some()),
                _ => false,
            };
            (metric(rows, Controller::Psm), metric(rows, Controller::Dmp).expect("the DMP always runs"), done)
        })
        .collect();
    let ran: Vec<(&Metrics, &Metrics)> = pairs.iter().filter_map(|(p, d, _)| p.as_ref().map(|p| (p, d))).collect();
    let mean = |f: &dyn Fn(&(&Metrics, &Metrics)) -> f64| {
        if ran.is_empty() {
            f64::NAN
        } else {
            ran.iter().map(f).sum::<f64>() / ran.len() as f64
        }
    };
    Row {
        weight,
        psm_msq: mean(&|(p, _)| p.mean_sq_torque_norm),
        dmp_msq: mean(&|(_, d)| d.mean_sq_torque_norm),
        ee_path_error_mean_m: mean(&|(p, _)| p.ee_path_error_mean_m),
        jerk_rms: mean(&|(p, _)| p.jerk_rms),
        fit_msq: if fit_msqs.is_empty() { f64::NAN } else { fit_msqs.iter().sum::<f64>() / fit_msqs.len() as f64 },
        task_success: pairs.iter().filter(|p| p.2).count() as f64 / pairs.len() as f64,
        failed: pairs.len() - ran.len(),
    }
}

/// The fit's C2 per sample: the sub-movements' sums over the number of their samples.
fn fit_torque_per_sample(report: &crate::phase_space::fit::report::FitReport) -> f64 {
    let samples: usize = report.sub_movements.iter().map(|s| s.frames.1 - s.frames.0 + 1).sum();
    report.sub_movements.iter().map(|s| s.terms.c2).sum::<f64>() / samples.max(1) as f64
}

/// The trade-off on `demos` (one row per weight of [`WEIGHTS`]), judged on `task` where given.
pub fn sweep(
    demos: &[Demonstration],
    payload_kg: f64,
    task: Option<Task>,
    motion: &str,
    progress: &dyn Fn(usize, usize),
) -> Vec<Row> {
    WEIGHTS
        .iter()
        .enumerate()
        .map(|(k, &w)| {
            let row = at_weight(w, demos, payload_kg, task, motion);
            progress(k + 1, WEIGHTS.len());
            row
        })
        .collect()
}

/// The largest end-effector path error of the chosen weight [m].
pub const MAX_EE_PATH_ERROR_M: f64 = 0.03;

/// The chosen weight: the largest saving among the weights whose rows in every table of `tables`
/// (one per payload) keep the end-effector path error within [`MAX_EE_PATH_ERROR_M`] and do the
/// task on every recording; the saving counted as its smallest over the tables. `None` if no
/// weight qualifies.
pub fn choose(tables: &[&[Row]]) -> Option<f64> {
    let ok = |w: f64| {
        tables.iter().all(|t| {
            t.iter().find(|r| r.weight == w).is_some_and(|r| {
                r.ee_path_error_mean_m <= MAX_EE_PATH_ERROR_M && r.task_success == 1.0 && r.failed == 0
            })
        })
    };
    let saving = |w: f64| {
        tables.iter().filter_map(|t| t.iter().find(|r| r.weight == w)).map(Row::saving).fold(f64::INFINITY, f64::min)
    };
    WEIGHTS.iter().copied().filter(|&w| ok(w)).max_by(|&a, &b| saving(a).total_cmp(&saving(b)))
}

/// For each row of `rows`, the smallest weight of another row that dominates it: no more PSM
/// torque and no more end-effector path error, and less of one (none: the row is on the front).
/// Rows without a run (NaN figures) neither dominate nor are dominated.
pub fn dominated_by(rows: &[Row]) -> Vec<Option<f64>> {
    let ok = |r: &Row| r.psm_msq.is_finite() && r.ee_path_error_mean_m.is_finite();
    rows.iter()
        .map(|r| {
            rows.iter()
                .filter(|o| ok(o) && ok(r) && o.weight != r.weight)
                .filter(|o| o.psm_msq <= r.psm_msq && o.ee_path_error_mean_m <= r.ee_path_error_mean_m)
                .filter(|o| o.psm_msq < r.psm_msq || o.ee_path_error_mean_m < r.ee_path_error_mean_m)
                .map(|o| o.weight)
                .fold(None, |m: Option<f64>, w| Some(m.map_or(w, |m| m.min(w))))
        })
        .collect()
}

/// A table as CSV: `weight,psm_msq,dmp_msq,ee_path_error_mean_m,jerk_rms,task_success,dominated_by,fit_msq`.
pub fn csv(rows: &[Row]) -> String {
    let mut s =
        String::from("weight,psm_msq,dmp_msq,ee_path_error_mean_m,jerk_rms,task_success,dominated_by,fit_msq\n");
    for (r, d) in rows.iter().zip(dominated_by(rows)) {
        s.push_str(&format!(
            "{:?},{:?},{:?},{:?},{:?},{:?},{},{:?}\n",
            r.weight,
            r.psm_msq,
            r.dmp_msq,
            r.ee_path_error_mean_m,
            r.jerk_rms,
            r.task_success,
            d.map_or(String::new(), |w| format!("{w:?}")),
            r.fit_msq
        ));
    }
    s
}

/// A table as markdown, with the saving and the fits that failed.
pub fn markdown(title: &str, rows: &[Row], chosen: Option<f64>) -> String {
    let mut s = format!("### {title}\n\n| weight | PSM mean ||tau||^2 | DMP | saving | ee path error [m] | jerk RMS [rad/s^3] | task success | failed fits | dominated by | the fit's own ||tau||^2 per sample |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (r, d) in rows.iter().zip(dominated_by(rows)) {
        let mark = if Some(r.weight) == chosen { " (chosen)" } else { "" };
        s.push_str(&format!(
            "| {}{mark} | {:.1} | {:.1} | {:.1}% | {:.4} | {:.1} | {:.0}% | {} | {} | {:.1} |\n",
            r.weight,
            r.psm_msq,
            r.dmp_msq,
            100.0 * r.saving(),
            r.ee_path_error_mean_m,
            r.jerk_rms,
            100.0 * r.task_success,
            r.failed,
            d.map_or("-".to_string(), |w| format!("weight {w}")),
            r.fit_msq
        ));
    }
    s
}

/// Writes `name.csv` under `out`.
pub fn write_csv(out: &Path, name: &str, rows: &[Row]) -> Result<(), ExperimentError> {
    let path = out.join(format!("{name}.csv"));
    crate::experiments::error::write_text(&path, &csv(rows))
}
