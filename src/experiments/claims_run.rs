//! The pipeline of the `claims` command: the studies `validate` does not run (pushes, Coriolis
//! against speed, the ablation, the lowest feasible limits), then every claim judged on them and
//! on `validate`'s results read back typed (`summary.json`, `calibrated_limit.json`,
//! `corpus/table3.csv`). The command parses its arguments and prints the verdicts.
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::error::{read_validate_output, write_text as write, ExperimentError};
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::outputs::plots;
use super::run::case::read_summary;
use super::run::case::Case;
use super::studies::plant_trials::{self, TrialSpec};
use super::studies::{ablation, claims, coriolis_speed, hold, limits, payload_refit, perturbation, tradeoff};
use crate::closed_loop::{Plant, RunOptions};
use crate::demo::uiprmd::{read_any, ReadOptions};
use crate::demo::Demonstration;
use crate::phase_space::config::PsmConfig;

/// What the claims are measured on and where they go.
#[derive(Debug, Clone)]
pub struct ClaimsSpec<'a> {
    /// The results folder: `validate`'s outputs are read from it, the claims' written to it.
    pub out: &'a Path,
    /// The recordings of the per-recording studies (lowest limits, ablation).
    pub recordings: &'a [PathBuf],
    /// The recording of the speed and push studies.
    pub demo: &'a Path,
    /// The repository's root, to write docs/results.md's blocks (`--write-docs`); none: only
    /// `out/blocks/`.
    pub docs: Option<&'a Path>,
}

fn load(path: &Path) -> Result<(String, Demonstration), ExperimentError> {
    let d = read_any(path, &ReadOptions::default())?;
    Ok((crate::demo::corpus::recording_name(path), d))
}

/// Measures the claims' studies, judges every claim and writes `claims.json`, `claims.md`, the
/// studies' files and the blocks under `spec.out`. `stage` is told each study as it starts.
/// `validate`'s outputs are read first: a missing one is an error before any long run.
pub fn measure_claims(spec: &ClaimsSpec, stage: &dyn Fn(&str)) -> Result<Vec<claims::Claim>, ExperimentError> {
    let out = spec.out;
    let table3_path = out.join("corpus/table3.csv");
    let table3 = claims::read_table3(&read_validate_output(&table3_path)?, &table3_path)?;
    let summary = read_summary(&out.join("summary.json"))?;
    let calibrated = limits::read_calibrated(&out.join("calibrated_limit.json"))?;
    let imitation_pour = read_imitation_pour(out)?;
    // TOPP-RA beside the PSM needs toppra and Pinocchio (scripts/compare-toppra.sh): read when
    // it has been run, reported as not measured otherwise.
    let retimed = read_if_measured(&out.join("limits/toppra.csv"), limits::read_retimed)?;
    // Table III over the derived recordings of the full `--derive all` run: read when it has been
    // run, reported as not measured otherwise.
    let table3_derived = read_if_measured(&out.join("corpus-derived/table3_derived.csv"), claims::read_table3)?;
    let demos: Vec<(String, Demonstration)> = spec.recordings.iter().map(|f| load(f)).collect::<Result<_, _>>()?;
    let one = load(spec.demo)?.1;
    let opts = RunOptions::default();

    stage("pushes");
    let pushes = perturbation::perturbation(&one, 0.0, &perturbation::FORCES_N, &opts)?;
    write(&out.join("perturbation.csv"), &perturbation::perturbation_csv(&pushes))?;

    stage("holds");
    let holds = hold::hold(&one, 0.0, &hold::HOLD_S, &hold::AT)?;
    write(&out.join("hold.csv"), &hold::hold_csv(&holds))?;

    stage("Coriolis against speed");
    let speed = coriolis_speed::coriolis_speed(&one, 1.0, &coriolis_speed::SPEEDS, &opts)?;
    write(&out.join("coriolis_speed.csv"), &coriolis_speed::coriolis_speed_csv(&speed))?;
    plots::coriolis_speed(&out.join("plots/coriolis_speed.svg"), &speed)?;

    stage(&format!("the method as printed against each repair ({} recordings)", demos.len()));
    let ablation_runs = ablation::ablation(&demos, 1.0, &opts);
    let figs = ablation::figures(&ablation_runs);
    write(&out.join("ablation.csv"), &ablation::ablation_csv(&figs))?;
    write(&out.join("ablation.md"), &format!("# The method as printed against each repair (`cargo run --release --bin claims`)\n\nImitation preset, every scaption recording at 1 kg, PSM and DMP in MuJoCo (docs/results.md).\n\n{}", ablation::ablation_md(&figs)))?;

    stage(&format!("lowest feasible limits ({} recordings, bisection)", demos.len()));
    let lowest = lowest_limits(&demos, &opts)?;
    write(&out.join("limits/lowest_limits.csv"), &limits::lowest_limits_csv(&lowest))?;

    stage("payload adaptation under a binding limit");
    let (refit, refit_evaluation) = refits((spec.demo, &one), &demos, &lowest, out, &opts)?;

    let (plant_runs, limit_plant) = plant_study(&demos, (&one, &calibrated), out, &opts, stage)?;

    let judged = claims::judge(&claims::Inputs {
        table3: &table3,
        table3_derived: &table3_derived,
        summary: &summary,
        calibrated: Some(&calibrated),
        lowest: &lowest,
        coriolis: &speed,
        pushes: &pushes,
        holds: &holds,
        refit: &refit,
        refit_evaluation: (&refit_evaluation.0, &refit_evaluation.1),
        ablation: &ablation_runs,
        retimed: &retimed,
        imitation_pour: &imitation_pour,
        plant: (PLANT, &plant_runs),
        limit_plant: &limit_plant,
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
        DocBlock { name: "hold", docs: RESULTS, text: hold::hold_md(&holds) },
        DocBlock { name: "payload-refit", docs: RESULTS, text: payload_refit::payload_refit_md(&refit) },
    ];
    write_doc_blocks(out, &blocks, spec.docs)?;
    Ok(judged)
}

/// The rows of an optional input at `path` read by `parse`: none when the file does not exist (its
/// study has not been run: the claims it feeds say "not measured"); another read error names it.
fn read_if_measured<T>(
    path: &Path,
    parse: impl Fn(&str, &Path) -> Result<Vec<T>, ExperimentError>,
) -> Result<Vec<T>, ExperimentError> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse(&text, path),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(ExperimentError::results(path, format!("cannot read: {e}"))),
    }
}

/// The plant the corpus claims are judged under too, the payloads [kg], the draws per recording
/// and their seed (`validate`'s default).
const PLANT: &str = "yumi";
const PLANT_PAYLOADS_KG: [f64; 2] = [0.0, 1.0];
const PLANT_DRAWS: usize = 4;
const PLANT_SEED: u64 = 20_261_213;

/// Every recording of `demos` at [`PLANT_PAYLOADS_KG`] under [`PLANT`], the imitation preset, PSM
/// and DMP on the same draws (`plant/claims.csv` under `out`), paired for the claims; and the
/// calibrated case (`calibrated`'s limit on its recording `one` at 1 kg) on the same draws
/// (`plant/limits.csv`), for the limits claim.
fn plant_study(
    demos: &[(String, Demonstration)],
    (one, calibrated): (&Demonstration, &limits::CalibratedRecord),
    out: &Path,
    opts: &RunOptions,
    stage: &dyn Fn(&str),
) -> Result<(Vec<claims::PlantRun>, Vec<plant_trials::TrialRow>), ExperimentError> {
    stage(&format!(
        "the corpus claims under the `{PLANT}` plant ({} recordings x {PLANT_PAYLOADS_KG:?} kg, {PLANT_DRAWS} draws each), and the calibrated limit",
        demos.len()
    ));
    let cases: Vec<Case> = demos
        .iter()
        .flat_map(|(_, d)| {
            PLANT_PAYLOADS_KG.map(|kg| Case::with_config("scaption", d.clone(), PsmConfig::scaption().with_payload(kg)))
        })
        .collect();
    let plant = Plant::named(PLANT).map_err(|e| ExperimentError::flag(format!("plant {PLANT}"), e.to_string()))?;
    let spec = TrialSpec { plant, trials: PLANT_DRAWS, seed: PLANT_SEED, believed_kg: None };
    let rows = plant_trials::run_trials(&cases, &spec, opts, &|| ())?;
    write(&out.join("plant/claims.csv"), &plant_trials::trials_csv(&rows))?;
    let limited = Case::new("scaption", one.clone(), 1.0, Some(calibrated.limit_nm))?;
    let limit_rows = plant_trials::run_trials(&[limited], &spec, opts, &|| ())?;
    write(&out.join("plant/limits.csv"), &plant_trials::trials_csv(&limit_rows))?;
    Ok((claims::plant_runs(&rows), limit_rows))
}

/// The trade-off's weight-0 PSM on the pour at 0 and 1 kg (`tradeoff/pour.csv`,
/// `tradeoff/pour-1kg.csv` under `out`): the optimising claim's control.
fn read_imitation_pour(out: &Path) -> Result<Vec<claims::ImitationPour>, ExperimentError> {
    let mut imitation_pour = Vec::new();
    for (kg, file) in [(0.0, "tradeoff/pour.csv"), (1.0, "tradeoff/pour-1kg.csv")] {
        let path = out.join(file);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            ExperimentError::results(&path, format!("cannot read: {e}; run `cargo run --release --bin tradeoff`"))
        })?;
        let (psm_msq, dmp_msq) = tradeoff::weight_zero(&text, &path)?;
        imitation_pour.push(claims::ImitationPour { payload_kg: kg, psm_msq, dmp_msq });
    }
    Ok(imitation_pour)
}

/// The payload study's rows on the default recording, and an evaluation recording's name and rows.
type Refits = (Vec<payload_refit::RefitRow>, (String, Vec<payload_refit::RefitRow>));

/// The payload study under a binding limit on the default recording `one` (at `path`), written to
/// `payload_refit.csv`, and on the first evaluation recording among `demos` (the held-out part of
/// the split), written to `payload_refit_evaluation.csv` with its name.
fn refits(
    (path, one): (&Path, &Demonstration),
    demos: &[(String, Demonstration)],
    lowest: &[(String, limits::LowestLimit)],
    out: &Path,
    opts: &RunOptions,
) -> Result<Refits, ExperimentError> {
    let refit = refit_under_lowest(&crate::demo::corpus::recording_name(path), one, lowest, opts)?;
    write(&out.join("payload_refit.csv"), &payload_refit::payload_refit_csv(&refit))?;
    let held_out = demos.iter().find(|(n, _)| crate::demo::corpus::part_of(n) == crate::demo::corpus::Part::Evaluation);
    let Some((name, demo)) = held_out else { return Ok((refit, (String::new(), Vec::new()))) };
    let rows = refit_under_lowest(name, demo, lowest, opts)?;
    write(
        &out.join("payload_refit_evaluation.csv"),
        &format!("# {name}\n{}", payload_refit::payload_refit_csv(&rows)),
    )?;
    Ok((refit, (name.clone(), rows)))
}

/// The payload study on the recording `name` (`one`) under the lowest limit its PSM holds at the
/// heaviest payload (from `lowest`, or found by bisection).
fn refit_under_lowest(
    name: &str,
    one: &Demonstration,
    lowest: &[(String, limits::LowestLimit)],
    opts: &RunOptions,
) -> Result<Vec<payload_refit::RefitRow>, ExperimentError> {
    let heaviest = payload_refit::PAYLOADS_KG.iter().copied().fold(0.0, f64::max);
    let found = lowest.iter().find(|(n, _)| n == name && heaviest == LOWEST_LIMITS_KG).map(|(_, l)| l.clone());
    let l = match found {
        Some(l) => l,
        None => limits::lowest_feasible_limit(one, heaviest, limits::dmp_peak(one, heaviest, opts)?, opts)?,
    };
    let limit = l.lowest_nm.ok_or_else(|| {
        ExperimentError::run(format!("{name} at {heaviest} kg"), "no limit up to the DMP's peak is held".to_string())
    })?;
    payload_refit::payload_refit(one, limit, &payload_refit::PAYLOADS_KG, opts)
}

/// The payload of the lowest-limits study [kg] (the paper's limited case).
const LOWEST_LIMITS_KG: f64 = 1.0;

/// The lowest feasible limit of each recording at [`LOWEST_LIMITS_KG`], in parallel with a progress bar; an error
/// names the recording.
fn lowest_limits(
    demos: &[(String, Demonstration)],
    opts: &RunOptions,
) -> Result<Vec<(String, limits::LowestLimit)>, ExperimentError> {
    let bar = indicatif::ProgressBar::new(demos.len() as u64);
    let named = |name: &str| {
        let name = name.to_string();
        move |e: ExperimentError| ExperimentError::run(name, e.to_string())
    };
    let lowest: Vec<Result<(String, limits::LowestLimit), ExperimentError>> = demos
        .par_iter()
        .map(|(name, d)| {
            let peak = limits::dmp_peak(d, LOWEST_LIMITS_KG, opts).map_err(named(name))?;
            let l = limits::lowest_feasible_limit(d, LOWEST_LIMITS_KG, peak, opts).map_err(named(name))?;
            bar.inc(1);
            Ok((name.clone(), l))
        })
        .collect();
    bar.finish_and_clear();
    lowest.into_iter().collect()
}
