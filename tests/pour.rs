//! Experiment 2 (the synthetic pour): the task measure against hand-made runs whose answer is
//! known, the controller's pause against the synthetic dwell, the trade-off's choice at its
//! thresholds, and the validate pour cases in MuJoCo against the pour's bounds.
mod common;

use psm::closed_loop::Record;
use psm::correspondence::{correspond, Mapping, Options};
use psm::demo::synthetic::{HumanArm, Motion, POUR_DWELL_S};
use psm::demo::Demonstration;
use psm::experiments::task::{self, Task, POUR_DWELL_FRACTION};
use psm::experiments::tradeoff::{choose, dominated_by, Row, WEIGHTS};
use psm::experiments::{run_case, Case};
use psm::phase_space::config::{PsmConfig, POUR_WEIGHT};
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::policy::rollout::rollout;
use psm::robot::model::Model;
use psm::robot::Vec7;
use psm::Arm;

fn pour() -> Demonstration {
    HumanArm::default().demonstrate(Motion::Pour, Arm::Right).unwrap()
}

fn model() -> Model {
    Model::yumi(Arm::Right).unwrap()
}

/// A record that executes the joint angles `q` at step `dt`, without torque.
fn record(q: Vec<[f64; 7]>, dt: f64) -> Record {
    common::record(q, dt, |_| [0.0; 7])
}

#[test]
fn pour_measure_on_runs_whose_answer_is_known() {
    let m = model();
    let c = correspond(&m, &pour(), &Options { mapping: Mapping::Hand, ..Options::default() });
    let hand = pour().hand_axes().unwrap();
    // The demonstration itself: at the pose, for the whole dwell, and back.
    let same = task::pour(&record(c.q.clone(), 0.01), &m, &c.t, &c.q, &hand);
    assert!(same.success && same.reached && same.returned, "{same:?}");
    assert!(
        (same.dwell_s - same.demo_dwell_s).abs() < 1e-9
            && same.pour_position_error_m < 1e-12
            && same.pour_tilt_error_deg < 1e-4
    );
    // The synthetic dwell is inside the measured one (the tolerances add the slow ends of the
    // tilt and untilt); the hand turns well beyond the tolerance on the way.
    assert!(same.demo_dwell_s >= POUR_DWELL_S && same.demo_dwell_s < POUR_DWELL_S + 1.0, "{}", same.demo_dwell_s);
    assert!(same.demo_tilt_deg > 90.0);
    // The dwell cut short: 0.6 s of the synthetic dwell's frames dropped, so the measured dwell
    // loses 0.6 s and falls under 80% of the demonstration's.
    let keys = Motion::Pour.keyframes();
    let dwell_start = (keys[1..=2].iter().map(|k| k.1).sum::<f64>() * 100.0).round() as usize;
    let short: Vec<[f64; 7]> =
        (0..c.q.len()).filter(|l| !(dwell_start..dwell_start + 60).contains(l)).map(|l| c.q[l]).collect();
    let cut = task::pour(&record(short, 0.01), &m, &c.t, &c.q, &hand);
    assert!(
        cut.reached
            && cut.returned
            && !cut.success
            && (cut.dwell_s - (same.demo_dwell_s - 0.6)).abs() < 1e-9
            && cut.dwell_s < POUR_DWELL_FRACTION * cut.demo_dwell_s,
        "{cut:?}"
    );
    // Never tilting: the wrist held at its first frame's angles.
    let flat: Vec<[f64; 7]> = c.q.iter().map(|q| [q[0], q[1], q[2], q[3], c.q[0][4], c.q[0][5], c.q[0][6]]).collect();
    let no_tilt = task::pour(&record(flat, 0.01), &m, &c.t, &c.q, &hand);
    assert!(!no_tilt.reached && !no_tilt.success && no_tilt.pour_tilt_error_deg > 10.0, "{no_tilt:?}");
    // Stopping at the pour pose: no return.
    let stay: Vec<[f64; 7]> = c.q[..c.q.len() / 2].to_vec();
    let stuck = task::pour(&record(stay, 0.01), &m, &c.t, &c.q, &hand);
    assert!(stuck.reached && !stuck.returned && !stuck.success && stuck.return_error_m > 0.03, "{stuck:?}");
}

#[test]
fn controller_pauses_for_the_demonstrated_dwell() {
    let m = model();
    let c = correspond(&m, &pour(), &Options { mapping: Mapping::Hand, ..Options::default() });
    let cfg = PsmConfig::pour();
    let (psm, _) = fit(&m, &c.t, &c.q, &cfg).unwrap();
    let pauses: Vec<f64> = psm.sub_movements.iter().map(|s| s.pause_s).collect();
    // Out (rest -> tilted pour pose) and back: one pause, the synthetic dwell within a frame or
    // two (the correspondence's tiny drift at the pose decides which frame is the turn).
    assert_eq!(pauses.len(), 2, "{pauses:?}");
    assert!(pauses[0] == 0.0 && (pauses[1] - POUR_DWELL_S).abs() <= 0.021, "{pauses:?}");
    // The offline closed loop stays at the turn for the pause: the time within 10 mrad of it.
    let (q0, qd0) = psm.start_state();
    let turn = psm.sub_movements[1].transform.from_phase(
        &psm::phase_space::policy::path::path_point(
            &psm.sub_movements[1].pstf,
            &psm.sub_movements[1].splines,
            psm.sub_movements[1].pstf.cuts[0],
        )
        .0,
    );
    let r = rollout(&psm, q0, qd0, 0.001, 15.0, None);
    let held = r.q.iter().filter(|q| (Vec7::from(**q) - turn).norm() < 1e-2).count() as f64 * 0.001;
    assert!(held >= pauses[1] && held < pauses[1] + 0.5, "held {held} s for a pause of {} s", pauses[1]);
    assert!(r.time_to_goal_s.is_some());
    // Without pauses (the paper's PSM) it turns at once.
    let (nopause, _) = fit(&m, &c.t, &c.q, &PsmConfig { pauses: false, ..cfg }).unwrap();
    assert!(nopause.sub_movements.iter().all(|s| s.pause_s == 0.0));
    let r = rollout(&nopause, q0, qd0, 0.001, 15.0, None);
    let held = r.q.iter().filter(|q| (Vec7::from(**q) - turn).norm() < 1e-2).count() as f64 * 0.001;
    assert!(held < 0.5 * pauses[1], "held {held} s without a pause");
}

#[test]
fn policy_files_without_pauses_or_the_release_still_read() {
    let m = model();
    let d = HumanArm::default().demonstrate(Motion::Scaption, Arm::Right).unwrap();
    let c = correspond(&m, &d, &Options::default());
    let (psm, _) = fit(&m, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&psm.to_json()).unwrap();
    for s in json["sub_movements"].as_array_mut().unwrap() {
        s.as_object_mut().unwrap().remove("pause_s");
    }
    assert!(psm.goal_release);
    json.as_object_mut().unwrap().remove("goal_release");
    let back = psm::phase_space::policy::controller::Psm::from_json(&json.to_string(), "old.json").unwrap();
    assert!(back.sub_movements.iter().all(|s| s.pause_s == 0.0));
    assert!(!back.goal_release, "a policy written before the release hands over as it was fitted to");
    let mut cfg = serde_json::to_value(PsmConfig::scaption()).unwrap();
    cfg.as_object_mut().unwrap().remove("pauses");
    assert!(PsmConfig::from_json(&cfg.to_string()).unwrap().pauses, "a config without `pauses` pauses (the default)");
}

fn row(weight: f64, saving: f64, ee: f64, task: f64) -> Row {
    Row {
        weight,
        psm_msq: 100.0 * (1.0 - saving),
        dmp_msq: 100.0,
        ee_path_error_mean_m: ee,
        jerk_rms: 1.0,
        fit_msq: 100.0 * (1.0 - saving),
        task_success: task,
        failed: 0,
    }
}

#[test]
fn trade_off_choice_at_its_thresholds() {
    let [a, b, c] = [WEIGHTS[1], WEIGHTS[2], WEIGHTS[3]];
    // The largest saving within 3 cm wins; 3 cm itself is within, a hair more is not.
    let t = [row(a, 0.1, 0.01, 1.0), row(b, 0.2, 0.03, 1.0), row(c, 0.3, 0.030001, 1.0)];
    assert_eq!(choose(&[&t]), Some(b));
    // A failed task disqualifies; so does a bound broken at the other payload.
    let t2 = [row(a, 0.1, 0.01, 1.0), row(b, 0.2, 0.02, 0.0), row(c, 0.3, 0.02, 1.0)];
    assert_eq!(choose(&[&t2]), Some(c));
    let other = [row(a, 0.1, 0.01, 1.0), row(b, 0.2, 0.01, 1.0), row(c, 0.3, 0.04, 1.0)];
    assert_eq!(choose(&[&t2, &other]), Some(a));
    // The saving counted is the smaller of the payloads.
    let low = [row(a, 0.5, 0.01, 1.0), row(b, 0.2, 0.01, 1.0), row(c, 0.1, 0.01, 1.0)];
    let high = [row(a, 0.1, 0.01, 1.0), row(b, 0.3, 0.01, 1.0), row(c, 0.9, 0.01, 1.0)];
    assert_eq!(choose(&[&low, &high]), Some(b));
    assert_eq!(choose(&[&[row(a, 0.1, 0.05, 1.0)]]), None);
    assert!(WEIGHTS.contains(&POUR_WEIGHT), "the preset is a member of the swept family");
}

#[test]
fn dominated_points_of_the_trade_off_are_marked() {
    // (torque saving, path error): b saves less than a at a larger error, so a dominates it; c
    // saves more at a larger error (the front); d ties a's error with less saving; e equals c.
    let t = [
        row(0.0, 0.10, 0.01, 1.0),
        row(0.1, 0.05, 0.02, 1.0),
        row(1.0, 0.30, 0.05, 1.0),
        row(2.0, 0.08, 0.01, 1.0),
        row(3.0, 0.30, 0.05, 1.0),
    ];
    assert_eq!(dominated_by(&t), vec![None, Some(0.0), None, Some(0.0), None]);
    // A row without a run neither dominates nor is dominated.
    let failed = Row { psm_msq: f64::NAN, ..row(5.0, 0.0, 0.0, 0.0) };
    assert_eq!(dominated_by(&[row(0.0, 0.1, 0.01, 1.0), failed]), vec![None, None]);
}

#[test]
fn validate_pour_holds_the_pour_bounds_in_mujoco() {
    // Experiment 2 as validate runs it, at 0 and 1 kg: the PSM pours (reaches the pose, dwells,
    // returns), stays within 3 cm of the demonstrated end-effector path and needs less torque
    // than the DMP.
    let paper = psm::experiments::paper::paper_cases().unwrap();
    for kg in [0.0, 1.0] {
        let case =
            paper.iter().find(|c| c.motion == "pour" && c.payload_kg() == kg && c.torque_limit_nm().is_none()).unwrap();
        assert_eq!((case.task, case.mapping), (Some(Task::Pour), Mapping::Hand));
        let rows = run_case(case, &Default::default());
        let (p, d) = (&rows[0], &rows[1]);
        let (pm, dm) = (p.metrics.as_ref().unwrap(), d.metrics.as_ref().unwrap());
        assert!(p.task.as_ref().unwrap().success, "{kg} kg: {:?}", p.task);
        assert!(pm.ee_path_error_mean_m <= 0.03, "{kg} kg: {} m", pm.ee_path_error_mean_m);
        assert!(
            pm.mean_sq_torque_norm < dm.mean_sq_torque_norm && pm.saturations == 0,
            "{kg} kg: {} vs {}",
            pm.mean_sq_torque_norm,
            dm.mean_sq_torque_norm
        );
        assert!(d.task.as_ref().unwrap().success, "the DMP replays the demonstration");
    }
    // Without the hand mapping the wrist cannot tilt: the same PSM fails the pour.
    let case = paper.iter().find(|c| c.motion == "pour" && c.payload_kg() == 0.0).unwrap();
    let rows = run_case(&Case { mapping: Mapping::Paper, ..case.clone() }, &Default::default());
    assert!(!rows[0].task.as_ref().unwrap().success);
}

#[test]
fn pour_task_needs_hand_markers_and_is_the_synthetic_pours_default() {
    let pour = pour();
    assert_eq!(Task::of_input(None, Some(Motion::Pour), &pour).unwrap(), Some(Task::Pour));
    assert_eq!(Task::of_input(None, Some(Motion::Scaption), &pour).unwrap(), None);
    let no_hand = Demonstration { hand: None, ..pour };
    let err = Task::of_input(Some(Task::Pour), None, &no_hand).unwrap_err().to_string();
    assert!(err.contains("--task pour") && err.contains("synthetic:pour") && err.contains("no hand markers"), "{err}");
    assert_eq!(Task::of_input(None, None, &no_hand).unwrap(), None);
}

/// The optimising claim on a real held-out recording (m10 s05 e01, the evaluation part) in
/// MuJoCo: the pour preset's weight needs less torque than the same family at weight 0 and than
/// the DMP, and the rule that reproduces it does not reproduce its control, the weight-0 PSM's run
/// in the optimised PSM's place.
#[test]
fn on_a_held_out_recording_the_optimisation_buys_torque_and_its_control_fails_the_rule() {
    use psm::experiments::claims::{judge, Inputs, Verdict};
    use psm::experiments::studies::optimising::{optimising_on, OptimisingController as Ctl, OptimisingRow};
    let demo = common::recording("m10_s05_e01_positions.txt.gz");
    let rig = |kg: f64| {
        psm::closed_loop::Rig::yumi(demo.arm, psm::robot::Payload::new(kg))
            .map_err(|e| psm::experiments::ExperimentError::run("rig", e.to_string()))
    };
    let opts = psm::closed_loop::RunOptions::default();
    let rows = optimising_on(("m10_s05_e01", &demo), &[0.0], false, &opts, &[&rig]).unwrap();
    let msq = |c: Ctl| rows.iter().find(|r| r.controller == c).and_then(|r| r.mean_sq_torque).unwrap();
    assert!(msq(Ctl::Optimised) < msq(Ctl::Imitation) && msq(Ctl::Optimised) < msq(Ctl::Dmp), "{rows:?}");
    let verdict = |rows: &[OptimisingRow]| {
        let inputs = Inputs { optimising_evaluation: ("m10 s05 e01", rows), ..Inputs::empty() };
        judge(&inputs).into_iter().find(|c| c.id == "less-torque-optimising").unwrap().on_evaluation.unwrap().verdict
    };
    assert_eq!(verdict(&rows), Verdict::Reproduced);
    let imitation = rows.iter().find(|r| r.controller == Ctl::Imitation).unwrap().clone();
    let control: Vec<OptimisingRow> = rows
        .iter()
        .map(|r| {
            if r.controller == Ctl::Optimised {
                OptimisingRow { controller: Ctl::Optimised, ..imitation.clone() }
            } else {
                r.clone()
            }
        })
        .collect();
    assert_ne!(verdict(&control), Verdict::Reproduced);
}

/// The time to rest on hand-made records whose answer is known: a joint that ramps from 0 to
/// 1 rad over 1 s and then holds is at rest from the first sample closer than the goal tolerance
/// (0.01 rad) to 1 rad: 1 s (the sample at 0.99 s is 0.01 rad away); one that never moves, from
/// its start.
#[test]
fn time_to_rest_is_when_the_run_stops_where_it_ends() {
    use psm::experiments::studies::optimising::time_to_rest_s;
    let dt = 0.01;
    let ramp: Vec<[f64; 7]> = (0..200).map(|k| [(k as f64 * dt).min(1.0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).collect();
    let t = time_to_rest_s(&record(ramp, dt)).unwrap();
    assert!((t - 1.0).abs() < 1e-9, "{t}");
    let still = vec![[0.3; 7]; 50];
    assert_eq!(time_to_rest_s(&record(still, dt)), Some(0.0));
}
