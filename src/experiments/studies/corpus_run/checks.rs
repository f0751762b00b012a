//! The checks `validate` prints of a corpus run: the gates over the recordings as recorded, the
//! open bounds over every run.
use super::pairs::{pairs, ratios, timing, Pair, Ratios};
use super::{bounds, CorpusRow, Group};
use crate::closed_loop::Metrics;
use crate::mujoco::checks::CheckResult;

/// The checks of a corpus run, each naming the worst run. Gates (they fail `validate`): the
/// bounds of [`bounds`] that the method meets on the recordings as recorded (fit usable, no
/// motor clamp, goal reached, peak |tau|, jerk RMS, mean ||tau||^2, the start's peak and torque
/// step, time to goal, time-free path error), over the runs as recorded. Open
/// ([`CheckResult::open`]; reported with their verdict): the same bounds over the derived
/// recordings, and the end's peak and torque step and the by-time tracking over every run, which
/// the method does not meet on every run yet.
pub fn corpus_checks(rows: &[CorpusRow]) -> Vec<CheckResult> {
    let all = pairs(rows);
    let (recorded, derived): (Vec<&Pair>, Vec<&Pair>) = all.iter().partition(|p| matches!(p.group, Group::Recorded(_)));
    let every: Vec<&Pair> = all.iter().collect();
    let mut out = gate_checks(&recorded, "corpus");
    if !derived.is_empty() {
        out.extend(gate_checks(&derived, "derived").into_iter().map(CheckResult::opened));
    }
    out.extend(open_checks(&every).into_iter().map(CheckResult::opened));
    out
}

/// The worst of `f` over `ps` and the run it is met on.
fn worst_of(ps: &[&Pair], f: &dyn Fn(&Pair) -> f64) -> (f64, String) {
    ps.iter().map(|p| (f(p), p.name())).fold((f64::NEG_INFINITY, "-".to_string()), |a, b| if b.0 > a.0 { b } else { a })
}

/// One of the [`Ratios`].
type RatioOf = fn(&Ratios) -> f64;

/// The ratio `f` of a run's PSM against its DMP (infinite without a PSM run).
fn ratio_of(f: RatioOf) -> impl Fn(&Pair) -> f64 {
    move |p: &Pair| p.psm.map_or(f64::INFINITY, |pm| f(&ratios(pm, p.dmp)))
}

/// The bounds the method meets on every run as recorded, over `ps`.
fn gate_checks(ps: &[&Pair], what: &str) -> Vec<CheckResult> {
    let n = ps.len();
    let unfitted = ps.iter().filter(|p| p.psm.is_none()).map(|p| p.name()).collect::<Vec<_>>();
    let mut out = vec![CheckResult::new(
        &format!("{what}: every PSM fit usable"),
        unfitted.len() as f64,
        0.0,
        n,
        "runs without a PSM run",
        unfitted.join(", "),
    )];
    let fitted: Vec<(&Pair, &Metrics)> = ps.iter().filter_map(|p| p.psm.map(|m| (*p, m))).collect();
    let clamps = fitted.iter().map(|(_, m)| m.saturations).sum::<usize>();
    let clamped: Vec<String> = fitted.iter().filter(|(_, m)| m.saturations > 0).map(|(p, _)| p.name()).collect();
    out.push(CheckResult::new(
        &format!("{what}: PSM motor clamps"),
        clamps as f64,
        0.0,
        n,
        "clamped steps",
        clamped.join(", "),
    ));
    let missed: Vec<String> =
        fitted.iter().filter(|(_, m)| m.time_to_goal_s.is_none()).map(|(p, _)| p.name()).collect();
    out.push(CheckResult::new(
        &format!("{what}: PSM runs that never reach the goal"),
        missed.len() as f64,
        0.0,
        n,
        "runs",
        missed.join(", "),
    ));
    let ratio_checks: [(&str, RatioOf, f64); 5] = [
        ("PSM peak |tau| / the DMP's", |r| r.peak, bounds::PEAK_TORQUE_RATIO),
        ("PSM jerk RMS / the DMP's", |r| r.jerk, bounds::JERK_RATIO),
        ("PSM mean ||tau||^2 / the DMP's", |r| r.mean_sq, bounds::MEAN_SQ_TORQUE_RATIO),
        ("PSM start peak |tau| / the DMP's peak", |r| r.start_peak, bounds::START_END_RATIO),
        ("PSM start torque change (20 ms) / the DMP's largest", |r| r.start_step, bounds::START_END_RATIO),
    ];
    for (name, f, bound) in ratio_checks {
        let (w, at) = worst_of(ps, &ratio_of(f));
        out.push(CheckResult::new(&format!("{what}: {name}"), w, bound, n, "ratio", at));
    }
    // Time to goal against the demonstration's achievable: the distance outside the band (0 inside).
    let (w, at) = worst_of(ps, &|p: &Pair| {
        p.psm.map_or(f64::INFINITY, |pm| {
            let r = timing(pm);
            (bounds::TIME_TO_GOAL.0 - r).max(r - bounds::TIME_TO_GOAL.1).max(0.0)
        })
    });
    out.push(CheckResult::new(
        &format!(
            "{what}: PSM time to goal outside {}-{} of the achievable time",
            bounds::TIME_TO_GOAL.0,
            bounds::TIME_TO_GOAL.1
        ),
        w,
        0.0,
        n,
        "ratio",
        at,
    ));
    let (w, at) = worst_of(ps, &|p: &Pair| p.psm.map_or(f64::INFINITY, |pm| pm.path_error_mean_rad));
    out.push(CheckResult::new(
        &format!("{what}: PSM time-free path error (mean)"),
        w,
        bounds::PATH_ERROR_RAD,
        n,
        "rad",
        at,
    ));
    out
}

/// The end's bounds and the by-time tracking, over `ps`.
fn open_checks(ps: &[&Pair]) -> Vec<CheckResult> {
    let n = ps.len();
    let mut out = Vec::new();
    let ratio_checks: [(&str, RatioOf); 2] = [
        ("PSM end peak |tau| / the DMP's peak", |r| r.end_peak),
        ("PSM end torque change (20 ms) / the DMP's largest", |r| r.end_step),
    ];
    for (name, f) in ratio_checks {
        let (w, at) = worst_of(ps, &ratio_of(f));
        out.push(CheckResult::new(&format!("every run: {name}"), w, bounds::START_END_RATIO, n, "ratio", at));
    }
    let (w, at) = worst_of(ps, &|p: &Pair| p.psm.map_or(f64::INFINITY, |pm| pm.tracking_achievable_rms_rad));
    out.push(CheckResult::new(
        "every run: PSM by-time tracking RMS, the achievable timing",
        w,
        bounds::TRACKING_RMS_RAD,
        n,
        "rad",
        at,
    ));
    out
}
