//! The method as printed under the calibrated limit and in the payload study.
use std::path::Path;

use super::LOWEST_LIMITS_KG;
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::run::case::Case;
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::{ablation, limits, payload_refit};

/// The method as printed's PSM (`ablation::printed`) on `one`: under the calibrated limit at its
/// payload (`limits/printed.csv` under `out`), and in the payload study under the limit of ours
/// (`refit`'s; `payload_refit_printed.csv`, its DMP rows left out: the printed d = 0 would leave
/// the DMP undamped, and the DMP's rows are ours').
pub(super) fn printed_studies(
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
