//! `cargo run --release --bin claims`: the paper's claims at scale, after `validate`.
//!
//! Measures what `validate` does not: the lowest torque limit the imitation PSM holds in MuJoCo
//! per scaption recording at 1 kg, by bisection (`limits/lowest_limits.csv`); eq. 11 against the
//! full model on m10 s01 e01 time-scaled (`coriolis_speed.csv`, `plots/coriolis_speed.svg`);
//! pushes of growing force (`perturbation.csv`); the method as printed against each repair on
//! every scaption recording at 1 kg (`ablation.csv`, `ablation.md`). Then judges every claim on
//! those and on `validate`'s `summary.json`, `calibrated_limit.json` and `corpus/table3.csv`
//! (read from `--out`; run `validate` first): `claims.json`, `claims.md`; for the repository's
//! own results/, the tables in docs/results.md's marked blocks. About 20 minutes on the
//! 2-core machine (docs/results.md).
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use psm::closed_loop::RunOptions;
use psm::demo::uiprmd::{read_any, ReadOptions};
use psm::demo::Demonstration;
use psm::experiments::{ablation, claims, coriolis_speed, limits, perturbation};
use psm::io::{write_doc_blocks, DocBlock};
use rayon::prelude::*;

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

fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    psm::io::write_atomic(path, text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn read_text(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| {
        format!(
            "cannot read {}: {e} (run `cargo run --release --bin validate -- --out {}` first)",
            path.display(),
            path.parent().map_or(".".into(), |p| p.display().to_string())
        )
    })
}

fn read_json(path: &Path) -> Result<serde_json::Value, String> {
    serde_json::from_str(&read_text(path)?).map_err(|e| format!("{}: not JSON: {e}", path.display()))
}

fn load(path: &Path) -> Result<(String, Demonstration), String> {
    let d = read_any(path, &ReadOptions::default()).map_err(|e| e.to_string())?;
    Ok((path.file_name().and_then(|n| n.to_str()).unwrap_or("?").to_string(), d))
}

fn main_inner(args: &Args) -> Result<Vec<claims::Claim>, String> {
    let out = &args.out;
    // Checked before the studies run: --write-docs only from the repository's own results/.
    let root = psm::demo::corpus::repo_root();
    let docs = psm::io::docs_root(args.write_docs, out, "results", root)?;
    // validate's outputs first: a missing one is an error before any long run.
    let table3 = claims::read_table3(&read_text(&out.join("corpus/table3.csv"))?, "corpus/table3.csv")?;
    let summary = read_json(&out.join("summary.json"))?;
    let calibrated = read_json(&out.join("calibrated_limit.json"))?;
    let files = if args.corpus.is_empty() {
        psm::demo::corpus::vicon_files(Some("m10"))?
    } else {
        psm::experiments::corpus_run::recordings(&args.corpus)?
    };
    let demos: Vec<(String, Demonstration)> = files.iter().map(|f| load(f)).collect::<Result<_, _>>()?;
    let one =
        load(&args.demo.clone().unwrap_or_else(|| psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION)))?.1;
    let opts = RunOptions::default();

    eprintln!("claims: pushes");
    let pushes = perturbation::perturbation(&one, 0.0, &perturbation::FORCES_N, &opts)?;
    write(&out.join("perturbation.csv"), &perturbation::perturbation_csv(&pushes))?;

    eprintln!("claims: Coriolis against speed");
    let speed = coriolis_speed::coriolis_speed(&one, 1.0, &coriolis_speed::SPEEDS, &opts)?;
    write(&out.join("coriolis_speed.csv"), &coriolis_speed::coriolis_speed_csv(&speed))?;
    std::fs::create_dir_all(out.join("plots"))
        .map_err(|e| format!("cannot create {}: {e}", out.join("plots").display()))?;
    psm::experiments::plots::coriolis_speed(&out.join("plots/coriolis_speed.svg"), &speed)?;

    eprintln!("claims: the method as printed against each repair ({} recordings)", demos.len());
    let figs = ablation::figures(&ablation::ablation(&demos, 1.0, &opts));
    write(&out.join("ablation.csv"), &ablation::ablation_csv(&figs))?;
    write(&out.join("ablation.md"), &format!("# The method as printed against each repair (`cargo run --release --bin claims`)\n\nImitation preset, every scaption recording at 1 kg, PSM and DMP in MuJoCo (docs/results.md).\n\n{}", ablation::ablation_md(&figs)))?;

    eprintln!("claims: lowest feasible limits ({} recordings, bisection)", demos.len());
    let bar = indicatif::ProgressBar::new(demos.len() as u64);
    let lowest: Vec<Result<(String, limits::LowestLimit), String>> = demos
        .par_iter()
        .map(|(name, d)| {
            let peak = limits::dmp_peak(d, 1.0, &opts).map_err(|e| format!("{name}: {e}"))?;
            let l = limits::lowest_feasible_limit(d, 1.0, peak, &opts).map_err(|e| format!("{name}: {e}"))?;
            bar.inc(1);
            Ok((name.clone(), l))
        })
        .collect();
    bar.finish_and_clear();
    let lowest: Vec<(String, limits::LowestLimit)> = lowest.into_iter().collect::<Result<_, _>>()?;
    write(&out.join("limits/lowest_limits.csv"), &limits::lowest_limits_csv(&lowest))?;

    let judged = claims::judge(&claims::Inputs {
        table3: &table3,
        summary: &summary,
        calibrated: &calibrated,
        lowest: &lowest,
        coriolis: &speed,
        pushes: &pushes,
    });
    write(&out.join("claims.json"), &claims::claims_json(&judged))?;
    write(&out.join("claims.md"), &claims::claims_md(&judged))?;
    const RESULTS: &[&str] = &["docs/results.md"];
    let blocks = [
        DocBlock { name: "claims", docs: RESULTS, text: claims::claims_table(&judged) },
        DocBlock { name: "ablation", docs: RESULTS, text: ablation::ablation_md(&figs) },
        DocBlock { name: "coriolis-speed", docs: RESULTS, text: coriolis_speed::coriolis_speed_md(&speed) },
        DocBlock { name: "lowest-limits", docs: RESULTS, text: limits::lowest_limits_md(&lowest) },
        DocBlock { name: "perturbation", docs: RESULTS, text: perturbation::perturbation_md(&pushes) },
    ];
    write_doc_blocks(out, &blocks, docs)?;
    Ok(judged)
}

fn main() -> ExitCode {
    let args = Args::parse();
    match main_inner(&args) {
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
