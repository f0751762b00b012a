//! `cargo run --release --bin validate`: the harness's checks on the shipped YuMi model.
//!
//! For now (foundation issue) these are the model checks: our rigid-body dynamics against
//! MuJoCo 3.17, finite differences and closed forms, at random states inside the joint limits,
//! both arms, payload 0 and 1 kg. Prints a table (check, worst error, tolerance, pass/fail),
//! writes `results/model_checks.json` and `results/model_checks.md` (or `--out DIR`), and exits
//! non-zero when a check fails. Later issues add the paper's experiments.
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

fn main() -> ExitCode {
    let args = Args::parse();
    let results = match run(&args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("validate: {e}");
            return ExitCode::FAILURE;
        }
    };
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
