//! The closed loop in MuJoCo at 1 kHz: every step reads q and qd from MuJoCo, the policy gives
//! the desired joint accelerations (PSM: eq. 9 on the measured state; DMP: its reference tracked
//! with the PSM's own feedback gains), and one computed-torque law turns them into motor torques
//! with our inverse dynamics: full RNEA (Coriolis included) or, as an option, the paper's eq. 11.
//! The motors clamp at their limits and every clamp is counted. The same law for PSM and DMP, so
//! the comparison is fair. The other arm is held at its home pose (gravity compensation and PD).
use nalgebra::Vector3;
use serde::Serialize;

use crate::data::Data;
use crate::dmp::Trajectory;
use crate::error::ModelError;
use crate::fk::{forward_kinematics, frame_pose};
use crate::model::{Arm, Model, Payload};
use crate::phase_space::controller::Controller;
use crate::phase_space::phase::Vec7;
use crate::rnea::{gravity, rnea_full_and_eq11};
use crate::sim::Sim;

/// Something that turns the measured state into desired joint accelerations.
pub trait Policy {
    /// Desired accelerations [rad/s^2] and the reference the policy pulls towards [rad], at time
    /// t [s] and measured state (q, qd).
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7);
    /// Nominal duration [s]: the run goes on until this and the policy's end, then settles.
    fn nominal_end(&self) -> f64;
}

/// The PSM as a policy.
pub struct PsmPolicy<'a> {
    /// The running controller.
    pub controller: Controller<'a>,
    /// The demonstration's duration [s].
    pub duration: f64,
}

impl Policy for PsmPolicy<'_> {
    fn command(&mut self, _t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let a = self.controller.command(q, qd);
        (a, self.controller.reference(q))
    }
    fn nominal_end(&self) -> f64 {
        self.duration
    }
}

/// The DMP as a policy: its reference, tracked with gains (p, d).
pub struct DmpPolicy {
    /// The reference (sampled at `dt`).
    pub reference: Trajectory,
    /// Sample step of the reference [s].
    pub dt: f64,
    /// Stiffness [1/s^2] and damping [1/s] of the tracking (the PSM's p and d).
    pub gains: (f64, f64),
    /// tau [s].
    pub tau: f64,
}

impl Policy for DmpPolicy {
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let k = ((t / self.dt).round() as usize).min(self.reference.t.len() - 1);
        let y = Vec7::from_column_slice(&self.reference.y[k]);
        let yd = Vec7::from_column_slice(&self.reference.yd[k]);
        let ydd = Vec7::from_column_slice(&self.reference.ydd[k]);
        (ydd + (yd - qd) * self.gains.1 + (y - q) * self.gains.0, y)
    }
    fn nominal_end(&self) -> f64 {
        self.tau
    }
}

/// A push: an external force on the arm's payload body for a short time (MuJoCo xfrc_applied).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Push {
    /// Start [s].
    pub at_s: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Force in world coordinates [N].
    pub force: [f64; 3],
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Full inverse dynamics (true) or the paper's eq. 11 without Coriolis.
    pub coriolis: bool,
    /// Run on this long after the policy's nominal end [s] (a DMP learned from a repetition that
    /// ends in motion overshoots its goal and needs ~2.5 s to settle).
    pub settle_s: f64,
    /// A push, if any.
    pub push: Option<Push>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { coriolis: true, settle_s: 3.0, push: None }
    }
}

/// What a run recorded, at every step.
#[derive(Debug, Clone, Default)]
pub struct Record {
    /// Time [s].
    pub t: Vec<f64>,
    /// The policy's reference [rad].
    pub q_ref: Vec<[f64; 7]>,
    /// Executed joint angles [rad] (MuJoCo).
    pub q: Vec<[f64; 7]>,
    /// Applied torques after the motor clamp [N m].
    pub tau: Vec<[f64; 7]>,
    /// Desired accelerations [rad/s^2].
    pub qdd_des: Vec<[f64; 7]>,
    /// ||tau_full - tau_eq11|| / ||tau_full|| at each step.
    pub coriolis_share: Vec<f64>,
    /// Motor clamps at each step (joints clamped).
    pub clamps: Vec<u8>,
}

/// Runs `policy` on `arm` of the YuMi in MuJoCo holding `payload`, from (q0, qd0).
pub fn run(arm: Arm, payload: Payload, policy: &mut dyn Policy, q0: &Vec7, qd0: &Vec7, opts: &RunOptions) -> Result<Record, ModelError> {
    let mut sim = Sim::yumi()?;
    sim.set_payload(arm, payload).expect("valid payload");
    let model = Model::yumi(arm)?.with_payload(payload).expect("valid payload");
    let other = if arm == Arm::Right { Arm::Left } else { Arm::Right };
    let other_model = Model::yumi(other)?;
    let (mut data, mut other_data) = (Data::new(&model), Data::new(&other_model));
    sim.data.reset_keyframe(0).expect("home keyframe");
    sim.set_arm_state(arm, q0.as_slice(), qd0.as_slice()).expect("sized");
    let home = sim.arm_q(other);
    let g_home: [f64; 7] = gravity(&other_model, &mut other_data, &home).expect("finite").try_into().expect("7 joints");
    let effort = model.effort();
    let dt = sim.model().opt().timestep;
    let t_end = policy.nominal_end() + opts.settle_s;
    let steps = (t_end / dt).round() as usize;
    let payload_body = sim.arm(arm).payload_body.expect("payload body");
    let mut rec = Record::default();
    for k in 0..=steps {
        let t = k as f64 * dt;
        let q = Vec7::from(sim.arm_q(arm));
        let qd = Vec7::from(sim.arm_qd(arm));
        let (qdd, q_ref) = policy.command(t, &q, &qd);
        let step = computed_torque(&model, &mut data, &q, &qd, &qdd, opts.coriolis, &effort);
        sim.set_arm_ctrl(arm, step.tau.as_slice()).expect("sized");
        // The other arm holds home.
        let hold = hold_torque(&g_home, &sim.arm_q(other), &sim.arm_qd(other), &home);
        sim.set_arm_ctrl(other, &hold).expect("sized");
        let (tau, full, noc, clamps) = (step.tau, step.full, step.no_coriolis, step.clamps);
        // The push.
        let f = match opts.push {
            Some(p) if t >= p.at_s && t < p.at_s + p.duration_s => p.force,
            _ => [0.0; 3],
        };
        sim.data.xfrc_applied_mut()[payload_body] = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
        rec.t.push(t);
        rec.q.push(q.into());
        rec.q_ref.push(q_ref.into());
        rec.tau.push(tau.into());
        rec.qdd_des.push(qdd.into());
        rec.coriolis_share.push((full - noc).norm() / full.norm().max(1e-12));
        rec.clamps.push(clamps);
        if k < steps {
            sim.data.step();
        }
    }
    Ok(rec)
}

/// One step of the computed-torque law.
#[derive(Debug, Clone, Copy)]
pub struct TorqueStep {
    /// Applied motor torques after the clamp [N m].
    pub tau: Vec7,
    /// Full inverse dynamics `M qdd + c(q, qd) + g` [N m].
    pub full: Vec7,
    /// The paper's eq. 11, `M qdd + g` [N m].
    pub no_coriolis: Vec7,
    /// Joints clamped at their motor limit.
    pub clamps: u8,
}

/// The computed-torque law: the torques for desired accelerations `qdd` at (q, qd) by our RNEA
/// (full, or eq. 11 when `coriolis` is false), clamped at the motors' `effort` [N m]. The same
/// law for every policy. Allocates nothing (`tests/no_allocation.rs`).
pub fn computed_torque(model: &Model, data: &mut Data, q: &Vec7, qd: &Vec7, qdd: &Vec7, coriolis: bool, effort: &[f64]) -> TorqueStep {
    let (mut full, mut no_coriolis) = (Vec7::zeros(), Vec7::zeros());
    rnea_full_and_eq11(model, data, q.as_slice(), qd.as_slice(), qdd.as_slice(), full.as_mut_slice(), no_coriolis.as_mut_slice()).expect("finite state");
    let mut tau = if coriolis { full } else { no_coriolis };
    let mut clamps = 0u8;
    for j in 0..7 {
        if tau[j].abs() > effort[j] {
            tau[j] = tau[j].clamp(-effort[j], effort[j]);
            clamps += 1;
        }
    }
    TorqueStep { tau, full, no_coriolis, clamps }
}

/// Torques that hold an arm at `home` [rad]: `g_home`, its gravity torques there [N m], plus
/// PD (100 /s^2, 20 /s). The held arm stays within micro-radians of home, where g barely
/// changes, and with the YuMi's fixed base it does not act on the moving arm; g is computed once.
pub fn hold_torque(g_home: &[f64; 7], q: &[f64; 7], qd: &[f64; 7], home: &[f64; 7]) -> [f64; 7] {
    std::array::from_fn(|j| g_home[j] + 100.0 * (home[j] - q[j]) - 20.0 * qd[j])
}

/// A run's figures.
#[derive(Debug, Clone, Serialize)]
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
    /// Time at which q came within 0.01 rad of the goal and stayed [s] (null if never).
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
    let time_to_goal = (0..n).rev().take_while(|&k| err(k) < 0.01).last().filter(|&k| k + 1 < n || err(k) < 0.01).map(|k| rec.t[k]);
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
            if m > l + 1e-9 {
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
    let (mut se, mut mx, mut see) = (0.0, 0.0f64, 0.0);
    for (l, tl) in t_demo.iter().enumerate() {
        let k = (((tl - t_demo[0]) / dt).round() as usize).min(n - 1);
        for j in 0..7 {
            let e = rec.q[k][j] - q_demo[l][j];
            se += e * e;
            mx = mx.max(e.abs());
        }
        see += (ee(&rec.q[k], &mut data) - ee(&q_demo[l], &mut data)).norm_squared();
    }
    let jerk: f64 = (1..motion_end).map(|k| (0..7).map(|j| ((rec.qdd_des[k][j] - rec.qdd_des[k - 1][j]) / dt).powi(2)).sum::<f64>()).sum::<f64>() / (motion_end.max(2) - 1) as f64;
    Metrics {
        mean_sq_torque_norm: sq[..motion_end].iter().sum::<f64>() / motion_end as f64,
        peak_abs_torque: peak,
        limit_violations: violations,
        worst_violation: worst,
        limit_held: limit.map(|_| violations == 0),
        saturations: rec.clamps.iter().map(|c| *c as usize).sum(),
        tracking_rms_rad: (se / (7 * t_demo.len()) as f64).sqrt(),
        tracking_max_rad: mx,
        ee_rms_m: (see / t_demo.len() as f64).sqrt(),
        time_to_goal_s: time_to_goal,
        final_error_rad: err(n - 1),
        jerk_rms: jerk.sqrt(),
        coriolis_share: rec.coriolis_share[..motion_end].iter().sum::<f64>() / motion_end as f64,
        duration_s: rec.t[n - 1],
    }
}
