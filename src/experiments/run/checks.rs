//! The checks `validate` prints besides the model checks: the shipped recordings intact, every
//! PSM fit of the corpus and of the synthetic motions solved with its constraints held and its
//! offline closed loop at the goal, and every MuJoCo run at its goal within the limit it was
//! fitted with.
use rayon::prelude::*;

use super::case::{fit_psm_reported, Case, FitOutcome, RunSummary, Target};
use super::run_key::Controller;
use crate::closed_loop::rig::controller_model;
use crate::closed_loop::GOAL_TOL_RAD;
use crate::demo::recording::{read, ReadOptions};
use crate::demo::synthetic::{HumanArm, Motion};
use crate::demo::{corpus, input, Demonstration};
use crate::experiments::error::ExperimentError;
use crate::mujoco::checks::CheckResult;
use crate::phase_space::policy::rollout::{rms_by_time, rollout};
use crate::robot::Payload;

/// Largest constraint residual accepted of a fit's result (its verification at the samples).
pub const FIT_RESIDUAL_TOL: f64 = 1e-7;

/// One fit's figures.
struct FitFigures {
    /// Worst constraint residual of the result at the samples.
    worst_residual: f64,
    /// The offline closed loop's RMS by time against the demonstration [rad].
    rms_by_time_rad: f64,
    /// Solved, and the offline closed loop at its goal.
    reached: bool,
}

/// The fit of `d` under `preset` with no payload, as the corpus run makes it (its case at 0 kg, on
/// the controller's model), so the corpus shares it ([`super::fit_memo`]).
fn fit_one(d: &Demonstration, preset: &str) -> Result<FitFigures, ExperimentError> {
    let case = Case::new(preset, d.clone(), 0.0, None)?;
    let model = controller_model(d.arm, Payload::new(0.0), "payload")?;
    let target = Target::of(&case, &model);
    let (policy, rep) = match fit_psm_reported(&case.config, &model, &target) {
        (Ok((policy, _)), Some(rep)) => (policy, rep),
        (Err(outcome), _) => {
            return Err(ExperimentError::Run { what: d.source.display().to_string(), message: outcome.to_string() })
        }
        (Ok(_), None) => unreachable!("a fitted policy comes with its report"),
    };
    let worst = rep.sub_movements.iter().map(|s| s.verification.worst_residual()).fold(0.0, f64::max);
    let (q0, qd0) = policy.start_state();
    let r = rollout(&policy, q0, qd0, 0.001, 3.0 * d.duration(), None);
    let reached = r.time_to_goal_s.is_some() && r.final_error_rad < GOAL_TOL_RAD && rep.status().is_solved();
    Ok(FitFigures { worst_residual: worst, rms_by_time_rad: rms_by_time(&r, &target.c.t, &target.c.q), reached })
}

/// The demonstrations of the fit checks, with their group; what could not be read is listed.
fn fit_demos() -> (Vec<(&'static str, Demonstration)>, Vec<String>) {
    let (mut demos, mut errors) = (Vec::new(), Vec::new());
    match corpus::vicon_files(Some("m10")) {
        Err(e) => errors.push(e.to_string()),
        Ok(files) => {
            for f in files {
                match read(&f, &ReadOptions::default()) {
                    Ok(d) => demos.push(("UI-PRMD scaption", d)),
                    Err(e) => errors.push(e.to_string()),
                }
            }
        }
    }
    for m in Motion::ALL {
        match input::load(None, Some(m), &ReadOptions::default(), &HumanArm::default()) {
            Ok(d) => demos.push(("synthetic", d)),
            Err(e) => errors.push(e.to_string()),
        }
    }
    (demos, errors)
}

/// PSM fits (Algorithm 2) on every UI-PRMD scaption recording in `data/` and every synthetic
/// motion, with both presets: solved, the worst constraint residual of the results, the offline
/// closed loop reaching its goal. In parallel (rayon), with a progress bar on a terminal. The
/// first row checks the recordings themselves.
pub fn fit_checks() -> Vec<CheckResult> {
    let (demos, read_errors) = fit_demos();
    let jobs: Vec<(usize, &str)> = (0..demos.len()).flat_map(|i| [(i, "scaption"), (i, "pour")]).collect();
    let bar = indicatif::ProgressBar::new(jobs.len() as u64).with_message("PSM fits");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"),
    );
    let outcomes: Vec<Result<FitFigures, ExperimentError>> = jobs
        .par_iter()
        .map(|&(i, preset)| {
            let out = fit_one(&demos[i].1, preset);
            bar.inc(1);
            out
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = vec![recordings_check(read_errors)];
    for group in ["UI-PRMD scaption", "synthetic"] {
        for preset in ["scaption", "pour"] {
            let mine: Vec<(&Demonstration, &Result<FitFigures, ExperimentError>)> = jobs
                .iter()
                .zip(&outcomes)
                .filter(|((i, p), _)| *p == preset && demos[*i].0 == group)
                .map(|((i, _), o)| (&demos[*i].1, o))
                .collect();
            rows.push(fit_group_check(group, preset, &mine));
        }
    }
    rows
}

fn fit_group_check(
    group: &str,
    preset: &str,
    mine: &[(&Demonstration, &Result<FitFigures, ExperimentError>)],
) -> CheckResult {
    let failed: Vec<String> = mine
        .iter()
        .filter_map(|(d, o)| match o {
            Err(e) => Some(e.to_string()),
            Ok(FitFigures { reached: false, .. }) => {
                Some(format!("{}: not Solved or goal not reached", d.source.display()))
            }
            _ => None,
        })
        .collect();
    let worst = mine.iter().filter_map(|(_, o)| o.as_ref().ok().map(|r| r.worst_residual)).fold(0.0, f64::max);
    let mut rms: Vec<f64> = mine.iter().filter_map(|(_, o)| o.as_ref().ok().map(|r| r.rms_by_time_rad)).collect();
    rms.sort_by(f64::total_cmp);
    let median = rms.get(rms.len() / 2).copied().unwrap_or(f64::NAN);
    CheckResult {
        name: format!("PSM fit, {preset} preset, {} {group} demos: solved, constraints, goal", mine.len()),
        worst,
        tolerance: FIT_RESIDUAL_TOL,
        passed: failed.is_empty() && worst <= FIT_RESIDUAL_TOL && !mine.is_empty(),
        samples: mine.len(),
        unit: "constraint residual".into(),
        detail: if failed.is_empty() {
            format!(
                "offline closed loop RMS by time: median {median:.3} rad, worst {:.3} rad",
                rms.last().copied().unwrap_or(f64::NAN)
            )
        } else {
            failed.join("; ")
        },
        open: false,
    }
}

/// The shipped recordings: every file matches `data/ui-prmd/SHA256SUMS` and every recording the
/// checks need reads (`read_errors`: those that did not).
pub fn recordings_check(read_errors: Vec<String>) -> CheckResult {
    use corpus::{repo_root, verify_manifest, UI_PRMD_MANIFEST, UI_PRMD_VICON};
    let (checked, mut problems) =
        match verify_manifest(&repo_root().join(UI_PRMD_MANIFEST), &repo_root().join(UI_PRMD_VICON)) {
            Ok(n) => (n, Vec::new()),
            Err(p) => (0, p.iter().map(|p| p.to_string()).collect()),
        };
    problems.extend(read_errors);
    CheckResult {
        name: format!("recordings in {UI_PRMD_VICON}: SHA-256 as in {UI_PRMD_MANIFEST}, every scaption file read"),
        worst: problems.len() as f64,
        tolerance: 0.0,
        passed: problems.is_empty() && checked > 0,
        samples: checked,
        unit: "files".into(),
        detail: if problems.is_empty() { format!("{checked} files") } else { problems.join("; ") },
        open: false,
    }
}

/// Checks of experiment rows: each run reaches its goal; a PSM holds the torque limit it was
/// fitted with; a fit without a run ended with a named infeasibility, not another failure.
pub fn run_checks(rows: &[RunSummary]) -> Vec<CheckResult> {
    let mut checks = Vec::new();
    for r in rows {
        let Some(m) = &r.metrics else {
            let named = matches!(&r.fit, FitOutcome::Infeasible { families, .. } if !families.is_empty());
            checks.push(CheckResult {
                name: format!("{}: fit infeasible, constraint family named", r.run),
                worst: 0.0,
                tolerance: 0.0,
                passed: named,
                samples: 1,
                unit: "".into(),
                detail: r.fit.to_string(),
                open: false,
            });
            continue;
        };
        let reached = m.time_to_goal_s.is_some() && m.final_error_rad < GOAL_TOL_RAD;
        checks.push(CheckResult {
            name: format!("MuJoCo run {}: reaches its goal", r.run),
            worst: m.final_error_rad,
            tolerance: GOAL_TOL_RAD,
            passed: reached,
            samples: 1,
            unit: "rad".into(),
            detail: format!("time to goal {:?} s", m.time_to_goal_s),
            open: false,
        });
        if let (true, Some(held)) = (r.controller == Controller::Psm, m.limit_held) {
            let excess = m.worst_violation.map_or(0.0, |w| w.0);
            checks.push(CheckResult {
                name: format!("MuJoCo run {}: fitted torque limit held", r.run),
                worst: excess,
                tolerance: 0.0,
                passed: held,
                samples: 1,
                unit: "N m over".into(),
                detail: format!("{:?}", m.worst_violation),
                open: false,
            });
        }
    }
    checks
}
