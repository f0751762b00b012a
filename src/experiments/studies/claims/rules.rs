//! The rule of each claim ([`super::judge`]): the figures it reads from [`Inputs`], its verdict,
//! what was found and the evidence, one function per claim.
use super::optimising::{control, optimising_verdict, Optimised, SAME_TIME};
use super::{ev, pct, plain, rel, t3, Claim, Evidence, Inputs, Judgement, Verdict, T3, T3_FILE};
use crate::experiments::run::case::run_of;
use crate::experiments::run::paper::PAPER_TABLE_III;
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::coriolis_speed::{breaks_at, eq11_breaks_beyond_full, SpeedRow};
use crate::experiments::studies::limits::{RetimedRow, PAPER_LIMIT_RATIO};
use crate::experiments::studies::stats::median;

/// Table III's scaption rows of `metric` over every subject, at 0 and 1 kg (those present).
fn scaption_rows<'a>(i: &Inputs<'a>, metric: &str) -> Vec<&'a T3> {
    [0.0, 1.0].iter().filter_map(|&kg| t3(i.table3, metric, kg)).collect()
}

/// Each row of `rows` described by `line`, joined by "; ".
fn each(rows: &[&T3], line: impl Fn(&T3) -> String) -> String {
    rows.iter().map(|r| line(r)).collect::<Vec<_>>().join("; ")
}

/// A column of Table III's rows: its label in the evidence and its value.
type Column = (&'static str, fn(&T3) -> f64);

/// The `columns` (label, value) of each row of `rows` as evidence from Table III, named
/// `scaption <kg> kg <metric> <label>`.
fn t3_evidence(rows: &[&T3], metric: &str, columns: &[Column]) -> Vec<Evidence> {
    rows.iter()
        .flat_map(|r| {
            columns.iter().map(move |(label, value)| {
                ev(T3_FILE, format!("scaption {} kg {metric} {label}", r.payload_kg), value(r))
            })
        })
        .collect()
}

/// Within +10% of the DMP's error: the 95% interval's upper end at most +10% at every payload.
fn as_accurate(rows: &[&T3]) -> bool {
    !rows.is_empty() && rows.iter().all(|r| r.ci_high <= 0.1)
}

/// Claim 1: Imitation accuracy, over the demonstration's window for both controllers, time-free
/// and by time (the window the same for both, so the DMP's settling after it is not counted).
pub(super) fn imitation_accuracy(i: &Inputs) -> Claim {
    let (free, by_time) = (scaption_rows(i, "window_path_error"), scaption_rows(i, "tracking_by_time"));
    let verdict = match (free.is_empty() || by_time.is_empty(), as_accurate(&free), as_accurate(&by_time)) {
        (true, _, _) => Verdict::NotTested,
        (false, true, true) => Verdict::Reproduced,
        (false, false, false) => Verdict::Refuted,
        _ => Verdict::Partly,
    };
    let line = |what: &'static str| {
        move |r: &T3| {
            format!(
                "{} kg {what}: PSM {:.4} rad vs DMP {:.4} rad over {} scaption recordings, {}",
                r.payload_kg,
                r.psm_mean,
                r.dmp_mean,
                r.n,
                rel(r)
            )
        }
    };
    let own = scaption_rows(i, "path_error");
    let finding = format!(
        "over the demonstration's window, {}; {}. Over each controller's own time to goal instead (the DMP's settling counted): {}",
        each(&free, line("time-free")),
        each(&by_time, line("by time")),
        each(&own, |r| format!("{} kg {}", r.payload_kg, rel(r)))
    );
    let columns: &[Column] =
        &[("psm_mean [rad]", |r| r.psm_mean), ("dmp_mean [rad]", |r| r.dmp_mean), ("ci_high", |r| r.ci_high)];
    let mut evidence = t3_evidence(&free, "window_path_error", columns);
    evidence.extend(t3_evidence(&by_time, "tracking_by_time", columns));
    Claim { id: "imitation-accuracy", claim: "The PSM imitates the demonstration as accurately as the DMP", paper: "section IV-A, Fig. 4: similar accuracy to the DMP", verdict, rule: "over the demonstration's window for both controllers: reproduced when the 95% interval of the PSM's mean error relative to the DMP's is below +10% at 0 and 1 kg both time-free (distance to the demonstrated path) and by time (joint RMS against the demonstration at its own times); partly when only one of the two holds; refuted when neither does", finding, evidence, as_printed: None, on_evaluation: None, on_derived: None, on_plant: None }
}

/// Claim 2: Torque equal when imitating.
pub(super) fn torque_equal_imitating(i: &Inputs) -> Claim {
    let rows = scaption_rows(i, "mean_sq_torque");
    let verdict = if rows.is_empty() {
        Verdict::NotTested
    } else if rows.iter().all(|r| r.ci_low >= -0.1 && r.ci_high <= 0.1) {
        Verdict::Reproduced
    } else if rows.iter().all(|r| r.rel_diff.abs() <= 0.1) {
        Verdict::Partly
    } else {
        Verdict::Refuted
    };
    let finding = each(&rows, |r| {
        format!(
            "{} kg: PSM {:.1} vs DMP {:.1} N^2 m^2 over {} recordings, {}",
            r.payload_kg,
            r.psm_mean,
            r.dmp_mean,
            r.n,
            rel(r)
        )
    });
    let evidence = t3_evidence(
        &rows,
        "mean_sq_torque",
        &[("rel_diff", |r| r.rel_diff), ("ci_low", |r| r.ci_low), ("ci_high", |r| r.ci_high)],
    );
    Claim { id: "torque-equal-imitating", claim: "Imitating, the PSM needs the same torque as the DMP", paper: "Table III, scaption: 107.9 vs 109.9 (0 kg), 188.9 vs 190.6 (1 kg): -1.8%, -0.9%", verdict, rule: "reproduced when the 95% interval of mean(PSM) / mean(DMP) - 1 of the mean squared torque lies within +-10% at 0 and 1 kg; partly when only the estimate does", finding, evidence, as_printed: None, on_evaluation: None, on_derived: None, on_plant: None }
}

/// Claim 3: Less torque when optimising; its control, the weight-0 PSM judged by the same rule.
pub(super) fn less_torque_optimising(i: &Inputs) -> Claim {
    let mut evidence = Vec::new();
    let mut figs = Vec::new();
    let mut deviation = Vec::new();
    let paper_pour: Vec<f64> = PAPER_TABLE_III.iter().filter(|p| p.0 == "pour").map(|p| p.2 / p.3 - 1.0).collect();
    for kg in [0.0, 1.0] {
        let (p, d) = (plain(i.summary, "pour", kg, Controller::Psm), plain(i.summary, "pour", kg, Controller::Dmp));
        let (pm, dm) = (p.and_then(|r| r.metrics.as_ref()), d.and_then(|r| r.metrics.as_ref()));
        let case = p.or(d).map_or(String::new(), |r| r.key().stem());
        let (Some(pm), Some(dm)) = (pm, dm) else { continue };
        let time = pm.time_to_goal_s.zip(dm.time_to_goal_s).map(|(p, d)| p / d);
        if let Some(t) = time {
            evidence.push(ev("summary.json", format!("{case} time_to_goal_s PSM / DMP"), t));
        }
        let (p_msq, d_msq) = (pm.mean_sq_torque_norm, dm.mean_sq_torque_norm);
        evidence.push(ev("summary.json", format!("{case}-psm mean_sq_torque_norm [N^2 m^2]"), p_msq));
        evidence.push(ev("summary.json", format!("{case}-dmp mean_sq_torque_norm [N^2 m^2]"), d_msq));
        let control = i.imitation_pour.iter().find(|c| c.payload_kg == kg);
        if let Some(c) = control {
            let file = if kg == 0.0 { "tradeoff/pour.csv" } else { "tradeoff/pour-1kg.csv" };
            evidence.push(ev(file, format!("{case} weight-0 PSM mean ||tau||^2 [N^2 m^2]"), c.psm_msq));
        }
        deviation.push(pm.ee_path_error_mean_m);
        evidence.push(ev("summary.json", format!("{case}-psm ee_path_error_mean_m"), pm.ee_path_error_mean_m));
        figs.push(Optimised {
            less: p_msq / d_msq - 1.0,
            bought: control.map(|c| p_msq / c.psm_msq - 1.0),
            own: control.map(|c| c.psm_msq / c.dmp_msq - 1.0),
            time,
            task: p.and_then(|r| r.task_success) == Some(true),
        });
    }
    let verdict = optimising_verdict(&figs);
    // The control: the weight-0 PSM in the optimised PSM's place (it buys nothing over itself).
    let control = control(&figs);
    let list = |v: Vec<String>| v.join(", ");
    let finding = format!(
        "PSM vs DMP mean squared torque on the synthetic pour: {} (the paper's {}); of which the optimisation buys {} against the weight-0 PSM, which alone saves {}; time to goal PSM / DMP {} (allowed {}-{}); the PSM's end-effector path error {} m, the pour {}: the demonstrated motion within 3 cm, where the paper's path differed significantly. Control, the weight-0 PSM judged by the same rule: {}",
        list(figs.iter().map(|f| pct(f.less)).collect()),
        list(paper_pour.iter().map(|&x| pct(x)).collect()),
        list(figs.iter().map(|f| f.bought.map_or("-".into(), pct)).collect()),
        list(figs.iter().map(|f| f.own.map_or("-".into(), pct)).collect()),
        list(figs.iter().map(|f| f.time.map_or("-".into(), |t| format!("{t:.2}"))).collect()),
        SAME_TIME.0,
        SAME_TIME.1,
        list(deviation.iter().map(|e| format!("{e:.3}")).collect()),
        list(figs.iter().map(|f| if f.task { "done" } else { "failed" }.to_string()).collect()),
        if control.is_empty() { "not measured" } else { optimising_verdict(&control).word() }
    );
    Claim { id: "less-torque-optimising", claim: "Optimising torque and jerk, the PSM needs less torque than the DMP in the same time", paper: "section IV-B, Table III, pouring: 31.4 vs 38.2 (0 kg), 84.6 vs 110.6 (1 kg), on a path significantly different from the demonstration", verdict, rule: "refuted when the PSM needs as much torque as the DMP or more; reproduced when it needs less, the optimisation buys at least what imitation alone saves (its saving against the weight-0 PSM of the trade-off is at least the weight-0 PSM's own against the DMP), it does the pour (experiments::task) and its time to goal is 0.8-1.25 times the DMP's; partly otherwise. The control, the weight-0 PSM in its place, must not be reproduced (the pour is synthetic: no public recording; the preset is the trade-off's choice within 3 cm of the demonstrated path)", finding, evidence, as_printed: None, on_evaluation: None, on_derived: None, on_plant: None }
}

/// Claim 4: Limits respected.
pub(super) fn limits_respected(i: &Inputs) -> Claim {
    let c = i.calibrated;
    let limit = c.map(|c| c.limit_nm);
    let paper_held = c.map(|c| c.paper_ratio_held);
    let over = |ctl: Controller| {
        c.and_then(|c| run_of(&c.runs, ctl)).and_then(|r| r.metrics.as_ref()).map(|m| m.limit_violations as f64)
    };
    let (psm_over, dmp_over) = (over(Controller::Psm), over(Controller::Dmp));
    let ratios: Vec<f64> = i.lowest.iter().filter_map(|(_, l)| l.ratio).collect();
    let med = median(&ratios);
    let mut evidence = Vec::new();
    for (k, v) in [
        ("limit_nm", limit),
        ("dmp_peak_nm", c.map(|c| c.dmp_peak_nm)),
        ("PSM steps over", psm_over),
        ("DMP steps over", dmp_over),
    ] {
        if let Some(v) = v {
            evidence.push(ev("calibrated_limit.json", k, v));
        }
    }
    if let Some(m) = med {
        evidence.push(ev("limits/lowest_limits.csv", "median lowest feasible limit / DMP peak", m));
        evidence.push(ev("limits/lowest_limits.csv", "recordings with a feasible limit", ratios.len() as f64));
    }
    let held = psm_over == Some(0.0) && dmp_over.is_some_and(|d| d > 0.0);
    let verdict = match (held, paper_held) {
        (true, Some(true)) if med.is_none_or(|m| m <= PAPER_LIMIT_RATIO) => Verdict::Reproduced,
        (true, _) => Verdict::Partly,
        (false, _) if limit.is_none() => Verdict::NotTested,
        _ => Verdict::Refuted,
    };
    let finding = format!(
        "scaption 1 kg (m10 s01 e01) under {} N m ({}): PSM {} steps over, DMP {}; the lowest limit the PSM holds, as a fraction of the DMP's peak on the same file: median {} over {} of {} recordings (the paper's ratio {:.3})",
        limit.map_or("-".into(), |l| format!("{l:.2}")),
        if paper_held == Some(true) { "the paper's ratio of our DMP's peak" } else { "the lowest feasible limit: the paper's ratio is not" },
        psm_over.map_or("-".into(), |v| format!("{v}")),
        dmp_over.map_or("-".into(), |v| format!("{v}")),
        med.map_or("-".into(), |m| format!("{m:.3}")),
        ratios.len(),
        i.lowest.len(),
        PAPER_LIMIT_RATIO
    ) + &retimed_finding(i.retimed);
    for r in i.retimed.iter().filter(|r| r.controller == "toppra") {
        if let Some(s) = r.steps_over {
            evidence.push(ev(
                "limits/toppra.csv",
                format!("{} under {:.2} N m, TOPP-RA steps over", r.recording, r.limit_nm),
                s as f64,
            ));
        }
    }
    Claim { id: "limits-respected", claim: "The PSM respects a torque limit the DMP breaks", paper: "section IV-C: under a 16 N m limit the PSM peaks at 16 N m, the DMP at 19.5 N m (ratio 0.82), scaption 1 kg", verdict, rule: "reproduced when, at the paper's ratio of our DMP's peak, the PSM is 0 MuJoCo steps over and the DMP over, and the median lowest feasible ratio over the corpus is at most the paper's; partly when that holds only at a higher limit; the demonstrated path retimed by TOPP-RA under the same limits (`limits/toppra.csv`) is judged by the same 0-steps-over rule and reported beside it", finding, evidence, as_printed: None, on_evaluation: None, on_derived: None, on_plant: None }
}

/// What `limits/toppra.csv` says, as a clause of the limits finding: TOPP-RA's retiming judged by
/// the same rule (0 MuJoCo steps over), its time to goal against the PSM's under each limit.
fn retimed_finding(rows: &[RetimedRow]) -> String {
    let find = |r: &RetimedRow, ctl: &str| {
        rows.iter().find(|o| o.recording == r.recording && o.limit_nm == r.limit_nm && o.controller == ctl)
    };
    let toppra: Vec<&RetimedRow> = rows.iter().filter(|r| r.controller == "toppra").collect();
    if toppra.is_empty() {
        return "; TOPP-RA under the same limit not measured (`scripts/compare-toppra.sh`)".into();
    }
    let each = toppra
        .iter()
        .map(|r| {
            let psm = find(r, "psm");
            format!(
                "{} under {:.2} N m: TOPP-RA {} steps over (peak {}), time to goal {} s against the PSM's {} ({} steps over)",
                r.recording.replace('_', " "),
                r.limit_nm,
                r.steps_over.map_or("-".into(), |v| v.to_string()),
                r.peak_nm.map_or("-".into(), |v| format!("{v:.2} N m")),
                r.time_to_goal_s.map_or("-".into(), |v| format!("{v:.2}")),
                psm.and_then(|p| p.time_to_goal_s).map_or("-".into(), |v| format!("{v:.2}")),
                psm.and_then(|p| p.steps_over).map_or("-".into(), |v| v.to_string())
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let held = toppra.iter().filter(|r| r.steps_over == Some(0)).count();
    format!(
        "; the demonstrated path retimed by TOPP-RA, judged by the same rule, holds {held} of {} limits: {each}",
        toppra.len()
    )
}

/// The Coriolis rule on one study's rows: the verdict and the figures.
fn coriolis_rule(rows: &[SpeedRow]) -> (Verdict, String) {
    let margin = crate::phase_space::config::Constraints::default().torque_margin;
    let (strict, beyond, full) =
        (eq11_breaks_beyond_full(rows, 0.0), eq11_breaks_beyond_full(rows, margin), breaks_at(rows, "full", 0.0));
    let at1 = |model: &str| rows.iter().find(|r| r.model == model && r.speed == 1.0);
    let verdict = match (rows.is_empty(), strict, beyond) {
        (true, _, _) => Verdict::NotTested,
        (false, None, _) => Verdict::Reproduced,
        (false, Some(_), b) if b.is_none_or(|b| b > 1.0) => Verdict::Partly,
        _ => Verdict::Refuted,
    };
    let speed = |s: Option<f64>| s.map_or("at no speed tried".to_string(), |s| format!("from {s}x"));
    let finding = format!(
        "under a binding limit in MuJoCo, the PSM fitted with eq. 11 goes over it further than the full model's fit at the same speed and limit {} (at 1x: {} steps, worst {} N m over {} N m; Coriolis share of the torque, a ratio of integrals, {}), further by more than the fit's {:.0}% margin {}; fitted with the full model it goes over {}",
        speed(strict),
        at1("eq11").and_then(|r| r.steps_over).map_or("-".into(), |v| v.to_string()),
        at1("eq11").and_then(|r| r.worst_excess_nm).map_or("-".into(), |v| format!("{v:.2}")),
        at1("eq11").map_or("-".into(), |r| format!("{:.2}", r.limit_nm)),
        at1("full").and_then(|r| r.coriolis_rms_share).map_or("-".into(), |c| format!("{:.1}%", 100.0 * c)),
        100.0 * margin,
        speed(beyond),
        speed(full)
    );
    (verdict, finding)
}

/// The Coriolis claim on another study's rows (`what` names them): the same rule; not tested
/// without rows.
pub(super) fn coriolis_again(what: &str, rows: &[SpeedRow]) -> Judgement {
    Judgement::on(what, coriolis_rule(rows))
}

/// The Coriolis claim under a plant the controller does not know (`what` names the runs): the rule
/// on each draw's rows (the same speeds, limits and fits, run on that draw); the verdict the worst
/// of the draws'.
pub(super) fn coriolis_under_plant(what: &str, draws: &[Vec<SpeedRow>]) -> Judgement {
    let severity = |v: Verdict| match v {
        Verdict::NotTested => 0,
        Verdict::Reproduced => 1,
        Verdict::Partly => 2,
        Verdict::Refuted => 3,
    };
    let margin = crate::phase_space::config::Constraints::default().torque_margin;
    let speed = |s: Option<f64>| s.map_or("never".to_string(), |s| format!("from {s}x"));
    let judged: Vec<(Verdict, String)> = draws
        .iter()
        .enumerate()
        .filter(|(_, rows)| !rows.is_empty())
        .map(|(k, rows)| {
            let verdict = coriolis_rule(rows).0;
            let figures = format!(
                "draw {k} {} (eq. 11 further over than the full fit {}, by more than the margin {}; the full fit over {})",
                verdict.word(),
                speed(eq11_breaks_beyond_full(rows, 0.0)),
                speed(eq11_breaks_beyond_full(rows, margin)),
                speed(breaks_at(rows, "full", 0.0))
            );
            (verdict, figures)
        })
        .collect();
    let verdict = judged.iter().map(|j| j.0).max_by_key(|&v| severity(v)).unwrap_or(Verdict::NotTested);
    let each = judged.into_iter().map(|j| j.1).collect::<Vec<_>>().join("; ");
    Judgement::on(
        what,
        (verdict, format!("the same speeds, limits and fits on each draw, the worst draw's verdict: {each}")),
    )
}

/// Claim 7: Coriolis small.
pub(super) fn coriolis_small(i: &Inputs) -> Claim {
    let (verdict, finding) = coriolis_rule(i.coriolis);
    let mut evidence: Vec<Evidence> = Vec::new();
    for r in i.coriolis {
        if let (Some(s), Some(e)) = (r.steps_over, r.worst_excess_nm) {
            evidence.push(ev(
                "coriolis_speed.csv",
                format!("{}x speed, {} fit under {:.2} N m: steps over", r.speed, r.model, r.limit_nm),
                s as f64,
            ));
            evidence.push(ev(
                "coriolis_speed.csv",
                format!("{}x speed, {} fit: worst excess [N m]", r.speed, r.model),
                e,
            ));
        }
    }
    evidence.extend(i.coriolis.iter().filter(|r| r.model == "full").filter_map(|r| {
        r.coriolis_rms_share
            .map(|c| ev("coriolis_speed.csv", format!("{}x speed: Coriolis share (ratio of integrals)", r.speed), c))
    }));
    Claim { id: "coriolis-small", claim: "The Coriolis terms are small enough to leave out of the fit (eq. 11)", paper: "section III-C, eq. 11: Coriolis and centrifugal forces are relatively small compared to gravity and inertia", verdict, rule: "at each speed the eq. 11 fit and the full model's fit run under the same binding limit; what counts against eq. 11 is how much further over the limit it goes than the full fit (the part time-scaling causes both is not Coriolis): reproduced when it goes no further over at any speed tried; partly when it does, but by no more than the fit's torque margin up to the demonstrated speed; refuted when by more at the demonstrated speed or slower", finding, evidence, as_printed: None, on_evaluation: None, on_derived: None, on_plant: None }
}
