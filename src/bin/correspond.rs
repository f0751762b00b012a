//! `correspond`: a human demonstration in, robot joint trajectories out (the paper's
//! correspondence, eq. 1 / Algorithm 1).
//!
//! ```text
//! cargo run --release --bin correspond -- --demo PATH --out DIR [--arm left|right] [--solver fast|paper] [--mapping hand|paper]
//! cargo run --release --bin correspond -- --motion scaption --out DIR      (synthetic)
//! ```
//!
//! Writes `DIR/q.csv` (`t,q1,...,q7`, rad, kinematic order), `DIR/frames.csv` (per-frame axis
//! errors, hand orientation error, iterations, limit contacts), `DIR/summary.json`, and with `--export-csv FILE` the
//! demonstration itself in the documented CSV. Everything is computed before anything is written;
//! each file is written through a temporary file and a rename.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::correspondence::{correspond, Mapping, Options, Solver};
use psm::demo::filter::LowPass;
use psm::demo::input::DemoArgs;
use psm::demo::recording::{BodyFrame, ReadOptions};
use psm::demo::synthetic::HumanArm;
use psm::experiments::error::write_text;
use psm::experiments::ExperimentError;
use psm::robot::model::Model;

/// Turn a human demonstration into YuMi joint trajectories.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    #[command(flatten)]
    input: DemoArgs,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Drive the robot's other arm (the mirror image of the motion).
    #[arg(long)]
    mirror: bool,
    /// The solver.
    #[arg(long, value_enum, default_value_t = Solver::Fast)]
    solver: Solver,
    /// What is mapped: `paper` (the paper's three markers; wrist joints at rest) or `hand` (the
    /// arm, then the wrist joints from the hand's markers where the recording has them).
    #[arg(long, value_enum, default_value_t = Mapping::Paper)]
    mapping: Mapping,
    /// Frame of the human vectors for UI-PRMD files.
    #[arg(long, value_enum, default_value_t = BodyFrame::Torso)]
    frame: BodyFrame,
    /// Longest lost-marker gap to fill [s].
    #[arg(long, default_value_t = 0.05)]
    max_gap: f64,
    /// Low-pass cutoff [Hz] of the zero-phase Butterworth on the markers.
    #[arg(long, default_value_t = 6.0)]
    cutoff: f64,
    /// Order of one pass of that filter.
    #[arg(long, default_value_t = 4)]
    filter_order: usize,
    /// Leave the markers unfiltered.
    #[arg(long)]
    no_filter: bool,
    /// Synthetic: Gaussian marker noise [m].
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Synthetic: noise seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Also write the demonstration as the documented CSV to this file.
    #[arg(long)]
    export_csv: Option<PathBuf>,
}

fn run(args: &Args) -> Result<(), ExperimentError> {
    let filter = (!args.no_filter).then_some(LowPass { order: args.filter_order, cutoff_hz: args.cutoff });
    // UI-PRMD markers are low-passed on reading, CSV and synthetic demonstrations after it.
    let opts = ReadOptions { max_gap_s: args.max_gap, frame: args.frame, filter, ..Default::default() };
    let human = HumanArm { noise_m: args.noise, seed: args.seed, ..Default::default() };
    let demo = args.input.load(opts, &human)?;
    let demo = if args.mirror { demo.mirrored() } else { demo };
    let model = Model::yumi(demo.arm)?;
    let opts = Options { solver: args.solver, mapping: args.mapping, ..Default::default() };
    let start = std::time::Instant::now();
    let c = correspond(&model, &demo, &opts);
    let seconds = start.elapsed().as_secs_f64();
    let summary = c.summary(demo.arm, args.solver, seconds);
    let json = serde_json::json!({
        "frames": summary.frames,
        "arm": summary.arm,
        "solver": summary.solver,
        "mapping": summary.mapping,
        "hand_error_mean_deg": summary.hand_error_mean_deg,
        "hand_error_max_deg": summary.hand_error_max_deg,
        "mean_axis_error_deg": summary.mean_axis_error_deg,
        "max_axis_error_deg": summary.max_axis_error_deg,
        "limit_contacts": summary.limit_contacts,
        "limit_violations": summary.limit_violations,
        "capped_frames": summary.capped_frames,
        "mean_iterations": summary.mean_iterations,
        "seconds": summary.seconds,
        "demo": demo.source.display().to_string(),
        "format": demo.format,
        "synthetic": demo.synthetic,
        "human_frame": demo.frame,
        "mirrored": args.mirror,
        "duration_s": demo.duration(),
        "filled_gaps": demo.gaps,
        "repairs": demo.repairs,
        "notes": demo.notes,
    });
    // Everything is computed: now write.
    let write = |name: &str, text: &str| write_text(&args.out.join(name), text);
    write("q.csv", &c.to_csv())?;
    write("frames.csv", &c.frames_csv())?;
    write("summary.json", &serde_json::to_string_pretty(&json).expect("serialisable"))?;
    if let Some(p) = &args.export_csv {
        demo.write_csv(p)?;
    }
    let synthetic = if demo.synthetic { " (synthetic)" } else { "" };
    println!(
        "{}{synthetic}: {} frames, {} arm, {:?} solver, {:?} mapping: axis error mean {:.4} deg, max {:.4} deg; hand error {}; {} frames at a joint limit, {} beyond; {:.3} s",
        demo.source.display(), summary.frames, summary.arm, summary.solver, summary.mapping, summary.mean_axis_error_deg, summary.max_axis_error_deg,
        match (summary.hand_error_mean_deg, summary.hand_error_max_deg) { (Some(m), Some(x)) => format!("mean {m:.2} deg, max {x:.2} deg"), _ => "not recorded (no hand markers)".into() },
        summary.limit_contacts, summary.limit_violations, seconds
    );
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("correspond: {e}");
            ExitCode::FAILURE
        }
    }
}
