//! Perturbation recovery, time-free: pushes of growing force (down on the payload for 50 ms at 40%
//! of the motion, as `paper::downward_push`) on one recording, PSM and DMP in MuJoCo. For each
//! push: motor clamps (a push that saturates a motor tests the motors, not the controller), the
//! largest time-free distance to the demonstrated path (which the learned path follows to a few
//! mrad) against the same controller unpushed, and whether the goal is reached.
//! `perturbation.csv` (docs/results.md).
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Rig, RunOptions};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm, learn_dmp, run_dmp, run_psm, Case, RunSummary, Target};
use crate::experiments::run::paper::downward_push;
use crate::experiments::run::run_key::Controller;
use crate::phase_space::config::PsmConfig;
use crate::robot::Payload;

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
    /// The draw of the plant it ran on (0 on the committed model, which has one).
    pub trial: usize,
}

/// Builds a rig for one run (MuJoCo and the controller's model), each call a fresh one.
pub type MakeRig<'a> = &'a (dyn Fn() -> Result<Rig, ExperimentError> + Sync);

/// The rows of `demo` learned under `config` (its payload) for each force of `forces` (the first
/// 0, the baseline), on the committed model.
pub fn perturbation(
    demo: &Demonstration,
    config: &PsmConfig,
    forces: &[f64],
    opts: &RunOptions,
) -> Result<Vec<PushRow>, ExperimentError> {
    let kg = config.payload_kg;
    let rig = || Rig::yumi(demo.arm, Payload::new(kg)).map_err(|e| ExperimentError::run("push study", e.to_string()));
    perturbation_on(demo, config, forces, opts, (&rig, 0))
}

/// As [`perturbation`], every run on a rig from `rig` (draw `trial` of a plant the controller does
/// not know); the PSM is fitted and the DMP learned once, on the controller's model, for every push.
pub fn perturbation_on(
    demo: &Demonstration,
    config: &PsmConfig,
    forces: &[f64],
    opts: &RunOptions,
    (rig, trial): (MakeRig, usize),
) -> Result<Vec<PushRow>, ExperimentError> {
    let case = Case::with_config("scaption", demo.clone(), config.clone());
    let probe = rig()?;
    let target = Target::of(&case, &probe.model);
    let fitted = fit_psm(&config.clone().with_payload(probe.model.payload().mass), &probe.model, &target);
    let dmp = learn_dmp(&case, &target, opts);
    let runs: Vec<Result<Vec<(f64, RunSummary)>, ExperimentError>> = forces
        .par_iter()
        .map(|&f| {
            let mut case = case.clone();
            if f > 0.0 {
                let mut push = downward_push(demo.duration());
                push.force = [0.0, 0.0, -f];
                case.push = Some(push);
            }
            let opts = RunOptions { push: case.push, ..opts.clone() };
            let (psm, _) = run_psm(&case, &fitted, &mut rig()?, &target, &opts);
            let (dmp, _) = run_dmp(&case, &dmp, &mut rig()?, &target, &opts);
            Ok(vec![(f, psm), (f, dmp)])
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
            trial,
        });
    }
    Ok(out)
}

/// `perturbation.csv`.
pub fn perturbation_csv(rows: &[PushRow]) -> String {
    let mut s = String::from("force_n,controller,saturations,path_error_max_rad,unpushed_path_error_max_rad,time_to_goal_s,final_error_rad,trial\n");
    for r in rows {
        s.push_str(&format!(
            "{:?},{},{},{:?},{:?},{},{:?},{}\n",
            r.force_n,
            r.controller,
            r.saturations,
            r.path_error_max_rad,
            r.unpushed_path_error_max_rad,
            r.time_to_goal_s.map_or(String::new(), |t| format!("{t:?}")),
            r.final_error_rad,
            r.trial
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
