//! The pipeline of `validate`: the default run ([`default_run`]: the model and fit checks, the
//! paper's experiments in MuJoCo ([`paper_experiments`]) and a corpus run with its reports
//! ([`corpus_reports`])), one case ([`single_case`]) and the checks' report ([`write_checks`]).
//! The command parses its arguments and prints; these run the cases and write the files.
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::error::{write_text as write, ExperimentError};
use super::outputs::case_report::case_report;
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::outputs::output::{run_and_write, write_case};
use super::outputs::report::{self, report, table_iii};
use super::run::case::{summary_json, summary_json_with_input, Case, RunSummary};
use super::run::checks::run_checks;
use super::run::paper;
use super::run::run_key::Controller;
use super::studies::corpus_run::{self, CorpusSpec};
use super::studies::plant_trials::{self, TrialSpec};
use super::studies::{hand_error, limits, marker_margins, table3};
use crate::closed_loop::RunOptions;
use crate::mujoco::checks::CheckResult;
use crate::mujoco::suite::model_checks;

/// The paper's experiments in MuJoCo, the cases of `paper::paper_cases`: writes summary.json,
/// report.md, trajectories/ and the blocks of the Table III and experiment 2 under `out` (with
/// `docs`, the repository's root, into README.md and docs/results.md too), and returns the checks
/// of the runs and the calibrated cases (built from the DMP's runs). `done` is called as each
/// case finishes (a progress bar).
pub fn paper_experiments(
    cases: &[Case],
    out: &Path,
    docs: Option<&Path>,
    done: &(dyn Fn() + Sync),
) -> Result<(Vec<CheckResult>, Vec<Case>), ExperimentError> {
    let opts = RunOptions::default();
    // The cases are independent (each writes its own files): run side by side, kept in order.
    let per_case: Vec<Vec<RunSummary>> = cases
        .par_iter()
        .map(|c| {
            let r = run_and_write(c, &opts, out);
            done();
            r
        })
        .collect::<Result<_, _>>()?;
    let mut rows: Vec<RunSummary> = per_case.into_iter().flatten().collect();
    // Each calibration is a bisection, one probe after another: the two side by side.
    let files = [("scaption", "calibrated_limit.json"), ("pour", "calibrated_limit_pour.json")];
    let calibrated: Vec<limits::Calibrated> = files
        .par_iter()
        .map(|(motion, _)| calibrated_case(paper::plain_1kg(cases, motion)?, &rows, &opts))
        .collect::<Result<_, _>>()?;
    let mut calibrations = Vec::new();
    for ((_, file), c) in files.iter().zip(calibrated) {
        write(&out.join(file), &serde_json::to_string_pretty(&c).expect("serialisable"))?;
        // The files of the runs at the calibrated limit (the probes write none).
        write_case(out, c.case(), &c.runs)?;
        rows.extend(c.runs.rows.iter().cloned());
        calibrations.push(c);
    }
    write(&out.join("summary.json"), &summary_json(&rows))?;
    write(&out.join("report.md"), &report(&rows, crate::demo::corpus::DEFAULT_SCAPTION))?;
    let blocks = [
        DocBlock { name: "table-iii", docs: &["README.md", "docs/results.md"], text: table_iii(&rows) },
        DocBlock { name: "experiment-2", docs: &["docs/results.md"], text: report::experiment_2(&rows) },
    ];
    write_doc_blocks(out, &blocks, docs)?;
    let mut checks = run_checks(&rows);
    checks.extend(calibrations.iter().map(limits::calibrated_check));
    Ok((checks, calibrations.iter().map(|c| c.case().clone()).collect()))
}

/// The Monte Carlo of `spec`'s plant on `cases`: `out/plant.csv` and `out/plant.md`, with a
/// progress bar on a terminal; the table of `plant.md`.
pub fn plant_reports(cases: &[Case], spec: &TrialSpec, out: &Path) -> Result<String, ExperimentError> {
    let bar = indicatif::ProgressBar::new((cases.len() * spec.draws()) as u64)
        .with_message(format!("plant {}", spec.plant.name));
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"),
    );
    let rows = plant_trials::run_trials(cases, spec, &RunOptions::default(), &|| bar.inc(1));
    bar.finish_and_clear();
    write_plant_reports(&rows?, spec, out)
}

/// The files of [`plant_reports`] from the Monte Carlo's `rows` (in case order, then draw):
/// `plant.csv`, `plant.md`; the table.
pub fn write_plant_reports(
    rows: &[plant_trials::TrialRow],
    spec: &TrialSpec,
    out: &Path,
) -> Result<String, ExperimentError> {
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    write(&out.join("plant.csv"), &plant_trials::trials_csv(rows))?;
    let table = plant_trials::trials_table(rows);
    let plant_json = serde_json::to_string(&spec.plant).expect("serialisable");
    write(
        &out.join("plant.md"),
        &format!(
            "# PSM and DMP on a plant the controller does not know (`cargo run --release --bin validate`)\n\nPlant `{}`, {} draws per case (seed {}; docs/plants.md gives each figure's source): the PSM fitted and the DMP learned once per case on the controller's model (the URDF's with the payload it believes), both run on the same draws. Each figure: the mean over the draws with its 95% interval (Student's t, its lower end clipped at 0 for figures that cannot be negative; shares: Wilson). Per draw: `plant.csv`.\n\nThe plant: `{}`\n\n{table}",
            spec.plant.name,
            spec.draws(),
            spec.seed,
            plant_json
        ),
    )?;
    Ok(table)
}

/// The model-calibrated limit case of `case` (a plain case at 1 kg): the paper's ratio of our
/// DMP's peak in `rows` (or the lowest limit held where that is not).
fn calibrated_case(case: &Case, rows: &[RunSummary], opts: &RunOptions) -> Result<limits::Calibrated, ExperimentError> {
    let dmp = rows
        .iter()
        .find(|r| r.case == case.stem() && r.controller == Controller::Dmp)
        .and_then(|r| r.metrics.as_ref())
        .ok_or_else(|| {
            ExperimentError::run(format!("the {} DMP at 1 kg", case.motion), "it failed (summary.json says why)")
        })?;
    limits::calibrated(case, crate::closed_loop::metrics::peak(dmp), opts)
}

/// What a corpus run gives besides its files.
#[derive(Debug, Clone)]
pub struct CorpusReports {
    /// The checks of its runs (gates and open bounds).
    pub checks: Vec<CheckResult>,
    /// The corpus figures (docs/results.md's block).
    pub figures: String,
    /// Table III at scale (docs/results.md's block).
    pub table3_md: String,
    /// The hand's orientation per subject (docs/correspondence.md's block).
    pub hand_md: String,
    /// The recordings against the limits of plausible marker data (docs/correspondence.md's block).
    pub margins_md: String,
    /// Recordings run (as recorded).
    pub recordings: usize,
    /// PSM runs outside a bound, of how many.
    pub outside: corpus_run::RunsOutside,
}

/// The corpus run of `files` under `spec`: `out/corpus.csv`, `out/corpus.md`, `out/table3.csv`,
/// `out/table3.md` (`out/table3_derived.csv` over the derived recordings, if any), and the hand's orientation under both mappings of the correspondence
/// (`out/hand_error.csv`, `out/hand_error.md`).
pub fn corpus_reports(files: &[PathBuf], spec: &CorpusSpec, out: &Path) -> Result<CorpusReports, ExperimentError> {
    let files = corpus_run::recordings(files)?;
    corpus_run::check_payloads(&spec.payloads)?;
    let rows = corpus_run::run_corpus(&files, spec, &RunOptions::default())?;
    write_corpus_reports(&files, spec, &rows, out)
}

/// The files of [`corpus_reports`] from the corpus run's `rows` (in case order) over the
/// recordings `files` (as [`corpus_run::recordings`] gives them) under `spec`.
pub fn write_corpus_reports(
    files: &[PathBuf],
    spec: &CorpusSpec,
    rows: &[corpus_run::CorpusRow],
    out: &Path,
) -> Result<CorpusReports, ExperimentError> {
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    let hands = hand_error::hand_errors(files)?;
    let hand_md = hand_error::hand_error_md(&hands);
    write(&out.join("hand_error.csv"), &hand_error::hand_error_csv(&hands))?;
    write(&out.join("hand_error.md"), &format!("# The hand's orientation in the correspondence (`cargo run --release --bin validate`)\n\nPer recording with hand markers (wrist bar and finger marker), the angle of the rotation between the robot's hand frame and the human's, with the wrist joints at rest (the paper's three-marker mapping, the pipeline's default) and with the hand mapping (`correspond --mapping hand`). Method: docs/correspondence.md.\n\n{hand_md}"))?;
    let margins_md = marker_margins::marker_margins_md(&marker_margins::marker_margins(files)?);
    write(&out.join("marker_margins.md"), &format!("# The recordings against the limits of plausible marker data (`cargo run --release --bin validate`)\n\nA recording beyond a limit is refused, or mended with `--implausible repair` (docs/correspondence.md, \"Implausible marker data\").\n\n{margins_md}"))?;
    write(&out.join("corpus.csv"), &corpus_run::corpus_csv(rows))?;
    let md = corpus_run::corpus_md(rows, &spec.payloads);
    write(&out.join("corpus.md"), &md)?;
    let t3 = table3::table3(rows);
    write(&out.join("table3.csv"), &table3::table3_csv(&t3))?;
    // Table III over the derived recordings too, when the run made any (`claims` reads the full
    // set's, `corpus-derived/table3_derived.csv`).
    let t3_derived = table3::table3_derived(rows);
    if !t3_derived.is_empty() {
        write(&out.join("table3_derived.csv"), &table3::table3_csv(&t3_derived))?;
    }
    let t3_md = table3::table3_md(&t3);
    write(&out.join("table3.md"), &format!("# Table III over every recording (`cargo run --release --bin validate`)\n\nPer movement and payload, PSM and DMP in MuJoCo on the same recordings (imitation preset); PSM vs DMP = mean(PSM) / mean(DMP) - 1 with a 95% paired bootstrap interval ({} resamples of the recordings, seed {}). The paper's Table III: one repetition per motion. Method: docs/results.md.\n\n{t3_md}", table3::BOOTSTRAP_RESAMPLES, table3::BOOTSTRAP_SEED))?;
    Ok(CorpusReports {
        checks: corpus_run::corpus_checks(rows),
        figures: corpus_run::corpus_figures(rows),
        table3_md: t3_md,
        hand_md,
        margins_md,
        recordings: files.len(),
        outside: corpus_run::runs_outside(rows),
    })
}

/// What `validate`'s default run runs and where it writes.
#[derive(Debug, Clone)]
pub struct DefaultRun<'a> {
    /// The results folder.
    pub out: &'a Path,
    /// The repository's root, to write the documents' blocks (`--write-docs`); none: only
    /// `out/blocks/`.
    pub docs: Option<&'a Path>,
    /// Random joint states per arm of the model checks.
    pub states: usize,
    /// Their seed.
    pub seed: u64,
    /// The corpus run (into `out/corpus`).
    pub corpus: CorpusSpec,
    /// The Monte Carlo on the paper's cases (into `out/plant`).
    pub plant: TrialSpec,
}

/// `validate`'s default run: the model checks against MuJoCo, the fit checks, the paper's
/// experiments and the corpus run over the shipped recordings, with a progress bar on a
/// terminal; the checks of all, and the corpus run's reports.
pub fn default_run(spec: &DefaultRun) -> Result<(Vec<CheckResult>, CorpusReports), ExperimentError> {
    std::fs::create_dir_all(spec.out).map_err(ExperimentError::write(spec.out))?;
    // The model checks run one after another; the fits' checks beside them fill the other core.
    let (model, fits) = rayon::join(|| model_checks(spec.states, spec.seed), super::run::checks::fit_checks);
    let mut results = model?;
    results.extend(fits);
    let cases = paper::paper_cases()?;
    let bar = indicatif::ProgressBar::new(cases.len() as u64).with_message("MuJoCo experiments");
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} {bar:40} {pos}/{len} {elapsed}").expect("valid template"),
    );
    // The corpus does not need the paper's cases: both at once, so that the calibrations'
    // bisections (a probe after another) leave no core idle.
    let (experiments, corpus) = rayon::join(
        || paper_experiments(&cases, spec.out, spec.docs, &|| bar.inc(1)),
        || corpus_reports(&[crate::demo::corpus::vicon_dir()], &spec.corpus, &spec.out.join("corpus")),
    );
    bar.finish_and_clear();
    let (checks, calibrated) = experiments?;
    let corpus = corpus?;
    results.extend(checks);
    let all: Vec<Case> = cases.into_iter().chain(calibrated).collect();
    let plant_table = plant_reports(&all, &spec.plant, &spec.out.join("plant"))?;
    results.extend(corpus.checks.iter().cloned());
    let blocks = [
        DocBlock { name: "corpus-figures", docs: &["docs/results.md"], text: corpus.figures.clone() },
        DocBlock { name: "table3-corpus", docs: &["docs/results.md"], text: corpus.table3_md.clone() },
        DocBlock { name: "hand-error", docs: &["docs/correspondence.md"], text: corpus.hand_md.clone() },
        DocBlock { name: "marker-margins", docs: &["docs/correspondence.md"], text: corpus.margins_md.clone() },
        DocBlock { name: "plant-paper", docs: &["docs/results.md"], text: plant_table },
    ];
    write_doc_blocks(spec.out, &blocks, spec.docs)?;
    Ok((results, corpus))
}

/// One case on any input: the PSM fitted, both controllers (and the case's given reference, if
/// any) in MuJoCo, `summary.json`, `report.md` and the runs' files under `out`; with a reference,
/// `reference.md` and its block `reference-comparison` (with `docs`, into docs/results.md); the
/// checks of the runs.
pub fn single_case(case: &Case, out: &Path, docs: Option<&Path>) -> Result<Vec<CheckResult>, ExperimentError> {
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    let rows = run_and_write(case, &RunOptions::default(), out)?;
    write(&out.join("summary.json"), &summary_json_with_input(&rows, &case.demo))?;
    write(&out.join("report.md"), &case_report(case, &rows))?;
    if let Some(reference) = &case.reference {
        let table = report::controllers_table(&rows);
        let source = reference.source.display();
        write(&out.join("reference.md"), &format!("# A given trajectory beside PSM and DMP (`validate --reference`)\n\n`{source}` run under the DMP's law (its samples by time plus the PD (100, 20), computed torque with the controller's model), on {}, with PSM and DMP learned from it, the same metrics (docs/results.md, \"Any trajectory in the same loop\").\n\n{table}", case.demo.source.display()))?;
        write_doc_blocks(
            out,
            &[DocBlock { name: "reference-comparison", docs: &["docs/results.md"], text: table }],
            docs,
        )?;
    }
    Ok(run_checks(&rows))
}

/// The checks as a Markdown table (`model_checks.md`).
pub fn checks_md(results: &[CheckResult]) -> String {
    let mut md = String::from(
        "| check | samples | worst | tolerance | unit | result | detail |\n|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        md.push_str(&format!(
            "| {} | {} | {:.2e} | {:.2e} | {} | {} | {} |\n",
            r.name,
            r.samples,
            r.worst,
            r.tolerance,
            r.unit,
            r.verdict(),
            r.detail
        ));
    }
    md
}

/// Writes `model_checks.json` and `model_checks.md` under `out`.
pub fn write_checks(out: &Path, results: &[CheckResult]) -> Result<(), ExperimentError> {
    let json = serde_json::to_string_pretty(&serde_json::json!({ "model_checks": results })).expect("serialisable");
    write(&out.join("model_checks.json"), &json)?;
    write(&out.join("model_checks.md"), &checks_md(results))
}
