//! Forward kinematics: the pose of every link frame in the world for joint angles q.
//!
//! `oM_i = oM_parent(i) * placement_i * Rot(axis_i, q_i)`, with `oM_base` the base link's pose.
use crate::error::{check_vector, InputError};
use crate::robot::data::Data;
use crate::robot::model::Model;
use crate::robot::spatial::{axis_angle, Pose};
use nalgebra::Matrix3;

/// Fills `data.rel_pose` and `data.link_pose` for joint angles `q` [rad] (`nv`).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<(), InputError> {
    check_vector("q", q, model.nv())?;
    forward_kinematics_unchecked(model, data, q);
    Ok(())
}

/// As [`forward_kinematics`], for callers that have checked `q` already.
pub(crate) fn forward_kinematics_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    relative_poses_unchecked(model, data, q);
    for i in 0..model.nv() {
        let parent = match model.parent[i] {
            Some(p) => data.link_pose[p],
            None => model.base_pose,
        };
        data.link_pose[i] = parent.compose(&data.rel_pose[i]);
    }
}

/// The half of FK the recursive dynamics need: `data.rel_pose` (each link in its parent's frame)
/// for joint angles `q` [rad] (`nv`, checked by the caller); `data.link_pose` is left as it was.
pub(crate) fn relative_poses_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    for ((rel, pl), (axis, &angle)) in data.rel_pose.iter_mut().zip(&model.placement).zip(model.axis.iter().zip(q)) {
        let r: Matrix3<f64> = axis_angle(axis, angle);
        *rel = Pose { rot: pl.rot * r, pos: pl.pos };
    }
}

/// World pose of fixed frame `frame` (gripper base, payload, ...). Needs FK to have run.
pub fn frame_pose(model: &Model, data: &Data, frame: usize) -> Pose {
    let f = &model.frames[frame];
    data.link_pose[f.parent].compose(&f.placement)
}

/// The payload point's world position [m] at `q` [rad] (FK into `data`): the end effector the
/// metrics, the task and the logs follow. A chain without a payload frame gives its last link's
/// origin. An error for a `q` of the wrong size or not finite.
pub fn payload_position(model: &Model, data: &mut Data, q: &[f64]) -> Result<nalgebra::Vector3<f64>, InputError> {
    forward_kinematics(model, data, q)?;
    Ok(match model.payload_frame() {
        Some(f) => frame_pose(model, data, f).pos,
        None => data.link_pose[model.nv() - 1].pos,
    })
}
