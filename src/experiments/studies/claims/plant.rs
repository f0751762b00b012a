//! The corpus claims judged under a plant the controller does not know (`closed_loop::plant`,
//! `yumi` by default): the PSM fitted and the DMP learned on the controller's model, both run on
//! the same seeded draws of the plant; per recording and payload the mean of each Table III
//! metric over the draws, the paired bootstrap over recordings of Table III, then the claim's own
//! rule, on the evaluation recordings (the verdict over every recording beside it). Claims whose
//! studies run on the ideal plant only are not tested under it.
use super::again::{t3_row, verdict_on};
use super::{Judgement, Verdict, T3};
use crate::closed_loop::Metrics;
use crate::demo::corpus::{part_of, Part};
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::plant_trials::TrialRow;
use crate::experiments::studies::table3::METRICS;

/// One draw of the plant on one recording at one payload: the PSM's and the DMP's figures (none
/// where the PSM's fit gave no policy or a run diverged at once).
#[derive(Debug, Clone)]
pub struct PlantRun {
    /// The recording's file name.
    pub recording: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Which draw.
    pub trial: usize,
    /// The PSM's figures.
    pub psm: Option<Metrics>,
    /// The DMP's on the same draw.
    pub dmp: Option<Metrics>,
}

/// The trials' rows paired: the PSM's and the DMP's run of each recording, case and draw.
pub fn plant_runs(rows: &[TrialRow]) -> Vec<PlantRun> {
    rows.iter()
        .filter(|r| r.controller == Controller::Psm)
        .map(|p| {
            let dmp = rows.iter().find(|d| {
                d.controller == Controller::Dmp && d.recording == p.recording && d.case == p.case && d.trial == p.trial
            });
            PlantRun {
                recording: p.recording.clone(),
                payload_kg: p.payload_kg,
                trial: p.trial,
                psm: p.metrics.clone(),
                dmp: dmp.and_then(|d| d.metrics.clone()),
            }
        })
        .collect()
}

/// Table III rows (scaption, every recording) from `runs`: per payload and metric, each
/// recording's PSM and DMP means over the draws where both ran, then the paired bootstrap.
pub fn plant_rows(runs: &[PlantRun]) -> Vec<T3> {
    let mut payloads: Vec<f64> = runs.iter().map(|r| r.payload_kg).collect();
    payloads.sort_by(f64::total_cmp);
    payloads.dedup();
    let mut recordings: Vec<&str> = runs.iter().map(|r| r.recording.as_str()).collect();
    recordings.sort();
    recordings.dedup();
    let mut rows = Vec::new();
    for &kg in &payloads {
        for (metric, _, value) in METRICS.iter() {
            let (mut p, mut d) = (Vec::new(), Vec::new());
            for rec in &recordings {
                let both: Vec<(f64, f64)> = runs
                    .iter()
                    .filter(|r| r.recording == *rec && r.payload_kg == kg)
                    .filter_map(|r| Some((value(r.psm.as_ref()?)?, value(r.dmp.as_ref()?)?)))
                    .collect();
                if !both.is_empty() {
                    let n = both.len() as f64;
                    p.push(both.iter().map(|b| b.0).sum::<f64>() / n);
                    d.push(both.iter().map(|b| b.1).sum::<f64>() / n);
                }
            }
            rows.extend(t3_row(metric, kg, &p, &d, "plant"));
        }
    }
    rows
}

/// Claim `id` judged under the plant `plant` (its name) on the evaluation recordings' runs among
/// `runs` (the part of the split the defaults were not chosen on; all of them when none is), the
/// verdict over every recording beside it; not tested for a claim whose studies run on the ideal
/// plant only, or without runs.
pub(super) fn under_plant(id: &str, plant: &str, runs: &[PlantRun]) -> Judgement {
    if runs.is_empty() {
        return Judgement { verdict: Verdict::NotTested, finding: format!("no run under the `{plant}` plant") };
    }
    let draws = runs.iter().map(|r| r.trial).max().map_or(0, |t| t + 1);
    let held_out: Vec<PlantRun> = runs.iter().filter(|r| part_of(&r.recording) == Part::Evaluation).cloned().collect();
    let count = |runs: &[PlantRun]| {
        let mut names: Vec<&str> = runs.iter().map(|r| r.recording.as_str()).collect();
        names.sort();
        names.dedup();
        names.len()
    };
    let (judged, which) = if held_out.is_empty() {
        (runs, "no evaluation recording among them: every recording".to_string())
    } else {
        (held_out.as_slice(), format!("the {} evaluation recordings", count(&held_out)))
    };
    match (verdict_on(id, &plant_rows(judged)), verdict_on(id, &plant_rows(runs))) {
        (Some((verdict, finding)), Some((all, _))) => Judgement {
            verdict,
            finding: format!(
                "{which}: {finding}; over all {} recordings: {} (the `{plant}` plant, {draws} draws per recording, each recording's mean over them)",
                count(runs),
                all.word()
            ),
        },
        _ => Judgement {
            verdict: Verdict::NotTested,
            finding: "the studies behind this claim run on the ideal plant only".into(),
        },
    }
}
