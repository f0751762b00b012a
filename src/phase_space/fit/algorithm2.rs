//! Algorithm 2: alternate the PSTF problem (k, c) and the spline problem (A), with the trust
//! step theta on A, for a fixed number of alternations or until the change is below a tolerance.
//! Every subproblem is a sparse QP on Clarabel ([`super::qp`]); M and g are re-evaluated at the
//! current iterate. Each alternation is recorded (objective terms, worst constraint violation,
//! solver statuses, iterations, time; [`super::report`]). An infeasible subproblem is an error
//! naming the constraint family responsible, never a silent fallback.
//!
//! Decisions (docs/psm.md): A starts from the imitation fit (C4 only, with continuity and
//! boundary constraints) instead of zeros, since a theta-blend with zero splines breaks the
//! boundary equalities; a last PSTF solve follows the loop so that the torque limit, exact in that
//! problem, holds for the splines returned. Joint- and torque-limit rows are added where the
//! current solution comes near a limit and the problem re-solved (a cutting-plane loop), so that
//! the QPs stay small; the result is checked against every sample and a dense grid
//! ([`super::verify`]).
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::certificate::{certify, holdable, Certificate};
use super::qp::Family;
pub use super::report::{Alternation, FitError, FitReport, FitStatus, ObjectiveTerms, SubReport, Verification};
use super::sub_demo::SubDemo;
use super::sub_fit::{fit_sub_movement, Fitted, Timer};
use super::{entry, entry_rows};
use crate::demo::filter::LowPass;
use crate::phase_space::config::{ArrivalShape, PsmConfig};
use crate::phase_space::policy::controller::{Psm, SubMovement, POLICY_VERSION};
use crate::phase_space::policy::phase::split;
use crate::robot::{Data, Model};

/// Fewest frames a demonstration, and each of its sub-movements, needs.
const MIN_FRAMES: usize = 8;
/// Fewest frames per segment between cut points of a short sub-movement.
const MIN_FRAMES_PER_SEGMENT: usize = 4;

/// Learns a PSM from one demonstration: time stamps `t` [s] and joint angles `q` [rad] per
/// frame (the correspondence Q, transposed), for the arm of `model` (with its payload).
pub fn fit(model: &Model, t: &[f64], q: &[[f64; 7]], cfg: &PsmConfig) -> Result<(Psm, FitReport), FitError> {
    check_inputs(model, t, q, cfg)?;
    let start = Instant::now();
    let mut timer = Timer::default();
    let mut data = Data::new(model);
    let scale = phase_scale(model, &mut data, q, cfg);
    let ranges = split(q, cfg.reversal_fraction, &scale);
    let (mut demos, sub_cfgs) = sub_demos(t, q, cfg, &ranges, &scale)?;
    // The demonstration's own sharpest torque change: what bounds the entry and the departures.
    let low_pass = cfg.entry_change_hz.map(|cutoff_hz| LowPass { order: 4, cutoff_hz });
    let demo_change = entry::demo_torque_change(model, &mut data, t, q, low_pass.as_ref());
    bound_steps(&mut demos, cfg, demo_change);
    // The poses the method fixes, against the limits, before any QP (`certificate`).
    let certificate = certify(model, &mut data, &demos, cfg);
    if let Some(c) = certificate.as_ref().filter(|c| c.infeasible()) {
        return Err(FitError::StaticallyInfeasible(Box::new(c.clone())));
    }
    // The sub-movements are independent problems: fitted side by side (each with its own
    // workspace; the same bits as one after another), reported in order. As one after another,
    // the first failure is the fit's: a sub-movement after a failed one is abandoned.
    let first_failure = AtomicUsize::new(usize::MAX);
    let outcomes: Vec<_> = demos
        .par_iter()
        .zip(&sub_cfgs)
        .enumerate()
        .map(|(k, (sub, sub_cfg))| fit_with_added_rows(model, sub, sub_cfg, k, &first_failure))
        .collect();
    let (mut subs, mut reports) = (Vec::new(), Vec::new());
    for (k, (outcome, sub)) in outcomes.into_iter().zip(&demos).enumerate() {
        let ((sm, rep), sub_timer) = match outcome {
            Err(e) => return Err(with_certificate(e, &certificate)),
            Ok(done) => done.expect(
                "a sub-movement is abandoned only after an earlier one failed, and that error is returned first",
            ),
        };
        timer.assembly += sub_timer.assembly;
        timer.solve += sub_timer.solve;
        let pause_s = pause(model, &mut data, cfg, &demos, k, t[sub.frames.0] - t[ranges[k].0]);
        subs.push(SubMovement { pause_s, ..sm });
        reports.push(rep);
    }
    let mut psm = Psm {
        format: "psm-policy".into(),
        version: POLICY_VERSION,
        arm: None,
        gains: cfg.gains,
        sub_movements: subs,
        entry_s: 0.0,
        entry_ramp: cfg.entry_ramp,
        goal_release: cfg.goal_release,
    };
    // The policy starts at rest: how long it takes to enter its first portrait (`entry`).
    let first = (&demos[0], &sub_cfgs[0]);
    let (entry, refit_timer) = plan_entry(model, &mut data, cfg, &mut psm, &mut reports, first, demo_change);
    timer.assembly += refit_timer.assembly;
    timer.solve += refit_timer.solve;
    psm.entry_s = entry.seconds;
    // A hesitation before the first sub-movement is time its entry from rest spends anyway.
    psm.sub_movements[0].pause_s = (psm.sub_movements[0].pause_s - entry.lag_s).max(0.0);
    let report = FitReport {
        config: cfg.clone(),
        certificate,
        entry: Some(entry),
        sub_movements: reports,
        seconds: start.elapsed().as_secs_f64(),
        assembly_s: timer.assembly,
        solve_s: timer.solve,
    };
    Ok((psm, report))
}

/// The entry of `psm` from rest (`entry`), planned in the first sub-movement's fit where the torque
/// limits lengthen it (`entry_rows`; `cfg` the fit's): then the first sub-movement (its
/// demonstration and configuration) and its report may be replaced by a refit with the entry's
/// rows. A refit keeps the rows the first fit kept, but may drop the departure row: the portrait's
/// start energy is the demonstration's, and where the recording starts fast a portrait that may not
/// slow after P'_1 leaves the entry's ramp no room (docs/psm.md, section 8). Also the time the kept
/// refit took.
fn plan_entry(
    model: &Model,
    data: &mut Data,
    cfg: &PsmConfig,
    psm: &mut Psm,
    reports: &mut [SubReport],
    (sub, sub_cfg): (&SubDemo, &PsmConfig),
    demo_change: f64,
) -> (entry::Entry, Timer) {
    let entry = entry::entry(model, data, psm, cfg, demo_change);
    let kept = reports[0].status.rows_dropped_but_departure();
    let refit = |sub: &SubDemo| match fit_with_added_rows(model, sub, sub_cfg, 0, &AtomicUsize::new(usize::MAX)) {
        Ok(Some(((sm, rep), t))) if rep.status.rows_dropped_but_departure() == kept => Some((sm, (rep, t))),
        _ => None,
    };
    match entry_rows::plan(model, data, psm, &entry, sub, cfg, demo_change, refit) {
        Some((sm, (rep, t), planned)) => {
            (psm.sub_movements[0], reports[0]) = (sm, rep);
            (planned, t)
        }
        None => (entry, Timer::default()),
    }
}

/// The pause before sub-movement `k` of `demos` [s] (`SubMovement::pause_s`; before the entry's
/// lag is taken off the first's). Between two sub-movements: the frames about the turning point
/// the fits dropped (q'_1 not advancing), the previous one's after its last advancing sample and
/// this one's before its start (`drift_s`), where the demonstration rested or drifted back; with
/// `hold_pauses`, also the holds inside the previous one's second half and this one's first half
/// (`SubDemo::held_s`). No pause at a turning point where holding its pose at rest needs more
/// torque than the fit allows (the motion then passes it, as the paper's PSM does).
fn pause(model: &Model, data: &mut Data, cfg: &PsmConfig, demos: &[SubDemo], k: usize, drift_s: f64) -> f64 {
    if !cfg.pauses {
        return 0.0;
    }
    let held = |d: &SubDemo, half: usize| if cfg.hold_pauses { d.held_s[half] } else { 0.0 };
    let sub = &demos[k];
    if k == 0 {
        return held(sub, 0);
    }
    let turn = sub.transform.from_phase(&sub.qp[0]);
    if !holdable(model, data, &turn, cfg) {
        return 0.0;
    }
    demos[k - 1].rest_at_goal_s + drift_s + held(&demos[k - 1], 1) + held(sub, 0)
}

/// The configuration valid, the demonstration long enough with a time stamp per frame, the model
/// holding the configuration's payload.
fn check_inputs(model: &Model, t: &[f64], q: &[[f64; 7]], cfg: &PsmConfig) -> Result<(), FitError> {
    cfg.validate().map_err(|e| FitError::BadConfig(e.to_string()))?;
    if t.len() != q.len() || q.len() < MIN_FRAMES {
        return Err(FitError::BadDemonstration(format!(
            "{} frames for {} time stamps; a fit needs matching lengths and at least {MIN_FRAMES} frames",
            q.len(),
            t.len()
        )));
    }
    if model.payload().mass != cfg.payload_kg {
        return Err(FitError::BadConfig(format!(
            "the model holds {} kg but the config says payload_kg = {}",
            model.payload().mass,
            cfg.payload_kg
        )));
    }
    Ok(())
}

/// The sub-movements of the demonstration between the turning points `ranges`, each with its
/// configuration: fewer cut points for a short one, the arrival row for the last only.
fn sub_demos(
    t: &[f64],
    q: &[[f64; 7]],
    cfg: &PsmConfig,
    ranges: &[(usize, usize)],
    scale: &crate::robot::Vec7,
) -> Result<(Vec<SubDemo>, Vec<PsmConfig>), FitError> {
    let (mut demos, mut sub_cfgs) = (Vec::new(), Vec::new());
    for (k, &range) in ranges.iter().enumerate() {
        let frames = range.1 - range.0 + 1;
        if frames < MIN_FRAMES {
            return Err(FitError::BadDemonstration(format!(
                "sub-movement {k} (frames {}..={}) has {frames} frames; a sub-movement needs at least {MIN_FRAMES}",
                range.0, range.1
            )));
        }
        // A short sub-movement gets fewer cut points (docs/psm.md).
        let mut sub_cfg = cfg.clone();
        sub_cfg.cut_points = cfg.cut_points.min((frames / MIN_FRAMES_PER_SEGMENT).max(2));
        // The arrival row belongs to the final goal only (a turning point is passed, not arrived at).
        sub_cfg.constraints.arrival &= k + 1 == ranges.len();
        let sub = SubDemo::new(t, q, range, &sub_cfg, scale);
        if sub.cuts.len() < 2 {
            return Err(FitError::BadDemonstration(format!(
                "sub-movement {k} (frames {}..={}) does not move along q'_1",
                range.0, range.1
            )));
        }
        demos.push(sub);
        sub_cfgs.push(sub_cfg);
    }
    Ok((demos, sub_cfgs))
}

/// The torque steps the sub-movements' ends may make, from the demonstration's own sharpest 20 ms
/// change `demo_change` [N m]: a departure from a turning point steps the torque no more than the
/// entry may change it (the first sub-movement has the entry instead: bounding its departure as
/// well made the PSTF creep off a start at rest, docs/psm.md, section 8), and the minimum-jerk
/// arrival's stop changes it no faster than its own factor allows (`arrival`).
fn bound_steps(demos: &mut [SubDemo], cfg: &PsmConfig, demo_change: f64) {
    if let Some(factor) = cfg.entry_torque_change.filter(|_| demos.len() > 1) {
        for sub in demos.iter_mut().skip(1) {
            sub.departure_step_nm = Some(factor * demo_change);
        }
    }
    if let (Some(factor), Some(last)) = (cfg.arrival_torque_change, demos.last_mut()) {
        if cfg.constraints.arrival && last.arrival == ArrivalShape::MinimumJerk {
            last.arrival_step_nm = Some(factor * demo_change);
        }
    }
}

/// Sub-movement `k` fitted under `cfg` (`sub_fit`); infeasible because of rows this
/// implementation adds to the paper's problem (departure, arrival, speed floor, acceleration
/// continuity, the arrival's torque-change bound), fitted again without those named, the paper's
/// constraints kept, and the status says so: the arrival's torque-change bound first (a
/// preference on the stop's speed, not a limit; docs/psm.md, section 3), then, without it, one
/// named row at a time (in [`ADDED_ROWS`]' order), then all of them.
fn fit_with_added_rows(
    model: &Model,
    sub: &SubDemo,
    cfg: &PsmConfig,
    k: usize,
    first_failure: &AtomicUsize,
) -> Result<Option<(Fitted, Timer)>, FitError> {
    let mut data = Data::new(model);
    let mut timer = Timer::default();
    let mut outcome = fit_sub_movement(model, &mut data, sub, cfg, k, &mut timer, first_failure);
    let step = sub.arrival_step_nm.is_some() && cfg.arrival_torque_change.is_some();
    let step = step && matches!(outcome, Err(FitError::Infeasible { .. }));
    if step {
        let (relaxed, dropped) = without_added_rows(cfg, &[], true);
        outcome = fit_sub_movement(model, &mut data, sub, &relaxed, k, &mut timer, first_failure);
        if let Ok(Some((_, rep))) = &mut outcome {
            rep.status = dropped;
        }
    }
    if let Err(FitError::Infeasible { families, .. }) = &outcome {
        let named: Vec<Family> = ADDED_ROWS.iter().copied().filter(|f| families.contains(f)).collect();
        let tries = named.iter().map(|f| vec![*f]).chain((named.len() > 1).then(|| named.clone()));
        for drop in tries {
            let (relaxed, dropped) = without_added_rows(cfg, &drop, step);
            if let Ok(Some((sm, mut rep))) =
                fit_sub_movement(model, &mut data, sub, &relaxed, k, &mut timer, first_failure)
            {
                rep.status = dropped;
                outcome = Ok(Some((sm, rep)));
                break;
            }
        }
    }
    if outcome.is_err() {
        first_failure.fetch_min(k, Ordering::Relaxed);
    }
    outcome.map(|done| done.map(|d| (d, timer)))
}

/// A sub-movement's error as the fit's: an infeasible one with the static certificate.
fn with_certificate(e: FitError, certificate: &Option<Certificate>) -> FitError {
    match e {
        FitError::Infeasible { sub_movement, alternation, subproblem, families, .. } => FitError::Infeasible {
            sub_movement,
            alternation,
            subproblem,
            families,
            certificate: certificate.clone().map(Box::new),
        },
        other => other,
    }
}

/// The joint coordinates' scale of the phase transform: all ones (radians), or with
/// `inertia_metric` the square roots of the joint-space inertia's diagonal at the demonstration's
/// mean pose [sqrt(kg) m].
pub fn phase_scale(model: &Model, data: &mut Data, q: &[[f64; 7]], cfg: &PsmConfig) -> crate::robot::Vec7 {
    use crate::robot::Vec7;
    if !cfg.inertia_metric {
        return crate::phase_space::policy::phase::RADIANS;
    }
    let mean: [f64; 7] = (q.iter().fold(Vec7::zeros(), |a, r| a + Vec7::from(*r)) / q.len() as f64).into();
    match crate::robot::crba::mass_matrix(model, data, &mean) {
        Ok(m) => Vec7::from_fn(|j, _| m[(j, j)].max(f64::MIN_POSITIVE).sqrt()),
        Err(_) => crate::phase_space::policy::phase::RADIANS,
    }
}

/// The rows this implementation adds to the paper's problem, in the order a fit infeasible with
/// them tries without each.
const ADDED_ROWS: [Family; 5] =
    [Family::Departure, Family::SpeedCeiling, Family::SpeedFloor, Family::AccelContinuity, Family::Arrival];

/// `cfg` without the rows this implementation adds to the paper's problem that are among
/// `families`, and without the arrival's torque-change bound when `without_step`, and the status
/// that reports it.
fn without_added_rows(cfg: &PsmConfig, families: &[Family], without_step: bool) -> (PsmConfig, FitStatus) {
    let mut relaxed = cfg.clone();
    let named = |f: Family| families.contains(&f);
    let arrival_step = without_step && relaxed.arrival_torque_change.take().is_some();
    let c = &mut relaxed.constraints;
    let departure = named(Family::Departure) && std::mem::take(&mut c.departure);
    let arrival = named(Family::Arrival) && std::mem::take(&mut c.arrival);
    let speed_floor = named(Family::SpeedFloor) && c.speed_floor.take().is_some();
    let speed_ceiling = named(Family::SpeedCeiling) && c.speed_ceiling.take().is_some();
    let accel_continuity = named(Family::AccelContinuity) && std::mem::take(&mut c.accel_continuity);
    let status =
        FitStatus::AddedRowsDropped { arrival_step, departure, arrival, speed_floor, speed_ceiling, accel_continuity };
    (relaxed, status)
}
