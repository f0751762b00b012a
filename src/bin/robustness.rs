//! `cargo run --release --bin robustness`: PSM and DMP against the size of one mismatch between
//! MuJoCo's YuMi and the controller's model (the believed payload, joint friction, the control
//! period; docs/plants.md), on the paper's scaption and pour at 1 kg. Writes one CSV and one SVG
//! per mismatch and `robustness.md` to `--out` (default `results/plant/robustness`).
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::experiments::doc_blocks::docs_root;
use psm::experiments::robustness_run::robustness_curves;
use psm::experiments::ExperimentError;

/// Robustness curves of PSM and DMP against one plant mismatch at a time.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Folder for the curves.
    #[arg(long, default_value = "results/plant/robustness")]
    out: PathBuf,
    /// Also write the curves' block into docs/results.md; only with the default `--out`.
    #[arg(long)]
    write_docs: bool,
}

fn run(args: &Args) -> Result<String, ExperimentError> {
    std::fs::create_dir_all(&args.out).map_err(ExperimentError::write(&args.out))?;
    let docs = docs_root(args.write_docs, &args.out, "results/plant/robustness", psm::demo::corpus::repo_root())?;
    let progress = |m: psm::experiments::robustness::Mismatch, size: f64| eprintln!("{}: {size} done", m.name());
    robustness_curves(&args.out, docs, &progress)
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(md) => {
            println!("{md}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("robustness: {e}");
            ExitCode::FAILURE
        }
    }
}
