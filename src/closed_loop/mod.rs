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

pub use metrics::{metrics, Metrics, GOAL_TOL_RAD};
pub use policy::{DmpPolicy, Policy, PsmPolicy};
pub use torque::{computed_torque, hold_torque, TorqueStep};

use crate::error::ModelError;
use crate::mujoco::mjcf::{mjcf_from_urdf_file, MjcfOptions};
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
    /// The held (other) arm's joint angles [rad] (MuJoCo), so that every body's pose can be
    /// replayed (`mujoco::scene`).
    pub other_q: Vec<[f64; 7]>,
    /// Set when the run diverged and ended early.
    pub diverged: Option<Divergence>,
}

/// When and why a run ended early: its state or its policy's command was no longer finite.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Divergence {
    /// The control step's time [s].
    pub t_s: f64,
    /// What was not finite.
    pub reason: String,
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
        Rig::with_sim(Sim::yumi()?, arm, payload)
    }

    /// `sim` with `payload` on `arm`, beside our models of both arms (the URDF's, with the payload).
    fn with_sim(mut sim: Sim, arm: Arm, payload: Payload) -> Result<Rig, ModelError> {
        sim.set_payload(arm, payload).map_err(bad_payload("payload"))?;
        let model = controller_model(arm, payload, "payload")?;
        let other_model = Model::yumi(arm.other())?;
        Ok(Rig { arm, sim, model, other_model })
    }

    /// The same rig on a plant the controller does not know: MuJoCo's YuMi written from the URDF
    /// with `plant`'s joint options (extra damping, friction, armature), while our model (the
    /// controller's) keeps the URDF's. With default options the plant is the committed model.
    pub fn on_plant(arm: Arm, payload: Payload, plant: &MjcfOptions) -> Result<Rig, ModelError> {
        let xml = mjcf_from_urdf_file(std::path::Path::new(crate::robot::model::YUMI_URDF), plant)?;
        let sim = Sim::from_mjcf_str(&xml, "the YuMi MJCF with plant options", &Arm::BOTH)?;
        Rig::with_sim(sim, arm, payload)
    }

    /// The same rig with the controller believing the payload is `believed` while MuJoCo keeps
    /// the true one: a payload it does not know (`Payload::none()`) or misjudges. Told the truth,
    /// the rig is what it was.
    pub fn believing(self, believed: Payload) -> Result<Rig, ModelError> {
        Ok(Rig { model: controller_model(self.arm, believed, "believed payload")?, ..self })
    }
}

/// Our model of `arm` with `payload` (the controller's); a bad payload is an error naming it as
/// `what`.
fn controller_model(arm: Arm, payload: Payload, what: &'static str) -> Result<Model, ModelError> {
    Model::yumi(arm)?.with_payload(payload).map_err(bad_payload(what))
}

/// A payload (named `what`) that the model or MuJoCo refused, as a model error on the URDF.
fn bad_payload(what: &'static str) -> impl Fn(crate::error::InputError) -> ModelError {
    move |e| ModelError::BadValue {
        path: crate::robot::model::YUMI_URDF.into(),
        element: what.into(),
        message: e.to_string(),
    }
}

/// What one control step measured and commanded.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Measured joint angles [rad].
    pub q: Vec7,
    /// The policy's reference [rad].
    pub q_ref: Vec7,
    /// Desired accelerations [rad/s^2].
    pub qdd: Vec7,
    /// The computed-torque step (applied torques after the clamp, full and eq. 11 torques).
    pub torque: TorqueStep,
    /// The held arm's measured joint angles [rad].
    pub other_q: [f64; 7],
}

/// A run in progress on a rig: the workspaces and the held arm's state, made once so that a
/// control step allocates nothing (`tests/no_allocation.rs`).
pub struct Loop {
    data: Data,
    effort: Vec<f64>,
    home: [f64; 7],
    g_home: [f64; 7],
    payload_body: usize,
}

impl Loop {
    /// Resets MuJoCo to its home keyframe, puts the rig's arm at (q0, qd0) and prepares the hold
    /// of the other arm at home.
    pub fn start(rig: &mut Rig, q0: &Vec7, qd0: &Vec7) -> Loop {
        let (arm, other) = (rig.arm, rig.arm.other());
        let sim = &mut rig.sim;
        sim.data.reset_keyframe(0).expect("home keyframe");
        sim.set_arm_state(arm, q0.as_slice(), qd0.as_slice()).expect("sized");
        let home = sim.arm_q(other);
        let mut other_data = Data::new(&rig.other_model);
        let g_home: [f64; 7] =
            gravity(&rig.other_model, &mut other_data, &home).expect("finite").try_into().expect("7 joints");
        let payload_body = sim.arm(arm).payload_body.expect("payload body");
        Loop { data: Data::new(&rig.model), effort: rig.model.effort(), home, g_home, payload_body }
    }

    /// One control step at time `t` [s]: reads the state from MuJoCo, asks the policy, applies the
    /// computed torques (clamped at the motors), holds the other arm, applies the push if it is on.
    /// MuJoCo is not stepped (the caller does, `rig.sim.data.step()`). An error, and no torque
    /// applied, when the measured state or the policy's command is not finite: the run diverged.
    pub fn step(
        &mut self,
        rig: &mut Rig,
        policy: &mut dyn Policy,
        t: f64,
        opts: &RunOptions,
    ) -> Result<Sample, Divergence> {
        let (arm, other) = (rig.arm, rig.arm.other());
        let sim = &mut rig.sim;
        let q = Vec7::from(sim.arm_q(arm));
        let qd = Vec7::from(sim.arm_qd(arm));
        let (qdd, q_ref) = policy.command(t, &q, &qd);
        let torque = computed_torque(&rig.model, &mut self.data, &q, &qd, &qdd, opts.coriolis, &self.effort)
            .map_err(|e| Divergence { t_s: t, reason: e.to_string() })?;
        sim.set_arm_ctrl(arm, torque.tau.as_slice()).expect("sized");
        let other_q = sim.arm_q(other);
        let hold = hold_torque(&self.g_home, &other_q, &sim.arm_qd(other), &self.home);
        sim.set_arm_ctrl(other, &hold).expect("sized");
        let force = opts.push.filter(|p| t >= p.at_s && t < p.at_s + p.duration_s).map_or([0.0; 3], |p| p.force);
        sim.data.xfrc_applied_mut()[self.payload_body] = [force[0], force[1], force[2], 0.0, 0.0, 0.0];
        Ok(Sample { q, q_ref, qdd, torque, other_q })
    }
}

impl Record {
    fn push(&mut self, t: f64, s: &Sample) {
        self.t.push(t);
        self.q.push(s.q.into());
        self.q_ref.push(s.q_ref.into());
        self.tau.push(s.torque.tau.into());
        self.qdd_des.push(s.qdd.into());
        self.coriolis_share.push((s.torque.full - s.torque.no_coriolis).norm() / s.torque.full.norm().max(1e-12));
        self.clamps.push(s.torque.clamps);
        self.other_q.push(s.other_q);
    }
}

/// Runs `policy` on the rig's arm from (q0, qd0), the other arm held at home, until the policy's
/// nominal end plus `opts.settle_s`: MuJoCo is reset to its home keyframe first, so every run on
/// a rig starts alike. A run that diverges (`Loop::step`'s error) ends there: the record holds the
/// steps before it and [`Record::diverged`] says when and why.
pub fn run(rig: &mut Rig, policy: &mut dyn Policy, q0: &Vec7, qd0: &Vec7, opts: &RunOptions) -> Record {
    let mut lp = Loop::start(rig, q0, qd0);
    let dt = rig.sim.model().opt().timestep;
    let steps = ((policy.nominal_end() + opts.settle_s) / dt).round() as usize;
    let mut rec = Record::default();
    for k in 0..=steps {
        let t = k as f64 * dt;
        let sample = match lp.step(rig, policy, t, opts) {
            Ok(sample) => sample,
            Err(d) => {
                rec.diverged = Some(d);
                break;
            }
        };
        rec.push(t, &sample);
        if k < steps {
            rig.sim.data.step();
        }
    }
    rec
}
