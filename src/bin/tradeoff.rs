//! The trade-off between imitation and torque (docs/results.md, "Trade-off"): the PSM under
//! `PsmConfig::trade_off(weight)` for every weight of `experiments::tradeoff::WEIGHTS`, on the
//! synthetic pour (0 and 1 kg, judged on the pour) and on the UI-PRMD scaption recordings (0 kg),
//! each run against the DMP in MuJoCo. Writes `pour.csv`, `pour-1kg.csv`, `scaption.csv`,
//! `tradeoff.md` and the plots `pour.svg`, `scaption.svg` (saving against deviation) to `--out`,
//! and checks that the pour preset's weight is the one the curve chooses.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::experiments::doc_blocks::docs_root;
use psm::experiments::tradeoff_run::{trade_off_curve, TradeOff};
use psm::experiments::ExperimentError;

/// Measures the trade-off between imitation and torque and chooses the pour preset from it.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Folder for the tables and plots.
    #[arg(long, default_value = "results/tradeoff")]
    out: PathBuf,
    /// Only the pour (no scaption corpus): a quicker look at the curve.
    #[arg(long)]
    pour_only: bool,
    /// Also write the curve's block (`results/tradeoff/blocks/tradeoff.md`) into docs/results.md;
    /// only with the default `--out` and the whole curve.
    #[arg(long)]
    write_docs: bool,
}

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(args: &Args) -> Result<bool, ExperimentError> {
    if args.write_docs && args.pour_only {
        return Err(ExperimentError::flag(
            "--write-docs",
            "writes docs/results.md from the whole curve: drop --pour-only",
        ));
    }
    // Checked before the curve runs: --write-docs only from the repository's own results/tradeoff.
    std::fs::create_dir_all(&args.out).map_err(ExperimentError::write(&args.out))?;
    let docs = docs_root(args.write_docs, &args.out, "results/tradeoff", psm::demo::corpus::repo_root())?;
    let progress = |what: &str, k: usize, n: usize| eprintln!("{what}: weight {k} of {n}");
    let curve: TradeOff = trade_off_curve(&args.out, args.pour_only, docs, &progress)?;
    println!("{}", curve.md);
    Ok(curve.confirms_preset())
}
