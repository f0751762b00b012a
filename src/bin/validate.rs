//! `cargo run --release --bin validate`: the harness's validation.
//!
//! By default: the model checks (our rigid-body dynamics against MuJoCo 3.17, finite
//! differences and closed forms, at random states inside the joint limits, both arms, payload 0
//! and 1 kg), the recordings against their manifest, the PSM fits (every UI-PRMD scaption file in
//! data/ and every synthetic motion, both presets: solved, constraints held, the offline closed
//! loop reaching its goal), and the paper's experiments in MuJoCo (`results/summary.json`,
//! `report.md`, `plots/`, `trajectories/`, `mcap/`; docs/results.md). Prints a table (check,
//! worst error, tolerance, pass/fail), writes `results/model_checks.{json,md}` (or `--out DIR`).
//! With `--demo` or `--motion`: one case on that input instead. Exits non-zero when a check
//! fails. A progress bar shows on a terminal.
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use psm::correspondence::Mapping;
use psm::demo::synthetic::HumanArm;
use psm::demo::uiprmd::ReadOptions;
use psm::error::ConfigError;
use psm::experiments::corpus_run::CorpusSpec;
use psm::experiments::default_run::{self, CorpusReports, DefaultRun};
use psm::experiments::doc_blocks::docs_root;
use psm::experiments::task::Task;
use psm::experiments::{Case, ExperimentError};
use psm::mujoco::checks::CheckResult;
use psm::phase_space::config::PsmConfig;
use psm::sweep::SweepError;
use psm::Arm;

/// Run the harness's validation.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// Random states per check and arm and payload.
    #[arg(long, default_value_t = 1000)]
    states: usize,
    /// Seed of the random states.
    #[arg(long, default_value_t = 20261213)]
    seed: u64,
    /// Folder for the reports.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run one case instead of the default set: this recording (UI-PRMD or the documented CSV).
    #[arg(long)]
    demo: Option<PathBuf>,
    /// One case: with --demo, the preset to learn with (`scaption` imitates, `pour` minimises
    /// torque and jerk); without --demo, the synthetic motion (learned with the `pour` preset if
    /// it is `pour`, else with the imitation preset `scaption`; --preset overrides).
    #[arg(long)]
    motion: Option<String>,
    /// One case: the PSM preset (`scaption`, `pour`), when not the one --motion implies.
    #[arg(long)]
    preset: Option<String>,
    /// Payload [kg], from 0 to 10: one value for one case (default 0); with --corpus a list
    /// (default 0,1).
    #[arg(long, value_delimiter = ',')]
    payload: Vec<f64>,
    /// Run every recording of these folders or files as one case each (per payload): PSM and
    /// DMP, written to `--out` as corpus.csv and corpus.md.
    #[arg(long, num_args = 1..)]
    corpus: Vec<PathBuf>,
    /// One case: torque limit imposed in the PSM fit [N m], > 0.
    #[arg(long)]
    torque_limit: Option<f64>,
    /// One case: the human arm to take from the recording.
    #[arg(long, value_enum)]
    arm: Option<Arm>,
    /// How the human arm is mapped onto the robot: `paper` (default: the paper's three markers,
    /// the robot's wrist held still) or `hand` (the wrist joints from the hand's markers where the
    /// recording has them, else as `paper`; docs/correspondence.md).
    #[arg(long, value_enum, default_value_t = Mapping::Paper)]
    mapping: Mapping,
    /// With --corpus (or the default run): derived recordings beside each recording as recorded,
    /// made on the fly (data/ui-prmd/README.md): `all` or a list of `cut10`, `cut25`, `time0.6`,
    /// `time1.5`, `rate50`, `rate200`, `noise2mm`, `noise5mm`, `mirror`. With --corpus every
    /// recording runs each kind; the default run runs a seeded sample of every kind.
    #[arg(long, value_delimiter = ',')]
    derive: Vec<String>,
    /// With --corpus: set a field of the PSM configuration for every case (`KEY=VALUE`, the keys
    /// of `sweep --set`, e.g. `smoothing_hz=4`); repeatable. For choosing a default on the
    /// tuning recordings.
    #[arg(long = "set")]
    set: Vec<String>,
    /// One case: judge the runs on this task too (`pour`: reach the demonstration's pour pose
    /// within 3 cm and 10 deg, dwell, return; maps the hand, so the recording needs hand
    /// markers). Default: `pour` for the synthetic pour, none otherwise.
    #[arg(long, value_enum)]
    task: Option<Task>,
    /// Also write the figures' blocks (`results/blocks/`) into README.md and docs/, which quote
    /// them; only with `--out` the repository's own results/ (a test compares the documents with
    /// the committed blocks).
    #[arg(long)]
    write_docs: bool,
}

/// The case `--demo`/`--motion`/`--preset` name; every argument checked, errors naming it.
fn single_case_of(args: &Args) -> Result<Case, ExperimentError> {
    let motion = args.motion.clone().unwrap_or_else(|| "scaption".into());
    let synthetic = match &args.demo {
        Some(_) => None,
        None => Some(psm::demo::input::synthetic_motion(&motion)?),
    };
    let preset = match (&args.preset, &args.demo) {
        (Some(p), _) => p.clone(),
        (None, Some(_)) => motion.clone(),
        (None, None) => if motion == "pour" { "pour" } else { "scaption" }.to_string(),
    };
    let payload = match args.payload[..] {
        [] => 0.0,
        [kg] => kg,
        _ => {
            return Err(ExperimentError::flag(
                format!("--payload {:?}", args.payload),
                "one case takes one payload (lists are for --corpus)",
            ))
        }
    };
    let config = PsmConfig::preset(&preset)
        .map_err(|source| ConfigError::Flag { flag: "--preset/--motion".into(), source })?
        .with_flags(Some(payload), args.torque_limit)?;
    let demo = psm::demo::input::load(
        args.demo.as_deref(),
        synthetic,
        &ReadOptions { arm: args.arm, ..Default::default() },
        &HumanArm::default(),
    )?;
    let case = Case { mapping: args.mapping, ..Case::with_config(&preset, demo, config) };
    Ok(match Task::of_input(args.task, synthetic, &case.demo)? {
        Some(t) => case.with_task(t),
        None => case,
    })
}

/// The corpus run's spec from the arguments: payloads (default 0 and 1 kg), `--derive` (every
/// recording, or `sample` recordings per kind), `--set`.
fn corpus_spec(args: &Args, default_derive: &[String], sample: Option<usize>) -> Result<CorpusSpec, ExperimentError> {
    let mut spec = CorpusSpec::new(&payloads_or(args, &[0.0, 1.0]));
    let kinds = if args.derive.is_empty() { default_derive } else { &args.derive[..] };
    spec.derive = psm::demo::derive::parse_list(kinds)?;
    spec.derive_sample = sample;
    spec.mapping = args.mapping;
    // The sweep's grammar for a key and its values (each checked there); a corpus run takes one.
    for kv in &args.set {
        let bad = |e: SweepError| ExperimentError::flag(format!("--set {kv}"), e.to_string());
        let axis = psm::sweep::grid::parse_set(kv, &spec.config).map_err(bad)?;
        let [value] = &axis.values[..] else {
            return Err(ExperimentError::flag(
                format!("--set {kv}"),
                "one value for a corpus run (grids are `sweep`'s)",
            ));
        };
        spec.config = psm::sweep::grid::apply(&spec.config, &axis.key, value).map_err(bad)?;
    }
    Ok(spec)
}

/// Prints how many PSM runs of a corpus run (written to `out`) are outside a bound.
fn print_corpus(r: &CorpusReports, out: &Path) {
    println!(
        "corpus ({} recordings): PSM runs outside the bounds: {} of {}; {}",
        r.recordings,
        r.outside.outside,
        r.outside.runs,
        out.join("corpus.md").display()
    );
}

/// Recordings per derived kind in the default run's seeded sample.
const DERIVED_SAMPLE: usize = 2;

fn payloads_or(args: &Args, default: &[f64]) -> Vec<f64> {
    if args.payload.is_empty() {
        default.to_vec()
    } else {
        args.payload.clone()
    }
}

fn default(args: &Args) -> Result<Vec<CheckResult>, ExperimentError> {
    // Before anything is written or run: --write-docs only from the repository's own results/.
    let docs = docs_root(args.write_docs, &args.out, "results", psm::demo::corpus::repo_root())?;
    let corpus = corpus_spec(args, &["all".to_string()], Some(DERIVED_SAMPLE))?;
    let spec = DefaultRun { out: &args.out, docs, states: args.states, seed: args.seed, corpus };
    let (checks, reports) = default_run::default_run(&spec)?;
    print_corpus(&reports, &args.out.join("corpus"));
    Ok(checks)
}

fn corpus(args: &Args) -> Result<Vec<CheckResult>, ExperimentError> {
    let spec = corpus_spec(args, &[], None)?;
    let reports = default_run::corpus_reports(&args.corpus, &spec, &args.out)?;
    print_corpus(&reports, &args.out);
    Ok(reports.checks)
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.write_docs && (!args.corpus.is_empty() || args.demo.is_some() || args.motion.is_some()) {
        eprintln!(
            "validate: --write-docs writes the documents from the default run; drop --corpus, --demo and --motion"
        );
        return ExitCode::FAILURE;
    }
    let results = if !args.corpus.is_empty() {
        corpus(&args)
    } else if args.demo.is_some() || args.motion.is_some() {
        single_case_of(&args).and_then(|case| default_run::single_case(&case, &args.out))
    } else {
        default(&args)
    };
    match results {
        Ok(results) => finish(&args, results),
        Err(e) => {
            eprintln!("validate: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Prints the table, writes the check reports, and gives the exit code.
fn finish(args: &Args, results: Vec<CheckResult>) -> ExitCode {
    println!("{:<72} {:>7} {:>10} {:>10}  result", "check", "samples", "worst", "tolerance");
    for r in &results {
        println!("{:<72} {:>7} {:>10.2e} {:>10.2e}  {}", r.name, r.samples, r.worst, r.tolerance, r.verdict());
    }
    let failed = results.iter().filter(|r| r.fails()).count();
    let open = results.iter().filter(|r| !r.passed && r.open).count();
    println!("{} passed, {} failed", results.len() - failed - open, failed);
    if open > 0 {
        println!("{open} open bounds not met (reported, not failing): docs/results.md, \"Open bounds\"");
    }
    if let Err(e) = default_run::write_checks(&args.out, &results) {
        eprintln!("validate: {e}");
        return ExitCode::FAILURE;
    }
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
