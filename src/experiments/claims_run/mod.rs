//! The pipeline of the `claims` command: the studies `validate` does not run (pushes, Coriolis
//! against speed, the ablation, the lowest feasible limits), then every claim judged on them and
//! on `validate`'s results read back typed (`summary.json`, `calibrated_limit.json`,
//! `corpus/table3.csv`). The command parses its arguments and prints the verdicts.
use std::path::{Path, PathBuf};

mod coriolis;
mod optimising;
mod payload;
mod plant;
mod printed;
pub mod recording_shards;
mod recovery;

use super::error::{read_validate_output, write_text as write, ExperimentError};
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::run::case::read_summary;
use super::studies::{
    ablation, claims, coriolis_speed, hold, limits, payload_refit, perturbation, plant_trials, tradeoff,
};
use crate::closed_loop::RunOptions;
use crate::demo::corpus::{part_of, Part};
use crate::demo::recording::{read_any, ReadOptions};
use crate::demo::Demonstration;
use coriolis::{coriolis_studies, coriolis_under_plant};
use optimising::optimising_studies;
use payload::{refit_under_plant, refits};
use plant::plant_study;
use printed::printed_studies;
use recovery::{borrow, recovery_studies};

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
    /// The folders of the per-recording studies' shards ([`recording_shards`]: the lowest limits,
    /// the ablation, the corpus under the plant) to read their rows from; empty: run them here.
    pub shards_from: &'a [PathBuf],
}

/// What the claims read from other commands' results.
struct Read {
    table3: Vec<claims::T3>,
    summary: Vec<crate::experiments::SummaryRow>,
    calibrated: limits::CalibratedRecord,
    imitation_pour: Vec<claims::ImitationPour>,
    retimed: Vec<limits::RetimedRow>,
    table3_derived: Vec<claims::T3>,
}

/// `validate`'s and `tradeoff`'s outputs under `out`, read typed; TOPP-RA's and the derived
/// recordings' where they have been run.
fn read_inputs(out: &Path) -> Result<Read, ExperimentError> {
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
    Ok(Read { table3, summary, calibrated, imitation_pour, retimed, table3_derived })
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
    let Read { table3, summary, calibrated, imitation_pour, retimed, table3_derived } = read_inputs(out)?;
    let demos: Vec<(String, Demonstration)> = spec.recordings.iter().map(|f| load(f)).collect::<Result<_, _>>()?;
    let one = load(spec.demo)?.1;
    let opts = RunOptions::default();

    let recovered = recovery_studies(&one, &demos, out, stage)?;

    let (speed, speed_evaluation, speed_printed) = coriolis_studies(&one, &demos, out, stage)?;
    let speed_plant = coriolis_under_plant(
        first_evaluation(&demos).map_or(("the default recording", &one), |(n, d)| (n.as_str(), d)),
        out,
        stage,
    )?;

    let PerRecording { lowest, ablation_runs, ablation_figs: figs, plant_rows } =
        per_recording_studies(spec, &demos, stage)?;

    stage("payload adaptation under a binding limit");
    let (refit, refit_evaluation) = refits((spec.demo, &one), &demos, &lowest, out, &opts)?;
    stage(&format!("payload adaptation under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    let refit_plant = refit_under_plant(&demos, (&one, &refit), &refit_evaluation, out, &opts)?;

    stage("the method as printed under the calibrated limit and in the payload study");
    let (limit_printed, refit_printed) = printed_studies(&one, &calibrated, &refit, out, &opts)?;

    let (plant_runs, limit_plant) = plant_study(&demos, &plant_rows, (&one, &calibrated), out, &opts, stage)?;

    let (optimising, optimising_plant) = optimising_studies(&demos, out, stage)?;

    let judged = claims::judge(&claims::Inputs {
        table3: &table3,
        table3_derived: &table3_derived,
        summary: &summary,
        calibrated: Some(&calibrated),
        lowest: &lowest,
        coriolis: &speed,
        coriolis_evaluation: (&speed_evaluation.0, &speed_evaluation.1),
        coriolis_printed: &speed_printed,
        coriolis_plant: (&speed_plant.0, &speed_plant.1),
        pushes: &recovered.default.0,
        holds: &recovered.default.1,
        recovery_evaluation: (&recovered.evaluation.0, borrow(&recovered.evaluation.1)),
        recovery_printed: borrow(&recovered.printed),
        recovery_plant: (&recovered.plant.0, borrow(&recovered.plant.1)),
        refit: &refit,
        refit_evaluation: (&refit_evaluation.0, &refit_evaluation.1),
        refit_printed: &refit_printed,
        refit_plant: (&refit_plant.0, &refit_plant.1),
        limit_printed: limit_printed.as_ref(),
        ablation: &ablation_runs,
        retimed: &retimed,
        imitation_pour: &imitation_pour,
        plant: (PLANT, &plant_runs),
        limit_plant: &limit_plant,
        optimising_evaluation: (&optimising.0, &optimising.1),
        optimising_plant: (&optimising_plant.0, &optimising_plant.1),
    });
    write(&out.join("claims.json"), &claims::claims_json(&judged))?;
    write(&out.join("claims.md"), &claims::claims_md(&judged))?;
    const RESULTS: &[&str] = &["docs/results.md"];
    let blocks = [
        DocBlock { name: "claims", docs: RESULTS, text: claims::claims_table(&judged) },
        DocBlock { name: "ablation", docs: RESULTS, text: ablation::ablation_md(&figs) },
        DocBlock { name: "coriolis-speed", docs: RESULTS, text: coriolis_speed::coriolis_speed_md(&speed) },
        DocBlock { name: "lowest-limits", docs: RESULTS, text: limits::lowest_limits_md(&lowest) },
        DocBlock { name: "perturbation", docs: RESULTS, text: perturbation::perturbation_md(&recovered.default.0) },
        DocBlock { name: "hold", docs: RESULTS, text: hold::hold_md(&recovered.default.1) },
        DocBlock { name: "payload-refit", docs: RESULTS, text: payload_refit::payload_refit_md(&refit) },
    ];
    write_doc_blocks(out, &blocks, spec.docs)?;
    Ok(judged)
}

/// The per-recording studies of `spec.recordings` ([`recording_shards`]), run here or read from
/// `spec.shards_from`'s shards.
pub struct PerRecording {
    /// The lowest limit at 1 kg of each recording (`limits/lowest_limits.csv`).
    pub lowest: Vec<(String, limits::LowestLimit)>,
    /// The ablation's runs, recording by recording.
    pub ablation_runs: Vec<ablation::AblationRun>,
    /// Their figures per variant (`ablation.csv`, `ablation.md`).
    pub ablation_figs: Vec<ablation::VariantFigures>,
    /// The corpus claims' runs under the plant (`plant/claims.csv`).
    pub plant_rows: Vec<plant_trials::TrialRow>,
}

/// The per-recording studies alone (`claims --recording-studies`): run on `spec.recordings` or
/// read from `spec.shards_from`'s shards; `limits/lowest_limits.csv`, `ablation.csv`,
/// `ablation.md` and `plant/claims.csv` written under `spec.out`; `validate`'s outputs are not
/// read.
pub fn measure_recording_studies(spec: &ClaimsSpec, stage: &dyn Fn(&str)) -> Result<PerRecording, ExperimentError> {
    let demos: Vec<(String, Demonstration)> = spec.recordings.iter().map(|f| load(f)).collect::<Result<_, _>>()?;
    per_recording_studies(spec, &demos, stage)
}

/// The per-recording studies of `demos` (`spec.recordings` loaded): run here, or read from
/// `spec.shards_from`'s shards; their files (`limits/lowest_limits.csv`, `ablation.csv`,
/// `ablation.md`, `plant/claims.csv`) written under `spec.out`.
fn per_recording_studies(
    spec: &ClaimsSpec,
    demos: &[(String, Demonstration)],
    stage: &dyn Fn(&str),
) -> Result<PerRecording, ExperimentError> {
    let studies = if spec.shards_from.is_empty() {
        recording_shards::recording_studies(demos, &RunOptions::default(), stage)?
    } else {
        stage(&format!(
            "the per-recording studies ({} recordings, from {} shards)",
            demos.len(),
            spec.shards_from.len()
        ));
        recording_shards::unique_names(demos)?;
        recording_shards::merge_recording_shards(spec.shards_from, spec.recordings)?
    };
    let (mut lowest, mut ablation_runs, mut plant_rows) = (Vec::new(), Vec::new(), Vec::new());
    for s in studies {
        lowest.push((s.name, s.lowest));
        ablation_runs.extend(s.ablation);
        plant_rows.extend(s.plant);
    }
    let out = spec.out;
    write(&out.join("limits/lowest_limits.csv"), &limits::lowest_limits_csv(&lowest))?;
    let ablation_figs = ablation::figures(&ablation_runs);
    write(&out.join("ablation.csv"), &ablation::ablation_csv(&ablation_figs))?;
    write(&out.join("ablation.md"), &format!("# The method as printed against each repair (`cargo run --release --bin claims`)\n\nImitation preset, every scaption recording at 1 kg, PSM and DMP in MuJoCo (docs/results.md).\n\n{}", ablation::ablation_md(&ablation_figs)))?;
    write(&out.join("plant/claims.csv"), &plant_trials::trials_csv(&plant_rows))?;
    Ok(PerRecording { lowest, ablation_runs, ablation_figs, plant_rows })
}

/// [`PLANT`], the plant the claims are judged under too.
fn plant() -> Result<crate::closed_loop::Plant, ExperimentError> {
    crate::closed_loop::Plant::named(PLANT).map_err(|e| ExperimentError::flag(format!("plant {PLANT}"), e.to_string()))
}

/// A rig factory per draw of [`PLANT`] ([`PLANT_DRAWS`] seeded draws) for the arm `arm`, each
/// taking the payload [kg].
type PlantRigs = Vec<Box<dyn Fn(f64) -> Result<crate::closed_loop::Rig, ExperimentError> + Sync>>;

fn plant_rigs(arm: crate::robot::Arm) -> Result<PlantRigs, ExperimentError> {
    let plant = plant()?;
    Ok((0..PLANT_DRAWS)
        .map(|trial| {
            let draw = plant.draw(PLANT_SEED, trial);
            Box::new(move |kg: f64| {
                crate::closed_loop::Rig::drawn(arm, crate::robot::Payload::new(kg), None, &draw)
                    .map_err(|e| ExperimentError::run(format!("plant {PLANT}, draw {trial}"), e.to_string()))
            }) as Box<dyn Fn(f64) -> Result<crate::closed_loop::Rig, ExperimentError> + Sync>
        })
        .collect())
}

/// The first recording of `demos` in the evaluation part of the split (the held-out recording of
/// the single-recording studies).
fn first_evaluation(demos: &[(String, Demonstration)]) -> Option<&(String, Demonstration)> {
    demos.iter().find(|(n, _)| part_of(n) == Part::Evaluation)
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

/// The payload of the lowest-limits study [kg] (the paper's limited case).
const LOWEST_LIMITS_KG: f64 = 1.0;
