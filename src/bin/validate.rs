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
use psm::experiments::output::{run_and_write, write_case};
use psm::experiments::task::Task;
use psm::experiments::Controller;
use psm::experiments::{
    corpus_run, hand_error, limits, paper, report, summary_json, table3, table_iii, Case, RunSummary,
};
use psm::io::{write_doc_blocks, DocBlock};
use psm::mujoco::checks::CheckResult;
use psm::mujoco::suite::model_checks;
use psm::phase_space::config::PsmConfig;
use psm::Arm;
use rayon::prelude::*;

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

/// The paper's experiments in MuJoCo: writes summary.json, report.md, trajectories/ and the
/// blocks of the Table III and experiment 2 under `out` (with `docs`, the repository's root, into
/// README.md and docs/results.md too), and returns the checks of the runs.
fn experiments(out: &Path, docs: Option<&Path>) -> Result<Vec<CheckResult>, String> {
    let cases = paper::paper_cases()?;
    let opts = RunOptions::default();
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("MuJoCo experiments");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"),
    );
    // The cases are independent (each writes its own files): run side by side, kept in order.
    let per_case: Vec<Vec<RunSummary>> = cases
        .par_iter()
        .map(|c| {
            let r = run_and_write(c, &opts, out);
            bar.inc(1);
            r
        })
        .collect();
    let mut rows: Vec<RunSummary> = per_case.into_iter().flatten().collect();
    bar.finish_and_clear();
    let mut calibrations = Vec::new();
    for (motion, file) in [("scaption", "calibrated_limit.json"), ("pour", "calibrated_limit_pour.json")] {
        let c = calibrated_case(paper::plain_1kg(&cases, motion)?, &rows, &opts)?;
        write(&out.join(file), &serde_json::to_string_pretty(&c).expect("serialisable"))?;
        // The files of the runs at the calibrated limit (the probes write none).
        write_case(out, c.case(), &c.runs);
        rows.extend(c.runs.rows.iter().cloned());
        calibrations.push(c);
    }
    write(&out.join("summary.json"), &summary_json(&rows))?;
    write(&out.join("report.md"), &report(&rows, psm::demo::corpus::DEFAULT_SCAPTION))?;
    let blocks = [
        DocBlock { name: "table-iii", docs: &["README.md", "docs/results.md"], text: table_iii(&rows) },
        DocBlock { name: "experiment-2", docs: &["docs/results.md"], text: report::experiment_2(&rows) },
    ];
    write_doc_blocks(out, &blocks, docs)?;
    let mut checks = run_checks(&rows);
    checks.extend(calibrations.iter().map(limits::calibrated_check));
    Ok(checks)
}

/// The model-calibrated limit case of `case` (a plain case at 1 kg): the paper's ratio of our
/// DMP's peak in `rows` (or the lowest limit held where that is not).
fn calibrated_case(case: &Case, rows: &[RunSummary], opts: &RunOptions) -> Result<limits::Calibrated, String> {
    let dmp = rows
        .iter()
        .find(|r| r.run == case.run_name(Controller::Dmp))
        .and_then(|r| r.metrics.as_ref())
        .ok_or_else(|| format!("the {} DMP run at 1 kg failed", case.motion))?;
    limits::calibrated(case, psm::closed_loop::metrics::peak(dmp), opts)
}

/// The corpus run of `files` at `payloads` [kg]: `out/corpus.csv`, `out/corpus.md`,
/// `out/table3.csv`, `out/table3.md`, and the hand's orientation under both mappings of the
/// correspondence (`out/hand_error.csv`, `out/hand_error.md`); prints how many PSM runs are
/// outside the bounds. Returns the checks, the corpus figures, Table III at scale and the
/// per-subject hand errors (the tables of the docs' blocks).
fn corpus(
    files: &[PathBuf],
    spec: &CorpusSpec,
    out: &Path,
) -> Result<(Vec<CheckResult>, String, String, String), String> {
    let files = corpus_run::recordings(files)?;
    corpus_run::check_payloads(&spec.payloads)?;
    out_dir(out)?;
    let hands = hand_error::hand_errors(&files)?;
    let hand_md = hand_error::hand_error_md(&hands);
    write(&out.join("hand_error.csv"), &hand_error::hand_error_csv(&hands))?;
    write(&out.join("hand_error.md"), &format!("# The hand's orientation in the correspondence (`cargo run --release --bin validate`)\n\nPer recording with hand markers (wrist bar and finger marker), the angle of the rotation between the robot's hand frame and the human's, with the wrist joints at rest (the paper's three-marker mapping, the pipeline's default) and with the hand mapping (`correspond --mapping hand`). Method: docs/correspondence.md.\n\n{hand_md}"))?;
    let rows = corpus_run::run_corpus(&files, spec, &RunOptions::default())?;
    write(&out.join("corpus.csv"), &corpus_run::corpus_csv(&rows))?;
    let md = corpus_run::corpus_md(&rows, &spec.payloads);
    write(&out.join("corpus.md"), &md)?;
    let recorded: Vec<corpus_run::CorpusRow> = rows.iter().filter(|r| r.derived.is_none()).cloned().collect();
    let t3 = table3::table3(&recorded);
    write(&out.join("table3.csv"), &table3::table3_csv(&t3))?;
    let t3_md = table3::table3_md(&t3);
    write(&out.join("table3.md"), &format!("# Table III over every recording (`cargo run --release --bin validate`)\n\nPer movement and payload, PSM and DMP in MuJoCo on the same recordings (imitation preset); PSM vs DMP = mean(PSM) / mean(DMP) - 1 with a 95% paired bootstrap interval ({} resamples of the recordings, seed {}). The paper's Table III: one repetition per motion. Method: docs/results.md.\n\n{t3_md}", table3::BOOTSTRAP_RESAMPLES, table3::BOOTSTRAP_SEED))?;
    if let Some(line) = md.lines().find(|l| l.starts_with("## PSM runs outside the bounds")) {
        println!(
            "corpus ({} recordings): {}; {}",
            files.len(),
            line.trim_start_matches("## "),
            out.join("corpus.md").display()
        );
    }
    Ok((corpus_run::corpus_checks(&rows), corpus_run::corpus_figures(&rows), t3_md, hand_md))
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
    out_dir(&args.out)?;
    let mut results = model_checks(args.states, args.seed).map_err(|e| e.to_string())?;
    results.extend(fit_checks());
    let root = psm::demo::corpus::repo_root();
    let docs = docs_root(args, root)?;
    results.extend(experiments(&args.out, docs).map_err(|e| format!("experiments: {e}"))?);
    let spec = corpus_spec(args, &["all".to_string()], Some(DERIVED_SAMPLE))?;
    let (checks, figures, t3, hands) = corpus(&[psm::demo::corpus::vicon_dir()], &spec, &args.out.join("corpus"))
        .map_err(|e| format!("corpus: {e}"))?;
    results.extend(checks);
    let blocks = [
        DocBlock { name: "corpus-figures", docs: &["docs/results.md"], text: figures },
        DocBlock { name: "table3-corpus", docs: &["docs/results.md"], text: t3 },
        DocBlock { name: "hand-error", docs: &["docs/correspondence.md"], text: hands },
    ];
    write_doc_blocks(&args.out, &blocks, docs)?;
    Ok(results)
}

/// The repository's root when `--write-docs` asks for its documents to be written: only from
/// its own results/ (an error otherwise, naming the flag).
fn docs_root<'a>(args: &Args, root: &'a Path) -> Result<Option<&'a Path>, String> {
    if !args.write_docs {
        return Ok(None);
    }
    if args.out.canonicalize().ok() != root.join("results").canonicalize().ok() {
        return Err(format!(
            "--write-docs writes README.md and docs/ from the repository's own results/, not from --out {}",
            args.out.display()
        ));
    }
    Ok(Some(root))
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
            Ok((results, ..)) => finish(&args, results),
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
