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
use psm::closed_loop::Plant;
use psm::correspondence::Mapping;
use psm::demo::recording::ReadOptions;
use psm::demo::synthetic::HumanArm;
use psm::error::ConfigError;
use psm::experiments::corpus_run::CorpusSpec;
use psm::experiments::corpus_shards::{merge_shards, run_shard};
use psm::experiments::default_run::{self, CorpusReports, DefaultRun};
use psm::experiments::doc_blocks::docs_root;
use psm::experiments::plant_trials::TrialSpec;
use psm::experiments::task::Task;
use psm::experiments::{Case, ExperimentError};
use psm::mujoco::checks::CheckResult;
use psm::phase_space::config::PsmConfig;
use psm::Arm;

/// Run the harness's validation.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// Random states per check and arm and payload.
    #[arg(long, default_value_t = 1000)]
    states: usize,
    /// Seed of the random states and of the plant draws.
    #[arg(long, default_value_t = 20261213)]
    seed: u64,
    /// Also run PSM and DMP on draws of a plant the controller does not know (docs/plants.md):
    /// `ideal`, `yumi`, `payload-unknown` or a FILE.json; on the paper's cases by default, on the
    /// case of --demo/--motion or the recordings of --corpus; writes plant.csv and plant.md. The
    /// default run draws `yumi` a few times on the paper's cases.
    #[arg(long)]
    plant: Option<String>,
    /// Draws of the plant per case (default 10 with --plant, 4 in the default run; one for a
    /// plant whose draws are all the same), 1-1000.
    #[arg(long)]
    trials: Option<usize>,
    /// With --plant: the payload the controller believes [kg] (0-10), instead of the plant's.
    #[arg(long)]
    payload_belief: Option<f64>,
    /// Folder for the reports.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run one case instead of the default set: this recording (UI-PRMD text, C3D, TRC or the
    /// documented CSV).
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
    /// With --corpus: run only slice i of n of the run's cases (index mod n = i), e.g. a Slurm
    /// array task (`--shard $SLURM_ARRAY_TASK_ID/$N`), and write their rows to `--out`/shard.cbor
    /// for --merge (docs/sweeps.md).
    #[arg(long, conflicts_with = "merge")]
    shard: Option<String>,
    /// With --corpus and the flags the shards ran with: join these shards' folders into the
    /// run's reports in `--out`, the same files as the run in one process.
    #[arg(long, num_args = 1..)]
    merge: Vec<PathBuf>,
    /// One case: torque limit imposed in the PSM fit [N m], > 0.
    #[arg(long)]
    torque_limit: Option<f64>,
    /// One case: the human arm to take from the recording.
    #[arg(long, value_enum)]
    arm: Option<Arm>,
    /// How to read a marker file (--demo).
    #[command(flatten)]
    read: psm::demo::input::MarkerArgs,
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
    /// One case (--demo or --motion): also run this joint trajectory (CSV: t,q1..q7[,qd1..qd7
    /// [,qdd1..qdd7]] in s and rad, kinematic order; README's format) under the DMP's law, the same
    /// plant and metrics as PSM and DMP: another method's or library's output on equal terms;
    /// `reference.md`.
    #[arg(long)]
    reference: Option<PathBuf>,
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
        &args.read.apply(args.arm, ReadOptions::default()).map_err(ExperimentError::from)?,
        &HumanArm::default(),
    )?;
    let reference = match &args.reference {
        Some(path) => Some(std::sync::Arc::new(psm::experiments::reference::JointReference::read(
            path,
            &psm::robot::Model::yumi(demo.arm)?,
        )?)),
        None => None,
    };
    let case = Case { mapping: args.mapping, reference, ..Case::with_config(&preset, demo, config) };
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
        spec.config = psm::sweep::grid::set_one(&spec.config, kv)
            .map_err(|e| ExperimentError::flag(format!("--set {kv}"), e.to_string()))?;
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

/// Draws of the `yumi` plant per case in the default run.
const DEFAULT_RUN_TRIALS: usize = 4;
/// Draws per case with an explicit --plant.
const PLANT_TRIALS: usize = 10;

/// The Monte Carlo asked for: --plant (or `yumi` in the default run, `default_plant`), --trials,
/// --seed, --payload-belief; none without --plant outside the default run.
fn trial_spec(args: &Args, default_plant: bool) -> Result<Option<TrialSpec>, ExperimentError> {
    let (name, trials) = match (&args.plant, default_plant) {
        (Some(p), _) => (p.as_str(), args.trials.unwrap_or(PLANT_TRIALS)),
        (None, true) => ("yumi", args.trials.unwrap_or(DEFAULT_RUN_TRIALS)),
        (None, false) => {
            if args.trials.is_some() || args.payload_belief.is_some() {
                return Err(ExperimentError::flag("--trials/--payload-belief", "they need --plant"));
            }
            return Ok(None);
        }
    };
    let plant =
        Plant::from_name_or_file(name).map_err(|e| ExperimentError::flag(format!("--plant {name}"), e.to_string()))?;
    if !(1..=1000).contains(&trials) {
        return Err(ExperimentError::flag(format!("--trials {trials}"), "from 1 to 1000 draws per case"));
    }
    if let Some(kg) = args.payload_belief {
        psm::robot::Payload::new(kg)
            .validate()
            .map_err(|e| ExperimentError::flag(format!("--payload-belief {kg}"), e.to_string()))?;
    }
    Ok(Some(TrialSpec { plant, trials, seed: args.seed, believed_kg: args.payload_belief }))
}

/// Prints where the Monte Carlo's table went.
fn print_plant(spec: &TrialSpec, out: &Path) {
    println!(
        "plant {} (draws per case: {}): PSM and DMP with 95% intervals in {}",
        spec.plant.name,
        spec.draws(),
        out.join("plant.md").display()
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
    let plant = trial_spec(args, true)?.expect("the default run always has a plant");
    let spec = DefaultRun { out: &args.out, docs, states: args.states, seed: args.seed, corpus, plant };
    let (checks, reports) = default_run::default_run(&spec)?;
    print_corpus(&reports, &args.out.join("corpus"));
    print_plant(&spec.plant, &args.out.join("plant"));
    Ok(checks)
}

fn corpus(args: &Args) -> Result<Vec<CheckResult>, ExperimentError> {
    let plant = trial_spec(args, false)?;
    let spec = corpus_spec(args, &[], None)?;
    let files = psm::experiments::corpus_run::recordings(&args.corpus)?;
    if !args.merge.is_empty() {
        let reports = merge_shards(&args.merge, &files, &spec, plant.as_ref(), &args.out)?;
        println!("corpus: {} shards merged", args.merge.len());
        print_corpus(&reports, &args.out);
        if let Some(plant) = &plant {
            print_plant(plant, &args.out);
        }
        return Ok(reports.checks);
    }
    let reports = default_run::corpus_reports(&args.corpus, &spec, &args.out)?;
    print_corpus(&reports, &args.out);
    if let Some(plant) = plant {
        let cases: Vec<Case> =
            psm::experiments::corpus_run::corpus_cases(&files, &spec)?.into_iter().map(|(_, _, c)| c).collect();
        default_run::plant_reports(&cases, &plant, &args.out)?;
        print_plant(&plant, &args.out);
    }
    Ok(reports.checks)
}

/// `--shard i/n` of a corpus run: its cases run, their rows written for `--merge`; no checks
/// (they are judged on the merged run).
fn shard(args: &Args, text: &str) -> Result<(), ExperimentError> {
    if args.corpus.is_empty() {
        return Err(ExperimentError::flag("--shard", "shards a corpus run: give --corpus"));
    }
    let (i, n) = psm::sweep::grid::parse_shard(text).map_err(|e| ExperimentError::flag("--shard", e.to_string()))?;
    let plant = trial_spec(args, false)?;
    let spec = corpus_spec(args, &[], None)?;
    let files = psm::experiments::corpus_run::recordings(&args.corpus)?;
    let s = run_shard(&files, &spec, plant.as_ref(), (i, n), &args.out)?;
    println!(
        "corpus: {} of {} cases in shard {i}/{n}; {}",
        s.rows.len(),
        s.units,
        args.out.join(psm::experiments::corpus_shards::SHARD_FILE).display()
    );
    Ok(())
}

fn one_case(args: &Args) -> Result<Vec<CheckResult>, ExperimentError> {
    let plant = trial_spec(args, false)?;
    let case = single_case_of(args)?;
    // --write-docs in a single case writes the reference comparison, from results/reference only
    // (checked before anything runs; a bad input above leaves no folder behind).
    std::fs::create_dir_all(&args.out).map_err(ExperimentError::write(&args.out))?;
    let docs = docs_root(args.write_docs, &args.out, "results/reference", psm::demo::corpus::repo_root())?;
    let checks = default_run::single_case(&case, &args.out, docs)?;
    if let Some(plant) = plant {
        default_run::plant_reports(std::slice::from_ref(&case), &plant, &args.out)?;
        print_plant(&plant, &args.out);
    }
    Ok(checks)
}

fn main() -> ExitCode {
    let args = Args::parse();
    let single = args.demo.is_some() || args.motion.is_some();
    if args.write_docs && (!args.corpus.is_empty() || (single && args.reference.is_none())) {
        eprintln!(
            "validate: --write-docs writes the documents from the default run (or a --reference comparison); drop --corpus, --demo and --motion"
        );
        return ExitCode::FAILURE;
    }
    if args.reference.is_some() && !single {
        eprintln!("validate: --reference runs beside one case: give --demo (the demonstration it is judged against) or --motion");
        return ExitCode::FAILURE;
    }
    if let Some(text) = &args.shard {
        return match shard(&args, text) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("validate: {e}");
                ExitCode::FAILURE
            }
        };
    }
    if !args.merge.is_empty() && args.corpus.is_empty() {
        eprintln!("validate: --merge joins the shards of a corpus run: give --corpus and the flags they ran with");
        return ExitCode::FAILURE;
    }
    let results = if !args.corpus.is_empty() {
        corpus(&args)
    } else if args.demo.is_some() || args.motion.is_some() {
        one_case(&args)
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
