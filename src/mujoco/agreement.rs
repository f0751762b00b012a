//! The compiled MJCF against our model: every quantity both hold.
use mujoco_rs::wrappers::mj_model::MjModel;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use super::sim::Sim;
use crate::error::ModelError;
use crate::robot::model::{Arm, Model};
use crate::robot::spatial::{Inertia, Pose};

/// The compiled MJCF against our model of `arm`: joint names and order, axes, body placements,
/// joint limits, motor ranges, masses, centres of mass and inertias (fixed attachments folded
/// into their link, as our model does, so that payload and gripper are covered).
pub fn mjcf_agreement(sim: &Sim, arm: Arm, model: &Model, tolerance: f64) -> Result<f64, ModelError> {
    let m = sim.model();
    let idx = sim.arm(arm);
    let path = sim.path.clone();
    let mut worst = 0.0f64;
    let mut check = |element: &str, quantity: &str, ours: &[f64], theirs: &[f64]| -> Result<(), ModelError> {
        let e = ours.iter().zip(theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        if e.is_nan() || e > tolerance || ours.len() != theirs.len() {
            return Err(ModelError::Disagree {
                path: path.clone(),
                element: element.into(),
                quantity: quantity.into(),
                urdf: format!("{ours:?}"),
                mjcf: format!("{theirs:?}"),
            });
        }
        worst = worst.max(e);
        Ok(())
    };
    // Order: MuJoCo's dofs of this arm must come in our kinematic order.
    let dofs = &idx.dof;
    if dofs.windows(2).any(|w| w[1] != w[0] + 1) {
        return Err(ModelError::Disagree {
            path: path.clone(),
            element: format!("{arm} arm"),
            quantity: "joint order".into(),
            urdf: format!("{:?}", model.joints.iter().map(|j| &j.name).collect::<Vec<_>>()),
            mjcf: format!("dof addresses {dofs:?}"),
        });
    }
    for (i, j) in model.joints.iter().enumerate() {
        let jid =
            m.name_to_id(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_JOINT, &j.name).expect("resolved at load");
        let b = idx.bodies[i];
        if m.id_to_name(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, b) != Some(j.link.as_str()) {
            return Err(ModelError::Disagree {
                path: path.clone(),
                element: j.name.clone(),
                quantity: "child link".into(),
                urdf: j.link.clone(),
                mjcf: format!("{:?}", m.id_to_name(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, b)),
            });
        }
        check(&j.name, "axis", model.axis[i].as_slice(), &m.jnt_axis()[jid])?;
        check(&j.name, "range [rad]", &[j.lower, j.upper], &m.jnt_range()[jid])?;
        check(&j.name, "damping", &[j.damping], &[m.dof_damping()[idx.dof[i]]])?;
        check(&j.name, "armature", &[model.armature[i]], &[m.dof_armature()[idx.dof[i]]])?;
        let a = idx.actuators[i];
        check(&j.name, "motor ctrlrange [N m]", &[-j.effort, j.effort], &m.actuator_ctrlrange()[a])?;
        check(&j.name, "motor forcerange [N m]", &[-j.effort, j.effort], &m.actuator_forcerange()[a])?;
        // Placement: body pose in its parent, composed up to the previous movable link (or base).
        let stop = if i == 0 { None } else { Some(idx.bodies[i - 1]) };
        let pose = placement(m, b, stop, &model.base_link);
        let ours = model.placement[i];
        check(&j.name, "origin xyz [m]", ours.pos.as_slice(), pose.pos.as_slice())?;
        check(&j.name, "origin rotation", ours.rot.as_slice(), pose.rot.as_slice())?;
        let total = lumped_inertia(m, b);
        let mine = model.body_inertia(i);
        check(&j.link, "mass [kg]", &[mine.mass], &[total.mass])?;
        check(&j.link, "centre of mass [m]", mine.com.as_slice(), total.com.as_slice())?;
        check(&j.link, "inertia [kg m^2]", mine.rot.as_slice(), total.rot.as_slice())?;
    }
    Ok(worst)
}

/// A rotation from MuJoCo's quaternion (w, x, y, z).
fn rotation(q: [f64; 4]) -> Matrix3<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])).to_rotation_matrix().into_inner()
}

/// Body `b`'s pose in its parent body.
fn pose_of_body(m: &MjModel, b: usize) -> Pose {
    Pose { rot: rotation(m.body_quat()[b]), pos: Vector3::from(m.body_pos()[b]) }
}

/// Body `b`'s own inertia in its frame.
fn inertia_of_body(m: &MjModel, b: usize) -> Inertia {
    let r = rotation(m.body_iquat()[b]);
    Inertia {
        mass: m.body_mass()[b],
        com: Vector3::from(m.body_ipos()[b]),
        rot: r * Matrix3::from_diagonal(&Vector3::from(m.body_inertia()[b])) * r.transpose(),
    }
}

/// Body `b`'s pose composed up its parents to `stop` (the previous movable link; none: the
/// world), the body named `base_link` or the world, whichever comes first.
fn placement(m: &MjModel, b: usize, stop: Option<usize>, base_link: &str) -> Pose {
    let parent = m.body_parentid();
    let base = m.name_to_id(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, base_link);
    let mut pose = pose_of_body(m, b);
    let mut p = parent[b] as usize;
    while Some(p) != stop && p != 0 && base != Some(p) {
        pose = pose_of_body(m, p).compose(&pose);
        p = parent[p] as usize;
    }
    pose
}

/// Body `b`'s inertia with every jointless body below it lumped in, in `b`'s frame (what a URDF
/// link is when fixed joints are merged).
fn lumped_inertia(m: &MjModel, b: usize) -> Inertia {
    let (nbody, parent) = (m.ffi().nbody as usize, m.body_parentid());
    let mut total = inertia_of_body(m, b);
    let mut stack = vec![(b, Pose::identity())];
    while let Some((pb, pp)) = stack.pop() {
        for (c, &pc) in parent.iter().enumerate().take(nbody) {
            if pc as usize == pb && c != pb && m.body_jntnum()[c] == 0 {
                let cp = pp.compose(&pose_of_body(m, c));
                total = total.combine(&inertia_of_body(m, c).to_parent(&cp));
                stack.push((c, cp));
            }
        }
    }
    total
}
