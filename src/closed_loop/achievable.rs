//! The demonstration's achievable time to goal: how long the demonstrated motion needs on the
//! robot, which starts it at rest, stops at its goal, and has motors of finite effort. A
//! recording cut in mid-motion, or performed faster than the arm's motors allow, cannot be
//! executed in its own time by any controller; its timing is judged against this instead
//! (docs/results.md, "Timing reference").
//!
//! Two physical facts, each computed from the demonstration alone (no controller's figure):
//! - **Rest at both ends.** Where the demonstration moves at path speed `v` [rad/s] at its first
//!   frame (or at its arrival), a start from rest must first gain that speed. At the largest
//!   rate of change of path speed the demonstrator shows anywhere, `a_max` [rad/s^2], the
//!   quickest smooth ramp (a smoothstep in speed, whose peak rate is 1.5 v / T) takes
//!   T = 1.5 v / a_max and falls behind the moving start by T / 2 = 0.75 v / a_max; the same to
//!   stop from `v` at the goal.
//! - **The motors' efforts.** Run uniformly slower by a factor c >= 1, the demonstrated motion
//!   needs `g(q) + (tau(q, qd, qdd) - g(q)) / c^2` (velocity and acceleration terms scale with
//!   1 / c^2); c is the least factor that keeps every joint within its effort (or the run's
//!   torque limit, if lower) at every frame. Times scale with c, the ramps too.
use serde::{Deserialize, Serialize};

use crate::demo::filter::gradient;
use crate::robot::rnea::{gravity, rnea, Terms};
use crate::robot::{Data, Model};

/// The achievable time to goal of a demonstration and its parts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Achievable {
    /// `c (own + start_s + stop_s)` [s].
    pub seconds: f64,
    /// The demonstration's own time to goal [s] (its arrival, from its first frame).
    pub own_s: f64,
    /// The lag of a start from rest at the demonstration's largest path acceleration [s].
    pub start_s: f64,
    /// The same for stopping at the goal [s].
    pub stop_s: f64,
    /// The uniform slowdown the motors need (1: none) [-]; infinite where a pose of the
    /// demonstration cannot be held within the efforts at all.
    pub slowdown: f64,
}

/// The achievable time of the demonstration (t [s], Q [rad]) that arrives at frame `arrival`,
/// on `model` (with its payload) under per-joint efforts lowered to `limit` [N m] if given.
pub fn achievable(model: &Model, t: &[f64], q: &[[f64; 7]], arrival: usize, limit: Option<f64>) -> Achievable {
    let n = q.len().min(t.len());
    let arrival = arrival.min(n.saturating_sub(1));
    let own_s = t[arrival] - t[0];
    if n < 3 {
        return Achievable { seconds: own_s, own_s, start_s: 0.0, stop_s: 0.0, slowdown: 1.0 };
    }
    let qd = derivative(q, t);
    let qdd = derivative(&qd, t);
    let speed: Vec<f64> = qd.iter().map(|v| v.iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    let a_max = gradient(&speed, t)[..=arrival].iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let ramp = |v: f64| if a_max > 0.0 { 0.75 * v / a_max } else { 0.0 };
    let (start_s, stop_s) = (ramp(speed[0]), ramp(speed[arrival]));
    let slowdown = slowdown(model, q, &qd, &qdd, arrival, limit);
    Achievable { seconds: slowdown * (own_s + start_s + stop_s), own_s, start_s, stop_s, slowdown }
}

/// The least c >= 1 with |g_j + (tau_j - g_j) / c^2| <= effort_j at every frame up to `arrival`.
fn slowdown(
    model: &Model,
    q: &[[f64; 7]],
    qd: &[[f64; 7]],
    qdd: &[[f64; 7]],
    arrival: usize,
    limit: Option<f64>,
) -> f64 {
    let mut data = Data::new(model);
    let effort: Vec<f64> = model.effort().into_iter().map(|e| limit.map_or(e, |l| e.min(l))).collect();
    let mut c2 = 1.0f64;
    for k in 0..=arrival {
        let Ok(g) = gravity(model, &mut data, &q[k]).map(|g| g.to_vec()) else { return f64::INFINITY };
        let Ok(tau) = rnea(model, &mut data, &q[k], &qd[k], &qdd[k], Terms::FULL) else { return f64::INFINITY };
        for j in 0..7 {
            let d = tau[j] - g[j];
            // Room left for the motion's own torque in its direction.
            let room = if d > 0.0 { effort[j] - g[j] } else { effort[j] + g[j] };
            if room <= 0.0 {
                return f64::INFINITY;
            }
            c2 = c2.max(d.abs() / room);
        }
    }
    c2.sqrt()
}

/// The time derivative of each joint's column of `x` (`filter::gradient`).
fn derivative(x: &[[f64; 7]], t: &[f64]) -> Vec<[f64; 7]> {
    let mut out = vec![[0.0; 7]; x.len()];
    for j in 0..7 {
        let col: Vec<f64> = x.iter().map(|r| r[j]).collect();
        for (o, v) in out.iter_mut().zip(gradient(&col, t)) {
            o[j] = v;
        }
    }
    out
}
