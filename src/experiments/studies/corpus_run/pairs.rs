//! A corpus run's PSM runs beside the DMP runs of the same recording and payload, and their
//! figures against each other (the bounds of [`super::bounds`]).
use super::{bounds, CorpusRow, Group};
use crate::closed_loop::metrics::peak;
use crate::closed_loop::Metrics;
use crate::experiments::run::run_key::Controller;

/// A PSM run beside the DMP run of the same recording (as recorded or derived) and payload.
pub(super) struct Pair<'a> {
    pub(super) recording: &'a str,
    pub(super) group: Group,
    pub(super) payload_kg: f64,
    pub(super) psm: Option<&'a Metrics>,
    pub(super) psm_fit: String,
    pub(super) dmp: &'a Metrics,
}

/// The PSM's figures against the DMP's on the same run, each bounded ([`bounds`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Ratios {
    pub(super) peak: f64,
    pub(super) jerk: f64,
    pub(super) mean_sq: f64,
    pub(super) start_peak: f64,
    pub(super) start_step: f64,
    pub(super) end_peak: f64,
    pub(super) end_step: f64,
}

pub(super) fn ratios(p: &Metrics, d: &Metrics) -> Ratios {
    Ratios {
        peak: peak(p) / peak(d),
        jerk: p.jerk_rms / d.jerk_rms,
        mean_sq: p.mean_sq_torque_norm / d.mean_sq_torque_norm,
        start_peak: p.start_peak_nm / peak(d),
        start_step: p.start_step_nm / d.torque_change_nm,
        end_peak: p.end_peak_nm / peak(d),
        end_step: p.end_step_nm / d.torque_change_nm,
    }
}

/// Time to goal over the demonstration's achievable time to goal (its own, started and stopped at
/// rest and within the motors' efforts: `closed_loop::achievable`; infinite when the run never
/// reaches the goal): the timing bound's figure.
pub(super) fn timing(m: &Metrics) -> f64 {
    m.time_to_goal_s.map_or(f64::INFINITY, |t| t / m.demo_achievable_s)
}

/// Whether a time-to-goal ratio is outside the timing bound's band.
pub(super) fn outside_timing(ratio: f64) -> bool {
    !(bounds::TIME_TO_GOAL.0..=bounds::TIME_TO_GOAL.1).contains(&ratio)
}

/// Time to goal over the demonstration's own (when it came within the goal tolerance of its last
/// frame and stayed).
pub(super) fn timing_of_own(m: &Metrics) -> f64 {
    m.time_to_goal_s.map_or(f64::INFINITY, |t| t / m.demo_time_to_goal_s)
}

/// Time to goal over the demonstration's duration.
pub(super) fn timing_of_duration(m: &Metrics) -> f64 {
    m.time_to_goal_s.map_or(f64::INFINITY, |t| t / m.demo_duration_s)
}

impl Pair<'_> {
    pub(super) fn name(&self) -> String {
        let derived = match &self.group {
            Group::Derived(k) => format!(" ~{k}"),
            Group::Recorded(_) => String::new(),
        };
        format!("{}{derived} at {} kg", self.recording, self.payload_kg)
    }

    /// What this PSM run breaks, in words (empty: nothing).
    pub(super) fn failures(&self) -> Vec<String> {
        let Some(p) = self.psm else { return vec![format!("no run ({})", self.psm_fit)] };
        let mut f = Vec::new();
        if p.saturations > 0 {
            f.push(format!("{} motor clamps", p.saturations));
        }
        if p.time_to_goal_s.is_none() {
            f.push("goal never reached".into());
        }
        let r = ratios(p, self.dmp);
        let over = [
            (r.peak, bounds::PEAK_TORQUE_RATIO, "peak torque"),
            (r.jerk, bounds::JERK_RATIO, "jerk"),
            (r.mean_sq, bounds::MEAN_SQ_TORQUE_RATIO, "mean ||tau||^2"),
            (r.start_peak, bounds::START_END_RATIO, "start peak"),
            (r.start_step, bounds::START_END_RATIO, "start step"),
            (r.end_peak, bounds::START_END_RATIO, "end peak"),
            (r.end_step, bounds::START_END_RATIO, "end step"),
        ];
        for (v, b, what) in over {
            if v > b {
                f.push(format!("{what} {v:.2}x the DMP's"));
            }
        }
        if p.path_error_mean_rad > bounds::PATH_ERROR_RAD {
            f.push(format!("path error {:.3} rad", p.path_error_mean_rad));
        }
        let tg = timing(p);
        if p.time_to_goal_s.is_some() && outside_timing(tg) {
            f.push(format!("time to goal {tg:.2}x the demonstration's achievable"));
        }
        if p.tracking_achievable_rms_rad > bounds::TRACKING_RMS_RAD {
            f.push(format!("by-time tracking {:.3} rad", p.tracking_achievable_rms_rad));
        }
        f
    }
}

/// Each run's PSM row with the DMP row of the same recording, derived kind and payload, in the
/// order of the DMP rows: `(psm, dmp)`.
pub fn psm_dmp_rows(rows: &[CorpusRow]) -> Vec<(&CorpusRow, &CorpusRow)> {
    rows.iter()
        .filter(|r| r.run.controller == Controller::Dmp)
        .filter_map(|dmp| {
            rows.iter()
                .find(|r| {
                    r.run.controller == Controller::Psm
                        && r.recording == dmp.recording
                        && r.derived == dmp.derived
                        && r.run.payload_kg == dmp.run.payload_kg
                })
                .map(|psm| (psm, dmp))
        })
        .collect()
}

pub(super) fn pairs(rows: &[CorpusRow]) -> Vec<Pair<'_>> {
    psm_dmp_rows(rows)
        .into_iter()
        .filter_map(|(psm, dmp)| {
            let d = dmp.run.metrics.as_ref()?;
            Some(Pair {
                recording: &dmp.recording,
                group: dmp.group(),
                payload_kg: dmp.run.payload_kg,
                psm: psm.run.metrics.as_ref(),
                psm_fit: psm.run.fit.to_string(),
                dmp: d,
            })
        })
        .collect()
}
