//! Coriolis against speed: the paper drops the velocity terms from the fit's torque model
//! (eq. 11) because they are small. Here a recording is time-scaled (each speed factor divides its
//! time stamps), the imitation PSM is fitted under a binding limit once with eq. 11
//! (`coriolis: false`) and once with the full model, and both run in MuJoCo (full dynamics):
//! steps over the limit, the worst excess, the Coriolis share of the torque (a ratio of integrals
//! over the demonstration's window, `closed_loop::metrics::coriolis_rms_share`) and the tracking.
//! The limit at each speed is [`BINDING_FRACTION`] of the peak |tau| of the unconstrained full-model
//! PSM at that speed in MuJoCo, so that it binds at every speed. `coriolis_speed.csv`,
//! `coriolis_speed.svg` (docs/results.md).
use rayon::prelude::*;
use serde::Serialize;

use super::limits::round_limit;
use crate::closed_loop::metrics::{coriolis_rms_share, peak, window_steps};
use crate::closed_loop::{Record, Rig, RunOptions};
use crate::demo::Demonstration;
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::{fit_psm, run_case, run_of, run_psm, Case, RunSummary, Target};
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::RigAt;
use crate::phase_space::config::PsmConfig;
use crate::robot::Payload;

/// The speed factors of the default run.
pub const SPEEDS: [f64; 5] = [0.5, 1.0, 1.5, 2.0, 3.0];
/// The limit as a fraction of the unconstrained PSM's peak at the same speed.
pub const BINDING_FRACTION: f64 = 0.9;

/// One fit-and-run at one speed with one torque model.
#[derive(Debug, Clone, Serialize)]
pub struct SpeedRow {
    /// Speed factor (2 = twice as fast as demonstrated).
    pub speed: f64,
    /// `eq11` (no velocity terms in the fit) or `full`.
    pub model: &'static str,
    /// The limit imposed in the fit [N m].
    pub limit_nm: f64,
    /// The fit's outcome, as text.
    pub fit: String,
    /// Steps over the limit in MuJoCo (none: no run).
    pub steps_over: Option<usize>,
    /// Largest excess over the limit [N m] (0 when held; none: no run).
    pub worst_excess_nm: Option<f64>,
    /// Mean ||tau_full - tau_eq11|| / ||tau_full|| along the run (per-step ratios: steps near
    /// zero torque count as much as any).
    pub coriolis_share: Option<f64>,
    /// sqrt(sum ||tau_full - tau_eq11||^2 / sum ||tau_full||^2) over the demonstration's window:
    /// the Coriolis torque's share as a ratio of integrals.
    pub coriolis_rms_share: Option<f64>,
    /// Tracking RMS by time against the (time-scaled) demonstration [rad].
    pub tracking_rms_rad: Option<f64>,
    /// Time-free path error, mean [rad].
    pub path_error_rad: Option<f64>,
}

/// `demo` with every time stamp divided by `speed`.
pub fn time_scaled(demo: &Demonstration, speed: f64) -> Demonstration {
    let mut d = demo.clone();
    d.t = demo.t.iter().map(|t| t / speed).collect();
    d
}

/// The rows of `demo` at `payload_kg` for each of `speeds`: per speed, the unconstrained full-model
/// PSM's peak sets the limit, then eq. 11 and the full model are fitted under it and run.
pub fn coriolis_speed(
    demo: &Demonstration,
    payload_kg: f64,
    speeds: &[f64],
    opts: &RunOptions,
) -> Result<Vec<SpeedRow>, ExperimentError> {
    coriolis_speed_with(demo, &PsmConfig::scaption().with_payload(payload_kg), speeds, opts)
}

/// As [`coriolis_speed`], the PSM learned under `config` (its payload; its `coriolis` set to the
/// full model for the unconstrained run and for the full fit, off for the eq. 11 fit), on the
/// committed model: [`coriolis_speed_on`] with its one rig.
pub fn coriolis_speed_with(
    demo: &Demonstration,
    config: &PsmConfig,
    speeds: &[f64],
    opts: &RunOptions,
) -> Result<Vec<SpeedRow>, ExperimentError> {
    let rig = |kg: f64| {
        Rig::yumi(demo.arm, Payload::new(kg)).map_err(|e| ExperimentError::run("Coriolis study", e.to_string()))
    };
    Ok(coriolis_speed_on(demo, config, speeds, opts, &[&rig])?.into_iter().next().unwrap_or_default())
}

/// The binding limit at one speed: [`BINDING_FRACTION`] of the peak of `free` (the unconstrained
/// full-model PSM) in MuJoCo on the committed model, rounded [N m].
fn binding_limit(free: &Case, speed: f64, opts: &RunOptions) -> Result<f64, ExperimentError> {
    let rows = run_case(free, opts);
    let psm = run_of(&rows, Controller::Psm).and_then(|r| r.metrics.as_ref()).ok_or_else(|| {
        ExperimentError::run(format!("speed {speed}, the PSM without a limit"), rows[0].fit.to_string())
    })?;
    Ok(round_limit(BINDING_FRACTION * peak(psm)))
}

/// One row from the PSM's run `r` (its record, where it ran) at `speed` with the `model` fit
/// under `limit_nm`.
fn speed_row((speed, model, limit_nm): (f64, &'static str, f64), r: &RunSummary, record: Option<&Record>) -> SpeedRow {
    let m = r.metrics.as_ref();
    let rms = record.zip(m).map(|(rec, m)| {
        let (t, n) = (&rec.t, rec.t.len());
        coriolis_rms_share(rec, window_steps(m.demo_duration_s, t[1] - t[0], n))
    });
    SpeedRow {
        speed,
        model,
        limit_nm,
        fit: r.fit.to_string(),
        steps_over: m.map(|m| m.limit_violations),
        worst_excess_nm: m.map(|m| m.worst_violation.map_or(0.0, |w| w.0)),
        coriolis_share: m.map(|m| m.coriolis_share),
        coriolis_rms_share: rms,
        tracking_rms_rad: m.map(|m| m.tracking_rms_rad),
        path_error_rad: m.map(|m| m.path_error_mean_rad),
    }
}

/// The study's rows on a rig of each factory of `rigs` (the committed model, or a plant's draws;
/// the draw is its index): per draw, its rows. Per speed the limit is set on the committed model
/// ([`binding_limit`]); each fit is done once, on the controller's model (the first factory's: a
/// draw changes MuJoCo only), and run on every draw.
pub fn coriolis_speed_on(
    demo: &Demonstration,
    config: &PsmConfig,
    speeds: &[f64],
    opts: &RunOptions,
    rigs: &[RigAt],
) -> Result<Vec<Vec<SpeedRow>>, ExperimentError> {
    let case = |d: &Demonstration, limit_nm: Option<f64>, coriolis: bool| {
        let mut c = config.clone().with_torque_limit(limit_nm);
        c.coriolis = coriolis;
        Case::with_config("scaption", d.clone(), c)
    };
    let kg = config.payload_kg;
    let per_speed: Vec<Result<Vec<Vec<SpeedRow>>, ExperimentError>> = speeds
        .par_iter()
        .map(|&speed| {
            let d = time_scaled(demo, speed);
            let limit_nm = binding_limit(&case(&d, None, true), speed, opts)?;
            let Some(first) = rigs.first() else { return Ok(Vec::new()) };
            let probe = first(kg)?;
            let mut per_draw = vec![Vec::new(); rigs.len()];
            for (model, coriolis) in [("eq11", false), ("full", true)] {
                let c = case(&d, Some(limit_nm), coriolis);
                let target = Target::of(&c, &probe.model);
                let fitted = fit_psm(&c.config, &probe.model, &target);
                for (trial, rig) in rigs.iter().enumerate() {
                    let (r, rec) = run_psm(&c, &fitted, &mut rig(kg)?, &target, opts);
                    per_draw[trial].push(speed_row((speed, model, limit_nm), &r, rec.as_ref()));
                }
            }
            Ok(per_draw)
        })
        .collect();
    let mut draws = vec![Vec::new(); rigs.len()];
    for r in per_speed {
        for (trial, rows) in r?.into_iter().enumerate() {
            draws[trial].extend(rows);
        }
    }
    Ok(draws)
}

fn cell<T: std::fmt::Debug>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| format!("{v:?}"))
}

/// `coriolis_speed.csv`: the study's columns, then the fit, tracking and path error.
pub fn coriolis_speed_csv(rows: &[SpeedRow]) -> String {
    let mut s = String::from(
        "speed,model,limit_nm,steps_over,worst_excess_nm,coriolis_share,coriolis_rms_share,tracking_rms_rad,path_error_rad,fit\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{:?},{},{:?},{},{},{},{},{},{},{}\n",
            r.speed,
            r.model,
            r.limit_nm,
            cell(r.steps_over),
            cell(r.worst_excess_nm),
            cell(r.coriolis_share),
            cell(r.coriolis_rms_share),
            cell(r.tracking_rms_rad),
            cell(r.path_error_rad),
            crate::io::csv_text(&r.fit)
        ));
    }
    s
}

/// The lowest speed at which the `model` fit goes over its limit in MuJoCo by more than
/// `fraction` of it (0: by anything; none: never).
pub fn breaks_at(rows: &[SpeedRow], model: &str, fraction: f64) -> Option<f64> {
    rows.iter()
        .filter(|r| {
            r.model == model
                && r.steps_over.is_some_and(|s| s > 0)
                && r.worst_excess_nm.is_some_and(|e| e > fraction * r.limit_nm)
        })
        .map(|r| r.speed)
        .fold(None, |a: Option<f64>, s| Some(a.map_or(s, |a| a.min(s))))
}

/// The lowest speed at which the eq. 11 fit goes over its limit in MuJoCo further than the full
/// model's fit at the same speed and limit, by more than `fraction` of the limit (0: by anything;
/// none: never): what leaving the velocity terms out costs, apart from what time-scaling does to
/// both fits.
pub fn eq11_breaks_beyond_full(rows: &[SpeedRow], fraction: f64) -> Option<f64> {
    let excess =
        |r: &SpeedRow| if r.steps_over.is_some_and(|s| s > 0) { r.worst_excess_nm.unwrap_or(0.0) } else { 0.0 };
    rows.iter()
        .filter(|r| r.model == "eq11" && r.steps_over.is_some_and(|s| s > 0))
        .filter(|r| {
            let full = rows.iter().find(|f| f.model == "full" && f.speed == r.speed).map_or(0.0, excess);
            excess(r) - full > fraction * r.limit_nm
        })
        .map(|r| r.speed)
        .fold(None, |a: Option<f64>, s| Some(a.map_or(s, |a| a.min(s))))
}

/// The table of `coriolis_speed.csv` (docs/results.md).
pub fn coriolis_speed_md(rows: &[SpeedRow]) -> String {
    let mut s = String::from("| speed | fit model | limit [N m] | steps over | worst excess [N m] | Coriolis share (ratio of integrals) | mean of per-step ratios | tracking RMS [rad] | path error [rad] |\n|---|---|---|---|---|---|---|---|---|\n");
    let f = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |v| format!("{v:.d$}"));
    for r in rows {
        s.push_str(&format!(
            "| {}x | {} | {:.2} | {} | {} | {} | {} | {} | {} |\n",
            r.speed,
            if r.model == "eq11" { "eq. 11" } else { "full" },
            r.limit_nm,
            r.steps_over.map_or("-".into(), |v| v.to_string()),
            f(r.worst_excess_nm, 2),
            r.coriolis_rms_share.map_or("-".into(), |c| format!("{:.1}%", 100.0 * c)),
            r.coriolis_share.map_or("-".into(), |c| format!("{:.1}%", 100.0 * c)),
            f(r.tracking_rms_rad, 3),
            f(r.path_error_rad, 4)
        ));
    }
    s
}
