//! A demonstration's hesitations and holds inside a sub-movement (frames in which q'_1 does not
//! advance, which a phase portrait cannot reproduce) become pauses of the controller
//! (`PsmConfig::hold_pauses`, docs/psm.md, section 8, "Holds"): the held time against its closed
//! form on a hand-made motion, the timing it restores on a real recording in MuJoCo against the
//! same fit without it, and the start's figures measured from where the policy leaves its start.
//! A creep (slow, but advancing in every frame, so nothing is held) is kept by the speed ceiling
//! (`Constraints::speed_ceiling`, docs/psm.md, section 3): its energies against their closed
//! form, and the tracking it restores in MuJoCo against the same fit without it.
use psm::closed_loop::metrics::{metrics, Metrics};
use psm::closed_loop::{run, PsmPolicy, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::corpus::vicon;
use psm::demo::recording::{read, ReadOptions};
use psm::experiments::corpus_run::bounds::{TIME_TO_GOAL, TRACKING_RMS_RAD};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::fit::problem::speed_ceiling_points;
use psm::phase_space::fit::report::FitReport;
use psm::phase_space::fit::sub_demo::SubDemo;
use psm::phase_space::policy::controller::Psm;
use psm::phase_space::policy::phase::RADIANS;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::Vec7;

/// A straight motion of joints 1 and 2 at 100 Hz: from 0 to 1 of its path at constant speed
/// over 1 s, standing still for `holds` (at path fraction, for seconds) on the way.
fn motion(holds: &[(f64, f64)]) -> (Vec<f64>, Vec<[f64; 7]>) {
    let dt = 0.01;
    let (mut t, mut q) = (Vec::new(), Vec::new());
    let (mut s, mut clock) = (0.0f64, 0.0);
    let mut pending: Vec<(f64, f64)> = holds.to_vec();
    let mut push = |s: f64, clock: f64| {
        t.push(clock);
        q.push([0.2 + 0.8 * s, -0.5 + 0.4 * s, 0.0, 0.0, 0.0, 0.0, 0.0]);
    };
    while s < 1.0 + 1e-12 {
        push(s, clock);
        if let Some(i) = pending.iter().position(|h| (h.0 - s).abs() < 1e-9) {
            let (_, seconds) = pending.remove(i);
            for _ in 0..(seconds / dt).round() as usize {
                clock += dt;
                push(s, clock);
            }
        }
        s += dt;
        clock += dt;
    }
    (t, q)
}

/// The held time is the time the motion stood still, in the half of the phase range it stood
/// in; a motion that never stands still has none.
#[test]
fn the_held_time_is_the_time_the_motion_stood_still() {
    let cfg = PsmConfig::scaption();
    let (t, q) = motion(&[(0.3, 0.20), (0.8, 0.10)]);
    let sub = SubDemo::new(&t, &q, (0, t.len() - 1), &cfg, &RADIANS);
    assert!((sub.held_s[0] - 0.20).abs() < 1e-9 && (sub.held_s[1] - 0.10).abs() < 1e-9, "held {:?}", sub.held_s);
    let (t, q) = motion(&[]);
    let sub = SubDemo::new(&t, &q, (0, t.len() - 1), &cfg, &RADIANS);
    assert_eq!(sub.held_s, [0.0, 0.0]);
}

/// The PSM `p` on the `arm` run from rest in MuJoCo on the demonstration (t, q), its figures.
fn go(arm: Arm, model: &Model, p: &Psm, t: &[f64], q: &[[f64; 7]]) -> (Metrics, psm::closed_loop::Record) {
    let mut rig = Rig::yumi(arm, Payload::none()).unwrap();
    let (q0, qd0) = p.start_state();
    let duration = t[t.len() - 1] - t[0];
    let rec = run(&mut rig, &mut PsmPolicy { controller: p.controller(), duration }, &q0, &qd0, &RunOptions::default());
    let goal = Vec7::from(q[q.len() - 1]);
    (metrics(&rec, model, t, q, &goal, None), rec)
}

/// The recording `name` (data/ui-prmd/vicon) put through the correspondence: a function that fits
/// the PSM under a configuration and runs it in MuJoCo, giving the policy, the fit's report and
/// the run's figures.
fn fitted_runs(name: &str) -> impl Fn(&PsmConfig) -> (Psm, FitReport, Metrics) {
    let d = read(&vicon(name), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    move |cfg: &PsmConfig| {
        let (policy, report) = fit(&model, &c.t, &c.q, cfg).unwrap();
        let (m, _) = go(d.arm, &model, &policy, &c.t, &c.q);
        (policy, report, m)
    }
}

/// m10 s06 e03 (evaluation part): the demonstrator hesitates at the start of the raise and of
/// the lower (the phase stands and drifts back for about 0.2 s each). With the holds as pauses
/// the PSM keeps the demonstration's timing within the corpus's bounds; the same fit without
/// them (the control) arrives earlier and runs ahead of the demonstration, over the by-time
/// tracking bound (with the speed ceiling off as well it arrived before 0.85 of the achievable
/// time).
#[test]
fn a_hesitation_held_keeps_the_demonstrations_timing() {
    let learn_and_run = fitted_runs("m10_s06_e03_positions.txt.gz");
    let timing = |cfg: &PsmConfig| {
        let (policy, _, m) = learn_and_run(cfg);
        let pauses: Vec<f64> = policy.sub_movements.iter().map(|s| s.pause_s).collect();
        (m.time_to_goal_s.expect("reaches the goal") / m.demo_achievable_s, m.tracking_achievable_rms_rad, pauses)
    };
    let (ratio, tracking, pauses) = timing(&PsmConfig::scaption());
    assert!(pauses[0] > 0.0 && pauses[1] > 0.1, "pauses {pauses:?}");
    assert!(ratio >= TIME_TO_GOAL.0 && ratio <= TIME_TO_GOAL.1, "time to goal {ratio:.3}x the achievable");
    assert!(tracking <= TRACKING_RMS_RAD, "by-time tracking {tracking:.3} rad");
    let (early, ahead, _) = timing(&PsmConfig { hold_pauses: false, ..PsmConfig::scaption() });
    assert!(early < ratio, "without the holds: time to goal {early:.3}x the achievable, {ratio:.3}x with them");
    assert!(ahead > TRACKING_RMS_RAD, "without the holds: by-time tracking {ahead:.3} rad");
}

/// A policy that first holds its start for 0.3 s starts as the same policy without the pause
/// does, 0.3 s later: its start figures (measured from where it leaves its start,
/// `Policy::start_s`) are the same and it arrives 0.3 s later. The control: measured from t = 0,
/// the start window covers the hold, and the figures differ.
#[test]
fn the_start_is_measured_from_where_the_policy_leaves() {
    let d = read(&vicon("m10_s01_e02_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let cfg = PsmConfig { hold_pauses: false, ..PsmConfig::scaption() };
    let (policy, _) = fit(&model, &c.t, &c.q, &cfg).unwrap();
    assert_eq!(policy.sub_movements[0].pause_s, 0.0);
    let mut held = policy.clone();
    held.sub_movements[0].pause_s = 0.3;
    let (m0, _) = go(d.arm, &model, &policy, &c.t, &c.q);
    let (m1, mut rec) = go(d.arm, &model, &held, &c.t, &c.q);
    assert!((rec.start_s - 0.3).abs() < 1e-12);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(1.0);
    assert!(close(m0.start_peak_nm, m1.start_peak_nm), "start peak {} vs {}", m0.start_peak_nm, m1.start_peak_nm);
    assert!(close(m0.start_step_nm, m1.start_step_nm), "start step {} vs {}", m0.start_step_nm, m1.start_step_nm);
    let late = m1.time_to_goal_s.unwrap() - m0.time_to_goal_s.unwrap();
    assert!((late - 0.3).abs() <= 0.002, "arrives {late:.4} s later");
    rec.start_s = 0.0;
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let from_zero = metrics(&rec, &model, &c.t, &c.q, &goal, None);
    assert!(
        !close(m0.start_step_nm, from_zero.start_step_nm),
        "measured from t = 0 the start step is {} as well",
        from_zero.start_step_nm
    );
}

/// The speed ceiling's energies (`speed_ceiling_points`) against their closed form on the
/// constant-speed motion with a 0.2 s hold: the phase speed is |d(path)/dt| everywhere the
/// motion moves, and the segments' mean speeds count the hold as one frame, so every sample's
/// ceiling is 1/2 (factor v)^2, the sample before the hold too (its own speed, a central
/// difference across the hold's first frame, is v / 2). Counted in full, the hold would lower
/// its segment's mean below v / 2 and that sample's ceiling to 1/2 (factor v / 2)^2.
#[test]
fn the_speed_ceiling_counts_a_hold_as_one_frame() {
    let cfg = PsmConfig::scaption();
    let factor = cfg.constraints.speed_ceiling.expect("on in the imitation preset");
    let (t, q) = motion(&[(0.3, 0.20)]);
    let sub = SubDemo::new(&t, &q, (0, t.len() - 1), &cfg, &RADIANS);
    let v = (0.8f64.powi(2) + 0.4f64.powi(2)).sqrt();
    let points = speed_ceiling_points(&sub, factor, cfg.epsilon);
    assert_eq!(points.len(), sub.qp.len() - 1);
    let want = 0.5 * (factor * v).powi(2);
    for (x, e) in &points {
        assert!((e - want).abs() < 1e-9 * want, "at q'_1 = {x:.4}: ceiling {e} against {want}");
    }
    let slow = sub.qpd.iter().filter(|d| (d[0].abs() - 0.5 * v).abs() < 1e-9).count();
    assert_eq!(slow, 1, "one sample (before the hold) has half the speed");
}

/// m09 s02 e02 (evaluation part): the demonstrator creeps at the start of the raise (0.047 rad
/// of phase in 0.88 s, advancing in every frame, so nothing is held). With the speed ceiling the
/// fit meets it at every sample and the PSM in MuJoCo tracks the demonstration by time within the
/// corpus's bound; the same fit without it (the control) crosses the creep at once, runs ahead
/// and is over the bound.
#[test]
fn a_creep_is_not_crossed_at_once() {
    let learn_and_run = fitted_runs("m09_s02_e02_positions.txt.gz");
    let tracking = |cfg: &PsmConfig| {
        let (_, report, m) = learn_and_run(cfg);
        let worst = report.sub_movements.iter().map(|s| s.verification.speed_ceiling).fold(0.0, f64::max);
        (m.tracking_achievable_rms_rad, worst)
    };
    let (with, excess) = tracking(&PsmConfig::scaption());
    assert!(excess <= 1e-6, "E_1 over the ceiling by {excess:.2e} rad^2/s^2");
    assert!(with <= TRACKING_RMS_RAD, "with the ceiling: by-time tracking {with:.3} rad");
    let mut off = PsmConfig::scaption();
    off.constraints.speed_ceiling = None;
    let (without, _) = tracking(&off);
    assert!(without > TRACKING_RMS_RAD, "without the ceiling: by-time tracking {without:.3} rad");
}
