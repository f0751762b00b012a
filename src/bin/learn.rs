//! `learn`: one demonstration in, a PSM policy out (the paper's section III, Algorithm 2).
//!
//! ```text
//! cargo run --release --bin learn -- --demo PATH --out DIR [--preset scaption|pour] [--payload KG]
//!     [--torque-limit NM] [--arm left|right] [--config FILE.json] [--set KEY=VALUE ...]
//! cargo run --release --bin learn -- --motion pour --out DIR --preset pour     (synthetic)
//! ```
//!
//! Writes `DIR/policy.json` (the versioned policy the executor reads), `DIR/fit.json` (the fit
//! report: every alternation's objective terms, worst violation, solver statuses and times; the
//! checks of the result), `DIR/config.json` (the configuration used) and `DIR/rollout.csv` (the
//! offline closed loop from the demonstration's start, `t,q1..q7`). An infeasible fit is an error
//! naming the constraint family; nothing is written then.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::correspondence::{correspond, Mapping, Options};
use psm::demo::input::DemoArgs;
use psm::demo::recording::ReadOptions;
use psm::demo::synthetic::HumanArm;
use psm::experiments::error::write_text;
use psm::experiments::ExperimentError;
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::policy::rollout::{rms_by_time, rollout};
use psm::robot::model::{Model, Payload};

/// Learn a PSM from a demonstration.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    #[command(flatten)]
    input: DemoArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Preset: `scaption` (imitate: w^p_1 and w^s_4, 12 cut points) or `pour` (minimise torque and jerk, 6 cut points).
    #[arg(long, default_value = "scaption")]
    preset: String,
    /// A full configuration (JSON, as `config.json` writes it) instead of a preset.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Payload at the end effector [kg].
    #[arg(long)]
    payload: Option<f64>,
    /// Torque limit on every joint [N m].
    #[arg(long)]
    torque_limit: Option<f64>,
    /// How the human arm is mapped onto the robot: `paper` (default: the paper's three markers,
    /// the robot's wrist held still) or `hand` (the wrist joints from the hand's markers where the
    /// recording has them, else as `paper`; docs/correspondence.md).
    #[arg(long, value_enum, default_value_t = Mapping::Paper)]
    mapping: Mapping,
    /// Set a field of the configuration (`KEY=VALUE`, the keys of `sweep --set`, e.g.
    /// `cut_points=7`), after the preset or `--config`; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

fn run(a: &Args) -> Result<(), ExperimentError> {
    let mut cfg = psm::phase_space::config::PsmConfig::from_file_or_preset(a.config.as_deref(), &a.preset)?;
    for kv in &a.set {
        cfg = psm::sweep::grid::set_one(&cfg, kv)
            .map_err(|e| ExperimentError::flag(format!("--set {kv}"), e.to_string()))?;
    }
    let cfg = cfg.with_flags(a.payload, a.torque_limit)?;
    let demo = a.input.load(ReadOptions::default(), &HumanArm::default())?;
    let model = Model::yumi(demo.arm)?.with_payload(Payload::new(cfg.payload_kg))?;
    let c = correspond(&model, &demo, &Options { mapping: a.mapping, ..Options::default() });
    let (mut policy, report) = fit(&model, &c.t, &c.q, &cfg)
        .map_err(|source| ExperimentError::Fit { what: demo.source.display().to_string(), source })?;
    policy.arm = Some(demo.arm);
    let (q0, qd0) = policy.start_state();
    let r = rollout(&policy, q0, qd0, 0.001, 3.0 * demo.duration(), None);
    let mut csv = String::from("t,q1,q2,q3,q4,q5,q6,q7\n");
    for (t, q) in r.t.iter().zip(&r.q).step_by(10) {
        csv.push_str(&format!("{t:?},{}\n", q.iter().map(|v| format!("{v:?}")).collect::<Vec<_>>().join(",")));
    }
    let fit_json = serde_json::json!({
        "demo": demo.source.display().to_string(),
        "synthetic": demo.synthetic,
        "arm": demo.arm,
        "mapping": a.mapping,
        "status": report.status(),
        "report": report,
        "rollout": { "time_to_goal_s": r.time_to_goal_s, "final_error_rad": r.final_error_rad, "rms_by_time_rad": rms_by_time(&r, &c.t, &c.q), "demo_duration_s": demo.duration() },
    });
    let write = |name: &str, text: &str| write_text(&a.out.join(name), text);
    write("policy.json", &policy.to_json())?;
    write("fit.json", &serde_json::to_string_pretty(&fit_json).expect("serialisable"))?;
    write("config.json", &serde_json::to_string_pretty(&cfg).expect("serialisable"))?;
    write("rollout.csv", &csv)?;
    let synthetic = if demo.synthetic { " (synthetic)" } else { "" };
    println!(
        "{}{synthetic}: {} sub-movements, {}, {:.1} ms ({:.1} ms assembling, {:.1} ms in Clarabel); offline closed loop: goal at {:?} s (demo {:.2} s), RMS {:.4} rad",
        demo.source.display(), report.sub_movements.len(), report.status(), report.seconds * 1e3, report.assembly_s * 1e3, report.solve_s * 1e3, r.time_to_goal_s, demo.duration(), rms_by_time(&r, &c.t, &c.q)
    );
    Ok(())
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("learn: {e}");
            ExitCode::FAILURE
        }
    }
}
