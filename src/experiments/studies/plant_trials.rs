//! Monte Carlo over a plant the controller does not know: for each case, the PSM is fitted and
//! the DMP learned once, on the controller's model (the URDF's with the payload it believes), and
//! both run on the same N draws of the plant (`closed_loop::plant`), in parallel. Per draw, case
//! and controller a [`TrialRow`]: goal reached, the fitted limit held in the plant, clamps,
//! by-time tracking over the demonstration's window, time-free path error, peak and mean squared
//! torque, time to goal. [`trials_md`] gives each with a 95% interval over the draws.
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::stats::{mean_interval, share_interval, Interval};
use crate::closed_loop::metrics::peak;
use crate::closed_loop::{Plant, Record, Rig, RunOptions};
use crate::demo::corpus::recording_name;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm, learn_dmp, run_dmp, run_psm, run_reference, Case, RunSummary, Target};
use crate::experiments::run::run_key::Controller;
use crate::robot::{Model, Payload, Vec7};

/// What to draw and how often.
#[derive(Debug, Clone)]
pub struct TrialSpec {
    /// The plant.
    pub plant: Plant,
    /// Draws per case (one for a plant whose draws are all the same).
    pub trials: usize,
    /// The draws' seed.
    pub seed: u64,
    /// The payload the controller believes [kg], instead of the plant's fraction of the true one.
    pub believed_kg: Option<f64>,
}

impl TrialSpec {
    /// The draws run per case: `trials`, or one when every draw of the plant is the same.
    pub fn draws(&self) -> usize {
        if self.plant.is_deterministic() {
            1
        } else {
            self.trials
        }
    }
}

/// One run of one controller on one draw of the plant.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrialRow {
    /// The recording (file name, or the synthetic motion's source).
    pub recording: String,
    /// The case's stem (`scaption-1kg`).
    pub case: String,
    /// PSM or DMP.
    pub controller: Controller,
    /// The plant's name.
    pub plant: String,
    /// Which draw.
    pub trial: usize,
    /// The true payload [kg].
    pub payload_kg: f64,
    /// The payload the controller believed [kg].
    pub believed_kg: f64,
    /// The torque limit the PSM was fitted under [N m], if any (the DMP is judged on it too).
    pub limit_nm: Option<f64>,
    /// Whether there was a run (the PSM's fit can fail; its reason is in `validate`'s summary).
    pub ran: bool,
    /// Whether it reached the goal and stayed.
    pub goal_reached: bool,
    /// Steps over the fitted limit (0 without one).
    pub steps_over_limit: usize,
    /// Motor clamps (joint-steps at the controller's effort).
    pub clamps: usize,
    /// By-time tracking RMS over the demonstration's window [rad].
    pub tracking_rms_rad: f64,
    /// Time-free path error, mean [rad].
    pub path_error_mean_rad: f64,
    /// Peak |tau_j| [N m].
    pub peak_nm: f64,
    /// Mean over the demonstration's window of ||tau||^2 [N^2 m^2].
    pub mean_sq_torque: f64,
    /// Time to goal / the demonstration's duration (none when the goal was not reached).
    pub time_to_goal_ratio: Option<f64>,
    /// Distance to the goal at the run's end [rad].
    pub final_error_rad: f64,
    /// RMS over the run of the distance between the joint angles and the controller's own
    /// reference [rad]: how well the loop follows what the controller asks (what a slow or late
    /// loop degrades first).
    pub reference_rms_rad: f64,
    /// Every figure of the run (none without one), for studies that judge more than these
    /// columns (the claims under a plant); not in `plant.csv`.
    pub metrics: Option<crate::closed_loop::Metrics>,
}

/// RMS over `rec` of |q - q_ref| [rad] (NaN without a record).
fn reference_rms(rec: Option<&Record>) -> f64 {
    let Some(rec) = rec.filter(|r| !r.q.is_empty()) else { return f64::NAN };
    let sq: f64 = rec.q.iter().zip(&rec.q_ref).map(|(q, r)| (Vec7::from(*q) - Vec7::from(*r)).norm_squared()).sum();
    (sq / rec.q.len() as f64).sqrt()
}

fn trial_row(
    (run, rec): (&RunSummary, Option<&Record>),
    recording: &str,
    spec: &TrialSpec,
    trial: usize,
    believed_kg: f64,
) -> TrialRow {
    let m = run.metrics.as_ref();
    let num = |f: &dyn Fn(&crate::closed_loop::Metrics) -> f64| m.map_or(f64::NAN, f);
    TrialRow {
        recording: recording.into(),
        case: run.case.clone(),
        controller: run.controller,
        plant: spec.plant.name.clone(),
        trial,
        payload_kg: run.payload_kg,
        believed_kg,
        limit_nm: run.torque_limit_nm,
        ran: m.is_some(),
        goal_reached: m.is_some_and(|m| m.time_to_goal_s.is_some()),
        steps_over_limit: m.map_or(0, |m| m.limit_violations),
        clamps: m.map_or(0, |m| m.saturations),
        tracking_rms_rad: num(&|m| m.tracking_rms_rad),
        path_error_mean_rad: num(&|m| m.path_error_mean_rad),
        peak_nm: num(&|m| peak(m)),
        mean_sq_torque: num(&|m| m.mean_sq_torque_norm),
        time_to_goal_ratio: m.and_then(|m| m.time_to_goal_s.map(|t| t / m.demo_duration_s)),
        final_error_rad: num(&|m| m.final_error_rad),
        reference_rms_rad: reference_rms(rec),
        metrics: m.cloned(),
    }
}

/// A case prepared once for every draw: the demonstration on the robot, the PSM fitted and the
/// DMP learned on the controller's model.
struct Prepared<'a> {
    recording: String,
    case: &'a Case,
    believed: Payload,
    target: Target,
    psm: crate::experiments::run::case::FittedPsm,
    dmp: crate::experiments::run::case::LearnedDmp,
}

fn prepare<'a>(case: &'a Case, spec: &TrialSpec, opts: &RunOptions) -> Result<Prepared<'a>, ExperimentError> {
    let payload = Payload::new(case.payload_kg());
    let believed = Payload::new(spec.believed_kg.unwrap_or(spec.plant.payload_belief * payload.mass));
    believed
        .validate()
        .map_err(|e| ExperimentError::flag(format!("--payload-belief {}", believed.mass), e.to_string()))?;
    let model = Model::yumi(case.demo.arm)?.with_payload(believed)?;
    let target = Target::of(case, &model);
    // The fit knows only what the controller believes (its model's payload is the config's).
    let psm = fit_psm(&case.config.clone().with_payload(believed.mass), &model, &target);
    let dmp = learn_dmp(case, &target, opts);
    Ok(Prepared { recording: recording_name(&case.demo.source), case, believed, target, psm, dmp })
}

/// Runs `cases` on `spec`'s draws, PSM and DMP (and a case's given reference) on the same draw,
/// in parallel, each row named by its recording's file name; `done` is called as each (case, draw) finishes. Rows in the order of the
/// cases, then the draws, PSM before DMP. An error names the case whose rig cannot be built.
pub fn run_trials(
    cases: &[Case],
    spec: &TrialSpec,
    opts: &RunOptions,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<TrialRow>, ExperimentError> {
    let prepared: Vec<Prepared> = cases.par_iter().map(|case| prepare(case, spec, opts)).collect::<Result<_, _>>()?;
    let jobs: Vec<(&Prepared, usize)> = prepared.iter().flat_map(|p| (0..spec.draws()).map(move |t| (p, t))).collect();
    let rows: Vec<Vec<TrialRow>> = jobs
        .par_iter()
        .map(|&(p, trial)| {
            let rows = draw_runs(p, spec, trial, opts);
            done();
            rows
        })
        .collect::<Result<_, _>>()?;
    Ok(rows.into_iter().flatten().collect())
}

/// PSM and DMP of one prepared case on draw `trial`, each on its own rig of that draw.
fn draw_runs(
    p: &Prepared,
    spec: &TrialSpec,
    trial: usize,
    opts: &RunOptions,
) -> Result<Vec<TrialRow>, ExperimentError> {
    let draw = spec.plant.draw(spec.seed, trial);
    let opts = RunOptions { push: p.case.push.or(opts.push), ..opts.clone() };
    let rig = || Rig::drawn(p.case.demo.arm, Payload::new(p.case.payload_kg()), Some(p.believed), &draw);
    let (mut psm_rig, mut dmp_rig) = (rig()?, rig()?);
    let (psm, psm_rec) = run_psm(p.case, &p.psm, &mut psm_rig, &p.target, &opts);
    let (dmp, dmp_rec) = run_dmp(p.case, &p.dmp, &mut dmp_rig, &p.target, &opts);
    let mut rows: Vec<TrialRow> = [(&psm, psm_rec.as_ref()), (&dmp, Some(&dmp_rec))]
        .into_iter()
        .map(|r| trial_row(r, &p.recording, spec, trial, p.believed.mass))
        .collect();
    if p.case.reference.is_some() {
        let mut reference_rig = rig()?;
        if let Some((run, rec)) = run_reference(p.case, &mut reference_rig, &p.target, &opts) {
            rows.push(trial_row((&run, Some(&rec)), &p.recording, spec, trial, p.believed.mass));
        }
    }
    Ok(rows)
}

/// `plant.csv`: one row per draw, case and controller.
pub fn trials_csv(rows: &[TrialRow]) -> String {
    let mut out = String::from("recording,case,controller,plant,trial,payload_kg,believed_kg,limit_nm,ran,goal_reached,steps_over_limit,clamps,tracking_rms_rad,path_error_mean_rad,peak_nm,mean_sq_torque,time_to_goal_ratio,final_error_rad,reference_rms_rad\n");
    for r in rows {
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.recording,
            r.case,
            r.controller,
            r.plant,
            r.trial,
            r.payload_kg,
            r.believed_kg,
            opt(r.limit_nm),
            r.ran,
            r.goal_reached,
            r.steps_over_limit,
            r.clamps,
            r.tracking_rms_rad,
            r.path_error_mean_rad,
            r.peak_nm,
            r.mean_sq_torque,
            opt(r.time_to_goal_ratio),
            r.final_error_rad,
            r.reference_rms_rad,
        ));
    }
    out
}

/// k of n, and its 95% Wilson interval (none when n is 0).
#[derive(Debug, Clone, Copy)]
pub struct Share {
    /// How many.
    pub k: usize,
    /// Of how many.
    pub n: usize,
    /// The interval of k / n.
    pub interval: Option<Interval>,
}

impl Share {
    fn of(k: usize, n: usize) -> Share {
        Share { k, n, interval: share_interval(k, n) }
    }
}

/// The figures of one group of rows (a case and controller, or every case of a controller) with
/// 95% intervals over its draws.
#[derive(Debug, Clone)]
pub struct TrialFigures {
    /// Runs (draws with a run) / draws.
    pub ran: (usize, usize),
    /// Runs that reached the goal.
    pub goal: Share,
    /// Runs with a fitted limit and no step over it.
    pub limit_held: Share,
    /// Clamps per run.
    pub clamps: Option<Interval>,
    /// By-time tracking RMS [rad].
    pub tracking: Option<Interval>,
    /// Time-free path error [rad].
    pub path: Option<Interval>,
    /// Peak torque [N m].
    pub peak: Option<Interval>,
    /// Mean squared torque norm [N^2 m^2].
    pub mean_sq: Option<Interval>,
    /// Time to goal / the demonstration's duration, over the runs that reached it.
    pub time_to_goal: Option<Interval>,
    /// Distance to the goal at the end [rad].
    pub final_error: Option<Interval>,
    /// Distance to the controller's own reference, RMS [rad].
    pub reference: Option<Interval>,
}

/// The figures of `rows`.
pub fn figures(rows: &[&TrialRow]) -> TrialFigures {
    let ran: Vec<&&TrialRow> = rows.iter().filter(|r| r.ran).collect();
    let n = ran.len();
    // Every figure here is >= 0: the t interval's lower end is clipped at 0.
    let non_negative = |i: Option<Interval>| i.map(|i| Interval { lo: i.lo.max(0.0), ..i });
    let of = |f: &dyn Fn(&TrialRow) -> f64| non_negative(mean_interval(&ran.iter().map(|r| f(r)).collect::<Vec<_>>()));
    let limited: Vec<&&&TrialRow> = ran.iter().filter(|r| r.limit_nm.is_some()).collect();
    TrialFigures {
        ran: (n, rows.len()),
        goal: Share::of(ran.iter().filter(|r| r.goal_reached).count(), n),
        limit_held: Share::of(limited.iter().filter(|r| r.steps_over_limit == 0).count(), limited.len()),
        clamps: of(&|r| r.clamps as f64),
        tracking: of(&|r| r.tracking_rms_rad),
        path: of(&|r| r.path_error_mean_rad),
        peak: of(&|r| r.peak_nm),
        mean_sq: of(&|r| r.mean_sq_torque),
        time_to_goal: non_negative(mean_interval(&ran.iter().filter_map(|r| r.time_to_goal_ratio).collect::<Vec<_>>())),
        final_error: of(&|r| r.final_error_rad),
        reference: of(&|r| r.reference_rms_rad),
    }
}

fn cell(i: Option<Interval>, digits: usize) -> String {
    match i {
        None => "-".into(),
        Some(i) if i.lo == i.hi => format!("{:.*}", digits, i.mean),
        Some(i) => format!("{:.*} [{:.*}, {:.*}]", digits, i.mean, digits, i.lo, digits, i.hi),
    }
}

fn share(s: Share) -> String {
    match s.interval {
        None => "-".into(),
        Some(i) => format!("{}/{} [{:.2}, {:.2}]", s.k, s.n, i.lo, i.hi),
    }
}

/// The table of `plant.md`: per case and controller (and, with more than one case, per controller
/// over every case), each figure's mean with its 95% interval over the draws.
pub fn trials_table(rows: &[TrialRow]) -> String {
    let mut md = String::from("| case | controller | runs / draws | goal reached [95%] | fitted limit held [95%] | clamps per run | own reference RMS [rad] | by-time tracking RMS [rad] | path error [rad] | peak torque [N m] | mean ||tau||^2 [N^2 m^2] | time to goal / demonstration's | final distance to the goal [rad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut groups: Vec<(String, Controller)> = Vec::new();
    for r in rows {
        let key = (format!("{} {}", r.recording, r.case), r.controller);
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    let mut line = |label: &str, controller: Controller, g: &[&TrialRow]| {
        let f = figures(g);
        md.push_str(&format!(
            "| {label} | {controller} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            f.ran.0,
            f.ran.1,
            share(f.goal),
            share(f.limit_held),
            cell(f.clamps, 1),
            cell(f.reference, 4),
            cell(f.tracking, 4),
            cell(f.path, 4),
            cell(f.peak, 2),
            cell(f.mean_sq, 1),
            cell(f.time_to_goal, 3),
            cell(f.final_error, 4),
        ));
    };
    for (label, controller) in &groups {
        let g: Vec<&TrialRow> = rows
            .iter()
            .filter(|r| &format!("{} {}", r.recording, r.case) == label && r.controller == *controller)
            .collect();
        line(label, *controller, &g);
    }
    let mut labels: Vec<&String> = groups.iter().map(|(label, _)| label).collect();
    labels.dedup();
    if labels.len() > 1 {
        for controller in [Controller::Psm, Controller::Dmp, Controller::Reference] {
            let g: Vec<&TrialRow> = rows.iter().filter(|r| r.controller == controller).collect();
            if !g.is_empty() {
                line("every case", controller, &g);
            }
        }
    }
    md
}
