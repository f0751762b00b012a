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
//! machine, most of them the per-recording studies (the bisection, the ablation, the corpus under
//! the plant), which `--shard i/n` and `--merge` split into a Slurm job array
//! (`--recording-studies`: those alone; docs/sweeps.md).
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::experiments::claims_run::recording_shards::{run_recording_shard, RECORDING_SHARD_FILE};
use psm::experiments::claims_run::{measure_claims, measure_recording_studies, ClaimsSpec};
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
    /// Run only shard I/N of the per-recording studies (the lowest-limits bisection, the ablation
    /// and the corpus under the plant, on the recordings whose index is I mod N, e.g. a Slurm
    /// array task's `--shard $SLURM_ARRAY_TASK_ID/$N`) and write their rows to
    /// `--out`/recording-shard.cbor for `--merge`; no other study, no verdicts (docs/sweeps.md).
    #[arg(long, conflicts_with_all = ["merge", "write_docs"])]
    shard: Option<String>,
    /// Read the per-recording studies from these shards' folders (`--shard`, the same `--corpus`)
    /// instead of running them, and run the rest as one process does.
    #[arg(long, num_args = 1..)]
    merge: Vec<PathBuf>,
    /// Only the per-recording studies (run, or read from `--merge`'s shards):
    /// `--out`/limits/lowest_limits.csv, ablation.csv, ablation.md and plant/claims.csv, without
    /// `validate`'s outputs, the other studies or the verdicts.
    #[arg(long, conflicts_with = "write_docs")]
    recording_studies: bool,
}

fn run(args: &Args) -> Result<Vec<claims::Claim>, ExperimentError> {
    // Checked before the studies run: --write-docs only from the repository's own results/.
    let root = psm::demo::corpus::repo_root();
    let docs = docs_root(args.write_docs, &args.out, "results", root)?;
    let recordings = recordings(args)?;
    let demo = args.demo.clone().unwrap_or_else(|| psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION));
    let spec = ClaimsSpec { out: &args.out, recordings: &recordings, demo: &demo, docs, shards_from: &args.merge };
    measure_claims(&spec, &|stage| eprintln!("claims: {stage}"))
}

/// `--recording-studies`: the per-recording studies alone.
fn recording_studies(args: &Args) -> Result<(), ExperimentError> {
    let recordings = recordings(args)?;
    let demo = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let spec =
        ClaimsSpec { out: &args.out, recordings: &recordings, demo: &demo, docs: None, shards_from: &args.merge };
    let per = measure_recording_studies(&spec, &|stage| eprintln!("claims: {stage}"))?;
    println!(
        "claims: the per-recording studies of {} recordings; {}, {}, {}",
        per.lowest.len(),
        args.out.join("limits/lowest_limits.csv").display(),
        args.out.join("ablation.csv").display(),
        args.out.join("plant/claims.csv").display()
    );
    Ok(())
}

/// The recordings of the per-recording studies: `--corpus`, or every shipped scaption recording.
fn recordings(args: &Args) -> Result<Vec<PathBuf>, ExperimentError> {
    if args.corpus.is_empty() {
        Ok(psm::demo::corpus::vicon_files(Some("m10"))?)
    } else {
        psm::experiments::corpus_run::recordings(&args.corpus)
    }
}

/// `--shard i/n`: that shard of the per-recording studies, its rows written for `--merge`.
fn shard(args: &Args, text: &str) -> Result<(), ExperimentError> {
    let (i, n) = psm::sweep::grid::parse_shard(text).map_err(|e| ExperimentError::flag("--shard", e.to_string()))?;
    let recordings = recordings(args)?;
    let s = run_recording_shard(&recordings, (i, n), &args.out, &|stage| eprintln!("claims: {stage}"))?;
    println!(
        "claims: the per-recording studies of {} of {} recordings in shard {i}/{n}; {}",
        s.rows.len(),
        s.units,
        args.out.join(RECORDING_SHARD_FILE).display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.shard.is_some() || args.recording_studies {
        let done = match &args.shard {
            Some(text) => shard(&args, text),
            None => recording_studies(&args),
        };
        return match done {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("claims: {e}");
                ExitCode::FAILURE
            }
        };
    }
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
