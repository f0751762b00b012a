//! The optimising claim on a recording: the PSM fitted with the pour preset's weight
//! ([`config::POUR_WEIGHT`] of [`PsmConfig::trade_off`]) against the same family at weight 0 (pure
//! imitation, its control) and the DMP, at each payload, every run on a rig from a factory (the
//! committed model, or a draw of a plant the controller does not know). For the method as printed
//! the two PSMs are fitted under [`ablation::as_printed`] of the same configurations; the DMP is
//! ours either way (the printed gains have no damping, which would leave the DMP undamped).
//! `optimising.csv` (docs/results.md).
//!
//! [`config::POUR_WEIGHT`]: crate::phase_space::config::POUR_WEIGHT
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{Record, RunOptions, GOAL_TOL_RAD};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm, learn_dmp, run_dmp, run_psm, Case, RunSummary, Target};
use crate::experiments::studies::{ablation, RigAt};
use crate::phase_space::config::{PsmConfig, POUR_WEIGHT};
use crate::robot::Vec7;

/// The payloads of the study [kg] (Table III's).
pub const PAYLOADS_KG: [f64; 2] = [0.0, 1.0];

/// Which controller of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptimisingController {
    /// The PSM at the pour preset's weight.
    Optimised,
    /// The PSM at weight 0 (imitation only): the control.
    Imitation,
    /// The DMP.
    Dmp,
}

impl OptimisingController {
    /// The name in `optimising.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Optimised => "psm-optimised",
            Self::Imitation => "psm-weight-0",
            Self::Dmp => "dmp",
        }
    }
}

/// The method a PSM row was fitted under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Ours, with every repair.
    Ours,
    /// The method as printed ([`ablation::as_printed`]).
    Printed,
}

impl Method {
    /// The name in `optimising.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ours => "ours",
            Self::Printed => "as-printed",
        }
    }
}

/// One run.
#[derive(Debug, Clone, Serialize)]
pub struct OptimisingRow {
    /// The recording's file name.
    pub recording: String,
    /// The method its PSM was fitted under (the DMP's rows: ours).
    pub method: Method,
    /// The controller.
    pub controller: OptimisingController,
    /// Payload carried and known [kg].
    pub payload_kg: f64,
    /// The draw of the plant (0 on the committed model).
    pub trial: usize,
    /// Mean ||tau||^2 over the demonstration's window [N^2 m^2] (none: the fit gave no policy).
    pub mean_sq_torque: Option<f64>,
    /// Time to goal [s]; on a plant where the run stops short of it, the time it came to rest
    /// ([`time_to_rest_s`]).
    pub time_s: Option<f64>,
    /// The goal reached ([`GOAL_TOL_RAD`]).
    pub reached: bool,
    /// Distance to the goal at the end [rad].
    pub final_error_rad: Option<f64>,
    /// The time-free end-effector path error, mean [m].
    pub ee_path_error_mean_m: Option<f64>,
    /// Steps with a motor at its effort.
    pub saturations: Option<usize>,
    /// The fit's outcome, as text.
    pub fit: String,
}

/// When the run came to rest: the first time after which q stays within [`GOAL_TOL_RAD`] of the
/// pose it ends at [s]. For a run that reaches its goal, about its time to goal; for one that
/// friction stops short (before the goal, or at a turning point on the way), when it stopped.
pub fn time_to_rest_s(rec: &Record) -> Option<f64> {
    let end = Vec7::from(*rec.q.last()?);
    let off = |q: &[f64; 7]| (Vec7::from(*q) - end).norm();
    (0..rec.q.len()).rev().take_while(|&k| off(&rec.q[k]) < GOAL_TOL_RAD).last().map(|k| rec.t[k])
}

/// The rows of `demo` (named `name`) at each payload of `payloads_kg`, ours and, with `printed`,
/// the method as printed, every run on a rig of each factory of `rigs` (the draw is its index);
/// each PSM is fitted and the DMP learned once per payload, on the controller's model (the first
/// factory's: a draw changes MuJoCo only), and run on every draw.
pub fn optimising_on(
    (name, demo): (&str, &Demonstration),
    payloads_kg: &[f64],
    printed: bool,
    opts: &RunOptions,
    rigs: &[RigAt],
) -> Result<Vec<OptimisingRow>, ExperimentError> {
    let mut methods = vec![Method::Ours];
    if printed {
        methods.push(Method::Printed);
    }
    let config = |w: f64, m: Method, kg: f64| {
        let c = PsmConfig::trade_off(w).with_payload(kg);
        if m == Method::Printed {
            ablation::as_printed(c)
        } else {
            c
        }
    };
    let weights = [(POUR_WEIGHT, OptimisingController::Optimised), (0.0, OptimisingController::Imitation)];
    let runs: Vec<Result<Vec<OptimisingRow>, ExperimentError>> = payloads_kg
        .par_iter()
        .map(|&kg| {
            let Some(first) = rigs.first() else { return Ok(Vec::new()) };
            let probe = first(kg)?;
            let dmp_case = Case::with_config("scaption", demo.clone(), config(POUR_WEIGHT, Method::Ours, kg));
            let target = Target::of(&dmp_case, &probe.model);
            let dmp = learn_dmp(&dmp_case, &target, opts);
            let psms: Vec<(Method, OptimisingController, Case, _)> = methods
                .iter()
                .flat_map(|&m| weights.map(|(w, ctl)| (m, ctl, w)))
                .map(|(m, ctl, w)| {
                    let case = Case::with_config("scaption", demo.clone(), config(w, m, kg));
                    let fitted = fit_psm(&case.config, &probe.model, &target);
                    (m, ctl, case, fitted)
                })
                .collect();
            let mut rows = Vec::new();
            for (trial, rig) in rigs.iter().enumerate() {
                let row = |method, controller, (r, rec): (RunSummary, Option<Record>)| {
                    let end = rec.as_ref().and_then(time_to_rest_s);
                    row(name, (method, controller), (kg, trial), &r, end)
                };
                for (m, ctl, case, fitted) in &psms {
                    rows.push(row(*m, *ctl, run_psm(case, fitted, &mut rig(kg)?, &target, opts)));
                }
                let (r, rec) = run_dmp(&dmp_case, &dmp, &mut rig(kg)?, &target, opts);
                rows.push(row(Method::Ours, OptimisingController::Dmp, (r, Some(rec))));
            }
            Ok(rows)
        })
        .collect();
    let mut out = Vec::new();
    for r in runs {
        out.extend(r?);
    }
    Ok(out)
}

fn row(
    recording: &str,
    (method, controller): (Method, OptimisingController),
    (payload_kg, trial): (f64, usize),
    r: &RunSummary,
    time_to_rest: Option<f64>,
) -> OptimisingRow {
    let m = r.metrics.as_ref();
    OptimisingRow {
        recording: recording.to_string(),
        method,
        controller,
        payload_kg,
        trial,
        mean_sq_torque: m.map(|m| m.mean_sq_torque_norm),
        time_s: m.and_then(|m| m.time_to_goal_s).or(time_to_rest.filter(|_| m.is_some())),
        reached: m.is_some_and(|m| m.time_to_goal_s.is_some()),
        final_error_rad: m.map(|m| m.final_error_rad),
        ee_path_error_mean_m: m.map(|m| m.ee_path_error_mean_m),
        saturations: m.map(|m| m.saturations),
        fit: r.fit.to_string(),
    }
}

/// `optimising.csv`.
pub fn optimising_csv(rows: &[OptimisingRow]) -> String {
    let mut s = String::from("recording,method,controller,payload_kg,trial,mean_sq_torque,time_s,reached,final_error_rad,ee_path_error_mean_m,saturations,fit\n");
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{:?},{},{},{},{},{},{},{},{}\n",
            crate::io::csv_text(&r.recording),
            r.method.as_str(),
            r.controller.as_str(),
            r.payload_kg,
            r.trial,
            num(r.mean_sq_torque),
            num(r.time_s),
            r.reached,
            num(r.final_error_rad),
            num(r.ee_path_error_mean_m),
            r.saturations.map_or(String::new(), |v| v.to_string()),
            crate::io::csv_text(&r.fit)
        ));
    }
    s
}
