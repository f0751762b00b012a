//! `cargo run --release --bin claims`: the paper's claims at scale, after `validate`.
//!
//! Measures what `validate` does not: the lowest torque limit the imitation PSM holds in MuJoCo
//! per scaption recording at 1 kg, by bisection (`limits/lowest_limits.csv`); eq. 11 against the
//! full model on m10 s01 e01 time-scaled (`coriolis_speed.csv`, `plots/coriolis_speed.svg`);
//! pushes of growing force (`perturbation.csv`); the arm held still and released, PSM against the
//! DMP and the DMP with phase stopping (`hold.csv`); under the lowest limit held at 1 kg, the PSM
//! refitted for each payload against the PSM not refitted (`payload_refit.csv`); the method as printed against each repair on
//! every scaption recording at 1 kg (`ablation.csv`, `ablation.md`). Then judges every claim on
//! those and on `validate`'s `summary.json`, `calibrated_limit.json` and `corpus/table3.csv`
//! (read from `--out`; run `validate` first): `claims.json`, `claims.md`; for the repository's
//! own results/, the tables in docs/results.md's marked blocks. Several minutes on the 2-core
//! machine.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::experiments::claims_run::{measure_claims, ClaimsSpec};
use psm::experiments::doc_blocks::docs_root;
use psm::experiments::{claims, ExperimentError};

/// The paper's claims, measured and judged.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// The results folder: `validate`'s outputs are read from it, these written to it.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// The recordings of the per-recording studies (lowest limits, ablation); default: every
    /// shipped scaption recording.
    #[arg(long, num_args = 1..)]
    corpus: Vec<PathBuf>,
    /// The recording of the speed and push studies (default: the shipped m10 s01 e01).
    #[arg(long)]
    demo: Option<PathBuf>,
    /// Also write the verdicts' and studies' blocks (`results/blocks/`) into docs/results.md;
    /// only with `--out` the repository's own results/.
    #[arg(long)]
    write_docs: bool,
}

fn run(args: &Args) -> Result<Vec<claims::Claim>, ExperimentError> {
    // Checked before the studies run: --write-docs only from the repository's own results/.
    let root = psm::demo::corpus::repo_root();
    let docs = docs_root(args.write_docs, &args.out, "results", root)?;
    let recordings = if args.corpus.is_empty() {
        psm::demo::corpus::vicon_files(Some("m10"))?
    } else {
        psm::experiments::corpus_run::recordings(&args.corpus)?
    };
    let demo = args.demo.clone().unwrap_or_else(|| psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION));
    let spec = ClaimsSpec { out: &args.out, recordings: &recordings, demo: &demo, docs };
    measure_claims(&spec, &|stage| eprintln!("claims: {stage}"))
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(claims) => {
            for c in &claims {
                println!(
                    "{:<24} {:<12} {}",
                    c.id,
                    serde_json::to_value(c.verdict).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
                    c.finding
                );
            }
            println!("{}", args.out.join("claims.md").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("claims: {e}");
            ExitCode::FAILURE
        }
    }
}
