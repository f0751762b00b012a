//! `corpus.md`: the figures of a corpus run by group (tuning, evaluation, each derived kind),
//! the runs outside a bound and the per-subject figures.
use std::collections::BTreeMap;

use super::pairs::{outside_timing, pairs, ratios, timing, timing_of_duration, timing_of_own, Pair, Ratios};
use super::{bounds, CorpusRow, Group};
use crate::closed_loop::metrics::{START_WINDOW_S, STEP_SPAN_S};
use crate::closed_loop::Metrics;
use crate::demo::corpus::subject_of as subject;
use crate::experiments::studies::stats::median;

/// Median and largest of `v` ("-" when empty).
fn median_max(v: Vec<f64>, digits: usize) -> String {
    match median(&v) {
        None => "-".into(),
        Some(m) => format!("{m:.digits$} ({:.digits$})", v.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
    }
}

/// Smallest, median and largest of `v` ("-" when empty).
fn range(v: Vec<f64>, digits: usize) -> String {
    match median(&v) {
        None => "-".into(),
        Some(m) => format!(
            "{:.digits$} / {m:.digits$} / {:.digits$}",
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        ),
    }
}

/// How many of `ms` meet `f`.
fn count(ms: &[&Metrics], f: &dyn Fn(&Metrics) -> bool) -> usize {
    ms.iter().filter(|m| f(m)).count()
}

/// The table of figures over `pairs`.
fn figures(pairs: &[&Pair]) -> String {
    let psm: Vec<&Metrics> = pairs.iter().filter_map(|p| p.psm).collect();
    let dmp: Vec<&Metrics> = pairs.iter().map(|p| p.dmp).collect();
    let r: Vec<Ratios> = pairs.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
    let mut s = format!("| figure ({} runs) | PSM | DMP |\n|---|---|---|\n", pairs.len());
    s.push_str(&format!("| runs without a PSM run (fit failed) | {} | - |\n", pairs.len() - psm.len()));
    s.push_str(&format!(
        "| runs outside a bound | {} | - |\n",
        pairs.iter().filter(|p| !p.failures().is_empty()).count()
    ));
    s.push_str(&format!(
        "| runs with motor clamps (saturations > 0) | {} | {} |\n",
        count(&psm, &|m| m.saturations > 0),
        count(&dmp, &|m| m.saturations > 0)
    ));
    s.push_str(&format!(
        "| runs that never reach the goal | {} | {} |\n",
        count(&psm, &|m| m.time_to_goal_s.is_none()),
        count(&dmp, &|m| m.time_to_goal_s.is_none())
    ));
    s.push_str(&torque_figures(&r, &psm, &dmp));
    s.push_str(&timing_and_path_figures(&psm, &dmp));
    s
}

/// The torque rows of [`figures`]: PSM against DMP per pair (`r`), and each controller's own.
fn torque_figures(r: &[Ratios], psm: &[&Metrics], dmp: &[&Metrics]) -> String {
    let col = |f: fn(&Ratios) -> f64| r.iter().map(f).collect::<Vec<_>>();
    let mut s = String::new();
    s.push_str(&format!(
        "| peak abs torque / the DMP's on the same file, median (worst) | {} | 1 |\n",
        median_max(col(|x| x.peak), 2)
    ));
    s.push_str(&format!("| jerk RMS / the DMP's, median (worst) | {} | 1 |\n", median_max(col(|x| x.jerk), 1)));
    s.push_str(&format!(
        "| mean squared torque norm / the DMP's, median (worst) | {} | 1 |\n",
        median_max(col(|x| x.mean_sq), 3)
    ));
    s.push_str(&format!(
        "| start: peak abs torque over the first {} s / the DMP's peak anywhere, median (worst) | {} | - |\n",
        START_WINDOW_S,
        median_max(col(|x| x.start_peak), 2)
    ));
    s.push_str(&format!(
        "| start: largest torque change over {} s / the DMP's largest anywhere, median (worst) | {} | - |\n",
        STEP_SPAN_S,
        median_max(col(|x| x.start_step), 2)
    ));
    s.push_str(&format!(
        "| start: largest torque change over {} s [N m], median (worst) | {} | {} |\n",
        STEP_SPAN_S,
        median_max(psm.iter().map(|m| m.start_step_nm).collect(), 2),
        median_max(dmp.iter().map(|m| m.start_step_nm).collect(), 2)
    ));
    s.push_str(&format!(
        "| end: peak abs torque about the arrival / the DMP's peak anywhere, median (worst) | {} | - |\n",
        median_max(col(|x| x.end_peak), 2)
    ));
    s.push_str(&format!("| end: largest torque change over {} s about the arrival / the DMP's largest anywhere, median (worst) | {} | - |\n", STEP_SPAN_S, median_max(col(|x| x.end_step), 2)));
    s.push_str(&format!(
        "| largest torque change over {} s anywhere [N m], median (worst) | {} | {} |\n",
        STEP_SPAN_S,
        median_max(psm.iter().map(|m| m.torque_change_nm).collect(), 2),
        median_max(dmp.iter().map(|m| m.torque_change_nm).collect(), 2)
    ));
    s
}

/// The timing and path rows of [`figures`].
fn timing_and_path_figures(psm: &[&Metrics], dmp: &[&Metrics]) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "| time to goal / the demonstration's achievable time to goal (the bound), least / median / most | {} | {} |\n",
        range(psm.iter().map(|m| timing(m)).collect(), 2),
        range(dmp.iter().map(|m| timing(m)).collect(), 2)
    ));
    s.push_str(&format!(
        "| time to goal / the demonstration's own time to goal, least / median / most | {} | {} |\n",
        range(psm.iter().map(|m| timing_of_own(m)).collect(), 2),
        range(dmp.iter().map(|m| timing_of_own(m)).collect(), 2)
    ));
    s.push_str(&format!(
        "| time to goal / the demonstration's duration, least / median / most | {} | {} |\n",
        range(psm.iter().map(|m| timing_of_duration(m)).collect(), 2),
        range(dmp.iter().map(|m| timing_of_duration(m)).collect(), 2)
    ));
    s.push_str(&format!(
        "| by-time tracking RMS over the demonstration's window, median (worst) [rad] | {} | {} |\n",
        median_max(psm.iter().map(|m| m.tracking_rms_rad).collect(), 4),
        median_max(dmp.iter().map(|m| m.tracking_rms_rad).collect(), 4)
    ));
    s.push_str(&format!(
        "| by-time tracking RMS against the demonstration slowed as far as the motors need (the bound), median (worst) [rad] | {} | {} |\n",
        median_max(psm.iter().map(|m| m.tracking_achievable_rms_rad).collect(), 4),
        median_max(dmp.iter().map(|m| m.tracking_achievable_rms_rad).collect(), 4)
    ));
    let over = |ms: &[&Metrics]| count(ms, &|m| m.path_error_mean_rad > bounds::PATH_ERROR_RAD);
    s.push_str(&format!(
        "| time-free path error > {} rad (mean) | {} runs | {} runs |\n",
        bounds::PATH_ERROR_RAD,
        over(psm),
        over(dmp)
    ));
    s.push_str(&format!(
        "| time-free path error, median (worst) [rad] | {} | {} |\n",
        median_max(psm.iter().map(|m| m.path_error_mean_rad).collect(), 4),
        median_max(dmp.iter().map(|m| m.path_error_mean_rad).collect(), 4)
    ));
    s
}

/// The runs of `all` by group, in report order (tuning, evaluation, then each derived kind).
fn groups<'a, 'b>(all: &'b [Pair<'a>]) -> BTreeMap<Group, Vec<&'b Pair<'a>>> {
    let mut by: BTreeMap<Group, Vec<&Pair>> = BTreeMap::new();
    for p in all {
        by.entry(p.group.clone()).or_default().push(p);
    }
    by
}

/// Per group, the runs outside the timing and tracking bounds against the achievable timing (the
/// bounds' reference) and against the recording's own, for both controllers: what the reference
/// changes, and that the DMP (the control) still breaks it.
fn timing_references(all: &[Pair]) -> String {
    let mut s = String::from("\n## Timing: the achievable time against the recording's own\n\nRuns outside the timing bound (time to goal within 0.85-1.25) and over the by-time tracking bound, judged against the achievable timing (`closed_loop::achievable`, the bounds' reference) and against the recording's own (docs/results.md, \"The timing reference\").\n\n| group | runs | PSM timing: achievable / own | DMP timing: achievable / own | PSM tracking: achievable / own | DMP tracking: achievable / own |\n|---|---|---|---|---|---|\n");
    for (group, ps) in groups(all) {
        let psm: Vec<&Metrics> = ps.iter().filter_map(|p| p.psm).collect();
        let dmp: Vec<&Metrics> = ps.iter().map(|p| p.dmp).collect();
        let both = |ms: &[&Metrics]| {
            (
                format!(
                    "{} / {}",
                    count(ms, &|m| outside_timing(timing(m))),
                    count(ms, &|m| outside_timing(timing_of_own(m)))
                ),
                format!(
                    "{} / {}",
                    count(ms, &|m| m.tracking_achievable_rms_rad > bounds::TRACKING_RMS_RAD),
                    count(ms, &|m| m.tracking_rms_rad > bounds::TRACKING_RMS_RAD)
                ),
            )
        };
        let ((pt, ptr), (dt, dtr)) = (both(&psm), both(&dmp));
        s.push_str(&format!("| {group} | {} | {pt} | {dt} | {ptr} | {dtr} |\n", ps.len()));
    }
    s
}

/// The table of figures for each part of the split, over its runs as recorded.
fn part_figures(all: &[Pair]) -> String {
    let mut s = String::new();
    for (group, ps) in groups(all) {
        if let Group::Recorded(_) = group {
            s.push_str(&format!(
                "**{group}** ({} recordings):\n\n{}\n",
                ps.iter().map(|p| p.recording).collect::<std::collections::BTreeSet<_>>().len(),
                figures(&ps)
            ));
        }
    }
    s
}

/// The tables of figures for the tuning and the evaluation part, then the row per group (what
/// `validate` writes into docs/results.md).
pub fn corpus_figures(rows: &[CorpusRow]) -> String {
    let all = pairs(rows);
    format!("{}{}", part_figures(&all), group_table(&all))
}

/// One row per group (tuning, evaluation, each derived kind): runs, runs outside a bound and the
/// worst of each bounded figure.
fn group_table(all: &[Pair]) -> String {
    let mut s = String::from("| group | runs | outside a bound | clamps | goal missed | peak ratio, median (worst) | mean ||tau||^2 ratio, median (worst) | start step ratio, median (worst) | end step ratio, median (worst) | time to goal / the demonstration's achievable, least / median / most | by-time tracking, median (worst) [rad] | path error, median (worst) [rad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (group, ps) in groups(all) {
        let psm: Vec<&Metrics> = ps.iter().filter_map(|p| p.psm).collect();
        let r: Vec<Ratios> = ps.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
        let col = |f: fn(&Ratios) -> f64| r.iter().map(f).collect::<Vec<_>>();
        s.push_str(&format!(
            "| {group} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            ps.len(),
            ps.iter().filter(|p| !p.failures().is_empty()).count(),
            psm.iter().filter(|m| m.saturations > 0).count(),
            psm.iter().filter(|m| m.time_to_goal_s.is_none()).count() + (ps.len() - psm.len()),
            median_max(col(|x| x.peak), 2),
            median_max(col(|x| x.mean_sq), 3),
            median_max(col(|x| x.start_step), 2),
            median_max(col(|x| x.end_step), 2),
            range(psm.iter().map(|m| timing(m)).collect(), 2),
            median_max(psm.iter().map(|m| m.tracking_achievable_rms_rad).collect(), 3),
            median_max(psm.iter().map(|m| m.path_error_mean_rad).collect(), 4),
        ));
    }
    s
}

/// `corpus.md`: the figures per part of the split and per derived kind, the runs that break a
/// bound with what they break, and the figures per subject (as recorded).
pub fn corpus_md(rows: &[CorpusRow], payloads: &[f64]) -> String {
    let all = pairs(rows);
    let recordings: std::collections::BTreeSet<&str> = all.iter().map(|p| p.recording).collect();
    let kg = payloads.iter().map(|k| format!("{k}")).collect::<Vec<_>>().join(", ");
    let mut s = format!(
        "# Corpus run (`cargo run --release --bin validate`)\n\nEvery recording ({} files) at {kg} kg, imitation preset (`scaption`), PSM and DMP in the same MuJoCo loop, both from rest at the demonstration's first pose (docs/results.md); the split into tuning and evaluation recordings and the derived kinds: data/ui-prmd/README.md. Bounds on a PSM run against the DMP on the same run: no motor clamp, goal reached, peak |tau| <= {}x, jerk RMS <= {}x, mean ||tau||^2 <= {}x, the start's and the end's peak <= {}x the DMP's peak anywhere in its run and their largest torque change over 20 ms <= {}x the DMP's sharpest change anywhere in its run, time-free path error <= {} rad, time to goal within {}-{} of the demonstration's achievable time to goal (its own, when it came within 0.01 rad of its last frame and stayed, plus a start from rest and a stop at its goal at its largest path acceleration, slowed uniformly as far as the motors' efforts need), by-time tracking RMS against the demonstration slowed as far as the motors need (its own timing where they need no slowdown) <= {} rad; `validate` checks each. All figures per run: `corpus.csv`.\n\n## By group\n\n",
        recordings.len(),
        bounds::PEAK_TORQUE_RATIO,
        bounds::JERK_RATIO,
        bounds::MEAN_SQ_TORQUE_RATIO,
        bounds::START_END_RATIO,
        bounds::START_END_RATIO,
        bounds::PATH_ERROR_RAD,
        bounds::TIME_TO_GOAL.0,
        bounds::TIME_TO_GOAL.1,
        bounds::TRACKING_RMS_RAD,
    );
    s.push_str(&group_table(&all));
    s.push('\n');
    s.push_str(&part_figures(&all));
    s.push_str(&timing_references(&all));
    let mut failing: Vec<(&Pair, Vec<String>)> =
        all.iter().map(|p| (p, p.failures())).filter(|(_, f)| !f.is_empty()).collect();
    failing.sort_by(|a, b| {
        b.0.psm
            .map_or(usize::MAX, |m| m.saturations)
            .cmp(&a.0.psm.map_or(usize::MAX, |m| m.saturations))
            .then(a.0.name().cmp(&b.0.name()))
    });
    s.push_str(&format!("\n## PSM runs outside the bounds: {} of {}\n\n", failing.len(), all.len()));
    if !failing.is_empty() {
        s.push_str("| run | group | what |\n|---|---|---|\n");
        for (p, f) in &failing {
            s.push_str(&format!("| {} | {} | {} |\n", p.name(), p.group, f.join("; ")));
        }
    }
    s.push_str("\n## Per subject (as recorded)\n\n");
    let mut by_subject: BTreeMap<String, Vec<&Pair>> = BTreeMap::new();
    for p in all.iter().filter(|p| matches!(p.group, Group::Recorded(_))) {
        by_subject.entry(subject(p.recording)).or_default().push(p);
    }
    s.push_str("| subject | runs | PSM outside the bounds | PSM clamps | peak ratio, median (worst) | mean ||tau||^2 ratio, median (worst) | PSM path error, median (worst) [rad] | PSM by-time tracking, median (worst) [rad] |\n|---|---|---|---|---|---|---|---|\n");
    for (subj, ps) in &by_subject {
        let r: Vec<Ratios> = ps.iter().filter_map(|p| p.psm.map(|m| ratios(m, p.dmp))).collect();
        let outside = ps.iter().filter(|p| !p.failures().is_empty()).count();
        let clamps = ps.iter().filter(|p| p.psm.is_some_and(|m| m.saturations > 0)).count();
        let path: Vec<f64> = ps.iter().filter_map(|p| p.psm.map(|m| m.path_error_mean_rad)).collect();
        let track: Vec<f64> = ps.iter().filter_map(|p| p.psm.map(|m| m.tracking_achievable_rms_rad)).collect();
        s.push_str(&format!(
            "| {subj} | {} | {outside} | {clamps} | {} | {} | {} | {} |\n",
            ps.len(),
            median_max(r.iter().map(|x| x.peak).collect(), 2),
            median_max(r.iter().map(|x| x.mean_sq).collect(), 3),
            median_max(path, 4),
            median_max(track, 3)
        ));
    }
    s
}

/// How many PSM runs of a corpus run are outside a bound (gate or open), of how many.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunsOutside {
    /// Runs outside a bound (the count of `corpus.md`'s list).
    pub outside: usize,
    /// Runs (one per recording and payload, as recorded and derived).
    pub runs: usize,
}

/// How many PSM runs of `rows` are outside a bound.
pub fn runs_outside(rows: &[CorpusRow]) -> RunsOutside {
    let all = pairs(rows);
    RunsOutside { outside: all.iter().filter(|p| !p.failures().is_empty()).count(), runs: all.len() }
}
