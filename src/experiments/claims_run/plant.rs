//! The corpus claims and the calibrated limit under the plant the controller does not know.
use std::path::Path;

use super::{PLANT, PLANT_DRAWS, PLANT_PAYLOADS_KG, PLANT_SEED};
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::run::case::Case;
use crate::experiments::studies::plant_trials::{self, TrialSpec};
use crate::experiments::studies::{claims, limits};
use crate::phase_space::config::PsmConfig;

/// Every recording of `demos` at [`PLANT_PAYLOADS_KG`] under [`PLANT`], the imitation preset, PSM
/// and DMP on the same draws: the rows of `plant/claims.csv`, recording by recording (a
/// per-recording study, `recording_shards`).
pub(super) fn plant_corpus_rows(
    demos: &[(String, Demonstration)],
    opts: &RunOptions,
) -> Result<Vec<plant_trials::TrialRow>, ExperimentError> {
    let cases: Vec<Case> = demos
        .iter()
        .flat_map(|(_, d)| {
            PLANT_PAYLOADS_KG.map(|kg| Case::with_config("scaption", d.clone(), PsmConfig::scaption().with_payload(kg)))
        })
        .collect();
    plant_trials::run_trials(&cases, &trial_spec()?, opts, &|| ())
}

/// [`PLANT`]'s draws as the claims run them.
fn trial_spec() -> Result<TrialSpec, ExperimentError> {
    Ok(TrialSpec { plant: super::plant()?, trials: PLANT_DRAWS, seed: PLANT_SEED, believed_kg: None })
}

/// The corpus claims' runs under the plant (`rows`, [`plant_corpus_rows`]) paired for the claims;
/// and the first evaluation recording of `demos` at 1 kg under its calibrated limit (found as
/// `validate` finds the default case's; `calibrated`'s limit on its recording `one` when there is
/// none) on the same draws (`plant/limits.csv` under `out`), for the limits claim.
pub(super) fn plant_study(
    demos: &[(String, Demonstration)],
    rows: &[plant_trials::TrialRow],
    (one, calibrated): (&Demonstration, &limits::CalibratedRecord),
    out: &Path,
    opts: &RunOptions,
    stage: &dyn Fn(&str),
) -> Result<(Vec<claims::PlantRun>, Vec<plant_trials::TrialRow>), ExperimentError> {
    stage(&format!("the calibrated limit under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    // The limits claim on the first evaluation recording, calibrated as the default case is.
    let (demo, limit_nm) = match super::first_evaluation(demos) {
        Some((_, d)) => {
            let template = Case::new("scaption", d.clone(), 1.0, None)?;
            (d, limits::calibrated(&template, limits::dmp_peak(d, 1.0, opts)?, opts)?.limit_nm)
        }
        None => (one, calibrated.limit_nm),
    };
    let limited = Case::new("scaption", demo.clone(), 1.0, Some(limit_nm))?;
    let limit_rows = plant_trials::run_trials(&[limited], &trial_spec()?, opts, &|| ())?;
    write(&out.join("plant/limits.csv"), &plant_trials::trials_csv(&limit_rows))?;
    Ok((claims::plant_runs(rows), limit_rows))
}
