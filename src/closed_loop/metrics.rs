//! A run's figures against the demonstration: torque (Table III's mean ||tau||^2, peaks,
//! limit violations, motor clamps), tracking by time, time to goal, jerk, Coriolis share.
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::Record;
use crate::robot::fk::{forward_kinematics, frame_pose};
use crate::robot::{Data, Model, Vec7};

/// Distance to the goal [rad] (norm over the joints) within which a run has reached it.
pub const GOAL_TOL_RAD: f64 = 0.01;
/// Excess over a torque limit [N m] below which a step does not count as a violation (rounding
/// of the clamp and the limit's own decimal).
pub const LIMIT_SLACK_NM: f64 = 1e-9;

/// A run's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Mean over the demonstration's duration of ||tau||^2 [N^2 m^2] (the unit of the paper's
    /// Table III); the same window for every controller.
    pub mean_sq_torque_norm: f64,
    /// Peak |tau_j| per joint over the run [N m].
    pub peak_abs_torque: [f64; 7],
    /// Steps at which some |tau_j| exceeded the torque limit of the fit.
    pub limit_violations: usize,
    /// Worst excess over that limit [N m], its joint (1-based, kinematic order) and time [s].
    pub worst_violation: Option<(f64, usize, f64)>,
    /// Whether the fit's torque limit held in the physics (null if none was imposed).
    pub limit_held: Option<bool>,
    /// Motor clamps (joint-steps at the actuator limit).
    pub saturations: usize,
    /// Tracking against the demonstration's Q, compared by time: RMS and max [rad].
    pub tracking_rms_rad: f64,
    /// See `tracking_rms_rad`.
    pub tracking_max_rad: f64,
    /// End-effector (payload point) position error against the demonstration, by time, RMS [m].
    pub ee_rms_m: f64,
    /// Time at which q came within [`GOAL_TOL_RAD`] of the goal and stayed [s] (null if never).
    pub time_to_goal_s: Option<f64>,
    /// |q - goal| at the end of the run [rad].
    pub final_error_rad: f64,
    /// RMS over the motion of the rate of change of the commanded accelerations [rad/s^3].
    pub jerk_rms: f64,
    /// Mean over the motion of ||tau_full - tau_eq11|| / ||tau_full||.
    pub coriolis_share: f64,
    /// Length of the run [s].
    pub duration_s: f64,
}

/// The figures of `rec` against the demonstration (t, Q) with goal `goal`, for the arm of
/// `model`; `limit` is the torque limit the fit imposed, if any.
pub fn metrics(rec: &Record, model: &Model, t_demo: &[f64], q_demo: &[[f64; 7]], goal: &Vec7, limit: Option<f64>) -> Metrics {
    let dt = rec.t[1] - rec.t[0];
    let n = rec.t.len();
    let err = |k: usize| (Vec7::from(rec.q[k]) - goal).norm();
    let time_to_goal = (0..n).rev().take_while(|&k| err(k) < GOAL_TOL_RAD).last().filter(|&k| k + 1 < n || err(k) < GOAL_TOL_RAD).map(|k| rec.t[k]);
    // "Over the motion": the demonstration's duration, the same window for PSM and DMP.
    let motion_end = ((((t_demo[t_demo.len() - 1] - t_demo[0]) / dt).round() as usize) + 1).min(n);
    let sq: Vec<f64> = rec.tau.iter().map(|t| t.iter().map(|v| v * v).sum()).collect();
    let mut peak = [0.0f64; 7];
    let (mut violations, mut worst) = (0usize, None::<(f64, usize, f64)>);
    for (k, tau) in rec.tau.iter().enumerate() {
        for j in 0..7 {
            peak[j] = peak[j].max(tau[j].abs());
        }
        if let Some(l) = limit {
            let (j, m) = tau.iter().enumerate().map(|(j, v)| (j, v.abs())).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            if m > l + LIMIT_SLACK_NM {
                violations += 1;
                if worst.is_none_or(|w| m - l > w.0) {
                    worst = Some((m - l, j + 1, rec.t[k]));
                }
            }
        }
    }
    let mut data = Data::new(model);
    let ee = |q: &[f64; 7], data: &mut Data| -> Vector3<f64> {
        forward_kinematics(model, data, q).expect("finite");
        frame_pose(model, data, model.payload_frame().expect("payload frame")).pos
    };
    // Sums over the demonstration's frames: squared joint error, largest joint error, squared
    // end-effector error.
    let (mut joint_sq, mut joint_max, mut ee_sq) = (0.0, 0.0f64, 0.0);
    for (l, tl) in t_demo.iter().enumerate() {
        let k = (((tl - t_demo[0]) / dt).round() as usize).min(n - 1);
        for (executed, demonstrated) in rec.q[k].iter().zip(&q_demo[l]) {
            let e = executed - demonstrated;
            joint_sq += e * e;
            joint_max = joint_max.max(e.abs());
        }
        ee_sq += (ee(&rec.q[k], &mut data) - ee(&q_demo[l], &mut data)).norm_squared();
    }
    let jerk: f64 = (1..motion_end).map(|k| (0..7).map(|j| ((rec.qdd_des[k][j] - rec.qdd_des[k - 1][j]) / dt).powi(2)).sum::<f64>()).sum::<f64>() / (motion_end.max(2) - 1) as f64;
    Metrics {
        mean_sq_torque_norm: sq[..motion_end].iter().sum::<f64>() / motion_end as f64,
        peak_abs_torque: peak,
        limit_violations: violations,
        worst_violation: worst,
        limit_held: limit.map(|_| violations == 0),
        saturations: rec.clamps.iter().map(|c| *c as usize).sum(),
        tracking_rms_rad: (joint_sq / (7 * t_demo.len()) as f64).sqrt(),
        tracking_max_rad: joint_max,
        ee_rms_m: (ee_sq / t_demo.len() as f64).sqrt(),
        time_to_goal_s: time_to_goal,
        final_error_rad: err(n - 1),
        jerk_rms: jerk.sqrt(),
        coriolis_share: rec.coriolis_share[..motion_end].iter().sum::<f64>() / motion_end as f64,
        duration_s: rec.t[n - 1],
    }
}
