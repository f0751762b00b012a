//! MuJoCo, the judge of the dynamics: the YuMi MJCF loaded through mujoco-rs, with the names
//! of our [`Model`] resolved to MuJoCo indices once at load (docs/conventions.md, item 9), and the
//! payload settable at run time as in our model.
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::DMatrix;

use crate::error::{check_vector, InputError, ModelError};
use crate::robot::model::{Arm, Payload, YUMI_MJCF};

/// MuJoCo indices of one arm, in our kinematic order.
#[derive(Debug, Clone)]
pub struct ArmIndex {
    /// Joint names.
    pub joints: Vec<String>,
    /// Joint ids.
    pub jnt: Vec<usize>,
    /// Address of each joint in `qpos`.
    pub qpos: Vec<usize>,
    /// Address of each joint in `qvel` (and of its dof).
    pub dof: Vec<usize>,
    /// Body id of each link.
    pub bodies: Vec<usize>,
    /// Actuator id of each joint's motor.
    pub actuators: Vec<usize>,
    /// Body id of the payload.
    pub payload_body: Option<usize>,
}

/// A MuJoCo model and its data, owned together.
pub struct Sim {
    /// The MJCF file.
    pub path: PathBuf,
    /// MuJoCo's data, owning its model.
    pub data: MjData<Box<MjModel>>,
    arms: Vec<(Arm, ArmIndex)>,
    /// The joint springs and damping of a hold under way ([`Sim::hold_joints`]) as they were
    /// before it, to restore at its release.
    held: Option<(Arm, Springs)>,
}

/// One arm's joint stiffness [N m/rad], spring pose [rad] and damping [N m s/rad].
#[derive(Debug, Clone, Copy)]
struct Springs {
    stiffness: [f64; 7],
    pose: [f64; 7],
    damping: [f64; 7],
}

impl Sim {
    /// Loads the shipped YuMi MJCF and resolves both arms.
    pub fn yumi() -> Result<Sim, ModelError> {
        Sim::load(YUMI_MJCF, &[Arm::Right, Arm::Left])
    }

    /// Loads the MJCF at `path`, resolving the joints, links, motors and payload of `arms`.
    pub fn load(path: impl AsRef<Path>, arms: &[Arm]) -> Result<Sim, ModelError> {
        let path = path.as_ref().to_path_buf();
        if !path.is_file() {
            return Err(ModelError::Io {
                path: path.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            });
        }
        let model = MjModel::from_xml(&path)
            .map_err(|e| ModelError::MujocoLoad { path: path.clone(), message: e.to_string() })?;
        Sim::resolved(model, path, arms)
    }

    fn resolved(model: MjModel, path: PathBuf, arms: &[Arm]) -> Result<Sim, ModelError> {
        let mut resolved = Vec::new();
        for &arm in arms {
            resolved.push((arm, resolve(&model, &path, arm)?));
        }
        let data = MjData::new(Box::new(model));
        Ok(Sim { path, data, arms: resolved, held: None })
    }

    /// Loads MJCF text (`name` stands for it in errors), resolving `arms`.
    pub fn from_mjcf_str(xml: &str, name: &str, arms: &[Arm]) -> Result<Sim, ModelError> {
        let path = PathBuf::from(name);
        let model = MjModel::from_xml_string(xml)
            .map_err(|e| ModelError::MujocoLoad { path: path.clone(), message: e.to_string() })?;
        Sim::resolved(model, path, arms)
    }

    /// The indices of `arm`.
    pub fn arm(&self, arm: Arm) -> &ArmIndex {
        &self.arms.iter().find(|(a, _)| *a == arm).expect("arm resolved at load").1
    }

    /// The MuJoCo model.
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// Sets the payload held by `arm`: mass at the payload body, inertia of the solid sphere,
    /// then `mj_setConst` so derived constants follow.
    pub fn set_payload(&mut self, arm: Arm, payload: Payload) -> Result<(), InputError> {
        payload.validate()?;
        let body = self.payload_body(arm)?;
        let i = payload.inertia();
        // SAFETY: only values of existing bodies change; no size, index or address does.
        let m = unsafe { self.data.model_mut() };
        m.body_mass_mut()[body] = payload.mass;
        m.body_inertia_mut()[body] = [i.rot[(0, 0)], i.rot[(1, 1)], i.rot[(2, 2)]];
        m.body_ipos_mut()[body] = [0.0; 3];
        m.body_iquat_mut()[body] = [1.0, 0.0, 0.0, 0.0];
        self.data.set_const();
        Ok(())
    }

    /// Sets the rotor armature of `arm`'s joints [kg m^2] (7 entries).
    pub fn set_armature(&mut self, arm: Arm, armature: &[f64]) -> Result<(), InputError> {
        check_vector("armature", armature, 7)?;
        let dofs = self.arm(arm).dof.clone();
        // SAFETY: values only.
        let m = unsafe { self.data.model_mut() };
        for (k, &d) in dofs.iter().enumerate() {
            m.dof_armature_mut()[d] = armature[k];
        }
        self.data.set_const();
        Ok(())
    }

    /// The body id of `arm`'s payload; an error when the MJCF has none.
    fn payload_body(&self, arm: Arm) -> Result<usize, InputError> {
        self.arm(arm)
            .payload_body
            .ok_or_else(|| InputError::UnknownName { kind: "body", name: format!("payload_{}", arm.suffix()) })
    }

    /// Adds joint effects the URDF does not hold to `arm`'s joints (7 entries each, kinematic
    /// order): viscous damping [N m s/rad] and rotor armature [kg m^2] on top of the model's,
    /// Coulomb friction (`frictionloss`) [N m] in place of the model's. A negative or non-finite
    /// entry is an error naming it.
    pub fn add_joint_effects(
        &mut self,
        arm: Arm,
        damping: &[f64],
        frictionloss: &[f64],
        armature: &[f64],
    ) -> Result<(), InputError> {
        for (name, v) in [("damping", damping), ("frictionloss", frictionloss), ("armature", armature)] {
            check_vector(name, v, 7)?;
            non_negative(name, v)?;
        }
        let dofs = self.arm(arm).dof.clone();
        // SAFETY: values only.
        let m = unsafe { self.data.model_mut() };
        for (k, &d) in dofs.iter().enumerate() {
            m.dof_damping_mut()[d] += damping[k];
            m.dof_frictionloss_mut()[d] = frictionloss[k];
            m.dof_armature_mut()[d] += armature[k];
        }
        self.data.set_const();
        Ok(())
    }

    /// Scales link `k` of `arm` (kinematic order, 0-based): its mass and its principal inertias by
    /// `factor` (> 0: the inertia stays positive definite and meets the triangle inequality, a
    /// uniform change of density), and moves its centre of mass by `shift` [m] in the body's
    /// frame (the inertia about the centre of mass kept). An invalid factor or shift is an error.
    pub fn scale_link(&mut self, arm: Arm, k: usize, factor: f64, shift: [f64; 3]) -> Result<(), InputError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(InputError::OutOfRange {
                name: "link mass factor",
                value: factor,
                message: "must be finite and > 0".into(),
            });
        }
        check_vector("link centre-of-mass shift", &shift, 3)?;
        let body = *self.arm(arm).bodies.get(k).ok_or(InputError::OutOfRange {
            name: "link index",
            value: k as f64,
            message: "an arm has 7 links (0-6)".into(),
        })?;
        // SAFETY: values of an existing body only.
        let m = unsafe { self.data.model_mut() };
        m.body_mass_mut()[body] *= factor;
        for i in &mut m.body_inertia_mut()[body] {
            *i *= factor;
        }
        for (p, s) in m.body_ipos_mut()[body].iter_mut().zip(shift) {
            *p += s;
        }
        self.data.set_const();
        Ok(())
    }

    /// Moves the centre of mass of `arm`'s payload by `shift` [m] in the payload body's frame
    /// (after [`Sim::set_payload`], which puts it at the body's origin).
    pub fn shift_payload_com(&mut self, arm: Arm, shift: [f64; 3]) -> Result<(), InputError> {
        check_vector("payload centre-of-mass shift", &shift, 3)?;
        let body = self.payload_body(arm)?;
        // SAFETY: values of an existing body only.
        let m = unsafe { self.data.model_mut() };
        for (p, s) in m.body_ipos_mut()[body].iter_mut().zip(shift) {
            *p += s;
        }
        self.data.set_const();
        Ok(())
    }

    /// Scales the motor limits of `arm` (MuJoCo's `ctrlrange` and `forcerange`, +-effort in the
    /// committed model) by `factor` (> 0): the plant's motors, which the controller's clamp at
    /// its own efforts does not know.
    pub fn scale_motor_limits(&mut self, arm: Arm, factor: f64) -> Result<(), InputError> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(InputError::OutOfRange {
                name: "motor limit factor",
                value: factor,
                message: "must be finite and > 0".into(),
            });
        }
        let act: [usize; 7] = std::array::from_fn(|k| self.arm(arm).actuators[k]);
        // SAFETY: values only.
        let m = unsafe { self.data.model_mut() };
        for a in act {
            for r in &mut m.actuator_ctrlrange_mut()[a] {
                *r *= factor;
            }
            for r in &mut m.actuator_forcerange_mut()[a] {
                *r *= factor;
            }
        }
        Ok(())
    }

    /// The force `arm`'s motors applied at the last step [N m] (MuJoCo's `actuator_force`, after
    /// its `forcerange`).
    pub fn arm_actuator_force(&self, arm: Arm) -> [f64; 7] {
        let idx = self.arm(arm);
        std::array::from_fn(|k| self.data.actuator_force()[idx.actuators[k]])
    }

    /// Writes `q` [rad] and `qd` [rad/s] (7 each, kinematic order) of `arm` into qpos, qvel.
    pub fn set_arm_state(&mut self, arm: Arm, q: &[f64], qd: &[f64]) -> Result<(), InputError> {
        check_vector("q", q, 7)?;
        check_vector("qd", qd, 7)?;
        self.set_arm_q(arm, q)?;
        let dofs = self.arm(arm).dof.clone();
        for (&d, &v) in dofs.iter().zip(qd) {
            self.data.qvel_mut()[d] = v;
        }
        Ok(())
    }

    /// Writes `q` [rad] (7, kinematic order) of `arm` into qpos; velocities untouched.
    pub fn set_arm_q(&mut self, arm: Arm, q: &[f64]) -> Result<(), InputError> {
        check_vector("q", q, 7)?;
        let idx = self.arm(arm).qpos.clone();
        for (k, &a) in idx.iter().enumerate() {
            self.data.qpos_mut()[a] = q[k];
        }
        Ok(())
    }

    /// `arm`'s joint angles [rad] from qpos.
    pub fn arm_q(&self, arm: Arm) -> [f64; 7] {
        let idx = self.arm(arm);
        std::array::from_fn(|k| self.data.qpos()[idx.qpos[k]])
    }

    /// `arm`'s joint velocities [rad/s] from qvel.
    pub fn arm_qd(&self, arm: Arm) -> [f64; 7] {
        let idx = self.arm(arm);
        std::array::from_fn(|k| self.data.qvel()[idx.dof[k]])
    }

    /// MuJoCo's inverse dynamics (`mj_inverse`) for `arm` at (q, qd, qdd), the other arm at
    /// rest where it is: qfrc_inverse at `arm`'s dofs [N m].
    pub fn inverse(&mut self, arm: Arm, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<[f64; 7], InputError> {
        check_vector("qdd", qdd, 7)?;
        self.set_arm_state(arm, q, qd)?;
        let idx = self.arm(arm).clone();
        for (&dof, &a) in idx.dof.iter().zip(qdd) {
            self.data.qacc_mut()[dof] = a;
        }
        self.data.inverse();
        Ok(std::array::from_fn(|k| self.data.qfrc_inverse()[idx.dof[k]]))
    }

    /// MuJoCo's mass matrix (`mj_fullM`) restricted to `arm`'s dofs, at `arm`'s q.
    pub fn mass_matrix(&mut self, arm: Arm, q: &[f64]) -> Result<DMatrix<f64>, InputError> {
        self.set_arm_state(arm, q, &[0.0; 7])?;
        self.data.forward();
        let nv = self.model().ffi().nv as usize;
        let mut full = vec![0.0; nv * nv];
        self.data.full_m(&mut full).expect("buffer is nv x nv");
        let idx = self.arm(arm);
        Ok(DMatrix::from_fn(7, 7, |r, c| full[idx.dof[r] * nv + idx.dof[c]]))
    }

    /// Sets the motor commands of `arm` [N m] (7 entries); MuJoCo clamps at the ctrlrange.
    pub fn set_arm_ctrl(&mut self, arm: Arm, tau: &[f64]) -> Result<(), InputError> {
        check_vector("tau", tau, 7)?;
        // Indices copied, not the index cloned: this runs every control step and allocates nothing.
        let act: [usize; 7] = std::array::from_fn(|k| self.arm(arm).actuators[k]);
        for k in 0..7 {
            self.data.ctrl_mut()[act[k]] = tau[k];
        }
        Ok(())
    }

    /// Holds `arm`'s joints with springs to `pose` [rad] of stiffness `k` [N m/rad] and added
    /// viscous damping `d` [N m s/rad] (MuJoCo's joint springs and damping: its Euler step
    /// integrates the damping implicitly, so a stiff hold stays stable), until
    /// [`Sim::release_joints`]; the joints' own springs and damping are kept to restore then.
    pub fn hold_joints(&mut self, arm: Arm, pose: &[f64], k: &[f64], d: &[f64]) -> Result<(), InputError> {
        for (name, v) in [("hold pose", pose), ("hold stiffness", k), ("hold damping", d)] {
            check_vector(name, v, 7)?;
        }
        non_negative("hold stiffness", k)?;
        non_negative("hold damping", d)?;
        self.release_joints();
        let (jnt, qpos, dof) = self.spring_indices(arm);
        // SAFETY: values only.
        let m = unsafe { self.data.model_mut() };
        let saved = Springs {
            stiffness: jnt.map(|j| m.jnt_stiffness()[j]),
            pose: qpos.map(|a| m.qpos_spring()[a]),
            damping: dof.map(|a| m.dof_damping()[a]),
        };
        for i in 0..7 {
            m.jnt_stiffness_mut()[jnt[i]] = k[i];
            m.qpos_spring_mut()[qpos[i]] = pose[i];
            m.dof_damping_mut()[dof[i]] = saved.damping[i] + d[i];
        }
        self.held = Some((arm, saved));
        Ok(())
    }

    /// Ends a hold ([`Sim::hold_joints`]): the joints' own springs and damping, exactly as before
    /// it. Nothing when no hold is under way.
    pub fn release_joints(&mut self) {
        let Some((arm, saved)) = self.held.take() else { return };
        let (jnt, qpos, dof) = self.spring_indices(arm);
        // SAFETY: values only.
        let m = unsafe { self.data.model_mut() };
        for i in 0..7 {
            m.jnt_stiffness_mut()[jnt[i]] = saved.stiffness[i];
            m.qpos_spring_mut()[qpos[i]] = saved.pose[i];
            m.dof_damping_mut()[dof[i]] = saved.damping[i];
        }
    }

    /// `arm`'s joint ids, qpos addresses and dof addresses, copied (a hold allocates nothing).
    fn spring_indices(&self, arm: Arm) -> ([usize; 7], [usize; 7], [usize; 7]) {
        let idx = self.arm(arm);
        (std::array::from_fn(|i| idx.jnt[i]), std::array::from_fn(|i| idx.qpos[i]), std::array::from_fn(|i| idx.dof[i]))
    }

    /// Number of active contacts after the last forward pass.
    pub fn contacts(&self) -> usize {
        self.data.ffi().ncon as usize
    }
}

/// An error naming `name` when an entry of `v` (checked finite by `check_vector`) is negative.
fn non_negative(name: &'static str, v: &[f64]) -> Result<(), InputError> {
    match v.iter().position(|x| *x < 0.0) {
        Some(k) => Err(InputError::OutOfRange {
            name,
            value: v[k],
            message: format!("entry {} (joint {} in kinematic order) must be >= 0", k, k + 1),
        }),
        None => Ok(()),
    }
}

fn resolve(model: &MjModel, path: &Path, arm: Arm) -> Result<ArmIndex, ModelError> {
    let missing = |kind: &'static str, name: &str| ModelError::MjcfMissing {
        path: path.to_path_buf(),
        kind,
        name: name.to_string(),
    };
    let joints: Vec<String> = arm.joint_names().to_vec();
    let mut idx = ArmIndex {
        joints: joints.clone(),
        jnt: vec![],
        qpos: vec![],
        dof: vec![],
        bodies: vec![],
        actuators: vec![],
        payload_body: None,
    };
    for j in &joints {
        let jid = model.name_to_id(MjtObjBase::mjOBJ_JOINT, j).ok_or_else(|| missing("joint", j))?;
        idx.jnt.push(jid);
        idx.qpos.push(model.jnt_qposadr()[jid] as usize);
        idx.dof.push(model.jnt_dofadr()[jid] as usize);
        idx.bodies.push(model.jnt_bodyid()[jid] as usize);
        let motor = format!("{j}_motor");
        let aid = model.name_to_id(MjtObjBase::mjOBJ_ACTUATOR, &motor).ok_or_else(|| missing("actuator", &motor))?;
        idx.actuators.push(aid);
    }
    let payload = format!("payload_{}", arm.suffix());
    idx.payload_body =
        Some(model.name_to_id(MjtObjBase::mjOBJ_BODY, &payload).ok_or_else(|| missing("body", &payload))?);
    Ok(idx)
}
