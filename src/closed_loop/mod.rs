//! The closed loop in MuJoCo at 1 kHz: every step reads q and qd from MuJoCo, the policy gives
//! the desired joint accelerations (PSM: eq. 9 on the measured state; DMP: its reference tracked
//! with the PSM's own feedback gains), and one computed-torque law turns them into motor torques
//! with our inverse dynamics: full RNEA (Coriolis included) or, as an option, the paper's eq. 11.
//! The motors clamp at their limits and every clamp is counted. The same law for PSM and DMP, so
//! the comparison is fair. The other arm is held at its home pose (gravity compensation and PD).
//!
//! Files: [`policy`] (what runs), [`torque`] (the law), [`metrics`] (a run's figures); here the
//! rig and the loop. Uses `robot`, `mujoco`, `phase_space::policy`, `dmp`.
use serde::Serialize;

pub mod metrics;
pub mod policy;
pub mod torque;

pub use metrics::{metrics, Metrics};
pub use policy::{DmpPolicy, Policy, PsmPolicy};
pub use torque::{computed_torque, hold_torque, TorqueStep};

use crate::error::ModelError;
use crate::mujoco::sim::Sim;
use crate::robot::rnea::gravity;
use crate::robot::{Arm, Data, Model, Payload, Vec7};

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

/// What a run needs, built once per case and reused by every run on it: MuJoCo's YuMi holding
/// the payload on `arm`, our model of that arm with the same payload (the computed-torque law,
/// the metrics), and our model of the other arm (held at home).
pub struct Rig {
    /// The arm that moves.
    pub arm: Arm,
    /// MuJoCo.
    pub sim: Sim,
    /// Our model of `arm`, with the payload.
    pub model: Model,
    /// Our model of the other arm.
    pub other_model: Model,
}

impl Rig {
    /// The YuMi with `payload` on `arm`; an invalid payload is an error naming it.
    pub fn yumi(arm: Arm, payload: Payload) -> Result<Rig, ModelError> {
        let mut sim = Sim::yumi()?;
        let bad_payload = |e: crate::error::InputError| ModelError::BadValue { path: crate::robot::model::YUMI_URDF.into(), element: "payload".into(), message: e.to_string() };
        sim.set_payload(arm, payload).map_err(bad_payload)?;
        let model = Model::yumi(arm)?.with_payload(payload).map_err(bad_payload)?;
        let other_model = Model::yumi(arm.other())?;
        Ok(Rig { arm, sim, model, other_model })
    }
}

/// Runs `policy` on the rig's arm from (q0, qd0), the other arm held at home: MuJoCo is reset to
/// its home keyframe first, so every run on a rig starts alike.
pub fn run(rig: &mut Rig, policy: &mut dyn Policy, q0: &Vec7, qd0: &Vec7, opts: &RunOptions) -> Record {
    let (arm, other) = (rig.arm, rig.arm.other());
    let (model, sim) = (&rig.model, &mut rig.sim);
    let (mut data, mut other_data) = (Data::new(model), Data::new(&rig.other_model));
    sim.data.reset_keyframe(0).expect("home keyframe");
    sim.set_arm_state(arm, q0.as_slice(), qd0.as_slice()).expect("sized");
    let home = sim.arm_q(other);
    let g_home: [f64; 7] = gravity(&rig.other_model, &mut other_data, &home).expect("finite").try_into().expect("7 joints");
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
        let step = computed_torque(model, &mut data, &q, &qd, &qdd, opts.coriolis, &effort);
        sim.set_arm_ctrl(arm, step.tau.as_slice()).expect("sized");
        let hold = hold_torque(&g_home, &sim.arm_q(other), &sim.arm_qd(other), &home);
        sim.set_arm_ctrl(other, &hold).expect("sized");
        let force = opts.push.filter(|p| t >= p.at_s && t < p.at_s + p.duration_s).map_or([0.0; 3], |p| p.force);
        sim.data.xfrc_applied_mut()[payload_body] = [force[0], force[1], force[2], 0.0, 0.0, 0.0];
        rec.t.push(t);
        rec.q.push(q.into());
        rec.q_ref.push(q_ref.into());
        rec.tau.push(step.tau.into());
        rec.qdd_des.push(qdd.into());
        rec.coriolis_share.push((step.full - step.no_coriolis).norm() / step.full.norm().max(1e-12));
        rec.clamps.push(step.clamps);
        if k < steps {
            sim.data.step();
        }
    }
    rec
}
