//! `sweep`: a grid of cases over PSM config fields, each fitted afresh and run closed-loop in
//! MuJoCo with PSM and DMP; parallel, resumable, shardable (docs/sweeps.md).
//!
//! ```text
//! cargo run --release --bin sweep -- --motion scaption --payload 0:2:0.05 [--torque-limit 16]
//!     [--demo PATH] [--set key=v1,v2 | key=a:b:step]... [--threads N] [--shard i/n] --out DIR
//! cargo run --release --bin sweep -- merge DIR1 DIR2 ... --out DIR
//! ```
//!
//! Writes `DIR/cases/<key>.json` per case (atomically; a rerun skips them), then `DIR/sweep.csv`
//! (one row per case and controller), `DIR/sweep.svg` and `DIR/report.md`.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use psm::demo::recording::ReadOptions;
use psm::demo::synthetic::HumanArm;
use psm::error::ConfigError;
use psm::experiments::ExperimentError;
use psm::robot::model::Arm;
use psm::sweep::{merge, parse_set, parse_shard, run, Axis, Spec, SweepError};

/// Sweep studies over config fields: PSM and DMP in MuJoCo per case.
#[derive(Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand)]
enum Command {
    /// Join the case files of shard directories into one sweep (every case once, exactly).
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory of the merged sweep.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// The motion: its preset (`scaption` imitates, `pour` minimises torque and jerk) and, without
    /// --demo, the synthetic motion performed.
    #[arg(long, default_value = "scaption")]
    motion: String,
    /// A recording (UI-PRMD .txt/.txt.gz, C3D, TRC or the correspondence CSV) instead of the
    /// synthetic motion.
    #[arg(long)]
    demo: Option<PathBuf>,
    /// The human arm to take from the recording.
    #[arg(long, value_enum)]
    arm: Option<Arm>,
    /// How to read a marker file (--demo).
    #[command(flatten)]
    read: psm::demo::input::MarkerArgs,
    /// A full PSM configuration (JSON, as `learn` writes it) instead of the motion's preset.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Payloads [kg]: `a:b:step` or `v1,v2,...` (shorthand for --set payload_kg=...).
    #[arg(long)]
    payload: Option<String>,
    /// Torque limit(s) imposed in the fit [N m]: one value, a list, a range, or `none`
    /// (shorthand for --set constraints.torque_limit=...).
    #[arg(long)]
    torque_limit: Option<String>,
    /// Another axis: `key=v1,v2,...` or `key=a:b:step` (repeatable; keys as `--set help=1` lists).
    #[arg(long = "set")]
    set: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Run slice i of n (cases with index % n == i), e.g. a Slurm array task: `--shard $SLURM_ARRAY_TASK_ID/$N`.
    #[arg(long)]
    shard: Option<String>,
    /// Seconds each run goes on after the motion's nominal end.
    #[arg(long, default_value_t = 3.0)]
    settle: f64,
    /// Output directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Judge the runs on this task too (`pour`: maps the hand; the recording needs hand markers).
    /// Default: `pour` for the synthetic pour, none otherwise.
    #[arg(long, value_enum)]
    task: Option<psm::experiments::task::Task>,
}

fn run_sweep(a: &RunArgs) -> Result<(), SweepError> {
    let out = a.out.clone().ok_or_else(|| {
        ExperimentError::flag("--out", "DIR is required (where the case files, sweep.csv, plots and report go)")
    })?;
    let base = psm::phase_space::config::PsmConfig::from_file_or_preset(a.config.as_deref(), &a.motion)
        .map_err(|e| match (&a.config, e) {
            (None, ConfigError::Input(source)) => ConfigError::Flag { flag: format!("--motion {}", a.motion), source },
            (_, e) => e,
        })
        .map_err(ExperimentError::from)?;
    let mut sets: Vec<String> = Vec::new();
    if let Some(p) = &a.payload {
        sets.push(format!("payload_kg={p}"));
    }
    if let Some(t) = &a.torque_limit {
        sets.push(format!("constraints.torque_limit={t}"));
    }
    sets.extend(a.set.iter().cloned());
    let axes: Vec<Axis> = sets.iter().map(|s| parse_set(s, &base)).collect::<Result<_, _>>()?;
    if axes.is_empty() {
        return Err(SweepError::BadValues {
            arg: "(none)".into(),
            message: "nothing to sweep: give --payload, --torque-limit or --set key=values".into(),
        });
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?.unwrap_or((0, 1));
    let synthetic = match &a.demo {
        Some(_) => None,
        None => Some(psm::demo::input::synthetic_motion(&a.motion).map_err(ExperimentError::from)?),
    };
    let demo = psm::demo::input::load(
        a.demo.as_deref(),
        synthetic,
        &a.read.apply(a.arm, ReadOptions::default()).map_err(ExperimentError::from)?,
        &HumanArm::default(),
    )
    .map_err(ExperimentError::from)?;
    if !(a.settle >= 0.0 && a.settle.is_finite()) {
        return Err(ExperimentError::flag(format!("--settle {}", a.settle), "must be >= 0 s").into());
    }
    let demo_name = match &a.demo {
        Some(p) => psm::demo::corpus::recording_name(p),
        None => format!("synthetic:{}", a.motion),
    };
    let task = psm::experiments::task::Task::of_input(a.task, synthetic, &demo)?;
    let spec = Spec {
        motion: a.motion.clone(),
        demo_name,
        demo_sha256: psm::sweep::demo_sha256(&demo),
        arm: demo.arm.to_string(),
        base,
        axes,
        settle_s: a.settle,
        task,
    };
    let threads = a.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let t0 = std::time::Instant::now();
    let o = run(&spec, &demo, &out, threads, shard)?;
    eprintln!(
        "sweep: {} cases in the grid, {} in shard {}/{}: {} run, {} already done ({:.1} s, {threads} threads); {} written",
        o.grid, o.shard, shard.0, shard.1, o.ran, o.skipped, t0.elapsed().as_secs_f64(), out.join("sweep.csv").display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Some(Command::Merge { dirs, out }) => merge(dirs, out).map(|(n, missing)| {
            eprintln!(
                "sweep merge: {n} cases into {}{}",
                out.display(),
                if missing > 0 { format!("; {missing} cases of the grid not in any shard") } else { String::new() }
            );
        }),
        None => run_sweep(&cli.run),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sweep: {e}");
            ExitCode::FAILURE
        }
    }
}
