//! What a run needs, built once per case: MuJoCo's YuMi (the plant), the controller's model of
//! the moving arm (the URDF's, with the payload it believes), our model of the other arm, and the
//! interface between controller and robot. On the ideal rig ([`Rig::yumi`]) plant and model are
//! the same; [`Rig::drawn`] builds the rig of one plant draw ([`super::plant`]).
use super::interface::Interface;
use super::plant::Draw;
use crate::error::ModelError;
use crate::mujoco::mjcf::{mjcf_from_urdf_file, MjcfOptions};
use crate::mujoco::sim::Sim;
use crate::robot::{Arm, Model, Payload};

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
    /// The controller's cycle and what it reads (ideal: every step, the exact state).
    pub interface: Interface,
}

impl Rig {
    /// The YuMi with `payload` on `arm`; an invalid payload is an error naming it.
    pub fn yumi(arm: Arm, payload: Payload) -> Result<Rig, ModelError> {
        Rig::with_sim(Sim::yumi()?, arm, payload, payload)
    }

    /// `sim` with `payload` on `arm`, beside our models of both arms (the URDF's; the moving
    /// arm's with the `believed` payload), on the ideal interface.
    fn with_sim(mut sim: Sim, arm: Arm, payload: Payload, believed: Payload) -> Result<Rig, ModelError> {
        sim.set_payload(arm, payload).map_err(bad_payload("payload"))?;
        let what = if believed == payload { "payload" } else { "believed payload" };
        let model = controller_model(arm, believed, what)?;
        let other_model = Model::yumi(arm.other())?;
        Ok(Rig { arm, sim, model, other_model, interface: Interface::ideal() })
    }

    /// The rig of one plant draw: MuJoCo's YuMi with `payload` on `arm` and the draw's joint
    /// effects, link errors, payload centre of mass and motor limits (MuJoCo only); the
    /// controller's model is the URDF's with the payload it believes (the draw's fraction of
    /// `payload`, or `believed` when given); the draw's interface. A value MuJoCo or the model
    /// refuses is an error naming it.
    pub fn drawn(arm: Arm, payload: Payload, believed: Option<Payload>, draw: &Draw) -> Result<Rig, ModelError> {
        let bad = bad_payload("plant draw");
        draw.interface.validate().map_err(&bad)?;
        let believed = believed.unwrap_or(Payload { mass: payload.mass * draw.payload_belief, ..payload });
        let mut rig = Rig::with_sim(Sim::yumi()?, arm, payload, believed)?;
        let sim = &mut rig.sim;
        sim.add_joint_effects(arm, &draw.damping_nms, &draw.frictionloss_nm, &draw.armature_kgm2).map_err(&bad)?;
        for k in 0..7 {
            sim.scale_link(arm, k, draw.mass_factor[k], draw.com_shift_m[k]).map_err(&bad)?;
        }
        sim.shift_payload_com(arm, draw.payload_com_shift_m).map_err(&bad)?;
        sim.scale_motor_limits(arm, draw.motor_limit).map_err(&bad)?;
        Ok(Rig { interface: draw.interface, ..rig })
    }

    /// The same rig on a plant the controller does not know: MuJoCo's YuMi written from the URDF
    /// with `plant`'s joint options (extra damping, friction, armature), while our model (the
    /// controller's) keeps the URDF's. With default options the plant is the committed model.
    pub fn on_plant(arm: Arm, payload: Payload, plant: &MjcfOptions) -> Result<Rig, ModelError> {
        let xml = mjcf_from_urdf_file(std::path::Path::new(crate::robot::model::YUMI_URDF), plant)?;
        let sim = Sim::from_mjcf_str(&xml, "the YuMi MJCF with plant options", &Arm::BOTH)?;
        Rig::with_sim(sim, arm, payload, payload)
    }

    /// The same rig with the controller believing the payload is `believed` while MuJoCo keeps
    /// the true one: a payload it does not know (`Payload::none()`) or misjudges. Told the truth,
    /// the rig is what it was.
    pub fn believing(self, believed: Payload) -> Result<Rig, ModelError> {
        Ok(Rig { model: controller_model(self.arm, believed, "believed payload")?, ..self })
    }
}

/// Our model of `arm` with `payload`, the one every rig's controller has (what a fit made outside
/// a rig must use to be the rig's fit); a bad payload is an error naming it as `what`.
pub fn controller_model(arm: Arm, payload: Payload, what: &'static str) -> Result<Model, ModelError> {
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
