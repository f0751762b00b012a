//! The offline closed loop: the eq. 9 controller driving a double integrator qdd = command(q, qd)
//! (perfect torque tracking), integrated by RK4. It shows what the policy does before any
//! physics; `closed_loop` runs it in MuJoCo.
use serde::Serialize;

use super::controller::{Controller, Psm};
use crate::robot::Vec7;

/// A sudden change of the state during a rollout (an idealised push: no physics to push).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateJump {
    /// When [s].
    pub at_s: f64,
    /// Added to the joint angles [rad].
    pub dq: Vec7,
    /// Added to the joint velocities [rad/s].
    pub dqd: Vec7,
}

/// A rollout's trajectory and figures.
#[derive(Debug, Clone, Serialize)]
pub struct Rollout {
    /// Time [s].
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<[f64; 7]>,
    /// Time at which the last sub-movement reached its goal [s], if it did.
    pub time_to_goal_s: Option<f64>,
    /// |q - Q_m| at the end [rad].
    pub final_error_rad: f64,
}

/// The start state of a demonstration (t, q): Q_1 and dQ/dt at the first frame (one-sided
/// difference), the state a rollout that imitates it starts from.
pub fn demo_start(t: &[f64], q: &[[f64; 7]]) -> (Vec7, Vec7) {
    let q0 = Vec7::from(q[0]);
    let qd0 = (Vec7::from(q[1]) - q0) / (t[1] - t[0]);
    (q0, qd0)
}

/// RMS joint error [rad] between a rollout and a demonstration compared at the same times
/// (the rollout's sample nearest each demonstration frame; frames after the rollout's end are
/// compared with its last state).
pub fn rms_by_time(r: &Rollout, t: &[f64], q: &[[f64; 7]]) -> f64 {
    let dt = r.t[1] - r.t[0];
    let mut se = 0.0;
    for (l, tl) in t.iter().enumerate() {
        let k = (((tl - t[0]) / dt).round() as usize).min(r.q.len() - 1);
        se += (0..7).map(|i| (r.q[k][i] - q[l][i]).powi(2)).sum::<f64>();
    }
    (se / (7 * t.len()) as f64).sqrt()
}

/// How long a rollout goes on after the goal is reached [s] (the goal PD settles).
pub const SETTLE_S: f64 = 1.0;

/// One RK4 step of qdd = command(t, q, qd) from `t0` over `dt` [s], (q, qd) advanced in place;
/// returns the command at the step's start. The controller's sub-movement switch happens on the
/// first stage (the other stages run on a copy).
pub fn rk4_step(c: &mut Controller, t0: f64, q: &mut Vec7, qd: &mut Vec7, dt: f64) -> Vec7 {
    let (q0, v0) = (*q, *qd);
    let k1 = c.command(t0, &q0, &v0);
    let mut c2 = c.clone();
    let k2 = c2.command(t0 + dt / 2.0, &(q0 + v0 * (dt / 2.0)), &(v0 + k1 * (dt / 2.0)));
    let k3 = c2.command(t0 + dt / 2.0, &(q0 + (v0 + k1 * (dt / 2.0)) * (dt / 2.0)), &(v0 + k2 * (dt / 2.0)));
    let k4 = c2.command(t0 + dt, &(q0 + (v0 + k2 * (dt / 2.0)) * dt), &(v0 + k3 * dt));
    let (v1, v2, v3) = (v0 + k1 * (dt / 2.0), v0 + k2 * (dt / 2.0), v0 + k3 * dt);
    *q += (v0 + v1 * 2.0 + v2 * 2.0 + v3) * (dt / 6.0);
    *qd += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    k1
}

/// Runs `psm` from (q0, qd0) for at most `t_max` seconds at step `dt` [s], stopping
/// [`SETTLE_S`] after the goal is reached.
pub fn rollout(psm: &Psm, q0: Vec7, qd0: Vec7, dt: f64, t_max: f64, push: Option<StateJump>) -> Rollout {
    let mut c = psm.controller();
    let (mut q, mut qd) = (q0, qd0);
    let mut out = Rollout { t: vec![0.0], q: vec![q.into()], time_to_goal_s: None, final_error_rad: 0.0 };
    let steps = (t_max / dt).ceil() as usize;
    let mut pushed = false;
    for k in 1..=steps {
        let t = k as f64 * dt;
        if let Some(p) = push.filter(|p| !pushed && t >= p.at_s) {
            q += p.dq;
            qd += p.dqd;
            pushed = true;
        }
        rk4_step(&mut c, t - dt, &mut q, &mut qd, dt);
        out.t.push(t);
        out.q.push(q.into());
        if c.done() && out.time_to_goal_s.is_none() {
            out.time_to_goal_s = Some(t);
        }
        if out.time_to_goal_s.is_some_and(|tg| t > tg + SETTLE_S) {
            break;
        }
    }
    out.final_error_rad = (psm.goal() - q).norm();
    out
}
