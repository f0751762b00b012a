//! `cargo run --release --bin validate`: the harness's checks on the shipped YuMi model.
//!
//! For now: the model checks (our rigid-body dynamics against MuJoCo 3.17, finite differences and
//! closed forms, at random states inside the joint limits, both arms, payload 0 and 1 kg) and the
//! PSM fits (every UI-PRMD scaption file in data/ and every synthetic motion, both presets:
//! solved, constraints held, the offline closed loop reaching its goal). Prints a table (check,
//! worst error, tolerance, pass/fail), writes `results/model_checks.json` and
//! `results/model_checks.md` (or `--out DIR`); then the paper's experiments in MuJoCo
//! (`results/summary.json`, `report.md`, `plots/`, `trajectories/`, `mcap/`; docs/results.md).
//! Exits non-zero when a check fails. A progress bar shows on a terminal.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::checks::{self, CheckResult};
use psm::model::{Arm, Model, Payload};

/// Run the harness's validation.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// Random states per check and arm and payload.
    #[arg(long, default_value_t = 1000)]
    states: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 20261213)]
    seed: u64,
    /// Folder for the reports.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run one case instead of the default set: this recording (UI-PRMD or the documented CSV).
    #[arg(long)]
    demo: Option<PathBuf>,
    /// One case: the preset (`scaption` imitates, `pour` minimises torque and jerk); without
    /// --demo, also the synthetic motion of that name.
    #[arg(long)]
    motion: Option<String>,
    /// One case: payload [kg].
    #[arg(long, default_value_t = 0.0)]
    payload: f64,
    /// One case: torque limit imposed in the PSM fit [N m].
    #[arg(long)]
    torque_limit: Option<f64>,
    /// One case: the human arm to take from the recording.
    #[arg(long, value_enum)]
    arm: Option<Arm>,
}

fn run(args: &Args) -> Result<Vec<CheckResult>, psm::error::ModelError> {
    use mujoco_rs::mujoco_c::mjtIntegrator;
    let mut all = Vec::new();
    let n = args.states;
    for arm in Arm::BOTH {
        // Agreement of names, order, axes, origins, limits, masses, COMs, inertias.
        for mass in [0.0, 1.0] {
            let p = Payload::new(mass);
            let (model, sim) = checks::setup(arm, p)?;
            let worst = sim.check_agreement(arm, &model, checks::tol::MJCF_AGREEMENT)?;
            all.push(CheckResult {
                name: format!("URDF vs compiled MJCF ({arm}, {mass} kg)"),
                worst,
                tolerance: checks::tol::MJCF_AGREEMENT,
                passed: true,
                samples: 1,
                unit: "SI, abs".into(),
                detail: "names, order, axes, origins, limits, motors, masses, COMs, inertias".into(),
            });
            let seed = args.seed ^ (mass as u64) ^ ((arm == Arm::Left) as u64) << 8;
            all.push(checks::fk_vs_mujoco(arm, p, n, seed)?);
            all.push(checks::mass_matrix_vs_mujoco(arm, p, n, seed + 1)?);
            all.extend(checks::inverse_dynamics_vs_mujoco(arm, p, n, seed + 2)?);
            let m = Model::yumi(arm)?.with_payload(p).expect("valid");
            all.push(checks::crba_vs_rnea(&m, n, seed + 3));
            all.push(checks::jacobian_vs_finite_differences(&m, n / 10, seed + 4));
            all.push(checks::gravity_compensation_holds(arm, p, 5, 2.0, seed + 5)?);
        }
        all.push(checks::payload_change_vs_mujoco(arm, 1.0, n, args.seed + 6)?);
        for (name, integrator, min_order) in [
            ("RK4", mjtIntegrator::mjINT_RK4, checks::tol::ENERGY_ORDER_RK4),
            ("Euler", mjtIntegrator::mjINT_EULER, checks::tol::ENERGY_ORDER_EULER),
        ] {
            let d = checks::energy_drift(arm, Payload::new(1.0), integrator, 5, 1.0, args.seed + 7)?;
            // Reported as the shortfall of the observed order below the accepted one.
            all.push(CheckResult {
                name: format!("energy drift, free fall 1 s, {name} ({arm}, 1 kg): order {:.2}", d.order),
                worst: (min_order - d.order).max(0.0),
                tolerance: 0.0,
                passed: d.order >= min_order,
                samples: 5,
                unit: "order shortfall".into(),
                detail: format!("relative drift {:.2e} at 1 ms, {:.2e} at 0.5 ms", d.drift, d.drift_half_step),
            });
        }
    }
    Ok(all)
}

/// PSM fits (Algorithm 2) on every UI-PRMD scaption file in data/ and every synthetic motion, with
/// both presets: status, the worst constraint residual of the results, and the offline closed
/// loop reaching its goal. Runs on both cores.
fn psm_checks() -> Vec<CheckResult> {
    use psm::correspondence::{correspond, Options};
    use psm::phase_space::{algorithm2::fit, config::PsmConfig, rollout};
    use psm::synthetic::{HumanArm, Motion};
    use psm::uiprmd::{read, ReadOptions};
    let mut demos: Vec<(String, psm::demo::Demonstration)> = Vec::new();
    // A recording that cannot be listed or read fails the check below, never silently shrinks it.
    let mut read_errors = Vec::new();
    match psm::corpus::vicon_files(Some("m10")) {
        Err(e) => read_errors.push(e),
        Ok(files) => {
            for f in files {
                match read(&f, &ReadOptions::default()) {
                    Ok(d) => demos.push(("UI-PRMD scaption".into(), d)),
                    Err(e) => read_errors.push(e.to_string()),
                }
            }
        }
    }
    for m in Motion::ALL {
        if let Ok(d) = psm::input::load(None, Some(m), &ReadOptions::default(), &HumanArm::default()) {
            demos.push(("synthetic".into(), d));
        }
    }
    let jobs: Vec<(usize, &str)> = (0..demos.len()).flat_map(|i| [(i, "scaption"), (i, "pour")]).collect();
    // Progress on a terminal only (indicatif draws nothing when stderr is not one).
    let bar = indicatif::ProgressBar::new(jobs.len() as u64).with_message("PSM fits");
    bar.set_style(indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"));
    let bar = &bar;
    let outcomes: Vec<(usize, &str, Result<(f64, f64, bool), String>)> = std::thread::scope(|scope| {
        let chunks: Vec<_> = jobs.chunks(jobs.len().div_ceil(2).max(1)).collect();
        let handles: Vec<_> = chunks.into_iter().map(|chunk| {
            let demos = &demos;
            scope.spawn(move || {
                chunk.iter().map(|&(i, preset)| {
                    let d = &demos[i].1;
                    let out = (|| {
                        let model = Model::yumi(d.arm).map_err(|e| e.to_string())?;
                        let c = correspond(&model, d, &Options::default());
                        let cfg = PsmConfig::preset(preset).map_err(|e| e.to_string())?;
                        let (policy, rep) = fit(&model, &c.t, &c.q, &cfg).map_err(|e| format!("{}: {e}", d.source.display()))?;
                        let worst = rep.sub_movements.iter().map(|s| {
                            let v = &s.verification;
                            v.joint_limit_samples.max(0.0).max(v.continuity).max(v.boundary).max(v.final_energy).max(if v.min_energy > 0.0 { 0.0 } else { 1.0 })
                        }).fold(0.0, f64::max);
                        let (q0, qd0) = policy.start_state();
                        let r = rollout::rollout(&policy, q0, qd0, 0.001, 3.0 * d.duration(), None);
                        let reached = r.time_to_goal_s.is_some() && r.final_error_rad < 1e-2 && rep.status() == "Solved";
                        Ok((worst, rollout::rms_by_time(&r, &c.t, &c.q), reached))
                    })();
                    bar.inc(1);
                    (i, preset, out)
                }).collect::<Vec<_>>()
            })
        }).collect();
        handles.into_iter().flat_map(|h| h.join().expect("worker")).collect()
    });
    bar.finish_and_clear();
    let mut rows = vec![recordings_check(read_errors)];
    for group in ["UI-PRMD scaption", "synthetic"] {
        for preset in ["scaption", "pour"] {
            let mine: Vec<_> = outcomes.iter().filter(|(i, p, _)| *p == preset && demos[*i].0 == group).collect();
            let failed: Vec<String> = mine.iter().filter_map(|(i, _, o)| match o {
                Err(e) => Some(e.clone()),
                Ok((_, _, false)) => Some(format!("{}: not Solved or goal not reached", demos[*i].1.source.display())),
                _ => None,
            }).collect();
            let worst = mine.iter().filter_map(|(_, _, o)| o.as_ref().ok().map(|r| r.0)).fold(0.0, f64::max);
            let mut rms: Vec<f64> = mine.iter().filter_map(|(_, _, o)| o.as_ref().ok().map(|r| r.1)).collect();
            rms.sort_by(f64::total_cmp);
            let median = rms.get(rms.len() / 2).copied().unwrap_or(f64::NAN);
            rows.push(CheckResult {
                name: format!("PSM fit, {preset} preset, {} {group} demos: solved, constraints, goal", mine.len()),
                worst,
                tolerance: 1e-7,
                passed: failed.is_empty() && worst <= 1e-7 && !mine.is_empty(),
                samples: mine.len(),
                unit: "constraint residual".into(),
                detail: if failed.is_empty() { format!("offline closed loop RMS by time: median {median:.3} rad, worst {:.3} rad", rms.last().copied().unwrap_or(f64::NAN)) } else { failed.join("; ") },
            });
        }
    }
    rows
}

/// The shipped recordings: every file matches `data/ui-prmd/SHA256SUMS` and every scaption file
/// reads (`read_errors`: the files that did not).
fn recordings_check(read_errors: Vec<String>) -> CheckResult {
    use psm::corpus::{repo_root, verify_manifest, UI_PRMD_MANIFEST, UI_PRMD_VICON};
    let (checked, mut problems) = match verify_manifest(&repo_root().join(UI_PRMD_MANIFEST), &repo_root().join(UI_PRMD_VICON)) {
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
    }
}

/// One case on any input (`--demo`, `--motion`, ...): fit, both controllers in MuJoCo, reports.
fn single_case(args: &Args) -> Result<Vec<CheckResult>, String> {
    use psm::closed_loop::RunOptions;
    use psm::experiments::{report, run_case, Case};
    use psm::synthetic::HumanArm;
    use psm::uiprmd::ReadOptions;
    let motion = args.motion.clone().unwrap_or_else(|| "scaption".into());
    let preset = if motion == "pour" { "pour" } else { "scaption" };
    let synthetic = match &args.demo {
        Some(_) => None,
        None => Some(psm::input::synthetic_motion(&motion)?),
    };
    let demo = psm::input::load(args.demo.as_deref(), synthetic, &ReadOptions { arm: args.arm, ..Default::default() }, &HumanArm::default()).map_err(|e| e.to_string())?;
    if !(args.payload >= 0.0 && args.payload.is_finite()) {
        return Err(format!("--payload {}: must be a mass >= 0 kg", args.payload));
    }
    let case = Case { motion: preset.into(), preset: None, demo, payload_kg: args.payload, torque_limit_nm: args.torque_limit, push: None };
    let rows = run_case(&case, &RunOptions::default(), &args.out);
    let json = serde_json::to_string_pretty(&serde_json::json!({ "format": "psm-validate-summary", "version": 1, "runs": rows })).expect("serialisable");
    psm::io::write_atomic(&args.out.join("summary.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    psm::io::write_atomic(&args.out.join("report.md"), report(&rows, &case.demo.source.display().to_string()).as_bytes()).map_err(|e| e.to_string())?;
    Ok(run_checks(&rows))
}

/// Checks of experiment rows: each run reaches its goal; a PSM holds the torque limit it was
/// fitted with.
fn run_checks(rows: &[psm::experiments::RunSummary]) -> Vec<CheckResult> {
    let mut checks = Vec::new();
    for r in rows {
        match &r.metrics {
            // No run: the fit must have ended with a named infeasibility, not another failure.
            None => checks.push(CheckResult { name: format!("{}: fit infeasible, constraint family named", r.run), worst: 0.0, tolerance: 0.0, passed: r.fit_status.starts_with("infeasible") && r.fit_status.contains("(eq"), samples: 1, unit: "".into(), detail: r.fit_status.clone() }),
            Some(m) => {
                let reached = m.time_to_goal_s.is_some() && m.final_error_rad < 1e-2;
                checks.push(CheckResult { name: format!("MuJoCo run {}: reaches its goal", r.run), worst: m.final_error_rad, tolerance: 1e-2, passed: reached, samples: 1, unit: "rad".into(), detail: format!("time to goal {:?} s", m.time_to_goal_s) });
                if r.controller == "psm" {
                    if let Some(held) = m.limit_held {
                        let excess = m.worst_violation.map_or(0.0, |w| w.0);
                        checks.push(CheckResult { name: format!("MuJoCo run {}: fitted torque limit held", r.run), worst: excess, tolerance: 0.0, passed: held, samples: 1, unit: "N m over".into(), detail: format!("{:?}", m.worst_violation) });
                    }
                }
            }
        }
    }
    checks
}

/// The paper's experiments in MuJoCo: writes summary.json, report.md and trajectories/ under
/// `out`, and returns the checks (each run reaches its goal; a PSM holds the torque limit it was
/// fitted with).
fn experiments(out: &std::path::Path) -> Result<Vec<CheckResult>, String> {
    use psm::closed_loop::RunOptions;
    use psm::experiments::{report, run_case, Case};
    use psm::synthetic::{HumanArm, Motion};
    use psm::uiprmd::{read, ReadOptions};
    let scaption = read(&psm::corpus::vicon(psm::corpus::DEFAULT_SCAPTION), &ReadOptions::default()).map_err(|e| e.to_string())?;
    let pour = psm::input::load(None, Some(Motion::Pour), &ReadOptions::default(), &HumanArm::default()).map_err(|e| e.to_string())?;
    let mut cases = Vec::new();
    for kg in [0.0, 1.0] {
        cases.push(Case { motion: "scaption".into(), preset: None, demo: scaption.clone(), payload_kg: kg, torque_limit_nm: None, push: None });
        cases.push(Case { motion: "pour".into(), preset: None, demo: pour.clone(), payload_kg: kg, torque_limit_nm: None, push: None });
    }
    // Perturbation: a downward push on the payload mid-motion; both controllers must still reach the goal.
    let push = psm::closed_loop::Push { at_s: 0.4 * scaption.duration(), duration_s: 0.05, force: [0.0, 0.0, -60.0] };
    cases.push(Case { motion: "scaption".into(), preset: None, demo: scaption.clone(), payload_kg: 0.0, torque_limit_nm: None, push: Some(push) });
    // The paper's 16 N m case. With the imitation preset our Algorithm 2 finds no feasible fit
    // (the demonstrated path needs 22 N m of static torque at 1 kg): the fit's error is reported.
    cases.push(Case { motion: "scaption".into(), preset: None, demo: scaption.clone(), payload_kg: 1.0, torque_limit_nm: Some(16.0), push: None });
    // A fitted limit in the physics: the torque-minimising pouring PSM fitted to 16 N m at 1 kg
    // (the learner's model with Coriolis) must hold 16 N m in MuJoCo; the DMP breaks it.
    cases.push(Case { motion: "pour".into(), preset: None, demo: pour.clone(), payload_kg: 1.0, torque_limit_nm: Some(16.0), push: None });
    let opts = RunOptions::default();
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("MuJoCo experiments");
    bar.set_style(indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"));
    let rows: Vec<_> = cases.iter().flat_map(|c| {
        let r = run_case(c, &opts, out);
        bar.inc(1);
        r
    }).collect();
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&serde_json::json!({ "format": "psm-validate-summary", "version": 1, "runs": rows })).expect("serialisable");
    psm::io::write_atomic(&out.join("summary.json"), json.as_bytes()).map_err(|e| e.to_string())?;
    let name = psm::corpus::DEFAULT_SCAPTION.to_string();
    psm::io::write_atomic(&out.join("report.md"), report(&rows, &name).as_bytes()).map_err(|e| e.to_string())?;
    // The repository's own results: its documents show the same Table III.
    let root = psm::corpus::repo_root();
    if out.canonicalize().ok() == root.join("results").canonicalize().ok() {
        let table = psm::experiments::table_iii(&rows);
        for doc in ["README.md", "docs/results.md"] {
            psm::io::replace_marked_block(&root.join(doc), "table-iii", &table)?;
        }
    }
    Ok(run_checks(&rows))
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.demo.is_some() || args.motion.is_some() {
        return match single_case(&args) {
            Ok(results) => finish(&args, results),
            Err(e) => {
                eprintln!("validate: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let mut results = match run(&args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("validate: {e}");
            return ExitCode::FAILURE;
        }
    };
    results.extend(psm_checks());
    match experiments(&args.out) {
        Ok(c) => results.extend(c),
        Err(e) => {
            eprintln!("validate: experiments: {e}");
            return ExitCode::FAILURE;
        }
    }
    finish(&args, results)
}

/// Prints the table, writes the check reports, and gives the exit code.
fn finish(args: &Args, results: Vec<CheckResult>) -> ExitCode {
    let mut md = String::from("| check | samples | worst | tolerance | unit | result | detail |\n|---|---|---|---|---|---|---|\n");
    println!("{:<72} {:>7} {:>10} {:>10}  result", "check", "samples", "worst", "tolerance");
    for r in &results {
        let verdict = if r.passed { "pass" } else { "FAIL" };
        println!("{:<72} {:>7} {:>10.2e} {:>10.1e}  {verdict}", r.name, r.samples, r.worst, r.tolerance);
        md.push_str(&format!("| {} | {} | {:.2e} | {:.1e} | {} | {} | {} |\n", r.name, r.samples, r.worst, r.tolerance, r.unit, verdict, r.detail));
    }
    let failed = results.iter().filter(|r| !r.passed).count();
    println!("{} passed, {} failed", results.len() - failed, failed);
    if let Err(e) = write_reports(&args.out, &results, &md) {
        eprintln!("validate: cannot write reports to {}: {e}", args.out.display());
        return ExitCode::FAILURE;
    }
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Writes each report to a temporary file, then renames it: never a half-written result.
fn write_reports(out: &std::path::Path, results: &[CheckResult], md: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(out)?;
    let json = serde_json::to_string_pretty(&serde_json::json!({ "model_checks": results })).expect("serialisable");
    for (name, text) in [("model_checks.json", json.as_str()), ("model_checks.md", md)] {
        let path = out.join(name);
        let tmp = out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, &path)?;
    }
    Ok(())
}
