//! Perturbation recovery, time-free: pushes of growing force (down on the payload for 50 ms at 40%
//! of the motion, as `paper::downward_push`) on one recording, PSM and DMP in MuJoCo. For each
//! push: motor clamps (a push that saturates a motor tests the motors, not the controller), the
//! largest time-free distance to the demonstrated path (which the learned path follows to a few
//! mrad) against the same controller unpushed, and whether the goal is reached.
//! `perturbation.csv` (docs/results.md).
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{run_case, Case};
use crate::experiments::run::paper::downward_push;
use crate::experiments::run::run_key::Controller;

/// The push forces of the default run [N, downward].
pub const FORCES_N: [f64; 7] = [0.0, 5.0, 10.0, 20.0, 40.0, 60.0, 90.0];

/// One pushed run.
#[derive(Debug, Clone, Serialize)]
pub struct PushRow {
    /// Downward force [N] (0: unpushed).
    pub force_n: f64,
    /// The controller.
    pub controller: Controller,
    /// Steps with a motor at its effort.
    pub saturations: usize,
    /// Largest time-free distance to the demonstrated path [rad].
    pub path_error_max_rad: f64,
    /// The same unpushed [rad].
    pub unpushed_path_error_max_rad: f64,
    /// Time to goal [s] (none: never reached).
    pub time_to_goal_s: Option<f64>,
    /// Distance to the goal at the end [rad].
    pub final_error_rad: f64,
}

/// The rows of `demo` at `payload_kg` for each force of `forces` (the first 0, the baseline).
pub fn perturbation(
    demo: &Demonstration,
    payload_kg: f64,
    forces: &[f64],
    opts: &RunOptions,
) -> Result<Vec<PushRow>, ExperimentError> {
    let runs: Vec<Result<Vec<(f64, crate::experiments::RunSummary)>, ExperimentError>> = forces
        .par_iter()
        .map(|&f| {
            let mut case = Case::new("scaption", demo.clone(), payload_kg, None)?;
            if f > 0.0 {
                let mut push = downward_push(demo.duration());
                push.force = [0.0, 0.0, -f];
                case.push = Some(push);
            }
            Ok(run_case(&case, opts).into_iter().map(|r| (f, r)).collect())
        })
        .collect();
    let mut all = Vec::new();
    for r in runs {
        all.extend(r?);
    }
    let base = |ctl: Controller| {
        all.iter()
            .find(|(f, r)| *f == 0.0 && r.controller == ctl)
            .and_then(|(_, r)| r.metrics.as_ref())
            .map(|m| m.path_error_max_rad)
    };
    let mut out = Vec::new();
    for (f, r) in &all {
        let Some(m) = &r.metrics else {
            return Err(ExperimentError::run(format!("push {f} N, {}", r.controller.label()), r.fit.to_string()));
        };
        out.push(PushRow {
            force_n: *f,
            controller: r.controller,
            saturations: m.saturations,
            path_error_max_rad: m.path_error_max_rad,
            unpushed_path_error_max_rad: base(r.controller).unwrap_or(f64::NAN),
            time_to_goal_s: m.time_to_goal_s,
            final_error_rad: m.final_error_rad,
        });
    }
    Ok(out)
}

/// `perturbation.csv`.
pub fn perturbation_csv(rows: &[PushRow]) -> String {
    let mut s = String::from("force_n,controller,saturations,path_error_max_rad,unpushed_path_error_max_rad,time_to_goal_s,final_error_rad\n");
    for r in rows {
        s.push_str(&format!(
            "{:?},{},{},{:?},{:?},{},{:?}\n",
            r.force_n,
            r.controller,
            r.saturations,
            r.path_error_max_rad,
            r.unpushed_path_error_max_rad,
            r.time_to_goal_s.map_or(String::new(), |t| format!("{t:?}")),
            r.final_error_rad
        ));
    }
    s
}

/// The table of `perturbation.csv` (docs/results.md).
pub fn perturbation_md(rows: &[PushRow]) -> String {
    let mut s = String::from("| push [N] | controller | motor clamps | largest distance to the path [rad] | unpushed [rad] | time to goal [s] |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} | {:.4} | {} |\n",
            r.force_n,
            r.controller.label(),
            r.saturations,
            r.path_error_max_rad,
            r.unpushed_path_error_max_rad,
            r.time_to_goal_s.map_or("never".into(), |t| format!("{t:.2}"))
        ));
    }
    s
}
