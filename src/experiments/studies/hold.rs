//! The temporal perturbation: the arm held still (`closed_loop::Hold`, a stiff spring to the
//! held pose) for 0.5, 1 and 2 s at 30, 50 and 70% of the demonstration's duration, then
//! released; the PSM against the DMP and the DMP with phase stopping
//! (`closed_loop::PhaseStoppingDmp`), one recording, MuJoCo. The paper's argument for the PSM:
//! "since DMP is implicitly time dependant, a heuristic is required to re-index time in the
//! presence of large temporal perturbations". For each hold: the share of the demonstrated path
//! the run never comes back to (its samples the run never passes within [`SKIP_TOL_RAD`] of,
//! weighted by arc length), how far the reference has run ahead of the arm at the release, the
//! sharpest torque change after it, the peak torque, motor clamps and the goal; the unheld run of
//! each controller is its control. `hold.csv` (docs/results.md).
use rayon::prelude::*;
use serde::Serialize;

use crate::closed_loop::{metrics, run, Hold, Metrics, PhaseStoppingDmp, Record, Rig, RunOptions};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm, learn_dmp, Case, LearnedDmp, Target};
use crate::experiments::studies::perturbation::MakeRig;
use crate::phase_space::config::PsmConfig;
use crate::robot::{Payload, Vec7};

/// How long the arm is held [s].
pub const HOLD_S: [f64; 3] = [0.5, 1.0, 2.0];
/// Where, as a fraction of the demonstration's duration.
pub const AT: [f64; 3] = [0.3, 0.5, 0.7];
/// A demonstrated sample counts as visited when the run passes within this of it [rad]: ten
/// times the PSM's largest time-free distance to the path unheld on the paper's recording and
/// below the distance a cut corner leaves (the DMP's, results/hold.csv).
pub const SKIP_TOL_RAD: f64 = 0.05;
/// The window after the release the torque change is measured over [s].
const AFTER_RELEASE_S: f64 = 0.1;

/// The controllers of the hold study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HoldController {
    /// The PSM (time-invariant).
    Psm,
    /// The DMP, its reference read by the clock.
    Dmp,
    /// The DMP with phase stopping.
    DmpPhaseStopping,
}

impl HoldController {
    /// All, in the order of the table.
    pub const ALL: [HoldController; 3] = [Self::Psm, Self::Dmp, Self::DmpPhaseStopping];

    /// The name in `hold.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Psm => "psm",
            Self::Dmp => "dmp",
            Self::DmpPhaseStopping => "dmp-phase-stopping",
        }
    }

    /// The name in tables.
    pub fn label(self) -> &'static str {
        match self {
            Self::Psm => "PSM",
            Self::Dmp => "DMP",
            Self::DmpPhaseStopping => "DMP, phase stopping",
        }
    }
}

/// One run of the hold study (hold 0: the unheld control).
#[derive(Debug, Clone, Serialize)]
pub struct HoldRow {
    /// How long the arm was held [s] (0: not held).
    pub hold_s: f64,
    /// Where, as a fraction of the demonstration's duration.
    pub at_fraction: f64,
    /// The controller.
    pub controller: HoldController,
    /// Share of the demonstrated path's arc length the run never passes within
    /// [`SKIP_TOL_RAD`] of.
    pub skipped_share: f64,
    /// Largest distance of the held arm from its held pose during the hold [rad].
    pub held_drift_rad: f64,
    /// Distance of the reference from the arm at the release [rad].
    pub lead_at_release_rad: f64,
    /// Largest change of one joint's applied torque between two steps within 0.1 s of the
    /// release (of the whole run when not held) [N m].
    pub torque_jump_nm: f64,
    /// Largest applied torque of any joint over the run [N m].
    pub peak_torque_nm: f64,
    /// Steps with a motor at its effort, summed over joints.
    pub saturations: usize,
    /// Time to goal [s] (none: never reached).
    pub time_to_goal_s: Option<f64>,
    /// Distance to the goal at the end [rad].
    pub final_error_rad: f64,
    /// Share of the arc length of the same controller's unheld run on the same draw (sampled every
    /// [`OWN_PATH_STEP`] steps) that the run never passes within [`SKIP_TOL_RAD`] of: the path
    /// skipped where the demonstrated one is no reference (a plant on which every run is off it).
    pub skipped_own_share: f64,
    /// The draw of the plant it ran on (0 on the committed model, which has one).
    pub trial: usize,
}

/// The unheld run's path is read every this many control steps (10 ms at 1 ms, the recordings'
/// frame interval).
pub const OWN_PATH_STEP: usize = 10;

/// The rows of `demo` learned under `config` (its payload): every hold of `holds_s` x `at`, and
/// the unheld control, for each controller, on the committed model. The PSM is fitted and the DMP
/// learned once and shared by every hold.
pub fn hold(
    demo: &Demonstration,
    config: &PsmConfig,
    holds_s: &[f64],
    at: &[f64],
) -> Result<Vec<HoldRow>, ExperimentError> {
    let kg = config.payload_kg;
    let rig = || Rig::yumi(demo.arm, Payload::new(kg)).map_err(|e| ExperimentError::run("hold study", e.to_string()));
    hold_on(demo, config, (holds_s, at), &rig, 0)
}

/// As [`hold`], every run on a rig from `rig` (draw `trial` of a plant the controller does not
/// know), the PSM fitted and the DMP learned on the controller's model.
pub fn hold_on(
    demo: &Demonstration,
    config: &PsmConfig,
    (holds_s, at): (&[f64], &[f64]),
    rig: MakeRig,
    trial: usize,
) -> Result<Vec<HoldRow>, ExperimentError> {
    let case = Case::with_config("scaption", demo.clone(), config.clone());
    let longest = holds_s.iter().copied().fold(0.0, f64::max);
    let settle = RunOptions::default().settle_s;
    let learn_opts = RunOptions { settle_s: settle + longest, ..RunOptions::default() };
    let probe = rig()?;
    let target = Target::of(&case, &probe.model);
    let believed = config.clone().with_payload(probe.model.payload().mass);
    let fitted = fit_psm(&believed, &probe.model, &target)
        .map_err(|outcome| ExperimentError::run("hold study, PSM fit", outcome.to_string()))?;
    let dmp = learn_dmp(&case, &target, &learn_opts);
    let opts_for = |hold: Option<Hold>| RunOptions {
        settle_s: settle + hold.map_or(0.0, |h| h.duration_s),
        hold,
        ..RunOptions::default()
    };
    // Each controller unheld first: its own path is what a held run of it must take up again.
    let unheld: Vec<Record> = HoldController::ALL
        .par_iter()
        .map(|&ctl| Ok(run_one(ctl, &fitted.0, &dmp, demo.duration(), &mut rig()?, &opts_for(None))))
        .collect::<Result<_, ExperimentError>>()?;
    let own: Vec<Vec<[f64; 7]>> = unheld.iter().map(|r| r.q.iter().step_by(OWN_PATH_STEP).copied().collect()).collect();
    let measure = |c: usize, hold: Option<Hold>, rec: &Record, rig: &Rig| {
        let m = metrics(rec, &rig.model, &target.c.t, &target.c.q, &target.goal, None);
        let skipped_own_share = skipped_share(&rec.q, &own[c], SKIP_TOL_RAD);
        HoldRow { trial, skipped_own_share, ..row(HoldController::ALL[c], hold, demo.duration(), rec, &m, &target.c.q) }
    };
    let mut out: Vec<HoldRow> = unheld.iter().enumerate().map(|(c, rec)| measure(c, None, rec, &probe)).collect();
    let mut settings: Vec<Hold> = Vec::new();
    for &h in holds_s {
        for &a in at {
            settings.push(Hold::stiff(a * demo.duration(), h));
        }
    }
    let rows: Vec<Result<Vec<HoldRow>, ExperimentError>> = settings
        .par_iter()
        .map(|&hold| {
            let mut rig = rig()?;
            let opts = opts_for(Some(hold));
            let mut rows = Vec::new();
            for (c, &ctl) in HoldController::ALL.iter().enumerate() {
                let rec = run_one(ctl, &fitted.0, &dmp, demo.duration(), &mut rig, &opts);
                rows.push(measure(c, Some(hold), &rec, &rig));
            }
            Ok(rows)
        })
        .collect();
    for r in rows {
        out.extend(r?);
    }
    Ok(out)
}

fn run_one(
    ctl: HoldController,
    psm: &crate::phase_space::policy::controller::Psm,
    dmp: &LearnedDmp,
    duration_s: f64,
    rig: &mut Rig,
    opts: &RunOptions,
) -> Record {
    match ctl {
        HoldController::Psm => {
            let mut p = crate::closed_loop::PsmPolicy { controller: psm.controller(), duration: duration_s };
            let (q0, qd0) = psm.start_state();
            run(rig, &mut p, &q0, &qd0, opts)
        }
        HoldController::Dmp => run(rig, &mut dmp.policy.clone(), &dmp.q0, &Vec7::zeros(), opts),
        HoldController::DmpPhaseStopping => {
            run(rig, &mut PhaseStoppingDmp::new(dmp.policy.clone()), &dmp.q0, &Vec7::zeros(), opts)
        }
    }
}

fn row(
    ctl: HoldController,
    hold: Option<Hold>,
    duration_s: f64,
    rec: &Record,
    m: &Metrics,
    q_demo: &[[f64; 7]],
) -> HoldRow {
    let dt = rec.t[1] - rec.t[0];
    let n = rec.t.len();
    let step = |t: f64| ((t / dt).round() as usize).min(n - 1);
    let (held, release) = match hold {
        Some(h) => (step(h.at_s)..step(h.at_s + h.duration_s), step(h.at_s + h.duration_s)),
        None => (0..0, 0),
    };
    let held_drift_rad =
        held.clone().map(|k| (Vec7::from(rec.q[k]) - Vec7::from(rec.q[held.start])).amax()).fold(0.0, f64::max);
    let jump_window = match hold {
        Some(_) => release..step(rec.t[release] + AFTER_RELEASE_S),
        None => 0..n - 1,
    };
    HoldRow {
        hold_s: hold.map_or(0.0, |h| h.duration_s),
        at_fraction: hold.map_or(0.0, |h| h.at_s / duration_s),
        controller: ctl,
        skipped_share: skipped_share(&rec.q, q_demo, SKIP_TOL_RAD),
        held_drift_rad,
        lead_at_release_rad: hold.map_or(0.0, |_| (Vec7::from(rec.q_ref[release]) - Vec7::from(rec.q[release])).norm()),
        torque_jump_nm: torque_jump(&rec.tau, jump_window),
        peak_torque_nm: m.peak_abs_torque.iter().copied().fold(0.0, f64::max),
        saturations: m.saturations,
        time_to_goal_s: m.time_to_goal_s,
        final_error_rad: m.final_error_rad,
        skipped_own_share: 0.0,
        trial: 0,
    }
}

/// Largest change of one joint's torque between consecutive steps in `window` [N m].
fn torque_jump(tau: &[[f64; 7]], window: std::ops::Range<usize>) -> f64 {
    let end = window.end.min(tau.len() - 1);
    (window.start..end).flat_map(|k| (0..7).map(move |j| (tau[k + 1][j] - tau[k][j]).abs())).fold(0.0, f64::max)
}

/// Share of the arc length of the demonstrated path `q_demo` whose samples no pose of `q` comes
/// within `tol` [rad] of: each sample stands for half of each segment it ends.
pub fn skipped_share(q: &[[f64; 7]], q_demo: &[[f64; 7]], tol: f64) -> f64 {
    let v = |p: &[f64; 7]| Vec7::from(*p);
    let visited: Vec<bool> = q_demo.iter().map(|d| q.iter().any(|p| (v(p) - v(d)).norm() < tol)).collect();
    let (mut skipped, mut total) = (0.0, 0.0);
    for j in 1..q_demo.len() {
        let len = (v(&q_demo[j]) - v(&q_demo[j - 1])).norm();
        total += len;
        skipped += 0.5 * len * (f64::from(u8::from(!visited[j - 1])) + f64::from(u8::from(!visited[j])));
    }
    if total > 0.0 {
        skipped / total
    } else {
        0.0
    }
}

/// `hold.csv`.
pub fn hold_csv(rows: &[HoldRow]) -> String {
    let mut s = String::from("hold_s,at_fraction,controller,skipped_share,held_drift_rad,lead_at_release_rad,torque_jump_nm,peak_torque_nm,saturations,time_to_goal_s,final_error_rad,skipped_own_share,trial\n");
    for r in rows {
        s.push_str(&format!(
            "{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{},{},{:?},{:?},{}\n",
            r.hold_s,
            r.at_fraction,
            r.controller.as_str(),
            r.skipped_share,
            r.held_drift_rad,
            r.lead_at_release_rad,
            r.torque_jump_nm,
            r.peak_torque_nm,
            r.saturations,
            r.time_to_goal_s.map_or(String::new(), |t| format!("{t:?}")),
            r.final_error_rad,
            r.skipped_own_share,
            r.trial
        ));
    }
    s
}

/// The table of `hold.csv` (docs/results.md).
pub fn hold_md(rows: &[HoldRow]) -> String {
    let mut s = String::from("| held [s] | at | controller | path skipped | own unheld path skipped | reference ahead at release [rad] | torque jump [N m] | peak [N m] | motor clamps | time to goal [s] |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.1}% | {:.1}% | {:.3} | {:.2} | {:.1} | {} | {} |\n",
            if r.hold_s == 0.0 { "not held".to_string() } else { format!("{}", r.hold_s) },
            if r.hold_s == 0.0 { "-".to_string() } else { format!("{:.0}%", 100.0 * r.at_fraction) },
            r.controller.label(),
            100.0 * r.skipped_share,
            100.0 * r.skipped_own_share,
            r.lead_at_release_rad,
            r.torque_jump_nm,
            r.peak_torque_nm,
            r.saturations,
            r.time_to_goal_s.map_or("never".into(), |t| format!("{t:.2}"))
        ));
    }
    s
}
