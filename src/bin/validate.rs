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
use psm::closed_loop::RunOptions;
use psm::correspondence::Mapping;
use psm::demo::synthetic::HumanArm;
use psm::demo::uiprmd::ReadOptions;
use psm::experiments::checks::{fit_checks, run_checks};
use psm::experiments::corpus_run::CorpusSpec;
use psm::experiments::default_run::{self, CorpusReports};
use psm::experiments::output::run_and_write;
use psm::experiments::task::Task;
use psm::experiments::{paper, report, summary_json, Case};
use psm::io::{write_doc_blocks, DocBlock};
use psm::mujoco::checks::CheckResult;
use psm::mujoco::suite::model_checks;
use psm::phase_space::config::PsmConfig;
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

/// The folder for the outputs, created; the error names it.
fn out_dir(out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("--out {}: cannot create the folder: {e}", out.display()))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    psm::io::write_atomic(path, text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The case `--demo`/`--motion`/`--preset` name; every argument checked, errors naming it.
fn single_case_of(args: &Args) -> Result<Case, String> {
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
        _ => return Err(format!("--payload {:?}: one case takes one payload (lists are for --corpus)", args.payload)),
    };
    let config = PsmConfig::preset(&preset)
        .map_err(|e| format!("--preset/--motion: {e}"))?
        .with_flags(Some(payload), args.torque_limit)?;
    let demo = psm::demo::input::load(
        args.demo.as_deref(),
        synthetic,
        &ReadOptions { arm: args.arm, ..Default::default() },
        &HumanArm::default(),
    )
    .map_err(|e| e.to_string())?;
    let case = Case { mapping: args.mapping, ..Case::with_config(&preset, demo, config) };
    Ok(match Task::of_input(args.task, synthetic, &case.demo)? {
        Some(t) => case.with_task(t),
        None => case,
    })
}

/// One case on any input: fit, both controllers in MuJoCo, reports.
fn single_case(args: &Args) -> Result<Vec<CheckResult>, String> {
    let case = single_case_of(args)?;
    out_dir(&args.out)?;
    let rows = run_and_write(&case, &RunOptions::default(), &args.out);
    write(&args.out.join("summary.json"), &summary_json(&rows))?;
    write(&args.out.join("report.md"), &report(&rows, &case.demo.source.display().to_string()))?;
    Ok(run_checks(&rows))
}

/// The corpus run's spec from the arguments: payloads (default 0 and 1 kg), `--derive` (every
/// recording, or `sample` recordings per kind), `--set`.
fn corpus_spec(args: &Args, default_derive: &[String], sample: Option<usize>) -> Result<CorpusSpec, String> {
    let mut spec = CorpusSpec::new(&payloads_or(args, &[0.0, 1.0]));
    let kinds = if args.derive.is_empty() { default_derive } else { &args.derive[..] };
    spec.derive = psm::demo::derive::parse_list(kinds)?;
    spec.derive_sample = sample;
    spec.mapping = args.mapping;
    // The sweep's grammar for a key and its values (each checked there); a corpus run takes one.
    for kv in &args.set {
        let axis = psm::sweep::grid::parse_set(kv, &spec.config).map_err(|e| e.to_string())?;
        let [value] = &axis.values[..] else {
            return Err(format!("--set {kv}: one value for a corpus run (grids are `sweep`'s)"));
        };
        spec.config = psm::sweep::grid::apply(&spec.config, &axis.key, value).map_err(|e| e.to_string())?;
    }
    Ok(spec)
}

/// The corpus run of `files` under `spec` into `out` (`experiments::default_run::corpus_reports`),
/// with how many PSM runs are outside a bound printed.
fn corpus(files: &[PathBuf], spec: &CorpusSpec, out: &Path) -> Result<CorpusReports, String> {
    let r = default_run::corpus_reports(files, spec, out)?;
    println!(
        "corpus ({} recordings): PSM runs outside the bounds: {} of {}; {}",
        r.recordings,
        r.outside.0,
        r.outside.1,
        out.join("corpus.md").display()
    );
    Ok(r)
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

fn default_run(args: &Args) -> Result<Vec<CheckResult>, String> {
    // Before anything is written or run: --write-docs only from the repository's own results/.
    let root = psm::demo::corpus::repo_root();
    let docs = psm::io::docs_root(args.write_docs, &args.out, "results", root)?;
    out_dir(&args.out)?;
    let mut results = model_checks(args.states, args.seed).map_err(|e| e.to_string())?;
    results.extend(fit_checks());
    let cases = paper::paper_cases()?;
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("MuJoCo experiments");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"),
    );
    let experiments = default_run::paper_experiments(&cases, &args.out, docs, &|| bar.inc(1));
    bar.finish_and_clear();
    results.extend(experiments.map_err(|e| format!("experiments: {e}"))?);
    let spec = corpus_spec(args, &["all".to_string()], Some(DERIVED_SAMPLE))?;
    let corpus = corpus(&[psm::demo::corpus::vicon_dir()], &spec, &args.out.join("corpus"))
        .map_err(|e| format!("corpus: {e}"))?;
    results.extend(corpus.checks);
    let blocks = [
        DocBlock { name: "corpus-figures", docs: &["docs/results.md"], text: corpus.figures },
        DocBlock { name: "table3-corpus", docs: &["docs/results.md"], text: corpus.table3_md },
        DocBlock { name: "hand-error", docs: &["docs/correspondence.md"], text: corpus.hand_md },
    ];
    write_doc_blocks(&args.out, &blocks, docs)?;
    Ok(results)
}

fn main() -> ExitCode {
    let args = Args::parse();
    if args.write_docs && (!args.corpus.is_empty() || args.demo.is_some() || args.motion.is_some()) {
        eprintln!(
            "validate: --write-docs writes the documents from the default run; drop --corpus, --demo and --motion"
        );
        return ExitCode::FAILURE;
    }
    if !args.corpus.is_empty() {
        return match corpus_spec(&args, &[], None).and_then(|spec| corpus(&args.corpus, &spec, &args.out)) {
            Ok(reports) => finish(&args, reports.checks),
            Err(e) => {
                eprintln!("validate: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let results = if args.demo.is_some() || args.motion.is_some() { single_case(&args) } else { default_run(&args) };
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
    let mut md = String::from(
        "| check | samples | worst | tolerance | unit | result | detail |\n|---|---|---|---|---|---|---|\n",
    );
    println!("{:<72} {:>7} {:>10} {:>10}  result", "check", "samples", "worst", "tolerance");
    for r in &results {
        let verdict = match (r.passed, r.open) {
            (true, _) => "pass",
            (false, false) => "FAIL",
            (false, true) => "fail (open)",
        };
        println!("{:<72} {:>7} {:>10.2e} {:>10.2e}  {verdict}", r.name, r.samples, r.worst, r.tolerance);
        md.push_str(&format!(
            "| {} | {} | {:.2e} | {:.2e} | {} | {} | {} |\n",
            r.name, r.samples, r.worst, r.tolerance, r.unit, verdict, r.detail
        ));
    }
    let failed = results.iter().filter(|r| r.fails()).count();
    let open = results.iter().filter(|r| !r.passed && r.open).count();
    println!("{} passed, {} failed", results.len() - failed - open, failed);
    if open > 0 {
        println!("{open} open bounds not met (reported, not failing): docs/results.md, \"Open bounds\"");
    }
    let json = serde_json::to_string_pretty(&serde_json::json!({ "model_checks": results })).expect("serialisable");
    for (name, text) in [("model_checks.json", json.as_str()), ("model_checks.md", md.as_str())] {
        if let Err(e) = write(&args.out.join(name), text) {
            eprintln!("validate: {e}");
            return ExitCode::FAILURE;
        }
    }
    if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
