//! The entry: how long the learned policy takes to enter its first portrait from rest
//! ([`Psm::entry_s`], the controller's ramp `policy::controller::entry_ramp`).
//!
//! A recording cut from a session starts in motion, so its portrait starts at a phase speed the
//! robot, at rest, does not have. The entry ramps the phase speed up from rest over T_e. T_e
//! starts at [`PsmConfig::entry_min_s`]; the entry is run on the learned path (the controller's
//! command, RK4 at 1 ms) and its torque, by our RNEA with the payload, checked against the fit's
//! torque limits (the motors' efforts and the user's limit, less their margins): while a joint
//! goes over, T_e grows by [`GROWTH`] (at most to [`MAX_ENTRY_S`]), so a fit that could not meet
//! the efforts on a fast start slows its entry instead of failing.
use serde::{Deserialize, Serialize};

use crate::phase_space::config::{PsmConfig, MAX_ENTRY_S};
use crate::phase_space::policy::controller::Psm;
use crate::robot::rnea::{rnea, Terms};
use crate::phase_space::policy::rollout::rk4_step;
use crate::robot::{Data, Model};

/// Factor by which T_e grows while the entry's torque exceeds a limit.
pub const GROWTH: f64 = 1.5;
/// Step of the entry's run on the path [s].
const STEP_S: f64 = 0.001;

/// How the entry was chosen (in the fit's report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// T_e [s].
    pub seconds: f64,
    /// The portrait's phase speed at the start, v_0 [rad/s].
    pub start_speed: f64,
    /// The largest |tau_j| / limit_j over the entry at T_e (0 without limits).
    pub worst_ratio: f64,
    /// The joint of that ratio (1-based).
    pub worst_joint: usize,
}

/// T_e for the fitted `psm` under `cfg` (the arm of `model`, payload included).
pub fn entry(model: &Model, data: &mut Data, psm: &Psm, cfg: &PsmConfig) -> Entry {
    let s = &psm.sub_movements[0];
    let v0 = s.pstf.velocity(s.pstf.cuts[0]);
    let lim = cfg.constraints.fit_torque_limits(&model.effort()).unwrap_or([f64::INFINITY; 7]);
    let mut seconds = cfg.entry_min_s.min(MAX_ENTRY_S);
    loop {
        let (ratio, joint) = worst_ratio(model, data, psm, seconds, &lim);
        if ratio <= 1.0 || seconds >= MAX_ENTRY_S || !ratio.is_finite() {
            return Entry { seconds, start_speed: v0, worst_ratio: ratio, worst_joint: joint };
        }
        seconds = (seconds * GROWTH).min(MAX_ENTRY_S);
    }
}

/// The largest |tau_j| / lim_j (and its joint, 1-based) while `psm` with an entry of
/// `entry_s` [s] enters its portrait from rest, on its path.
fn worst_ratio(model: &Model, data: &mut Data, psm: &Psm, entry_s: f64, lim: &[f64; 7]) -> (f64, usize) {
    let policy = Psm { entry_s, ..psm.clone() };
    let mut c = policy.controller();
    let (mut q, mut qd) = policy.start_state();
    let steps = (entry_s / STEP_S).ceil() as usize;
    let (mut worst, mut joint) = (0.0f64, 1);
    for k in 0..=steps {
        let t = k as f64 * STEP_S;
        // The command of this step, without advancing the controller (the step below does).
        let qdd = c.clone().command(t, &q, &qd);
        if let Ok(tau) = rnea(model, data, q.as_slice(), qd.as_slice(), qdd.as_slice(), Terms::FULL) {
            for (j, (v, l)) in tau.iter().zip(lim).enumerate() {
                if v.abs() / l > worst {
                    (worst, joint) = (v.abs() / l, j + 1);
                }
            }
        }
        rk4_step(&mut c, t, &mut q, &mut qd, STEP_S);
    }
    (worst, joint)
}
