//! The payload study under a binding limit and the lowest feasible limits it is set from.
use std::path::Path;

use rayon::prelude::*;

use super::{first_evaluation, LOWEST_LIMITS_KG, PLANT, PLANT_DRAWS};
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::studies::{limits, payload_refit, RigAt};
use crate::phase_space::config::PsmConfig;

/// The payload study's rows on the default recording, and an evaluation recording's name and rows.
pub(super) type Refits = (Vec<payload_refit::RefitRow>, (String, Vec<payload_refit::RefitRow>));

/// The payload study under a binding limit on the default recording `one` (at `path`), written to
/// `payload_refit.csv`, and on the first evaluation recording among `demos` (the held-out part of
/// the split), written to `payload_refit_evaluation.csv` with its name.
pub(super) fn refits(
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

/// The lowest feasible limit of each recording at [`LOWEST_LIMITS_KG`], in parallel with a progress bar; an error
/// names the recording.
pub(super) fn lowest_limits(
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

/// The payload study on the first evaluation recording among `demos` under the limit of its study
/// on the committed model (`refit_evaluation`'s; the default recording `one` under `refit`'s
/// when there is none) on [`PLANT_DRAWS`] draws of [`PLANT`] (`plant/payload_refit.csv` under
/// `out`): its name for the runs and the rows; none without a limit.
pub(super) fn refit_under_plant(
    demos: &[(String, Demonstration)],
    (one, refit): (&Demonstration, &[payload_refit::RefitRow]),
    refit_evaluation: &(String, Vec<payload_refit::RefitRow>),
    out: &Path,
    opts: &RunOptions,
) -> Result<(String, Vec<payload_refit::RefitRow>), ExperimentError> {
    let (name, demo, rows) = match first_evaluation(demos) {
        Some((name, demo)) if !refit_evaluation.1.is_empty() => (name.as_str(), demo, refit_evaluation.1.as_slice()),
        _ => ("the default recording", one, refit),
    };
    let Some(limit) = rows.first().map(|r| r.limit_nm) else { return Ok((String::new(), Vec::new())) };
    let one = demo;
    let factories = super::plant_rigs(one.arm)?;
    let rigs: Vec<RigAt> = factories.iter().map(|f| f.as_ref() as RigAt).collect();
    let rows = payload_refit::payload_refit_on(
        one,
        (&PsmConfig::scaption(), limit),
        &payload_refit::PAYLOADS_KG,
        opts,
        &rigs,
    )?;
    write(&out.join("plant/payload_refit.csv"), &payload_refit::payload_refit_csv(&rows))?;
    Ok((format!("{name} on {PLANT_DRAWS} draws of the `{PLANT}` plant"), rows))
}
