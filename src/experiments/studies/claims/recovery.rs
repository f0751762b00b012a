//! The rule of the time-invariance claim: pushes (`perturbation.csv`) and holds (`hold.csv`).
//! The same rule judges the PSM and, as its controls, the DMP read by the clock (which must fail
//! the time-invariant part) and the DMP with phase stopping (the heuristic the paper says a DMP
//! needs).
use super::{ev, Claim, Evidence, Inputs, Verdict};
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::hold::{HoldController, HoldRow};

/// How much more of the demonstrated path a held run may skip than the same controller unheld
/// (a share of its arc length) and still count as taking up where it was held.
pub const SKIP_MARGIN: f64 = 0.01;

/// One controller's holds judged: how many, how many it took up where it was held (skipping at
/// most [`SKIP_MARGIN`] more than unheld), how many reached the goal, its worst skipped share and
/// its motor clamps summed over the holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldJudgement {
    /// Holds run.
    pub holds: usize,
    /// Holds after which the run skipped no more of the path than unheld (+ the margin).
    pub taken_up: usize,
    /// Holds after which the goal was reached.
    pub reached: usize,
    /// The largest share of the path skipped after a hold.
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

/// `ctl`'s holds among `rows` judged against its unheld run; none without both.
pub fn judge_holds(rows: &[HoldRow], ctl: HoldController) -> Option<HoldJudgement> {
    let unheld = rows.iter().find(|r| r.controller == ctl && r.hold_s == 0.0)?;
    let held: Vec<&HoldRow> = rows.iter().filter(|r| r.controller == ctl && r.hold_s > 0.0).collect();
    (!held.is_empty()).then(|| HoldJudgement {
        holds: held.len(),
        taken_up: held.iter().filter(|r| r.skipped_share <= unheld.skipped_share + SKIP_MARGIN).count(),
        reached: held.iter().filter(|r| r.time_to_goal_s.is_some()).count(),
        worst_skipped: held.iter().map(|r| r.skipped_share).fold(0.0, f64::max),
        clamps: held.iter().map(|r| r.saturations).sum(),
    })
}

fn judged(j: Option<HoldJudgement>) -> String {
    j.map_or("-".into(), |j| {
        format!(
            "taken up where held after {} of {} holds (worst {:.1}% of the path skipped), the goal after {}, {} motor clamps",
            j.taken_up,
            j.holds,
            100.0 * j.worst_skipped,
            j.reached,
            j.clamps
        )
    })
}

/// Claim 6: Time invariance and perturbation recovery.
pub(super) fn perturbation_recovery(i: &Inputs) -> Claim {
    let pushed: Vec<_> = i.pushes.iter().filter(|r| r.controller == Controller::Psm && r.force_n > 0.0).collect();
    let holds = judge_holds(i.holds, HoldController::Psm);
    let pushes_reached = pushed.iter().filter(|r| r.time_to_goal_s.is_some()).count();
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
    let mut evidence: Vec<Evidence> = Vec::new();
    for r in &pushed {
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
    let largest_clean = pushed.iter().filter(|r| r.saturations == 0).map(|r| r.force_n).fold(0.0, f64::max);
    let finding = format!(
        "the PSM reaches the goal after {pushes_reached} of {} pushes (up to {} N; motors saturate above {largest_clean} N); held still and released (0.5-2 s at 30-70% of the motion): PSM {}; the DMP read by the clock {}; the DMP with phase stopping {}",
        pushed.len(),
        pushed.iter().map(|r| r.force_n).fold(0.0, f64::max),
        judged(holds),
        judged(judge_holds(i.holds, HoldController::Dmp)),
        judged(judge_holds(i.holds, HoldController::DmpPhaseStopping)),
    );
    Claim {
        id: "perturbation-recovery",
        claim: "Time invariant, the PSM recovers from a perturbation and reaches its goal",
        paper: "sections I-III: perturbations are handled by the time-invariant dynamic system, where a DMP needs a heuristic to re-index time (not measured in the paper)",
        verdict,
        rule: "reproduced when the PSM reaches its goal after every push (saturating or not) and every hold, and after every hold takes up the path where it was held (skips at most 1% more of the demonstrated path's arc length than unheld; a demonstrated sample is skipped when the run never passes within 0.05 rad of it); partly when it reaches every goal but skips path after a hold; refuted when it misses a goal. The same rule fails the DMP read by the clock",
        finding,
        evidence,
        as_printed: None,
        on_evaluation: None,
        on_derived: None,
        on_plant: None,
    }
}
