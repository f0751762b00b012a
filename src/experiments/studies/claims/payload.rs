//! The rule of the payload claim: under a binding limit (`payload_refit.csv`), the PSM refitted for
//! each payload against the PSM not refitted (its control, which must fail) and the DMP; Table
//! III's torque factors beside it as figures (with the imitation preset the refit at 1 kg is the
//! same motion, so they agree by construction and prove no adaptation).
use super::{ev, t3, Claim, Evidence, Inputs, Judgement, Verdict, T3_FILE};
use crate::experiments::run::paper::PAPER_TABLE_III;
use crate::experiments::studies::payload_refit::{RefitController, RefitRow};

/// One controller's runs under the binding limit judged: payloads run, held (0 MuJoCo steps over),
/// goals reached, and the slowest time to goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefitJudgement {
    /// Payloads run.
    pub payloads: usize,
    /// Payloads at which the limit was held.
    pub held: usize,
    /// Payloads at which the goal was reached.
    pub reached: usize,
}

impl RefitJudgement {
    /// Held and reached at every payload.
    pub fn adapts(&self) -> bool {
        self.payloads > 0 && self.held == self.payloads && self.reached == self.payloads
    }
}

/// `ctl`'s rows among `rows` judged; none without any. A run ends at its goal when it reaches it,
/// or, on a plant where the DMP on the same draw and payload stops short of its goal too, when it
/// ends as close to it as the DMP ([`super::recovered`]).
pub fn judge_refit(rows: &[RefitRow], ctl: RefitController) -> Option<RefitJudgement> {
    let mine: Vec<&RefitRow> = rows.iter().filter(|r| r.controller == ctl).collect();
    let dmp = |r: &RefitRow| {
        rows.iter()
            .find(|d| d.controller == RefitController::Dmp && d.payload_kg == r.payload_kg && d.trial == r.trial)
            .map(|d| (d.time_to_goal_s.is_some(), d.final_error_rad))
    };
    let ended =
        |r: &RefitRow| super::recovery::at_goal_beside_dmp(r.time_to_goal_s.is_some(), r.final_error_rad, dmp(r));
    (!mine.is_empty()).then(|| RefitJudgement {
        payloads: mine.len(),
        held: mine.iter().filter(|r| r.steps_over == Some(0)).count(),
        reached: mine.iter().filter(|r| ended(r)).count(),
    })
}

fn runs(rows: &[RefitRow], ctl: RefitController) -> String {
    rows.iter()
        .filter(|r| r.controller == ctl)
        .map(|r| {
            format!(
                "{} kg {}",
                r.payload_kg,
                match (r.steps_over, r.time_to_goal_s) {
                    (Some(s), Some(t)) => format!("{s} steps over, goal at {t:.2} s"),
                    (Some(s), None) => format!("{s} steps over, goal missed"),
                    (None, _) => format!("not run ({})", r.fit),
                }
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Table III's torque factors (1 kg over 0 kg), ours and the paper's, as a clause and figures.
fn factors(i: &Inputs) -> (String, Vec<Evidence>) {
    let (Some(m0), Some(m1)) = (t3(i.table3, "mean_sq_torque", 0.0), t3(i.table3, "mean_sq_torque", 1.0)) else {
        return ("no corpus table".into(), vec![]);
    };
    let (fp, fd) = (m1.psm_mean / m0.psm_mean, m1.dmp_mean / m0.dmp_mean);
    let paper = |c: usize| {
        PAPER_TABLE_III
            .iter()
            .find(|p| p.0 == "scaption" && p.1 == 1.0)
            .zip(PAPER_TABLE_III.iter().find(|p| p.0 == "scaption" && p.1 == 0.0))
            .map_or(f64::NAN, |(a, b)| if c == 0 { a.2 / b.2 } else { a.3 / b.3 })
    };
    (
        format!("over the corpus without a limit, 1 kg over 0 kg mean squared torque: PSM x{fp:.2}, DMP x{fd:.2} (the paper's x{:.2}, x{:.2}, its PSM at 1 kg under its 16 N m limit; the imitation preset refitted at 1 kg is the same motion, so these agree by construction)", paper(0), paper(1)),
        vec![
            ev(T3_FILE, "scaption PSM mean_sq_torque psm_mean 1 kg / 0 kg", fp),
            ev(T3_FILE, "scaption DMP mean_sq_torque dmp_mean 1 kg / 0 kg", fd),
        ],
    )
}

/// The payload rule on one recording's rows: the refitted PSM against its control.
fn refit_verdict(rows: &[RefitRow]) -> Verdict {
    let refitted = judge_refit(rows, RefitController::Refitted);
    let control = judge_refit(rows, RefitController::NotRefitted);
    match (refitted, control) {
        (None, _) => Verdict::NotTested,
        (Some(r), _) if !r.adapts() => Verdict::Refuted,
        (Some(_), Some(c)) if !c.adapts() => Verdict::Reproduced,
        _ => Verdict::Partly,
    }
}

/// The payload claim on an evaluation recording (`name`, its rows): the same rule.
pub(super) fn on_evaluation((name, rows): (&str, &[RefitRow])) -> Judgement {
    if rows.is_empty() {
        return Judgement {
            verdict: Verdict::NotTested,
            finding: "no evaluation recording in the payload study".into(),
        };
    }
    let limit = rows.first().map_or("-".into(), |r| format!("{:.2}", r.limit_nm));
    Judgement {
        verdict: refit_verdict(rows),
        finding: format!(
            "{name} under {limit} N m (the lowest limit its PSM holds at the heaviest payload): the PSM refitted for each payload: {}; not refitted: {}; the DMP: {} (payload_refit_evaluation.csv)",
            runs(rows, RefitController::Refitted),
            runs(rows, RefitController::NotRefitted),
            runs(rows, RefitController::Dmp)
        ),
    }
}

/// The payload claim for the method as printed: the same rule on its PSM's rows (`rows`, the
/// default recording under our PSM's limit; its DMP rows left out, the printed gains d = 0 would
/// leave the DMP undamped).
pub(super) fn as_printed(rows: &[RefitRow]) -> Judgement {
    if rows.is_empty() {
        return Judgement {
            verdict: Verdict::NotTested,
            finding: "the method as printed's payload study not measured".into(),
        };
    }
    let limit = rows.first().map_or("-".into(), |r| format!("{:.2}", r.limit_nm));
    Judgement {
        verdict: refit_verdict(rows),
        finding: format!(
            "the method as printed's PSM on the default recording under {limit} N m (our PSM's limit there): refitted for each payload: {}; fitted at 0 kg and not refitted: {} (payload_refit_printed.csv)",
            runs(rows, RefitController::Refitted),
            runs(rows, RefitController::NotRefitted)
        ),
    }
}

/// The payload claim under a plant the controller does not know (`what` names the runs): the
/// same rule on every draw's runs together, each controller's runs counted.
pub(super) fn under_plant(what: &str, rows: &[RefitRow]) -> Judgement {
    let count = |ctl| {
        judge_refit(rows, ctl).map_or("-".into(), |j| {
            format!("held the limit in {} of {} runs, ended at its goal in {}", j.held, j.payloads, j.reached)
        })
    };
    let limit = rows.first().map_or("-".into(), |r| format!("{:.2}", r.limit_nm));
    let finding = format!(
        "under {limit} N m (the recording's limit in the study on the committed model) the PSM refitted for each payload {}; the PSM fitted at 0 kg and not refitted {}; the DMP {} (plant/payload_refit.csv; at its goal: reached, or as close as the DMP where it stops short too)",
        count(RefitController::Refitted),
        count(RefitController::NotRefitted),
        count(RefitController::Dmp)
    );
    Judgement::on(what, (refit_verdict(rows), finding))
}

/// Claim 5: Payload adaptation.
pub(super) fn payload_adaptation(i: &Inputs) -> Claim {
    let verdict = refit_verdict(i.refit);
    let (corpus, mut evidence) = factors(i);
    for r in i.refit {
        if let Some(s) = r.steps_over {
            evidence.push(ev(
                "payload_refit.csv",
                format!("{} kg under {:.2} N m, {}: steps over", r.payload_kg, r.limit_nm, r.controller.label()),
                s as f64,
            ));
        }
    }
    let limit = i.refit.first().map_or("-".into(), |r| format!("{:.2}", r.limit_nm));
    let finding = format!(
        "under {limit} N m (the lowest limit the PSM holds at the heaviest payload) the PSM refitted for each payload: {}; the PSM fitted at 0 kg and not refitted: {}; the DMP: {}. {corpus}",
        runs(i.refit, RefitController::Refitted),
        runs(i.refit, RefitController::NotRefitted),
        runs(i.refit, RefitController::Dmp)
    );
    Claim {
        id: "payload-adaptation",
        claim: "The PSM adapts to a payload",
        paper: "section IV-C, Table III: the PSM refitted with 1 kg added, under its 16 N m limit",
        verdict,
        rule: "reproduced when, under a limit that binds at the heaviest payload, the PSM refitted for each payload holds the limit (0 MuJoCo steps over) and reaches its goal at every payload while the PSM fitted without payload and not refitted (the control) does not; partly when the control holds too (the limit did not need the adaptation); refuted when the refitted PSM breaks the limit or misses a goal",
        finding,
        evidence,
        as_printed: None,
        on_evaluation: None,
        on_derived: None,
        on_plant: None,
    }
}
