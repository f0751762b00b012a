//! The limits claim judged again by its own rule on other figures: on the evaluation recordings
//! (the lowest feasible limits' rows of the held-out part of the split) and under a plant the
//! controller does not know (the calibrated case, fitted under its limit on the controller's model,
//! run on seeded draws of the plant; `plant/limits.csv`), and for the method as printed (the
//! calibrated case, its PSM fitted with the paper's choices).
use super::{Judgement, Verdict};
use crate::demo::corpus::{part_of, Part};
use crate::experiments::run::run_key::Controller;
use crate::experiments::run::summary::RunSummary;
use crate::experiments::studies::limits::{LowestLimit, PAPER_LIMIT_RATIO};
use crate::experiments::studies::plant_trials::TrialRow;
use crate::experiments::studies::stats::median;

/// The limits claim on the evaluation recordings among `lowest`: reproduced when the median
/// lowest limit the PSM holds in MuJoCo, as a fraction of the DMP's peak on the same file (the
/// DMP breaks every such limit), is at most the paper's ratio; partly when it holds limits only
/// above it; refuted when no evaluation recording holds a limit below the DMP's peak.
pub fn on_evaluation(lowest: &[(String, LowestLimit)]) -> Judgement {
    let held: Vec<&(String, LowestLimit)> =
        lowest.iter().filter(|(name, _)| part_of(name) == Part::Evaluation).collect();
    if held.is_empty() {
        return Judgement {
            verdict: Verdict::NotTested,
            finding: "no evaluation recording in the lowest limits' study".into(),
        };
    }
    let ratios: Vec<f64> = held.iter().filter_map(|(_, l)| l.ratio).collect();
    let med = median(&ratios);
    let verdict = match med {
        None => Verdict::Refuted,
        Some(m) if m <= PAPER_LIMIT_RATIO => Verdict::Reproduced,
        Some(_) => Verdict::Partly,
    };
    let at_paper = ratios.iter().filter(|&&r| r <= PAPER_LIMIT_RATIO).count();
    Judgement {
        verdict,
        finding: format!(
            "the lowest limit the PSM holds at 1 kg, as a fraction of the DMP's peak on the same file: median {} over {} of {} evaluation recordings, at or below the paper's ratio {PAPER_LIMIT_RATIO:.3} on {at_paper} (limits/lowest_limits.csv)",
            med.map_or("-".into(), |m| format!("{m:.3}")),
            ratios.len(),
            held.len()
        ),
    }
}

/// The limits claim under the plant `plant` (its name) from the calibrated case's runs on its
/// draws `rows`: reproduced when the PSM is 0 MuJoCo steps over the limit it was fitted under on
/// every draw and the DMP over it on every draw; refuted when the PSM goes over on every draw;
/// partly otherwise.
pub fn under_plant(plant: &str, rows: &[TrialRow]) -> Judgement {
    let of = |c: Controller| rows.iter().filter(|r| r.controller == c && r.ran).collect::<Vec<_>>();
    let (psm, dmp) = (of(Controller::Psm), of(Controller::Dmp));
    let Some(limit) = rows.iter().find_map(|r| r.limit_nm) else {
        return Judgement { verdict: Verdict::NotTested, finding: format!("no limited run under the `{plant}` plant") };
    };
    if psm.is_empty() {
        return Judgement {
            verdict: Verdict::Refuted,
            finding: format!("no PSM run under {limit:.2} N m on the `{plant}` plant (no policy)"),
        };
    }
    let psm_held = psm.iter().filter(|r| r.steps_over_limit == 0).count();
    let dmp_over = dmp.iter().filter(|r| r.steps_over_limit > 0).count();
    let verdict = if psm_held == psm.len() && dmp_over == dmp.len() && !dmp.is_empty() {
        Verdict::Reproduced
    } else if psm_held == 0 {
        Verdict::Refuted
    } else {
        Verdict::Partly
    };
    let steps = |v: &[&TrialRow]| v.iter().map(|r| r.steps_over_limit.to_string()).collect::<Vec<_>>().join(" / ");
    let recording = rows.first().map_or("-", |r| r.recording.as_str());
    Judgement {
        verdict,
        finding: format!(
            "{recording} at 1 kg under {limit:.2} N m, the PSM fitted on the controller's model, on {} draws of the `{plant}` plant: MuJoCo steps over the limit, PSM {} (held on {psm_held}), DMP {} (plant/limits.csv)",
            psm.len(),
            steps(&psm),
            steps(&dmp)
        ),
    }
}

/// The limits claim for the method as printed on the calibrated case (`limit_nm`; the lowest
/// limits are not bisected for it): reproduced when its PSM (`printed`) is 0 MuJoCo steps over the
/// limit it was fitted under and our DMP (`dmp_over` steps) over it; refuted when it goes over or
/// gives no policy; not tested without its run.
pub fn as_printed(limit_nm: Option<f64>, printed: Option<&RunSummary>, dmp_over: Option<usize>) -> Judgement {
    let (Some(limit), Some(run)) = (limit_nm, printed) else {
        return Judgement {
            verdict: Verdict::NotTested,
            finding: "the method as printed under the calibrated limit not measured".into(),
        };
    };
    let over = run.metrics.as_ref().map(|m| m.limit_violations);
    let verdict = match over {
        Some(0) if dmp_over.is_some_and(|d| d > 0) => Verdict::Reproduced,
        Some(0) => Verdict::Partly,
        _ => Verdict::Refuted,
    };
    let psm = match (&run.metrics, over) {
        (Some(m), Some(s)) => format!(
            "{s} MuJoCo steps over, goal {}",
            m.time_to_goal_s.map_or("missed".into(), |t| format!("at {t:.2} s"))
        ),
        _ => format!("no policy ({})", run.fit),
    };
    Judgement {
        verdict,
        finding: format!(
            "the calibrated case (m10 s01 e01, 1 kg) under {limit:.2} N m, the PSM fitted with the paper's choices: {psm}; our DMP {} steps over (limits/printed.csv; the lowest limits are not bisected for it)",
            dmp_over.map_or("-".into(), |d| d.to_string())
        ),
    }
}
