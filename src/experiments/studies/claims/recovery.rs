//! The rule of the time-invariance claim: pushes (`perturbation.csv`) and holds (`hold.csv`).
//! The same rule judges the PSM and, as its controls, the DMP read by the clock (which must fail
//! the time-invariant part) and the DMP with phase stopping (the heuristic the paper says a DMP
//! needs).
use super::{ev, Claim, Evidence, Inputs, Judgement, Verdict};
use crate::closed_loop::GOAL_TOL_RAD;
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::hold::{HoldController, HoldRow};
use crate::experiments::studies::perturbation::PushRow;

/// How much of its own unheld run's path (on the same draw of the plant) a held run may skip (a
/// share of its arc length) and still count as taking up where it was held.
pub const SKIP_MARGIN: f64 = 0.01;

/// One controller's holds judged: how many, how many it took up where it was held (skipping at
/// most [`SKIP_MARGIN`] of its unheld path), how many ended at its goal, its worst skipped share
/// and its motor clamps summed over the holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldJudgement {
    /// Holds run.
    pub holds: usize,
    /// Holds after which the run skipped at most the margin of its unheld path.
    pub taken_up: usize,
    /// Holds after which the run ended at its goal ([`recovered`]).
    pub reached: usize,
    /// The largest share of its unheld path skipped after a hold.
    pub worst_skipped: f64,
    /// Motor clamps over every held run.
    pub clamps: usize,
}

impl HoldJudgement {
    /// True when every hold was taken up where it was held.
    pub fn time_invariant(&self) -> bool {
        self.holds > 0 && self.taken_up == self.holds
    }
}

/// Whether a disturbed run ended at its goal: it reached it (`closed_loop::Metrics::time_to_goal_s`),
/// or it ends no further from it than the same controller undisturbed on the same draw, within
/// the goal tolerance (a plant on which no run reaches the goal, friction stopping it short).
pub fn recovered(reached: bool, final_error_rad: f64, undisturbed_final_error_rad: f64) -> bool {
    reached || final_error_rad <= undisturbed_final_error_rad + GOAL_TOL_RAD
}

/// Whether a run ended at its goal judged beside the DMP on the same draw (and payload): it reached
/// the goal, or the DMP stopped short of its goal too and the run ends within the goal tolerance
/// as close to it as the DMP ([`recovered`]). `final_error_rad` none: no run; `dmp`: whether the
/// DMP reached its goal and where it ended (none: no DMP run, the goal must be reached).
pub(super) fn at_goal_beside_dmp(
    reached: bool,
    final_error_rad: Option<f64>,
    dmp: Option<(bool, Option<f64>)>,
) -> bool {
    let base = dmp.filter(|(dmp_reached, _)| !dmp_reached).and_then(|(_, f)| f).unwrap_or(f64::NEG_INFINITY);
    reached || final_error_rad.is_some_and(|end| recovered(false, end, base))
}

/// `ctl`'s holds among `rows` judged, each against its unheld run on the same draw of the plant;
/// none without both.
pub fn judge_holds(rows: &[HoldRow], ctl: HoldController) -> Option<HoldJudgement> {
    let unheld = |trial: usize| rows.iter().find(|r| r.controller == ctl && r.hold_s == 0.0 && r.trial == trial);
    let held: Vec<(&HoldRow, &HoldRow)> = rows
        .iter()
        .filter(|r| r.controller == ctl && r.hold_s > 0.0)
        .filter_map(|r| Some((r, unheld(r.trial)?)))
        .collect();
    (!held.is_empty()).then(|| HoldJudgement {
        holds: held.len(),
        taken_up: held.iter().filter(|(r, _)| r.skipped_own_share <= SKIP_MARGIN).count(),
        reached: held
            .iter()
            .filter(|(r, u)| recovered(r.time_to_goal_s.is_some(), r.final_error_rad, u.final_error_rad))
            .count(),
        worst_skipped: held.iter().map(|(r, _)| r.skipped_own_share).fold(0.0, f64::max),
        clamps: held.iter().map(|(r, _)| r.saturations).sum(),
    })
}

fn judged(j: Option<HoldJudgement>) -> String {
    j.map_or("-".into(), |j| {
        format!(
            "taken up where held after {} of {} holds (worst {:.1}% of its unheld path skipped), its goal after {}, {} motor clamps",
            j.taken_up,
            j.holds,
            100.0 * j.worst_skipped,
            j.reached,
            j.clamps
        )
    })
}

/// One recording's pushes (`perturbation.csv`'s rows) and holds (`hold.csv`'s), as the
/// time-invariance rule reads them.
#[derive(Debug, Clone, Copy, Default)]
pub struct Recovery<'a> {
    /// The pushes, the unpushed run (force 0) among them.
    pub pushes: &'a [PushRow],
    /// The holds, the unheld runs among them.
    pub holds: &'a [HoldRow],
}

/// The rule on `r`'s PSM runs: the verdict and the PSM's figures; the DMP controls' where `r`
/// has them.
fn rule(r: Recovery) -> (Verdict, String) {
    let pushed: Vec<_> = r.pushes.iter().filter(|r| r.controller == Controller::Psm && r.force_n > 0.0).collect();
    let unpushed = |trial: usize| {
        r.pushes.iter().find(|u| u.controller == Controller::Psm && u.force_n == 0.0 && u.trial == trial)
    };
    let holds = judge_holds(r.holds, HoldController::Psm);
    let pushes_reached = pushed
        .iter()
        .filter(|p| {
            let base = unpushed(p.trial).map_or(f64::NEG_INFINITY, |u| u.final_error_rad);
            recovered(p.time_to_goal_s.is_some(), p.final_error_rad, base)
        })
        .count();
    let reached_all = pushes_reached == pushed.len() && holds.is_none_or(|h| h.reached == h.holds);
    let verdict = if pushed.is_empty() && holds.is_none() {
        Verdict::NotTested
    } else if !reached_all {
        Verdict::Refuted
    } else if holds.is_some_and(|h| h.time_invariant()) {
        Verdict::Reproduced
    } else {
        Verdict::Partly
    };
    let largest_clean = pushed.iter().filter(|r| r.saturations == 0).map(|r| r.force_n).fold(0.0, f64::max);
    let mut finding = format!(
        "the PSM ends at its goal after {pushes_reached} of {} pushes (up to {} N; motors saturate above {largest_clean} N); held still and released (0.5-2 s at 30-70% of the motion): PSM {}",
        pushed.len(),
        pushed.iter().map(|r| r.force_n).fold(0.0, f64::max),
        judged(holds),
    );
    let dmp = judge_holds(r.holds, HoldController::Dmp);
    let stopping = judge_holds(r.holds, HoldController::DmpPhaseStopping);
    if dmp.is_some() || stopping.is_some() {
        finding.push_str(&format!(
            "; the DMP read by the clock {}; the DMP with phase stopping {}",
            judged(dmp),
            judged(stopping)
        ));
    }
    (verdict, finding)
}

/// The rule on another recording's or method's pushes and holds (`what` names them in the
/// finding); not tested without runs.
pub(super) fn again(what: &str, r: Recovery) -> Judgement {
    Judgement::on(what, rule(r))
}

/// Claim 6: Time invariance and perturbation recovery.
pub(super) fn perturbation_recovery(i: &Inputs) -> Claim {
    let (verdict, finding) = rule(Recovery { pushes: i.pushes, holds: i.holds });
    let pushed = i.pushes.iter().filter(|r| r.controller == Controller::Psm && r.force_n > 0.0);
    let mut evidence: Vec<Evidence> = Vec::new();
    for r in pushed {
        evidence.push(ev(
            "perturbation.csv",
            format!("{} N push, PSM path_error_max_rad ({} motor clamps)", r.force_n, r.saturations),
            r.path_error_max_rad,
        ));
    }
    for r in i.holds.iter().filter(|r| r.hold_s > 0.0) {
        evidence.push(ev(
            "hold.csv",
            format!(
                "held {} s at {:.0}%, {}: skipped_share ({} motor clamps)",
                r.hold_s,
                100.0 * r.at_fraction,
                r.controller.label(),
                r.saturations
            ),
            r.skipped_share,
        ));
    }
    Claim {
        id: "perturbation-recovery",
        claim: "Time invariant, the PSM recovers from a perturbation and reaches its goal",
        paper: "sections I-III: perturbations are handled by the time-invariant dynamic system, where a DMP needs a heuristic to re-index time (not measured in the paper)",
        verdict,
        rule: "reproduced when the PSM ends at its goal after every push (saturating or not) and every hold (reaches it, or ends within 0.01 rad as close as the same PSM undisturbed on the same plant draw, where friction stops every run short), and after every hold takes up the path where it was held (skips at most 1% of the arc length of its own unheld run's path; a sample of that path is skipped when the held run never passes within 0.05 rad of it); partly when it ends at every goal but skips path after a hold; refuted when it misses a goal. The same rule fails the DMP read by the clock",
        finding,
        evidence,
        as_printed: None,
        on_evaluation: None,
        on_derived: None,
        on_plant: None,
    }
}
