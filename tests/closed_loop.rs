//! PSM and DMP executed in MuJoCo: both reach the goal at 0 and 1 kg, the PSM recovers from a
//! push, a fitted torque limit is checked against the physics, and runs are deterministic.

mod common;

use psm::closed_loop::{metrics, run, PsmPolicy, Push, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::experiments::{run_case, Case};
use psm::experiments::{run_of, Controller};
use psm::phase_space::{config::PsmConfig, fit::algorithm2::fit, policy::rollout::demo_start};
use psm::robot::model::{Model, Payload};
use psm::robot::Vec7;

use common::scaption;

#[test]
fn both_controllers_reach_the_goal_at_0_and_1_kg() {
    let d = scaption();
    for kg in [0.0, 1.0] {
        let case = Case::new("scaption", d.clone(), kg, None).unwrap();
        let rows = run_case(&case, &RunOptions::default());
        assert_eq!(rows.len(), 2);
        for r in rows {
            let m = r.metrics.as_ref().unwrap_or_else(|| panic!("{}: {}", r.run, r.fit));
            assert!(
                m.time_to_goal_s.is_some() && m.final_error_rad < 1e-2,
                "{}: {:?} {}",
                r.run,
                m.time_to_goal_s,
                m.final_error_rad
            );
            // Both start at rest. This repetition was cut while the arm rose, so the DMP's spring
            // catches up from rest and saturates joint 2 at 1 kg (docs/results.md); the PSM's entry
            // keeps within the motors (its torque is checked along the entry in the fit).
            if r.controller == Controller::Psm {
                assert_eq!(m.saturations, 0, "{}", r.run);
            }
        }
    }
}

#[test]
fn same_inputs_give_byte_identical_summaries() {
    let case = Case::new("scaption", scaption(), 1.0, None).unwrap();
    let a = serde_json::to_string(&run_case(&case, &RunOptions::default())).unwrap();
    let b = serde_json::to_string(&run_case(&case, &RunOptions::default())).unwrap();
    assert_eq!(a, b);
}

#[test]
fn psm_recovers_from_a_push_in_mujoco() {
    let d = scaption();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let (policy, _) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let (q0, qd0) = demo_start(&c.t, &c.q);
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let push = Push { at_s: 0.4, duration_s: 0.05, force: [0.0, 0.0, -60.0] };
    let mut p = PsmPolicy { controller: policy.controller(), duration: d.duration() };
    let rec = run(
        &mut psm::closed_loop::Rig::yumi(d.arm, Payload::none()).unwrap(),
        &mut p,
        &q0,
        &qd0,
        &RunOptions { push: Some(push), ..Default::default() },
    );
    let m = metrics(&rec, &model, &c.t, &c.q, &goal, None);
    // The push moved the arm (the run differs from the unpushed one) and it still reached the goal.
    let mut p2 = PsmPolicy { controller: policy.controller(), duration: d.duration() };
    let free = run(
        &mut psm::closed_loop::Rig::yumi(d.arm, Payload::none()).unwrap(),
        &mut p2,
        &q0,
        &qd0,
        &RunOptions::default(),
    );
    let k = 450;
    let moved = (0..7).map(|j| (rec.q[k][j] - free.q[k][j]).abs()).fold(0.0, f64::max);
    assert!(moved > 0.01, "the push moved the arm by only {moved} rad");
    assert!(
        m.time_to_goal_s.is_some() && m.final_error_rad < 1e-2,
        "pushed PSM: {:?} {}",
        m.time_to_goal_s,
        m.final_error_rad
    );
}

/// A PSM fitted with a torque limit, its torque model including Coriolis, is run in MuJoCo with
/// full dynamics: the limit holds at every step (the pour at 1 kg under 98% of its DMP's peak,
/// just above validate's calibrated limit, so the DMP goes over it by construction), while the
/// unconstrained DMP breaks it. Where no fit meets the limit, the error names the constraint
/// family instead.
#[test]
fn fitted_torque_limit_holds_in_the_physics() {
    use psm::experiments::limits::probe;
    let cases = psm::experiments::paper::paper_cases().unwrap();
    let plain = psm::experiments::paper::plain_1kg(&cases, "pour").unwrap();
    let dmp = run_case(plain, &RunOptions::default());
    let dmp = run_of(&dmp, Controller::Dmp).unwrap();
    let dmp_peak = psm::closed_loop::metrics::peak(dmp.metrics.as_ref().unwrap());
    let (p, runs) = probe(plain, 0.98 * dmp_peak, &RunOptions::default()).unwrap();
    let rows = runs.rows;
    let limit = p.limit_nm;
    let psm = run_of(&rows, Controller::Psm).unwrap();
    let m = psm.metrics.as_ref().unwrap_or_else(|| panic!("{}", psm.fit));
    assert_eq!(
        m.limit_held,
        Some(true),
        "fitted {limit} N m exceeded in MuJoCo: {:?} (excess N m, joint, s), {} steps",
        m.worst_violation,
        m.limit_violations
    );
    assert_eq!(m.limit_violations, 0);
    let peak = m.peak_abs_torque.iter().fold(0.0f64, |a, b| a.max(*b));
    assert!(peak <= limit && peak > 0.9 * limit, "peak {peak} N m under {limit} N m: the limit should bind");
    assert!(m.time_to_goal_s.is_some() && m.final_error_rad < 1e-2);
    let dmp = run_of(&rows, Controller::Dmp).unwrap().metrics.as_ref().unwrap();
    assert!(dmp.limit_violations > 0 && dmp.limit_held == Some(false));
    // The imitation preset cannot meet 16 N m on the real scaption repetition at 1 kg: a named error.
    let case = Case::new("scaption", scaption(), 1.0, Some(16.0)).unwrap();
    let rows = run_case(&case, &RunOptions::default());
    let psm = run_of(&rows, Controller::Psm).unwrap();
    assert!(
        psm.metrics.is_none()
            && matches!(&psm.fit, psm::experiments::FitOutcome::Infeasible { families, .. } if families.contains(&psm::phase_space::fit::qp::Family::TorqueLimits)),
        "{}",
        psm.fit
    );
    assert!(psm.fit.to_string().contains("torque limits (eq. 14)"), "{}", psm.fit);
}

#[test]
fn mcap_output_reads_back() {
    let out = std::env::temp_dir().join(format!("psm-mcap-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let case = Case::new("scaption", scaption(), 0.0, None).unwrap();
    let rows = psm::experiments::output::run_and_write(&case, &RunOptions::default(), &out).unwrap();
    for r in &rows {
        let bytes = std::fs::read(out.join("mcap").join(format!("{}.mcap", r.run))).unwrap();
        let mut counts = std::collections::BTreeMap::new();
        let mut last_metrics = None;
        for msg in mcap::MessageStream::new(&bytes).unwrap() {
            let msg = msg.unwrap();
            *counts.entry(msg.channel.topic.clone()).or_insert(0usize) += 1;
            if msg.channel.topic == "/metrics" {
                last_metrics = Some(serde_json::from_slice::<serde_json::Value>(&msg.data).unwrap());
            }
            if msg.channel.topic == "/joint_states" {
                let v: serde_json::Value = serde_json::from_slice(&msg.data).unwrap();
                assert_eq!(v["values"].as_array().unwrap().len(), 7);
            }
        }
        let m = r.metrics.as_ref().unwrap();
        let steps = (m.duration_s / 0.001).round() as usize + 1;
        assert_eq!(counts["/joint_states"], steps.div_ceil(5), "{}", r.run);
        assert_eq!(counts["/torque"], counts["/reference"]);
        assert_eq!(counts["/metrics"], 1);
        assert_eq!(last_metrics.unwrap()["mean_sq_torque_norm"].as_f64().unwrap(), m.mean_sq_torque_norm);
    }
    // The plots and trajectories are there too.
    assert!(
        out.join("plots/scaption-0kg-joints.svg").is_file()
            && out.join("trajectories").join(format!("{}.csv", rows[0].run)).is_file()
    );
}

/// The time-free path error against closed forms: a point's distance to a polyline, and a run
/// that moves along the demonstrated path with another timing has path error 0 (up to the
/// interpolation between frames) while its error by time is not.
#[test]
fn path_error_is_time_free() {
    use nalgebra::Vector2;
    use psm::closed_loop::polyline::distance_to_polyline;
    use psm::closed_loop::Record;
    let square = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(1.0, 1.0)];
    assert!((distance_to_polyline(&Vector2::new(0.5, 0.3), &square) - 0.3).abs() < 1e-15);
    assert!((distance_to_polyline(&Vector2::new(1.4, 0.5), &square) - 0.4).abs() < 1e-15);
    assert!((distance_to_polyline(&Vector2::new(-3.0, -4.0), &square) - 5.0).abs() < 1e-15);
    // A demonstration of a joint path, and a run along it at half the speed (1 kHz).
    let t_demo: Vec<f64> = (0..101).map(|l| l as f64 * 0.01).collect();
    let q_demo: Vec<[f64; 7]> = t_demo
        .iter()
        .map(|t| std::array::from_fn(|j| (j as f64 + 1.0) * 0.1 * (1.0 - (std::f64::consts::PI * t).cos())))
        .collect();
    let n = 2001;
    let mut rec = Record::default();
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64; // fraction of the path
        rec.t.push(k as f64 * 0.001);
        rec.q.push(std::array::from_fn(|j| (j as f64 + 1.0) * 0.1 * (1.0 - (std::f64::consts::PI * s).cos())));
        rec.q_ref.push(rec.q[k]);
        rec.tau.push([0.0; 7]);
        rec.qdd_des.push([0.0; 7]);
        rec.coriolis_share.push(0.0);
        rec.clamps.push(0);
    }
    let model = Model::yumi(psm::Arm::Right).unwrap();
    let goal = Vec7::from(q_demo[100]);
    let m = metrics(&rec, &model, &t_demo, &q_demo, &goal, None);
    assert!(
        m.path_error_max_rad < 1e-3 && m.ee_path_error_mean_m < 1e-3,
        "retimed path: {} rad, {} m",
        m.path_error_max_rad,
        m.ee_path_error_mean_m
    );
    assert!(m.tracking_rms_rad > 0.1, "by time the retimed run is off: {}", m.tracking_rms_rad);
}

/// The jerk figure does not depend on the simulator's step: the same PSM run at 1 and 2 kHz.
/// The pruned polyline search gives the brute force's distance bit for bit: the path is one real
/// repetition's joint angles (m10 s01 e01 on the robot), the points another repetition's
/// (m10 s01 e02) and the path's own vertices and midpoints, queried in order and backwards.
#[test]
fn the_pruned_path_distance_is_the_brute_force_one() {
    use psm::closed_loop::polyline::{distance_to_polyline, Polyline};
    use psm::robot::Vec7;
    let q = |name: &str| {
        let d = common::recording(name);
        let model = psm::Model::yumi(d.arm).unwrap();
        psm::correspondence::correspond(&model, &d, &Default::default()).q
    };
    let path: Vec<Vec7> = q("m10_s01_e01_positions.txt.gz").iter().map(|r| Vec7::from(*r)).collect();
    let mut points: Vec<Vec7> = q("m10_s01_e02_positions.txt.gz").iter().map(|r| Vec7::from(*r)).collect();
    points.extend(path.windows(2).flat_map(|w| [w[0], (w[0] + w[1]) / 2.0]));
    assert!(path.len() > 100 && points.len() > 400, "{} {}", path.len(), points.len());
    let mut fast = Polyline::new(path.clone());
    for p in points.iter().chain(points.iter().rev()) {
        let (a, b) = (fast.distance(p), distance_to_polyline(p, &path));
        assert_eq!(a.to_bits(), b.to_bits(), "{a} against {b}");
    }
    // One point, and a point query far from the path.
    let mut single = Polyline::new(vec![path[0]]);
    assert_eq!(single.distance(&path[5]), (path[5] - path[0]).norm());
    let far = Vec7::repeat(10.0);
    assert_eq!(fast.distance(&far).to_bits(), distance_to_polyline(&far, &path).to_bits());
}

#[test]
fn jerk_rms_does_not_depend_on_the_step() {
    let d = scaption();
    let mut rig = psm::closed_loop::Rig::yumi(d.arm, Payload::none()).unwrap();
    let c = correspond(&rig.model, &d, &Options::default());
    let (policy, _) = fit(&rig.model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let (q0, qd0) = policy.start_state();
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let (mut jerk, mut steps) = (Vec::new(), Vec::new());
    for dt in [0.001, 0.0005] {
        rig.sim.data.model_opt_mut().timestep = dt;
        let mut p = PsmPolicy { controller: policy.controller(), duration: d.duration() };
        let rec = run(&mut rig, &mut p, &q0, &qd0, &RunOptions { settle_s: 0.5, ..Default::default() });
        jerk.push(metrics(&rec, &rig.model, &c.t, &c.q, &goal, None).jerk_rms);
        steps.push(rec.t.len());
    }
    assert!(steps[1] > steps[0] * 19 / 10, "the second run is at 2 kHz: {steps:?} steps");
    assert!((jerk[1] / jerk[0] - 1.0).abs() < 0.10, "jerk RMS {:.1} at 1 kHz, {:.1} at 2 kHz", jerk[0], jerk[1]);
}

/// The model-calibrated limit: scaption at 1 kg under the paper's fraction (16 / 19.5) of our DMP's
/// peak on the same file. The PSM fitted under it stays under it at every MuJoCo step; the DMP,
/// which knows no limit, goes over.
#[test]
fn calibrated_limit_is_held_by_the_psm_and_broken_by_the_dmp() {
    use psm::experiments::limits::{calibrated, dmp_peak, PAPER_LIMIT_RATIO};
    let opts = RunOptions::default();
    let peak = dmp_peak(&scaption(), 1.0, &opts).unwrap();
    let c = calibrated(&Case::new("scaption", scaption(), 1.0, None).unwrap(), peak, &opts).unwrap();
    assert!(c.paper_ratio_held && (c.limit_nm - PAPER_LIMIT_RATIO * peak).abs() < 0.01, "{:?}", c.probes);
    let m = |ctl: Controller| run_of(&c.runs.rows, ctl).and_then(|r| r.metrics.clone()).unwrap();
    let (psm, dmp) = (m(Controller::Psm), m(Controller::Dmp));
    assert_eq!(psm.limit_violations, 0);
    assert!(psm.peak_abs_torque.iter().all(|&t| t <= c.limit_nm));
    assert!(dmp.limit_violations > 0 && dmp.peak_abs_torque.iter().any(|&t| t > c.limit_nm));
}

/// A policy that holds its start pose by PD and, from `nan_after_s` on, commands NaN (a controller
/// that blew up).
struct BlowsUp {
    hold: Vec7,
    nan_after_s: f64,
}

impl psm::closed_loop::Policy for BlowsUp {
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let qdd = 100.0 * (self.hold - q) - 20.0 * qd;
        (if t >= self.nan_after_s { qdd * f64::NAN } else { qdd }, self.hold)
    }
    fn nominal_end(&self) -> f64 {
        0.5
    }
}

#[test]
fn a_run_that_diverges_ends_with_its_reason_instead_of_a_panic() {
    let d = scaption();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let (q0, _) = demo_start(&c.t, &c.q);
    let mut rig = psm::closed_loop::Rig::yumi(d.arm, Payload::none()).unwrap();
    let opts = RunOptions { settle_s: 0.0, ..RunOptions::default() };
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    // The control: the same policy without the blow-up runs to its end.
    let whole = run(&mut rig, &mut BlowsUp { hold: q0, nan_after_s: f64::INFINITY }, &q0, &Vec7::zeros(), &opts);
    assert!(whole.diverged.is_none() && whole.t.len() == 501, "{:?} {}", whole.diverged, whole.t.len());
    let rec = run(&mut rig, &mut BlowsUp { hold: q0, nan_after_s: 0.1 }, &q0, &Vec7::zeros(), &opts);
    let d = rec.diverged.as_ref().expect("the run diverged");
    assert!((d.t_s - 0.1).abs() < 1.5e-3 && d.reason.contains("qdd"), "{d:?}");
    assert_eq!(rec.t.len(), 100, "the steps before the divergence are kept");
    let m = metrics(&rec, &model, &c.t, &c.q, &goal, None);
    assert_eq!(m.diverged.as_ref(), Some(d));
    assert!(m.time_to_goal_s.is_none());
}
