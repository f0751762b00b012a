//! The trade-off between imitation and torque (docs/results.md, "Trade-off"): the PSM under
//! `PsmConfig::trade_off(weight)` for every weight of `experiments::tradeoff::WEIGHTS`, on the
//! synthetic pour (0 and 1 kg, judged on the pour) and on the UI-PRMD scaption recordings (0 kg),
//! each run against the DMP in MuJoCo. Writes `pour.csv`, `pour-1kg.csv`, `scaption.csv`,
//! `tradeoff.md` and the plots `pour.svg`, `scaption.svg` (saving against deviation) to `--out`,
//! and checks that the pour preset's weight is the one the curve chooses.
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use psm::demo::synthetic::{HumanArm, Motion};
use psm::demo::uiprmd::{read, ReadOptions};
use psm::demo::{corpus, input};
use psm::experiments::task::Task;
use psm::experiments::tradeoff::{self, Row};
use psm::io::{write_doc_blocks, DocBlock};
use psm::phase_space::config::POUR_WEIGHT;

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

fn progress(what: &str) -> impl Fn(usize, usize) + '_ {
    move |k, n| eprintln!("{what}: weight {k} of {n}")
}

fn run(args: &Args) -> Result<bool, String> {
    if args.write_docs && args.pour_only {
        return Err("--write-docs writes docs/results.md from the whole curve: drop --pour-only".into());
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("--out {}: cannot create the folder: {e}", args.out.display()))?;
    // Checked before the curve runs: --write-docs only from the repository's own results/tradeoff.
    let root = psm::demo::corpus::repo_root();
    let docs = psm::io::docs_root(args.write_docs, &args.out, "results/tradeoff", root)?;
    let pour = input::load(None, Some(Motion::Pour), &ReadOptions::default(), &HumanArm::default())
        .map_err(|e| e.to_string())?;
    let pour0 = tradeoff::sweep(std::slice::from_ref(&pour), 0.0, Some(Task::Pour), "pour", &progress("pour 0 kg"));
    let pour1 = tradeoff::sweep(std::slice::from_ref(&pour), 1.0, Some(Task::Pour), "pour", &progress("pour 1 kg"));
    let chosen = tradeoff::choose(&[&pour0, &pour1]);
    let mut md = String::from("<!-- written by `cargo run --release --bin tradeoff` -->\n\n");
    md.push_str(&tradeoff::markdown("Synthetic pour, 0 kg", &pour0, chosen));
    md.push('\n');
    md.push_str(&tradeoff::markdown("Synthetic pour, 1 kg", &pour1, chosen));
    tradeoff::write_csv(&args.out, "pour", &pour0)?;
    tradeoff::write_csv(&args.out, "pour-1kg", &pour1)?;
    let mut series: Vec<(String, &[Row])> = vec![("pour 0 kg".into(), &pour0), ("pour 1 kg".into(), &pour1)];
    psm::experiments::plots::tradeoff(
        &args.out.join("pour.svg"),
        "Synthetic pour: PSM saving in mean ||tau||^2 against the DMP vs end-effector path error",
        &series,
    )?;
    let scaption;
    if !args.pour_only {
        let files = corpus::vicon_files(Some("m10"))?;
        let demos = files
            .iter()
            .map(|f| read(f, &ReadOptions::default()).map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        scaption = tradeoff::sweep(&demos, 0.0, None, "scaption", &progress("scaption 0 kg"));
        tradeoff::write_csv(&args.out, "scaption", &scaption)?;
        md.push('\n');
        md.push_str(&tradeoff::markdown(
            &format!("UI-PRMD scaption, {} recordings, 0 kg (task: reaching the goal)", demos.len()),
            &scaption,
            None,
        ));
        series = vec![("scaption 0 kg".into(), &scaption)];
        psm::experiments::plots::tradeoff(
            &args.out.join("scaption.svg"),
            "UI-PRMD scaption: PSM saving in mean ||tau||^2 against the DMP vs end-effector path error",
            &series,
        )?;
    }
    let verdict = match chosen {
        Some(w) if w == POUR_WEIGHT => format!("The pour preset's weight {POUR_WEIGHT} is the curve's choice."),
        Some(w) => format!(
            "The curve chooses weight {w}, but the pour preset has {POUR_WEIGHT}: set `config::POUR_WEIGHT` to {w}."
        ),
        None => "No weight keeps the end-effector path error within 3 cm and does the pour at 0 and 1 kg.".into(),
    };
    md.push_str(&format!("\nChosen: the largest saving (the smaller of 0 and 1 kg) whose end-effector path error is within {} m and whose pour succeeds at both. {verdict}\n", tradeoff::MAX_EE_PATH_ERROR_M));
    psm::io::write_atomic(&args.out.join("tradeoff.md"), md.as_bytes())
        .map_err(|e| format!("cannot write tradeoff.md: {e}"))?;
    let text = md.trim_start_matches("<!-- written by `cargo run --release --bin tradeoff` -->\n\n").to_string();
    write_doc_blocks(&args.out, &[DocBlock { name: "tradeoff", docs: &["docs/results.md"], text }], docs)?;
    println!("{md}");
    Ok(chosen == Some(POUR_WEIGHT))
}
