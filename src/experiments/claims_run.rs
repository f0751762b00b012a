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
use crate::closed_loop::{Plant, Rig, RunOptions};
use crate::demo::corpus::{part_of, Part};
use crate::demo::uiprmd::{read_any, ReadOptions};
use crate::demo::Demonstration;
use crate::experiments::run::run_key::Controller;
use crate::phase_space::config::PsmConfig;
use crate::robot::Payload;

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

    let recovered = recovery_studies(&one, &demos, out, stage)?;

    let (speed, speed_evaluation, speed_printed) = coriolis_studies(&one, &demos, out, stage)?;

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

    stage("the method as printed under the calibrated limit and in the payload study");
    let (limit_printed, refit_printed) = printed_studies(&one, &calibrated, &refit, out, &opts)?;

    let (plant_runs, limit_plant) = plant_study(&demos, (&one, &calibrated), out, &opts, stage)?;

    let judged = claims::judge(&claims::Inputs {
        table3: &table3,
        table3_derived: &table3_derived,
        summary: &summary,
        calibrated: Some(&calibrated),
        lowest: &lowest,
        coriolis: &speed,
        coriolis_evaluation: (&speed_evaluation.0, &speed_evaluation.1),
        coriolis_printed: &speed_printed,
        pushes: &recovered.default.0,
        holds: &recovered.default.1,
        recovery_evaluation: (&recovered.evaluation.0, borrow(&recovered.evaluation.1)),
        recovery_printed: borrow(&recovered.printed),
        recovery_plant: borrow(&recovered.plant),
        refit: &refit,
        refit_evaluation: (&refit_evaluation.0, &refit_evaluation.1),
        refit_printed: &refit_printed,
        limit_printed: limit_printed.as_ref(),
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
        DocBlock { name: "perturbation", docs: RESULTS, text: perturbation::perturbation_md(&recovered.default.0) },
        DocBlock { name: "hold", docs: RESULTS, text: hold::hold_md(&recovered.default.1) },
        DocBlock { name: "payload-refit", docs: RESULTS, text: payload_refit::payload_refit_md(&refit) },
    ];
    write_doc_blocks(out, &blocks, spec.docs)?;
    Ok(judged)
}

/// The Coriolis study's rows: on the default recording, on the first evaluation recording (its
/// name), and of the method as printed on the default recording.
type Speeds = (Vec<coriolis_speed::SpeedRow>, (String, Vec<coriolis_speed::SpeedRow>), Vec<coriolis_speed::SpeedRow>);

/// The Coriolis study at 1 kg on `one` (`coriolis_speed.csv` and its plot under `out`), on the
/// first evaluation recording among `demos` (`coriolis_speed_evaluation.csv`), and for the method
/// as printed on `one` (`coriolis_speed_printed.csv`).
fn coriolis_studies(
    one: &Demonstration,
    demos: &[(String, Demonstration)],
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<Speeds, ExperimentError> {
    let opts = RunOptions::default();
    let run = |demo: &Demonstration, config: PsmConfig, file: &str| {
        let rows =
            coriolis_speed::coriolis_speed_with(demo, &config.with_payload(1.0), &coriolis_speed::SPEEDS, &opts)?;
        write(&out.join(file), &coriolis_speed::coriolis_speed_csv(&rows))?;
        Ok::<_, ExperimentError>(rows)
    };
    stage("Coriolis against speed");
    let speed = run(one, PsmConfig::scaption(), "coriolis_speed.csv")?;
    plots::coriolis_speed(&out.join("plots/coriolis_speed.svg"), &speed)?;
    let evaluation = match first_evaluation(demos) {
        Some((name, demo)) => {
            stage(&format!("Coriolis against speed on {name}"));
            (name.clone(), run(demo, PsmConfig::scaption(), "coriolis_speed_evaluation.csv")?)
        }
        None => (String::new(), Vec::new()),
    };
    stage("Coriolis against speed, the method as printed");
    let printed = run(one, ablation::printed(), "coriolis_speed_printed.csv")?;
    Ok((speed, evaluation, printed))
}

/// The first recording of `demos` in the evaluation part of the split (the held-out recording of
/// the single-recording studies).
fn first_evaluation(demos: &[(String, Demonstration)]) -> Option<&(String, Demonstration)> {
    demos.iter().find(|(n, _)| part_of(n) == Part::Evaluation)
}

/// One study's pushes and holds.
type Runs = (Vec<perturbation::PushRow>, Vec<hold::HoldRow>);

/// The time-invariance claim's pushes and holds: on the default recording, on the first
/// evaluation recording (its name), of the method as printed, and under the plant.
struct RecoveryRuns {
    default: Runs,
    evaluation: (String, Runs),
    printed: Runs,
    plant: Runs,
}

fn borrow(r: &Runs) -> claims::Recovery<'_> {
    claims::Recovery { pushes: &r.0, holds: &r.1 }
}

/// Every study of [`RecoveryRuns`]: on `one` (the default recording), on the first evaluation
/// recording among `demos`, of the method as printed on `one` and under [`PLANT`] on `one`.
fn recovery_studies(
    one: &Demonstration,
    demos: &[(String, Demonstration)],
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<RecoveryRuns, ExperimentError> {
    stage("pushes and holds");
    let default = recovery(one, &PsmConfig::scaption(), true, out, "")?;
    let evaluation = match first_evaluation(demos) {
        Some((name, demo)) => {
            stage(&format!("pushes and holds on {name}"));
            (name.clone(), recovery(demo, &PsmConfig::scaption(), true, out, "_evaluation")?)
        }
        None => (String::new(), (Vec::new(), Vec::new())),
    };
    stage("pushes and holds of the method as printed");
    let printed = recovery(one, &ablation::printed(), false, out, "_printed")?;
    stage(&format!("pushes and holds under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    let plant = recovery_under_plant(one, out)?;
    Ok(RecoveryRuns { default, evaluation, printed, plant })
}

/// The pushes and holds of the time-invariance claim on `demo` learned under `config`, written to
/// `perturbation{suffix}.csv` and `hold{suffix}.csv` under `out`; without `dmp`, the PSM's rows
/// only (a variant's gains, such as the printed d = 0, would leave the DMP's tracking undamped;
/// its controls are the default run's).
fn recovery(
    demo: &Demonstration,
    config: &PsmConfig,
    dmp: bool,
    out: &Path,
    suffix: &str,
) -> Result<Runs, ExperimentError> {
    let mut pushes = perturbation::perturbation(demo, config, &perturbation::FORCES_N, &RunOptions::default())?;
    let mut holds = hold::hold(demo, config, &hold::HOLD_S, &hold::AT)?;
    if !dmp {
        pushes.retain(|r| r.controller == Controller::Psm);
        holds.retain(|r| r.controller == hold::HoldController::Psm);
    }
    write(&out.join(format!("perturbation{suffix}.csv")), &perturbation::perturbation_csv(&pushes))?;
    write(&out.join(format!("hold{suffix}.csv")), &hold::hold_csv(&holds))?;
    Ok((pushes, holds))
}

/// The pushes and holds of the time-invariance claim on `demo` (the imitation preset, 0 kg) on
/// each of [`PLANT_DRAWS`] seeded draws of [`PLANT`], the PSM fitted and the DMP learned on the
/// controller's model; `plant/perturbation.csv` and `plant/hold.csv` under `out`.
fn recovery_under_plant(demo: &Demonstration, out: &Path) -> Result<Runs, ExperimentError> {
    let plant = Plant::named(PLANT).map_err(|e| ExperimentError::flag(format!("plant {PLANT}"), e.to_string()))?;
    let config = PsmConfig::scaption();
    let (mut pushes, mut holds) = (Vec::new(), Vec::new());
    for trial in 0..PLANT_DRAWS {
        let draw = plant.draw(PLANT_SEED, trial);
        let rig = || {
            Rig::drawn(demo.arm, Payload::new(config.payload_kg), None, &draw)
                .map_err(|e| ExperimentError::run(format!("plant {PLANT}, draw {trial}"), e.to_string()))
        };
        let opts = RunOptions::default();
        pushes.extend(perturbation::perturbation_on(demo, &config, &perturbation::FORCES_N, &opts, (&rig, trial))?);
        holds.extend(hold::hold_on(demo, &config, (&hold::HOLD_S, &hold::AT), &rig, trial)?);
    }
    write(&out.join("plant/perturbation.csv"), &perturbation::perturbation_csv(&pushes))?;
    write(&out.join("plant/hold.csv"), &hold::hold_csv(&holds))?;
    Ok((pushes, holds))
}

/// The method as printed's PSM (`ablation::printed`) on `one`: under the calibrated limit at its
/// payload (`limits/printed.csv` under `out`), and in the payload study under the limit of ours
/// (`refit`'s; `payload_refit_printed.csv`, its DMP rows left out: the printed d = 0 would leave
/// the DMP undamped, and the DMP's rows are ours').
fn printed_studies(
    one: &Demonstration,
    calibrated: &limits::CalibratedRecord,
    refit: &[payload_refit::RefitRow],
    out: &Path,
    opts: &RunOptions,
) -> Result<(Option<crate::experiments::RunSummary>, Vec<payload_refit::RefitRow>), ExperimentError> {
    let printed = ablation::printed();
    let kg = calibrated.runs.first().map_or(LOWEST_LIMITS_KG, |r| r.payload_kg);
    let case = Case::with_config(
        "scaption",
        one.clone(),
        printed.clone().with_payload(kg).with_torque_limit(Some(calibrated.limit_nm)),
    );
    let psm = crate::experiments::run_of(&crate::experiments::run_case(&case, opts), Controller::Psm).cloned();
    if let Some(r) = &psm {
        let m = r.metrics.as_ref();
        let cell = |v: Option<String>| v.unwrap_or_default();
        write(
            &out.join("limits/printed.csv"),
            &format!(
                "payload_kg,limit_nm,fit,steps_over,peak_nm,time_to_goal_s\n{kg:?},{:?},{},{},{},{}\n",
                calibrated.limit_nm,
                crate::io::csv_text(&r.fit.to_string()),
                cell(m.map(|m| m.limit_violations.to_string())),
                cell(m.map(|m| format!("{:?}", crate::closed_loop::metrics::peak(m)))),
                cell(m.and_then(|m| m.time_to_goal_s).map(|t| format!("{t:?}")))
            ),
        )?;
    }
    let Some(limit) = refit.first().map(|r| r.limit_nm) else { return Ok((psm, Vec::new())) };
    let mut rows = payload_refit::payload_refit_with(one, &printed, limit, &payload_refit::PAYLOADS_KG, opts)?;
    rows.retain(|r| r.controller != payload_refit::RefitController::Dmp);
    write(&out.join("payload_refit_printed.csv"), &payload_refit::payload_refit_csv(&rows))?;
    Ok((psm, rows))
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
    let held_out = first_evaluation(demos);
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
