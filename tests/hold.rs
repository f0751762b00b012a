//! The temporal perturbation (`closed_loop::Hold`, `experiments::studies::hold`) against oracles:
//! MuJoCo holds the arm within the stated give and gives its own springs back exactly (a run on
//! the rig after a held one is bit for bit a run on a fresh rig); the phase-stopping DMP is the
//! plain DMP when nothing holds it; the skipped-path measure against its closed form on a line;
//! and on the real recording the measure fails the DMP read by the clock (the control the
//! time-invariance rule must fail) while the unheld runs skip nothing.
mod common;

use psm::closed_loop::{run, Hold, PhaseStoppingDmp, Rig, RunOptions};
use psm::experiments::case::{learn_dmp, Case, Target};
use psm::experiments::studies::hold::{hold, skipped_share, HoldController, AT, HOLD_S};
use psm::phase_space::config::PsmConfig;
use psm::robot::{Payload, Vec7};

fn dmp_case() -> (Case, Rig, Target) {
    let case = Case::new("scaption", common::scaption(), 0.0, None).unwrap();
    let rig = Rig::yumi(case.demo.arm, Payload::new(0.0)).unwrap();
    let target = Target::of(&case, &rig.model);
    (case, rig, target)
}

#[test]
fn a_hold_keeps_the_arm_within_its_give_and_gives_the_springs_back() {
    let (case, mut rig, target) = dmp_case();
    let long = RunOptions { settle_s: 4.0, ..RunOptions::default() };
    let dmp = learn_dmp(&case, &target, &long);
    let h = Hold::stiff(0.5 * case.demo.duration(), 1.0);
    let held = RunOptions { hold: Some(h), ..long.clone() };
    let rec = run(&mut rig, &mut dmp.policy.clone(), &dmp.q0, &Vec7::zeros(), &held);
    let dt = rec.t[1] - rec.t[0];
    let (a, b) = ((h.at_s / dt).round() as usize, ((h.at_s + h.duration_s) / dt).round() as usize);
    let drift = (a..b).map(|k| (Vec7::from(rec.q[k]) - Vec7::from(rec.q[a])).amax()).fold(0.0, f64::max);
    // The DMP's reference runs away while held, its motors at full effort: each motor at its
    // effort moves its joint by the give, the coupled arm by a few gives.
    assert!(drift < 3.0 * Hold::GIVE_RAD, "held arm drifted {drift} rad");
    assert!(rec.clamps[a..b].iter().any(|&c| c > 0), "the held DMP never pushed at full effort: no test of the hold");
    // Released: the arm moves again.
    let moved = (Vec7::from(rec.q[b + 300]) - Vec7::from(rec.q[b])).amax();
    assert!(moved > 0.05, "released arm moved {moved} rad in 0.3 s");
    // The rig's springs are given back: the next run is a fresh rig's.
    let again = run(&mut rig, &mut dmp.policy.clone(), &dmp.q0, &Vec7::zeros(), &long);
    let mut fresh_rig = Rig::yumi(case.demo.arm, Payload::new(0.0)).unwrap();
    let fresh = run(&mut fresh_rig, &mut dmp.policy.clone(), &dmp.q0, &Vec7::zeros(), &long);
    assert_eq!(again.q, fresh.q);
}

#[test]
fn phase_stopping_is_the_plain_dmp_when_nothing_holds_it() {
    let (case, mut rig, target) = dmp_case();
    let opts = RunOptions::default();
    let dmp = learn_dmp(&case, &target, &opts);
    let plain = run(&mut rig, &mut dmp.policy.clone(), &dmp.q0, &Vec7::zeros(), &opts);
    // alpha_e = 0: the clock never slows, the plain DMP to rounding (the phase is a sum of steps).
    let mut never = PhaseStoppingDmp::new(dmp.policy.clone());
    never.alpha_err_per_rad2 = 0.0;
    let same = run(&mut rig, &mut never, &dmp.q0, &Vec7::zeros(), &opts);
    let worst = plain.q.iter().zip(&same.q).map(|(a, b)| (Vec7::from(*a) - Vec7::from(*b)).amax()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "alpha_e = 0 moved the DMP by {worst} rad");
    // The default alpha_e, unperturbed: its clock loses what its tracking error says,
    // sum (1 - 1 / (1 + alpha_e ||q - y||^2)) dt over the run, and it ends where the DMP ends.
    let mut stopping = PhaseStoppingDmp::new(dmp.policy.clone());
    let slowed = run(&mut rig, &mut stopping, &dmp.q0, &Vec7::zeros(), &opts);
    let dt = slowed.t[1] - slowed.t[0];
    let alpha = PhaseStoppingDmp::ALPHA_ERR_PER_RAD2;
    let expected: f64 = slowed.q[..slowed.q.len() - 1]
        .iter()
        .zip(&slowed.q_ref)
        .map(|(q, y)| (1.0 - 1.0 / (1.0 + alpha * (Vec7::from(*q) - Vec7::from(*y)).norm_squared())) * dt)
        .sum();
    let lag = *slowed.t.last().unwrap() - stopping.phase_s();
    assert!(
        expected > 0.0 && (lag - expected).abs() < 0.05 * expected,
        "the clock lost {lag} s, its error says {expected} s"
    );
    let (a, b) = (Vec7::from(*plain.q.last().unwrap()), Vec7::from(*slowed.q.last().unwrap()));
    assert!((a - b).amax() < 1e-4, "ends {} rad apart", (a - b).amax());
}

#[test]
fn skipped_share_on_a_line_is_its_closed_form() {
    let line: Vec<[f64; 7]> = (0..=10).map(|k| [0.1 * k as f64, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).collect();
    assert_eq!(skipped_share(&line, &line, 0.01), 0.0);
    // A run that stops at the sixth sample: samples 0-5 visited; segment 5-6 half, 6-10 whole
    // skipped: 4.5 of 10 segments.
    let half: Vec<[f64; 7]> = line[..=5].to_vec();
    assert!((skipped_share(&half, &line, 0.01) - 0.45).abs() < 1e-12);
    // Cutting the corner: nothing of the line's middle within the tolerance.
    let ends = vec![line[0], line[10]];
    assert!((skipped_share(&ends, &line, 0.01) - 0.9).abs() < 1e-12);
}

#[test]
fn the_time_indexed_dmp_skips_path_after_a_hold_and_unheld_runs_skip_none() {
    let rows = hold(&common::scaption(), &PsmConfig::scaption(), &HOLD_S[1..2], &AT).unwrap();
    for r in rows.iter().filter(|r| r.hold_s == 0.0) {
        assert!(r.skipped_share < 1e-9, "{} skips {} unheld", r.controller.label(), r.skipped_share);
        assert!(
            r.skipped_own_share < 1e-9,
            "{} skips {} of its own path unheld",
            r.controller.label(),
            r.skipped_own_share
        );
    }
    let judged = |ctl| psm::experiments::studies::claims::judge_holds(&rows, ctl).unwrap();
    let dmp = judged(HoldController::Dmp);
    assert_eq!(dmp.holds, 3);
    assert!(!dmp.time_invariant(), "the DMP read by the clock passes the time-invariance rule: {dmp:?}");
    let stopping = judged(HoldController::DmpPhaseStopping);
    assert!(stopping.clamps < dmp.clamps, "phase stopping does not relieve the motors: {stopping:?} vs {dmp:?}");
}
