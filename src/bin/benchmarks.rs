//! `cargo run --release --bin benchmarks`: writes results/benchmarks.md from criterion's own
//! output (`target/criterion/<group>/<bench>/new/{benchmark,estimates}.json`, the medians and
//! their 95% intervals), the closed loop's simulated time and step count from its bench's run
//! (`target/criterion/closed_loop/simulated.json`), the movement_primitives anchor from
//! `scripts/compare-dmp.sh` (`target/dmp-compare/comparison.json`) when it was run, and, unless
//! `--no-commands`, the wall times of the default `validate`, of 1,000 Monte Carlo runs over the
//! corpus, of the scaption payload sweep and of `claims` (on a copy of results/), timed here.
//! Every figure is read or measured; none is typed. A figure whose bench has not been run is
//! reported as missing, with the command that measures it.
//!
//! Run the benches first, one after another on an otherwise idle machine:
//! `cargo bench` (or `bash scripts/compare-dmp.sh` for the DMP group with its anchor).
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::experiments::benchmarks_run::benchmarks_md;
use psm::experiments::error::write_text;

/// Writes results/benchmarks.md from criterion's measurements.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// criterion's output folder.
    #[arg(long, default_value = "target/criterion")]
    criterion: PathBuf,
    /// Where to write the report.
    #[arg(long, default_value = "results/benchmarks.md")]
    out: PathBuf,
    /// Do not time the whole commands (`validate`, its Monte Carlo, the sweep, `claims`; each
    /// run once here, `claims` for several minutes).
    #[arg(long)]
    no_commands: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match benchmarks_md(&args.criterion, !args.no_commands).and_then(|md| write_text(&args.out, &md)) {
        Ok(()) => {
            println!("{} written", args.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("benchmarks: {e}");
            ExitCode::FAILURE
        }
    }
}
