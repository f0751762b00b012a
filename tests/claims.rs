//! The claims' machinery against closed forms and its own stated rules: the paired bootstrap of
//! Table III at scale (a constant PSM/DMP ratio has a zero-width interval at that ratio), the CSV
//! read back, and each verdict rule on figures just inside and just outside its threshold.
mod common;

use std::path::Path;

use psm::experiments::claims::{
    judge, judge_holds, judge_refit, read_table3, ImitationPour, Inputs, Recovery, Verdict, SKIP_MARGIN, T3,
};
use psm::experiments::coriolis_speed::SpeedRow;
use psm::experiments::studies::hold::{HoldController, HoldRow};
use psm::experiments::studies::limits::{read_calibrated, read_retimed, CalibratedRecord, RetimedRow};
use psm::experiments::studies::optimising::{Method, OptimisingController, OptimisingRow};
use psm::experiments::studies::payload_refit::{RefitController, RefitRow};
use psm::experiments::table3::{bootstrap_ci, table3_csv, Table3Row};
use psm::experiments::{read_summary, Controller};
use rand::SeedableRng;

#[test]
fn bootstrap_of_a_constant_ratio_is_that_ratio() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let dmp: Vec<f64> = (0..20).map(|i| 100.0 + 7.0 * i as f64).collect();
    let psm: Vec<f64> = dmp.iter().map(|d| 0.95 * d).collect();
    let (lo, hi) = bootstrap_ci(&psm, &dmp, &mut rng);
    assert!((lo + 0.05).abs() < 1e-12 && (hi + 0.05).abs() < 1e-12, "{lo} {hi}");
    // A varying ratio: the interval holds the estimate and has a width.
    let psm: Vec<f64> = dmp.iter().enumerate().map(|(i, d)| d * if i % 2 == 0 { 0.9 } else { 1.1 }).collect();
    let est = psm.iter().sum::<f64>() / dmp.iter().sum::<f64>() - 1.0;
    let (lo, hi) = bootstrap_ci(&psm, &dmp, &mut rng);
    assert!(lo < est && est < hi && hi - lo > 0.01 && hi - lo < 0.2, "{lo} {est} {hi}");
}

fn row(metric: &'static str, kg: f64, rel: f64, lo: f64, hi: f64) -> Table3Row {
    Table3Row {
        motion: "scaption".into(),
        payload_kg: kg,
        metric,
        subject: "all".into(),
        n: 38,
        psm_mean: 1.0 + rel,
        dmp_mean: 1.0,
        psm_median: 1.0,
        dmp_median: 1.0,
        rel_diff: rel,
        ci_low: lo,
        ci_high: hi,
    }
}

fn read(rows: &[Table3Row]) -> Vec<T3> {
    read_table3(&table3_csv(rows), Path::new("table3.csv")).unwrap()
}

fn verdict_of(table: &[T3], coriolis: &[SpeedRow], id: &str) -> Verdict {
    judge(&Inputs { table3: table, coriolis, ..Inputs::empty() }).into_iter().find(|c| c.id == id).unwrap().verdict
}

#[test]
fn table3_reads_back_and_its_rules_hold_at_their_thresholds() {
    let accuracy = |metric: &'static str, hi: f64| [0.0, 1.0].map(|kg| row(metric, kg, hi - 0.1, hi - 0.2, hi));
    let mut rows: Vec<Table3Row> = accuracy("window_path_error", 0.09).to_vec();
    rows.extend(accuracy("tracking_by_time", 0.1));
    rows.extend([row("mean_sq_torque", 0.0, -0.05, -0.09, 0.02), row("mean_sq_torque", 1.0, -0.05, -0.09, 0.02)]);
    let t = read(&rows);
    assert_eq!(t.len(), 6);
    assert!((t[4].ci_low + 0.09).abs() < 1e-15 && t[4].metric == "mean_sq_torque" && t[4].n == 38);
    assert_eq!(verdict_of(&t, &[], "imitation-accuracy"), Verdict::Reproduced, "at +10% by time");
    assert_eq!(verdict_of(&t, &[], "torque-equal-imitating"), Verdict::Reproduced);
    // Accuracy needs the matched window both time-free and by time.
    let both = |free: f64, by_time: f64| {
        let mut r: Vec<Table3Row> = accuracy("window_path_error", free).to_vec();
        r.extend(accuracy("tracking_by_time", by_time));
        verdict_of(&read(&r), &[], "imitation-accuracy")
    };
    assert_eq!(both(0.09, 0.1001), Verdict::Partly, "time-free only: the path, re-timed");
    assert_eq!(both(0.1001, 0.09), Verdict::Partly);
    assert_eq!(both(0.3, 0.3), Verdict::Refuted);
    // The path error over each controller's own time to goal is not the matched window.
    let own = read(&accuracy("path_error", 0.0));
    assert_eq!(verdict_of(&own, &[], "imitation-accuracy"), Verdict::NotTested);
    let wide = read(&[row("mean_sq_torque", 0.0, -0.08, -0.12, -0.03)]);
    assert_eq!(verdict_of(&wide, &[], "torque-equal-imitating"), Verdict::Partly);
    assert_eq!(verdict_of(&[], &[], "torque-equal-imitating"), Verdict::NotTested);
}

fn speed(speed: f64, model: &'static str, steps: usize, excess: f64) -> SpeedRow {
    SpeedRow {
        speed,
        model,
        limit_nm: 20.0,
        fit: "Solved".into(),
        steps_over: Some(steps),
        worst_excess_nm: Some(excess),
        coriolis_share: Some(0.1),
        coriolis_rms_share: Some(0.1),
        tracking_rms_rad: Some(0.01),
        path_error_rad: Some(0.001),
    }
}

/// The Coriolis share as a ratio of integrals against its closed form on a hand-made record: a
/// step of 10 N m with 1% Coriolis and one of 0.01 N m that is all Coriolis give
/// sqrt((0.1^2 + 0.01^2) / (10^2 + 0.01^2)), about 1%, where the mean of the per-step ratios says
/// 50.5% (the control: the second step dominates it by its count, not its torque). Only the steps
/// of the window count.
#[test]
fn coriolis_share_is_a_ratio_of_integrals() {
    let mut rec = psm::closed_loop::Record::default();
    for (share, norm) in [(0.01, 10.0), (1.0, 0.01), (1.0, 100.0)] {
        rec.coriolis_share.push(share);
        rec.full_torque_norm.push(norm);
    }
    let expected = ((0.1f64.powi(2) + 0.01f64.powi(2)) / (100.0 + 1e-4)).sqrt();
    let got = psm::closed_loop::metrics::coriolis_rms_share(&rec, 2);
    assert!((got - expected).abs() < 1e-15, "{got} vs {expected}");
    let mean_of_ratios = rec.coriolis_share[..2].iter().sum::<f64>() / 2.0;
    assert!(mean_of_ratios > 50.0 * got, "{mean_of_ratios} vs {got}");
    assert!(psm::closed_loop::metrics::coriolis_rms_share(&rec, 3) > 0.9, "the third step is in a longer window");
}

#[test]
fn coriolis_rule_separates_small_and_large_excess() {
    // Never over: reproduced. Over by less than the fit's 1% margin at 1x, more at 3x: partly.
    // Over by more than the margin at 1x: refuted.
    let held = [speed(1.0, "eq11", 0, 0.0), speed(3.0, "eq11", 0, 0.0)];
    assert_eq!(verdict_of(&[], &held, "coriolis-small"), Verdict::Reproduced);
    let small = [speed(1.0, "eq11", 50, 0.19), speed(3.0, "eq11", 50, 3.0)];
    assert_eq!(verdict_of(&[], &small, "coriolis-small"), Verdict::Partly);
    let large = [speed(1.0, "eq11", 50, 0.21), speed(3.0, "eq11", 50, 3.0)];
    assert_eq!(verdict_of(&[], &large, "coriolis-small"), Verdict::Refuted);
    assert_eq!(verdict_of(&[], &[], "coriolis-small"), Verdict::NotTested);
    // The full model's fit over by as much at the same speed and limit: the excess is what
    // time-scaling does to both, not Coriolis; eq. 11 further over by more than the margin is.
    let both = [speed(0.5, "eq11", 900, 3.0), speed(0.5, "full", 700, 3.0), speed(1.0, "eq11", 0, 0.0)];
    assert_eq!(verdict_of(&[], &both, "coriolis-small"), Verdict::Reproduced);
    let further = [speed(0.5, "eq11", 900, 3.21), speed(0.5, "full", 700, 3.0)];
    assert_eq!(verdict_of(&[], &further, "coriolis-small"), Verdict::Refuted);
    let within = [speed(0.5, "eq11", 900, 3.19), speed(0.5, "full", 700, 3.0)];
    assert_eq!(verdict_of(&[], &within, "coriolis-small"), Verdict::Partly);
}

/// The Coriolis claim on an evaluation recording and for the method as printed is the same rule on
/// those studies' rows, at the same thresholds.
#[test]
fn coriolis_rule_on_the_evaluation_recording_and_the_method_as_printed_is_the_same_rule() {
    let again = |rows: &[SpeedRow]| {
        let c = judge(&Inputs {
            coriolis_evaluation: ("m10_s05_e01_positions.txt.gz", rows),
            coriolis_printed: rows,
            ..Inputs::empty()
        })
        .into_iter()
        .find(|c| c.id == "coriolis-small")
        .unwrap();
        let (e, p) = (c.on_evaluation.unwrap(), c.as_printed.unwrap());
        assert_eq!(e.verdict, p.verdict, "{} / {}", e.finding, p.finding);
        assert!(e.finding.contains("m10_s05_e01"), "{}", e.finding);
        e.verdict
    };
    assert_eq!(again(&[speed(1.0, "eq11", 0, 0.0), speed(3.0, "eq11", 0, 0.0)]), Verdict::Reproduced);
    assert_eq!(again(&[speed(1.0, "eq11", 50, 0.19), speed(3.0, "eq11", 50, 3.0)]), Verdict::Partly);
    assert_eq!(again(&[speed(1.0, "eq11", 50, 0.21), speed(3.0, "eq11", 50, 3.0)]), Verdict::Refuted);
    assert_eq!(again(&[]), Verdict::NotTested);
}

/// The optimising claim at its thresholds: less torque than the DMP, at least as much of it bought
/// by the optimisation as imitation alone saves (against the weight-0 PSM), the pour done and the
/// time within 0.8-1.25x reproduce it; a failed pour, a time outside, or a saving that is mostly
/// imitation's make it partly; as much torque refutes it. The control: the weight-0 PSM in the
/// optimised PSM's place is not reproduced, and the finding says so.
#[test]
fn optimising_rule_needs_the_optimisation_the_pour_and_the_same_time() {
    // validate's committed runs, read back typed; the plain pour runs' figures set per case.
    let committed = read_summary(&Path::new(env!("CARGO_MANIFEST_DIR")).join("results/summary.json")).unwrap();
    let judge_with = |psm_msq: f64, task: bool, psm_time: f64, imitation: Option<f64>| {
        let mut summary = committed.clone();
        let plain_pours = summary.iter_mut().filter(|r| r.motion == "pour" && r.torque_limit_nm.is_none());
        for r in plain_pours {
            let psm = r.controller == Controller::Psm;
            let m = r.metrics.as_mut().expect("the committed pour runs ran");
            m.mean_sq_torque_norm = if psm { psm_msq } else { 100.0 };
            m.time_to_goal_s = Some(if psm { psm_time } else { 4.0 });
            m.ee_path_error_mean_m = 0.01;
            r.task_success = Some(!psm || r.payload_kg != 0.0 || task);
        }
        let control: Vec<ImitationPour> = imitation
            .map(|msq| [0.0, 1.0].map(|kg| ImitationPour { payload_kg: kg, psm_msq: msq, dmp_msq: 100.0 }).to_vec())
            .unwrap_or_default();
        let inputs = Inputs { summary: &summary, imitation_pour: &control, ..Inputs::empty() };
        let claim = judge(&inputs).into_iter().find(|c| c.id == "less-torque-optimising").unwrap();
        (claim.verdict, claim.finding)
    };
    let verdict = |psm: f64, task: bool, time: f64, imitation: Option<f64>| judge_with(psm, task, time, imitation).0;
    assert_eq!(verdict(80.0, true, 4.0, Some(95.0)), Verdict::Reproduced);
    assert_eq!(verdict(80.0, true, 3.2, Some(95.0)), Verdict::Reproduced, "0.8x the DMP's time");
    assert_eq!(verdict(80.0, true, 5.0, Some(95.0)), Verdict::Reproduced, "1.25x");
    assert_eq!(verdict(80.0, true, 5.01, Some(95.0)), Verdict::Partly);
    assert_eq!(verdict(80.0, true, 3.19, Some(95.0)), Verdict::Partly, "faster than 0.8x is not the same time");
    assert_eq!(verdict(80.0, false, 4.0, Some(95.0)), Verdict::Partly);
    assert_eq!(verdict(90.0, true, 4.0, Some(93.0)), Verdict::Partly, "imitation saves 7%, the optimisation 3%");
    assert_eq!(verdict(80.0, true, 4.0, None), Verdict::Partly, "no control measured");
    assert_eq!(verdict(100.0, true, 4.0, Some(95.0)), Verdict::Refuted);
    // The control: the weight-0 PSM as the optimised one buys nothing over itself.
    assert_eq!(verdict(95.0, true, 4.0, Some(95.0)), Verdict::Partly);
    let (_, finding) = judge_with(80.0, true, 4.0, Some(95.0));
    assert!(finding.ends_with("judged by the same rule: partly"), "{finding}");
}

/// Without the pour runs the optimising claim is not tested; a summary of another format is an
/// error naming the file and the command that writes it.
#[test]
fn the_summary_is_read_typed_or_refused() {
    let verdict = judge(&Inputs::empty()).into_iter().find(|c| c.id == "less-torque-optimising").unwrap().verdict;
    assert_eq!(verdict, Verdict::NotTested);
    let dir = std::env::temp_dir().join(format!("psm-summary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let old = dir.join("summary.json");
    std::fs::write(&old, r#"{"format": "psm-validate-summary", "version": 1, "runs": []}"#).unwrap();
    let e = read_summary(&old).unwrap_err().to_string();
    assert!(e.contains(&old.display().to_string()) && e.contains("version 1") && e.contains("--bin validate"), "{e}");
    let e = read_summary(&dir.join("missing.json")).unwrap_err().to_string();
    assert!(e.contains("missing.json") && e.contains("--bin validate"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The optimising claim's control comes from the trade-off's weight-0 row; a table without one
/// is an error naming the file and the command that writes it.
#[test]
fn the_weight_zero_control_is_read_or_refused() {
    use psm::experiments::tradeoff::weight_zero;
    let path = Path::new("tradeoff/pour.csv");
    let text = "weight,psm_msq,dmp_msq,ee_path_error_mean_m,jerk_rms,task_success\n0.0001,80.0,86.0,0.003,99.0,1.0\n0.0,82.5,86.0,0.0001,105.0,1.0\n";
    assert_eq!(weight_zero(text, path).unwrap(), (82.5, 86.0));
    let e = weight_zero("weight,psm_msq,dmp_msq\n0.5,1,2\n", path).unwrap_err().to_string();
    assert!(e.contains("tradeoff/pour.csv") && e.contains("no weight-0 row") && e.contains("--bin tradeoff"), "{e}");
}

fn hold_row(ctl: HoldController, hold_s: f64, skipped: f64, reached: bool) -> HoldRow {
    HoldRow {
        hold_s,
        at_fraction: if hold_s > 0.0 { 0.5 } else { 0.0 },
        controller: ctl,
        skipped_share: skipped,
        skipped_own_share: if hold_s > 0.0 { skipped } else { 0.0 },
        held_drift_rad: 0.01,
        lead_at_release_rad: 0.0,
        torque_jump_nm: 1.0,
        peak_torque_nm: 20.0,
        saturations: 0,
        time_to_goal_s: reached.then_some(3.0),
        final_error_rad: if reached { 0.0 } else { 0.5 },
        trial: 0,
    }
}

/// The time-invariance claim's verdict on `holds` alone.
fn recovery_verdict(holds: &[HoldRow]) -> Verdict {
    judge(&Inputs { holds, ..Inputs::empty() }).into_iter().find(|c| c.id == "perturbation-recovery").unwrap().verdict
}

#[test]
fn time_invariance_rule_needs_every_goal_and_the_path_taken_up_where_held() {
    let verdict = recovery_verdict;
    let psm = |skipped: f64, reached: bool| {
        vec![hold_row(HoldController::Psm, 0.0, 0.002, true), hold_row(HoldController::Psm, 1.0, skipped, reached)]
    };
    assert_eq!(verdict(&[]), Verdict::NotTested);
    assert_eq!(verdict(&psm(0.0, true)), Verdict::Reproduced);
    assert_eq!(verdict(&psm(SKIP_MARGIN, true)), Verdict::Reproduced, "at the margin of its unheld path");
    assert_eq!(verdict(&psm(SKIP_MARGIN + 1e-6, true)), Verdict::Partly);
    assert_eq!(verdict(&psm(0.0, false)), Verdict::Refuted, "a held run that never reaches its goal");
    // The control: the time-indexed DMP's rows (it cuts the corner to its clock) as the PSM's.
    let dmp = [hold_row(HoldController::Dmp, 0.0, 0.0, true), hold_row(HoldController::Dmp, 1.0, 0.14, true)];
    let as_psm: Vec<HoldRow> = dmp.iter().map(|r| HoldRow { controller: HoldController::Psm, ..r.clone() }).collect();
    assert_eq!(verdict(&as_psm), Verdict::Partly);
    assert!(!judge_holds(&dmp, HoldController::Dmp).unwrap().time_invariant());
}

#[test]
fn toppra_rows_are_read_and_judged_by_the_limit_rule() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/limits/toppra.csv");
    let committed = read_retimed(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
    assert!(committed.iter().any(|r| r.controller == "toppra" && r.steps_over.is_some()));
    let finding = |rows: &[RetimedRow]| {
        judge(&Inputs { retimed: rows, ..Inputs::empty() })
            .into_iter()
            .find(|c| c.id == "limits-respected")
            .unwrap()
            .finding
    };
    let toppra = |over: usize| RetimedRow {
        recording: "m10_s01_e01".into(),
        limit_nm: 23.5,
        controller: "toppra".into(),
        steps_over: Some(over),
        peak_nm: Some(23.6),
        time_to_goal_s: Some(1.76),
    };
    assert!(finding(&[toppra(0)]).contains("holds 1 of 1 limits"), "{}", finding(&[toppra(0)]));
    assert!(finding(&[toppra(1)]).contains("holds 0 of 1 limits"));
    assert!(finding(&[]).contains("not measured"));
    let err = read_retimed("recording,limit_nm,controller\nm10,23.5,toppra\n", Path::new("toppra.csv")).unwrap_err();
    assert!(err.to_string().contains("limit_violations") && err.to_string().contains("toppra.csv"), "{err}");
}

fn refit_row(payload_kg: f64, controller: RefitController, steps_over: usize, reached: bool) -> RefitRow {
    RefitRow {
        payload_kg,
        limit_nm: 23.5,
        controller,
        steps_over: Some(steps_over),
        peak_nm: Some(23.0),
        time_to_goal_s: reached.then_some(2.0),
        mean_sq_torque: Some(300.0),
        fit: "solved".into(),
        final_error_rad: Some(if reached { 0.001 } else { 0.2 }),
        trial: 0,
    }
}

#[test]
fn payload_rule_needs_the_refit_to_hold_where_the_unrefitted_psm_does_not() {
    let verdict = |refit: &[RefitRow]| {
        judge(&Inputs { refit, ..Inputs::empty() }).into_iter().find(|c| c.id == "payload-adaptation").unwrap().verdict
    };
    let rows = |refitted_over: usize, refitted_reached: bool, control_over: usize| {
        vec![
            refit_row(0.0, RefitController::Refitted, 0, true),
            refit_row(1.0, RefitController::Refitted, refitted_over, refitted_reached),
            refit_row(0.0, RefitController::NotRefitted, 0, true),
            refit_row(1.0, RefitController::NotRefitted, control_over, true),
        ]
    };
    assert_eq!(verdict(&[]), Verdict::NotTested);
    assert_eq!(verdict(&rows(0, true, 12)), Verdict::Reproduced);
    assert_eq!(verdict(&rows(0, true, 0)), Verdict::Partly, "the limit needed no adaptation");
    assert_eq!(verdict(&rows(1, true, 12)), Verdict::Refuted, "the refit breaks the limit by one step");
    assert_eq!(verdict(&rows(0, false, 12)), Verdict::Refuted, "the refit misses its goal");
    // The control: the PSM not refitted, judged as the refitted one, fails.
    assert!(!judge_refit(&rows(0, true, 12), RefitController::NotRefitted).unwrap().adapts());
}

#[test]
fn the_method_as_printed_is_judged_by_each_claims_own_rule() {
    use psm::closed_loop::RunOptions;
    use psm::experiments::studies::ablation::AblationRun;
    use psm::experiments::{run_case, run_of, Case};
    let real = run_case(&Case::new("scaption", common::scaption(), 1.0, None).unwrap(), &RunOptions::default());
    let (psm, dmp) = (run_of(&real, Controller::Psm).unwrap().clone(), run_of(&real, Controller::Dmp).unwrap().clone());
    // Five recordings: the variant's PSM needs `ratio` times the DMP's mean squared torque.
    let runs_of = |variant: &'static str, ratio: f64| {
        (0..5)
            .map(|k| {
                let (mut p, mut d) = (psm.clone(), dmp.clone());
                d.metrics.as_mut().unwrap().mean_sq_torque_norm = 100.0 + 10.0 * k as f64;
                p.metrics.as_mut().unwrap().mean_sq_torque_norm = ratio * (100.0 + 10.0 * k as f64);
                AblationRun { variant: variant.to_string(), recording: format!("r{k}"), psm: p, dmp: d }
            })
            .collect::<Vec<_>>()
    };
    let ablation: Vec<AblationRun> =
        [runs_of("as printed", 1.3), runs_of("+ robustness rows", 1.0), runs_of("ours (all)", 1.0)].concat();
    let judged = |ablation: &[AblationRun]| judge(&Inputs { ablation, ..Inputs::empty() });
    let claims = judged(&ablation);
    let printed = |id: &str| claims.iter().find(|c| c.id == id).unwrap().as_printed.clone().unwrap();
    let torque = printed("torque-equal-imitating");
    assert_eq!(torque.verdict, Verdict::Refuted, "{}", torque.finding);
    assert!(torque.finding.contains("+ robustness rows: reproduced"), "{}", torque.finding);
    assert_eq!(printed("coriolis-small").verdict, Verdict::NotTested);
    assert_eq!(judged(&[])[1].as_printed.clone().unwrap().verdict, Verdict::NotTested);
}

#[test]
fn every_claim_is_judged_again_on_the_evaluation_recordings() {
    let on = |subject: &str, rel: f64| {
        [0.0, 1.0]
            .map(|kg| Table3Row { subject: subject.into(), ..row("mean_sq_torque", kg, rel, rel - 0.02, rel + 0.02) })
    };
    let mut rows = on("all", -0.03).to_vec();
    rows.extend(on("evaluation", 0.3));
    let t = read(&rows);
    let claims = judge(&Inputs { table3: &t, ..Inputs::empty() });
    let torque = claims.iter().find(|c| c.id == "torque-equal-imitating").unwrap();
    assert_eq!(torque.verdict, Verdict::Reproduced, "over every recording");
    assert_eq!(torque.on_evaluation.as_ref().unwrap().verdict, Verdict::Refuted, "held out it needs 30% more");
    let coriolis = claims.iter().find(|c| c.id == "coriolis-small").unwrap();
    assert_eq!(coriolis.on_evaluation.as_ref().unwrap().verdict, Verdict::NotTested);
    // The table shows it in its own column, before the method as printed.
    let table = psm::experiments::claims::claims_table(&claims);
    assert!(table.starts_with(
        "| claim | paper | verdict | what we measured | on the evaluation recordings | under a plant the controller does not know | the method as printed |"
    ));
    assert!(
        table.lines().nth(3).unwrap().contains("| **reproduced** | 0 kg: PSM")
            && table.lines().nth(3).unwrap().contains("| **refuted**: 0 kg"),
        "{table}"
    );
    // Without evaluation rows nothing is judged held out.
    let only_all = read(&on("all", -0.03));
    let claims = judge(&Inputs { table3: &only_all, ..Inputs::empty() });
    assert_eq!(claims[1].on_evaluation.as_ref().unwrap().verdict, Verdict::NotTested);
    assert_eq!(claims[1].on_derived.as_ref().unwrap().verdict, Verdict::NotTested, "no derived rows");
    // The derived recordings of the evaluation part: their own rows, their own verdict.
    let mut derived = on("evaluation-derived", 0.3).to_vec();
    derived.extend(on("tuning-derived", -0.03));
    let derived = read(&derived);
    let claims = judge(&Inputs { table3: &only_all, table3_derived: &derived, ..Inputs::empty() });
    let torque = claims.iter().find(|c| c.id == "torque-equal-imitating").unwrap();
    assert_eq!(torque.verdict, Verdict::Reproduced);
    assert_eq!(torque.on_derived.as_ref().unwrap().verdict, Verdict::Refuted, "derived, it needs 30% more");
    let table = psm::experiments::claims::claims_table(&claims);
    assert!(table.contains("Their derived recordings: **refuted**"), "{table}");
}

/// The corpus claims under a plant the controller does not know: each recording's mean over its
/// draws, then the claim's own rule. Six recordings, four draws each: a PSM whose torque equals
/// the DMP's on every draw is reproduced; the control, one that needs 30% more on every draw, is
/// refuted; claims whose studies run on the ideal plant only are not tested.
#[test]
fn the_corpus_claims_are_judged_again_under_a_plant_the_controller_does_not_know() {
    use psm::closed_loop::RunOptions;
    use psm::experiments::claims::{plant_rows, PlantRun};
    use psm::experiments::{run_case, run_of, Case};
    let real = run_case(&Case::new("scaption", common::scaption(), 0.0, None).unwrap(), &RunOptions::default());
    let (psm, dmp) = (run_of(&real, Controller::Psm).unwrap(), run_of(&real, Controller::Dmp).unwrap());
    let runs = |ratio: f64| {
        let mut out = Vec::new();
        for (rec, kg, trial) in
            (0..6).flat_map(|r| [0.0, 1.0].into_iter().flat_map(move |kg| (0..4).map(move |t| (r, kg, t))))
        {
            let (mut p, mut d) = (psm.metrics.clone().unwrap(), dmp.metrics.clone().unwrap());
            d.mean_sq_torque_norm = 100.0 + 10.0 * rec as f64 + trial as f64;
            p.mean_sq_torque_norm = ratio * d.mean_sq_torque_norm;
            out.push(PlantRun { recording: format!("r{rec}"), payload_kg: kg, trial, psm: Some(p), dmp: Some(d) });
        }
        out
    };
    // The rows are each recording's mean over its draws: 6 recordings, the ratio exactly.
    let rows = plant_rows(&runs(1.3));
    let msq = rows.iter().find(|r| r.metric == "mean_sq_torque" && r.payload_kg == 1.0).unwrap();
    assert_eq!(msq.n, 6);
    assert!((msq.rel_diff - 0.3).abs() < 1e-12 && (msq.ci_low - 0.3).abs() < 1e-12, "{msq:?}");
    assert!((msq.dmp_mean - (125.0 + 1.5)).abs() < 1e-12, "{msq:?}");
    let under = |runs: &[PlantRun], id: &str| {
        let claims = judge(&Inputs { plant: ("yumi", runs), ..Inputs::empty() });
        claims.into_iter().find(|c| c.id == id).unwrap().on_plant.unwrap()
    };
    let same = under(&runs(1.0), "torque-equal-imitating");
    assert_eq!(same.verdict, Verdict::Reproduced, "{}", same.finding);
    assert!(same.finding.contains("`yumi` plant, 4 draws"), "{}", same.finding);
    assert_eq!(under(&runs(1.3), "torque-equal-imitating").verdict, Verdict::Refuted);
    assert_eq!(under(&runs(1.0), "coriolis-small").verdict, Verdict::NotTested);
    assert_eq!(under(&[], "torque-equal-imitating").verdict, Verdict::NotTested);
    // The verdict is the evaluation recordings': tuning recordings (m10, subjects s01-s04) that
    // need 30% more torque do not refute it, and the verdict over every recording is given beside.
    let mut mixed = runs(1.0);
    mixed.extend(
        runs(1.3)
            .into_iter()
            .map(|r| PlantRun { recording: format!("m10_s01_e0{}_positions.txt.gz", &r.recording[1..]), ..r }),
    );
    let j = under(&mixed, "torque-equal-imitating");
    assert_eq!(j.verdict, Verdict::Reproduced, "{}", j.finding);
    assert!(
        j.finding.starts_with("the 6 evaluation recordings: ") && j.finding.contains("over all 12 recordings: refuted"),
        "{}",
        j.finding
    );
}

/// The limits claim on the evaluation recordings, at its threshold: the median lowest held limit
/// / the DMP's peak over the held-out recordings against the paper's ratio; tuning recordings do
/// not count. The control: the same ratios on tuning recordings only leave it not tested.
#[test]
fn the_limits_rule_on_the_evaluation_recordings_at_its_threshold() {
    use psm::experiments::studies::limits::{LowestLimit, PAPER_LIMIT_RATIO};
    let lowest = |name: &str, ratio: Option<f64>| {
        let l = LowestLimit {
            dmp_peak_nm: 20.0,
            lowest_nm: ratio.map(|r| 20.0 * r),
            ratio,
            at_bracket_low: false,
            runs: vec![],
            probes: vec![],
        };
        (name.to_string(), l)
    };
    let on = |rows: &[(String, LowestLimit)]| {
        judge(&Inputs { lowest: rows, ..Inputs::empty() })
            .into_iter()
            .find(|c| c.id == "limits-respected")
            .unwrap()
            .on_evaluation
            .unwrap()
            .verdict
    };
    let eval = |r: f64| {
        vec![
            lowest("m10_s05_e01_positions.txt.gz", Some(r)),
            lowest("m09_s01_e01_positions.txt.gz", Some(r)),
            lowest("m10_s01_e01_positions.txt.gz", Some(0.1)),
        ]
    };
    assert_eq!(on(&eval(PAPER_LIMIT_RATIO)), Verdict::Reproduced);
    assert_eq!(on(&eval(PAPER_LIMIT_RATIO + 1e-6)), Verdict::Partly, "the tuning recording's 0.1 does not count");
    let none = vec![lowest("m10_s05_e01_positions.txt.gz", None)];
    assert_eq!(on(&none), Verdict::Refuted, "no limit below the DMP's peak held");
    assert_eq!(on(&[lowest("m10_s01_e01_positions.txt.gz", Some(0.1))]), Verdict::NotTested);
}

/// The limits claim under a plant the controller does not know, at its thresholds: the PSM 0
/// steps over on every draw and the DMP over on every draw; one draw over makes it partly, all
/// over refuted. The control: the DMP's rows as the PSM's (it has no limit) do not reproduce it.
#[test]
fn the_limits_rule_under_a_plant_at_its_thresholds() {
    let row = |controller: Controller, trial: usize, over: usize| psm::experiments::studies::plant_trials::TrialRow {
        recording: "m10_s01_e01_positions.txt.gz".into(),
        case: "scaption-1kg".into(),
        controller,
        plant: "yumi".into(),
        trial,
        payload_kg: 1.0,
        believed_kg: 1.0,
        limit_nm: Some(38.56),
        ran: true,
        goal_reached: true,
        steps_over_limit: over,
        clamps: 0,
        tracking_rms_rad: 0.0,
        path_error_mean_rad: 0.0,
        peak_nm: 0.0,
        mean_sq_torque: 0.0,
        time_to_goal_ratio: None,
        final_error_rad: 0.0,
        reference_rms_rad: 0.0,
        metrics: None,
    };
    let on = |rows: &[psm::experiments::studies::plant_trials::TrialRow]| {
        judge(&Inputs { limit_plant: rows, ..Inputs::empty() })
            .into_iter()
            .find(|c| c.id == "limits-respected")
            .unwrap()
            .on_plant
            .unwrap()
            .verdict
    };
    let runs = |psm: [usize; 2], dmp: [usize; 2]| {
        (0..2).flat_map(|t| [row(Controller::Psm, t, psm[t]), row(Controller::Dmp, t, dmp[t])]).collect::<Vec<_>>()
    };
    assert_eq!(on(&[]), Verdict::NotTested);
    assert_eq!(on(&runs([0, 0], [5, 9])), Verdict::Reproduced);
    assert_eq!(on(&runs([0, 1], [5, 9])), Verdict::Partly);
    assert_eq!(on(&runs([0, 0], [5, 0])), Verdict::Partly, "the DMP held it on one draw");
    assert_eq!(on(&runs([3, 1], [5, 9])), Verdict::Refuted);
    // The control: the DMP, which knows no limit, judged as the PSM.
    let dmp_as_psm: Vec<_> = runs([5, 9], [5, 9]);
    assert_eq!(on(&dmp_as_psm), Verdict::Refuted);
}

/// The payload claim on an evaluation recording is the same rule on that recording's rows: the
/// refit holding where its control, the PSM not refitted, does not; the control's rows as the
/// refit's do not reproduce it.
#[test]
fn payload_rule_on_the_evaluation_recording_is_the_same_rule() {
    let on = |rows: &[RefitRow]| {
        judge(&Inputs { refit_evaluation: ("m10_s05_e01_positions.txt.gz", rows), ..Inputs::empty() })
            .into_iter()
            .find(|c| c.id == "payload-adaptation")
            .unwrap()
            .on_evaluation
            .unwrap()
            .verdict
    };
    let rows = |refitted_over: usize, control_over: usize| {
        vec![
            refit_row(1.0, RefitController::Refitted, refitted_over, true),
            refit_row(1.0, RefitController::NotRefitted, control_over, true),
        ]
    };
    assert_eq!(on(&[]), Verdict::NotTested);
    assert_eq!(on(&rows(0, 40)), Verdict::Reproduced);
    assert_eq!(on(&rows(0, 0)), Verdict::Partly, "the control holds too");
    assert_eq!(on(&rows(3, 40)), Verdict::Refuted);
    let control_as_refit: Vec<RefitRow> =
        rows(0, 40).iter().map(|r| RefitRow { controller: RefitController::Refitted, ..r.clone() }).collect();
    assert_ne!(on(&control_as_refit), Verdict::Reproduced);
}

/// The time-invariance claim on an evaluation recording and for the method as printed is the same
/// rule on those runs' pushes and holds: reproduced when every hold is taken up where it was held,
/// partly when path is skipped, refuted on a missed goal; the time-indexed DMP's holds as the PSM's
/// (the control) do not reproduce it.
#[test]
fn time_invariance_rule_on_the_evaluation_recording_and_the_method_as_printed_is_the_same_rule() {
    let judged = |holds: &[HoldRow]| {
        let r = Recovery { pushes: &[], holds };
        let c = judge(&Inputs {
            recovery_evaluation: ("m10_s05_e01_positions.txt.gz", r),
            recovery_printed: r,
            ..Inputs::empty()
        })
        .into_iter()
        .find(|c| c.id == "perturbation-recovery")
        .unwrap();
        let (e, p) = (c.on_evaluation.unwrap(), c.as_printed.unwrap());
        assert!(e.finding.contains("m10_s05_e01"), "{}", e.finding);
        assert_eq!(e.verdict, p.verdict, "one rule: {} / {}", e.finding, p.finding);
        e.verdict
    };
    let psm = |skipped: f64, reached: bool| {
        vec![hold_row(HoldController::Psm, 0.0, 0.002, true), hold_row(HoldController::Psm, 1.0, skipped, reached)]
    };
    assert_eq!(judged(&[]), Verdict::NotTested);
    assert_eq!(judged(&psm(0.0, true)), Verdict::Reproduced);
    assert_eq!(judged(&psm(SKIP_MARGIN + 1e-6, true)), Verdict::Partly);
    assert_eq!(judged(&psm(0.0, false)), Verdict::Refuted);
    let dmp = [hold_row(HoldController::Dmp, 0.0, 0.0, true), hold_row(HoldController::Dmp, 1.0, 0.14, true)];
    let as_psm: Vec<HoldRow> = dmp.iter().map(|r| HoldRow { controller: HoldController::Psm, ..r.clone() }).collect();
    assert_ne!(judged(&as_psm), Verdict::Reproduced, "the time-indexed DMP's holds pass as the PSM's");
}

/// On a plant where friction stops every run short of its goal, a disturbed run ends at its goal
/// when it ends within the goal tolerance as close as the same controller undisturbed on the same
/// draw; a held run that ends further away misses it, and each held run is judged against the
/// unheld run of its own draw.
#[test]
fn where_no_run_reaches_the_goal_a_held_run_is_judged_against_its_unheld_run_on_the_same_draw() {
    let stopped = |hold_s: f64, final_error_rad: f64, trial: usize| HoldRow {
        final_error_rad,
        trial,
        ..hold_row(HoldController::Psm, hold_s, 0.0, false)
    };
    let verdict = recovery_verdict;
    let tol = psm::closed_loop::GOAL_TOL_RAD;
    assert_eq!(verdict(&[stopped(0.0, 0.16, 0), stopped(1.0, 0.16 + tol, 0)]), Verdict::Reproduced);
    assert_eq!(verdict(&[stopped(0.0, 0.16, 0), stopped(1.0, 0.16 + tol + 1e-6, 0)]), Verdict::Refuted);
    // Draw 1's unheld run ends further away; draw 0's held run is not judged against it.
    let two = [stopped(0.0, 0.10, 0), stopped(0.0, 0.30, 1), stopped(1.0, 0.25, 0), stopped(1.0, 0.25, 1)];
    assert_eq!(verdict(&two), Verdict::Refuted);
    assert!(
        psm::experiments::claims::recovered(false, 0.165, 0.16)
            && !psm::experiments::claims::recovered(false, 0.2, 0.16)
    );
}

/// The payload and limits claims for the method as printed are their own rules on its PSM's runs:
/// the payload rule on its refit rows (reproduced only where its control, not refitted, breaks the
/// limit), the limits rule on the calibrated case (0 steps over where our DMP goes over; refuted
/// with steps over or without a policy). The calibrated case's real runs stand in for the printed
/// PSM's.
#[test]
fn the_payload_and_limits_rules_judge_the_method_as_printed() {
    let printed =
        |inputs: &Inputs, id: &str| judge(inputs).into_iter().find(|c| c.id == id).unwrap().as_printed.unwrap().verdict;
    let rows = |refitted_over: usize, control_over: usize| {
        vec![
            refit_row(1.0, RefitController::Refitted, refitted_over, true),
            refit_row(1.0, RefitController::NotRefitted, control_over, true),
        ]
    };
    let payload = |r: &[RefitRow]| printed(&Inputs { refit_printed: r, ..Inputs::empty() }, "payload-adaptation");
    assert_eq!(payload(&[]), Verdict::NotTested);
    assert_eq!(payload(&rows(0, 40)), Verdict::Reproduced);
    assert_eq!(payload(&rows(0, 0)), Verdict::Partly);
    assert_eq!(payload(&rows(3, 40)), Verdict::Refuted);

    let calibrated =
        read_calibrated(&Path::new(env!("CARGO_MANIFEST_DIR")).join("results/calibrated_limit.json")).unwrap();
    let psm = calibrated.runs.iter().find(|r| r.controller == Controller::Psm).unwrap().clone();
    assert_eq!(psm.metrics.as_ref().unwrap().limit_violations, 0, "the calibrated PSM holds its limit");
    let limits = |run: Option<&psm::experiments::RunSummary>, cal: &CalibratedRecord| {
        printed(&Inputs { calibrated: Some(cal), limit_printed: run, ..Inputs::empty() }, "limits-respected")
    };
    assert_eq!(limits(None, &calibrated), Verdict::NotTested);
    assert_eq!(limits(Some(&psm), &calibrated), Verdict::Reproduced);
    let mut over = psm.clone();
    over.metrics.as_mut().unwrap().limit_violations = 1;
    assert_eq!(limits(Some(&over), &calibrated), Verdict::Refuted);
    let none = psm::experiments::RunSummary { metrics: None, ..psm.clone() };
    assert_eq!(limits(Some(&none), &calibrated), Verdict::Refuted, "no policy");
    // Our DMP within the limit too: the limit did not need holding.
    let mut held = calibrated.clone();
    for r in held.runs.iter_mut().filter(|r| r.controller == Controller::Dmp) {
        r.metrics.as_mut().unwrap().limit_violations = 0;
    }
    assert_eq!(limits(Some(&psm), &held), Verdict::Partly);
}

fn opt_row(controller: OptimisingController, method: Method, msq: f64, time_s: f64, path_m: f64) -> OptimisingRow {
    OptimisingRow {
        recording: "m10_s05_e01_positions.txt.gz".into(),
        method,
        controller,
        payload_kg: 0.0,
        trial: 0,
        mean_sq_torque: Some(msq),
        time_s: Some(time_s),
        reached: true,
        final_error_rad: Some(0.001),
        ee_path_error_mean_m: Some(path_m),
        saturations: Some(0),
        fit: "solved".into(),
    }
}

/// The optimising claim on recordings (`optimising.csv`) is the pour's rule: less torque than the
/// DMP, at least as much of it bought against the weight-0 PSM as imitation alone saves, the time
/// within 0.8-1.25x and the task (every optimised run at its goal, or as close as the DMP on
/// the same draw, its path within 3 cm). Its
/// control, the weight-0 PSM's rows in the optimised PSM's place, is not reproduced; a fit without
/// a policy fails the task; the method as printed is judged on its own rows.
#[test]
fn optimising_rule_on_recordings_fails_for_the_weight_zero_psm() {
    use OptimisingController::{Dmp, Imitation, Optimised};
    let judged = |rows: &[OptimisingRow]| {
        let inputs = Inputs { optimising_evaluation: ("on test rows", rows), ..Inputs::empty() };
        let claim = judge(&inputs).into_iter().find(|c| c.id == "less-torque-optimising").unwrap();
        let (e, p) = (claim.on_evaluation.unwrap(), claim.as_printed.unwrap());
        (e.verdict, p.verdict, e.finding)
    };
    let set = |opt: f64, time: f64, path: f64| {
        vec![
            opt_row(Optimised, Method::Ours, opt, time, path),
            opt_row(Imitation, Method::Ours, 95.0, 4.0, 0.01),
            opt_row(Dmp, Method::Ours, 100.0, 4.0, 0.0),
        ]
    };
    assert_eq!(judged(&set(80.0, 4.0, 0.02)).0, Verdict::Reproduced);
    assert_eq!(judged(&set(80.0, 5.01, 0.02)).0, Verdict::Partly, "slower than 1.25x");
    assert_eq!(judged(&set(80.0, 4.0, 0.031)).0, Verdict::Partly, "off the path by more than 3 cm");
    assert_eq!(judged(&set(92.0, 4.0, 0.02)).0, Verdict::Partly, "imitation saves 5%, the optimisation 3%");
    assert_eq!(judged(&set(100.0, 4.0, 0.02)).0, Verdict::Refuted);
    // The control: the weight-0 PSM's rows as the optimised PSM's.
    let mut control = set(95.0, 4.0, 0.01);
    control[0] = OptimisingRow { controller: Optimised, ..control[1].clone() };
    assert_ne!(judged(&control).0, Verdict::Reproduced, "the weight-0 PSM passes as optimising");
    let (_, _, finding) = judged(&set(80.0, 4.0, 0.02));
    assert!(finding.starts_with("on test rows: ") && finding.ends_with("judged by the same rule: partly"), "{finding}");
    // A fit without a policy fails the task; a run that stops further from its goal than the DMP
    // on the same draw does (beyond the goal tolerance) too.
    let mut failed = set(80.0, 4.0, 0.02);
    failed.push(OptimisingRow { trial: 1, mean_sq_torque: None, ..failed[0].clone() });
    assert_eq!(judged(&failed).0, Verdict::Partly);
    let mut short = set(80.0, 4.0, 0.02);
    short[0] = OptimisingRow { reached: false, final_error_rad: Some(0.2), ..short[0].clone() };
    short[2] = OptimisingRow { reached: false, final_error_rad: Some(0.15), ..short[2].clone() };
    assert_eq!(judged(&short).0, Verdict::Partly);
    short[0].final_error_rad = Some(0.155);
    assert_eq!(judged(&short).0, Verdict::Reproduced, "as close as the DMP, within the tolerance");
    // The method as printed: its own PSM rows against our DMP; without them not tested.
    assert_eq!(judged(&set(80.0, 4.0, 0.02)).1, Verdict::NotTested);
    let mut printed = set(80.0, 4.0, 0.02);
    printed.extend([
        opt_row(Optimised, Method::Printed, 101.0, 4.0, 0.02),
        opt_row(Imitation, Method::Printed, 97.0, 4.0, 0.02),
    ]);
    assert_eq!(judged(&printed).1, Verdict::Refuted);
}

/// Under a plant where friction stops every run short, the payload rule counts a run at its goal
/// when it ends as close to it as the DMP on the same draw and payload (within the goal
/// tolerance); where the DMP reaches its goal a run must reach it too. Every draw's runs count, and
/// the control (not refitted, over the limit on one draw) fails it.
#[test]
fn payload_rule_under_a_plant_judges_every_draw_against_the_dmp_on_it() {
    let judged = |rows: &[RefitRow]| {
        let inputs = Inputs { refit_plant: ("on draws", rows), ..Inputs::empty() };
        let claim = judge(&inputs).into_iter().find(|c| c.id == "payload-adaptation").unwrap();
        claim.on_plant.unwrap()
    };
    let short = |kg: f64, c: RefitController, over: usize, final_error_rad: f64, trial: usize| RefitRow {
        final_error_rad: Some(final_error_rad),
        trial,
        ..refit_row(kg, c, over, false)
    };
    use RefitController::{Dmp, NotRefitted, Refitted};
    let draws = |refit_end: f64, control_over: usize| {
        let mut rows = Vec::new();
        for trial in 0..2 {
            for kg in [0.0, 1.0] {
                rows.push(short(kg, Dmp, 40, 0.20, trial));
                rows.push(short(kg, Refitted, 0, if trial == 1 && kg == 1.0 { refit_end } else { 0.2 }, trial));
                let over = if trial == 1 && kg == 1.0 { control_over } else { 0 };
                rows.push(short(kg, NotRefitted, over, 0.2, trial));
            }
        }
        rows
    };
    let tol = psm::closed_loop::GOAL_TOL_RAD;
    assert_eq!(judged(&draws(0.2 + tol, 12)).verdict, Verdict::Reproduced);
    assert_eq!(judged(&draws(0.2 + tol + 1e-6, 12)).verdict, Verdict::Refuted, "ends further than the DMP");
    assert_eq!(judged(&draws(0.2, 0)).verdict, Verdict::Partly, "the control holds on every draw");
    let j = judged(&draws(0.2, 12));
    assert!(
        j.finding.starts_with("on draws: ") && j.finding.contains("held the limit in 4 of 4 runs"),
        "{}",
        j.finding
    );
    // Where the DMP reaches its goal, ending as close as it is not enough: the run must reach it.
    let mut reached = draws(0.2, 12);
    for r in reached.iter_mut().filter(|r| r.controller == Dmp) {
        r.time_to_goal_s = Some(2.0);
        r.final_error_rad = Some(0.2);
    }
    assert_eq!(judged(&reached).verdict, Verdict::Refuted);
    assert_eq!(judged(&[]).verdict, Verdict::NotTested);
}

/// Under a plant the Coriolis rule judges each draw's rows by itself and gives the worst draw's
/// verdict: one draw where eq. 11 goes further over than the full fit beyond the margin at the
/// demonstrated speed refutes it however the others went.
#[test]
fn coriolis_rule_under_a_plant_gives_the_worst_draws_verdict() {
    let judged = |draws: &[Vec<SpeedRow>]| {
        let inputs = Inputs { coriolis_plant: ("on draws", draws), ..Inputs::empty() };
        judge(&inputs).into_iter().find(|c| c.id == "coriolis-small").unwrap().on_plant.unwrap()
    };
    let clean = vec![speed(1.0, "eq11", 0, 0.0), speed(1.0, "full", 0, 0.0)];
    let broken = vec![speed(1.0, "eq11", 50, 0.5), speed(1.0, "full", 0, 0.0)];
    assert_eq!(judged(&[clean.clone(), clean.clone()]).verdict, Verdict::Reproduced);
    let j = judged(&[clean.clone(), broken]);
    assert_eq!(j.verdict, Verdict::Refuted);
    assert!(j.finding.contains("draw 0 reproduced") && j.finding.contains("draw 1 refuted"), "{}", j.finding);
    assert_eq!(judged(&[]).verdict, Verdict::NotTested);
}
