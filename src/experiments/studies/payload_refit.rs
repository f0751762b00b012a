//! Payload adaptation under a binding limit, with its control: one recording under the lowest
//! limit its imitation PSM holds at the heaviest payload (`limits::lowest_feasible_limit`), at each
//! payload the PSM refitted for it (the paper's adaptation), the PSM fitted without payload and not
//! refitted (the same policy; the computed-torque law knows the payload, so only the motion does
//! not adapt), and the DMP, all in MuJoCo with the payload. `payload_refit.csv` (docs/results.md).
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Rig, RunOptions};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::Case;
use crate::experiments::run::case::{fit_psm, learn_dmp, run_dmp, run_psm, RunSummary, Target};
use crate::experiments::studies::limits::limited;
use crate::experiments::studies::RigAt;
use crate::phase_space::config::PsmConfig;
use crate::robot::Payload;

/// The payloads of the study [kg].
pub const PAYLOADS_KG: [f64; 3] = [0.0, 0.5, 1.0];

/// Which PSM, or the DMP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RefitController {
    /// The PSM fitted for the payload it carries.
    Refitted,
    /// The PSM fitted without payload, carrying it.
    NotRefitted,
    /// The DMP.
    Dmp,
}

impl RefitController {
    /// The name in `payload_refit.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Refitted => "psm-refitted",
            Self::NotRefitted => "psm-not-refitted",
            Self::Dmp => "dmp",
        }
    }

    /// The name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Self::Refitted => "PSM refitted",
            Self::NotRefitted => "PSM fitted at 0 kg",
            Self::Dmp => "DMP",
        }
    }
}

/// One run.
#[derive(Debug, Clone, Serialize)]
pub struct RefitRow {
    /// Payload carried [kg].
    pub payload_kg: f64,
    /// The limit [N m].
    pub limit_nm: f64,
    /// Which controller.
    pub controller: RefitController,
    /// MuJoCo steps over the limit (none: no run, the fit failed).
    pub steps_over: Option<usize>,
    /// Largest applied torque [N m].
    pub peak_nm: Option<f64>,
    /// Time to goal [s].
    pub time_to_goal_s: Option<f64>,
    /// Mean ||tau||^2 over the motion [N^2 m^2].
    pub mean_sq_torque: Option<f64>,
    /// The fit's outcome, as text.
    pub fit: String,
    /// Distance to the goal at the end [rad] (none: no run).
    pub final_error_rad: Option<f64>,
    /// The draw of the plant it ran on (0 on the committed model).
    pub trial: usize,
}

/// The rows of `demo` under `limit_nm` at each of `payloads_kg` (the first the one the
/// not-refitted PSM is fitted at), the imitation preset.
pub fn payload_refit(
    demo: &Demonstration,
    limit_nm: f64,
    payloads_kg: &[f64],
    opts: &RunOptions,
) -> Result<Vec<RefitRow>, ExperimentError> {
    payload_refit_with(demo, &PsmConfig::scaption(), limit_nm, payloads_kg, opts)
}

/// As [`payload_refit`], the PSM learned under `config` (its payload and limit replaced), on the
/// committed model.
pub fn payload_refit_with(
    demo: &Demonstration,
    config: &PsmConfig,
    limit_nm: f64,
    payloads_kg: &[f64],
    opts: &RunOptions,
) -> Result<Vec<RefitRow>, ExperimentError> {
    let rig = |kg: f64| {
        Rig::yumi(demo.arm, Payload::new(kg)).map_err(|e| ExperimentError::run("payload study", e.to_string()))
    };
    payload_refit_on(demo, (config, limit_nm), payloads_kg, opts, &[&rig])
}

/// As [`payload_refit_with`], every run on a rig of each factory of `rigs` (the draw is its
/// index); each PSM is fitted and the DMP learned once per payload on the controller's model (the
/// first factory's: a draw changes MuJoCo only) and run on every draw.
pub fn payload_refit_on(
    demo: &Demonstration,
    (config, limit_nm): (&PsmConfig, f64),
    payloads_kg: &[f64],
    opts: &RunOptions,
    rigs: &[RigAt],
) -> Result<Vec<RefitRow>, ExperimentError> {
    let Some(first) = rigs.first() else { return Ok(Vec::new()) };
    let imitation = |kg: f64| Case::with_config("scaption", demo.clone(), config.clone().with_payload(kg));
    let base = limited(&imitation(payloads_kg[0]), limit_nm);
    let base_rig = first(payloads_kg[0])?;
    let base_fit = fit_psm(&base.config, &base_rig.model, &Target::of(&base, &base_rig.model));
    let rows: Vec<Result<Vec<RefitRow>, ExperimentError>> = payloads_kg
        .par_iter()
        .map(|&kg| {
            let case = limited(&imitation(kg), limit_nm);
            let probe = first(kg)?;
            let target = Target::of(&case, &probe.model);
            // At the base payload the refit is the base fit (the same config and model).
            let own;
            let refit = if kg == payloads_kg[0] {
                &base_fit
            } else {
                own = fit_psm(&case.config, &probe.model, &target);
                &own
            };
            let dmp = learn_dmp(&case, &target, opts);
            let mut out = Vec::new();
            for (trial, rig) in rigs.iter().enumerate() {
                let (refitted, _) = run_psm(&case, refit, &mut rig(kg)?, &target, opts);
                let (not_refitted, _) = run_psm(&case, &base_fit, &mut rig(kg)?, &target, opts);
                let (dmp, _) = run_dmp(&case, &dmp, &mut rig(kg)?, &target, opts);
                let row = |c, r: &RunSummary| row((kg, trial), limit_nm, c, r);
                out.extend([
                    row(RefitController::Refitted, &refitted),
                    row(RefitController::NotRefitted, &not_refitted),
                    row(RefitController::Dmp, &dmp),
                ]);
            }
            Ok(out)
        })
        .collect();
    let mut out = Vec::new();
    for r in rows {
        out.extend(r?);
    }
    Ok(out)
}

fn row((payload_kg, trial): (f64, usize), limit_nm: f64, controller: RefitController, r: &RunSummary) -> RefitRow {
    let m = r.metrics.as_ref();
    RefitRow {
        payload_kg,
        limit_nm,
        controller,
        steps_over: m.map(|m| m.limit_violations),
        peak_nm: m.map(crate::closed_loop::metrics::peak),
        time_to_goal_s: m.and_then(|m| m.time_to_goal_s),
        mean_sq_torque: m.map(|m| m.mean_sq_torque_norm),
        fit: r.fit.to_string(),
        final_error_rad: m.map(|m| m.final_error_rad),
        trial,
    }
}

/// `payload_refit.csv`.
pub fn payload_refit_csv(rows: &[RefitRow]) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
    let mut s = String::from(
        "payload_kg,limit_nm,controller,fit,steps_over,peak_nm,time_to_goal_s,mean_sq_torque,final_error_rad,trial\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{:?},{:?},{},{},{},{},{},{},{},{}\n",
            r.payload_kg,
            r.limit_nm,
            r.controller.as_str(),
            r.fit,
            r.steps_over.map_or(String::new(), |v| v.to_string()),
            opt(r.peak_nm),
            opt(r.time_to_goal_s),
            opt(r.mean_sq_torque),
            opt(r.final_error_rad),
            r.trial
        ));
    }
    s
}

/// The table of `payload_refit.csv` (docs/results.md).
pub fn payload_refit_md(rows: &[RefitRow]) -> String {
    let cell = |v: Option<f64>, p: usize| v.map_or("-".into(), |v| format!("{v:.p$}"));
    let mut s = String::from("| payload [kg] | limit [N m] | controller | MuJoCo steps over | peak [N m] | time to goal [s] | mean \\|\\|tau\\|\\|^2 [N^2 m^2] |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.2} | {} | {} | {} | {} | {} |\n",
            r.payload_kg,
            r.limit_nm,
            r.controller.label(),
            r.steps_over.map_or(format!("- ({})", r.fit), |v| v.to_string()),
            cell(r.peak_nm, 2),
            cell(r.time_to_goal_s, 2),
            cell(r.mean_sq_torque, 1)
        ));
    }
    s
}
