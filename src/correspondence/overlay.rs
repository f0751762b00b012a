//! The human's arm placed on the robot, for pictures and 3D views: the demonstration's shoulder,
//! elbow, wrist (and finger) markers mapped into the robot's world frame, and the robot arm's
//! points in the same frame.
//!
//! The map of frame l: `p -> s_l + k R (p - S_l)`, with S_l the human shoulder marker, s_l the
//! robot's shoulder (joint_2's origin) at the correspondence's q_l, R the turn from the
//! demonstration's body frame into world coordinates (the one [`super::targets`] applies to the
//! arm's directions), and one scale k per demonstration: the robot's shoulder-elbow-wrist length
//! (joint_2 -> joint_3 -> joint_5 origins) over the human's mean upper arm plus forearm. The
//! directions of the human's segments are kept exactly; their lengths are the human's,
//! scaled.
use nalgebra::Vector3;

use crate::demo::Demonstration;
use crate::robot::data::Data;
use crate::robot::fk::{forward_kinematics, frame_pose};
use crate::robot::model::Model;

/// Link indices (kinematic order) whose origins are the robot's shoulder (joint_2), elbow
/// (joint_3) and wrist (joint_5).
pub const SHOULDER_ELBOW_WRIST: [usize; 3] = [1, 3, 5];

/// One frame of the human arm in the robot's world frame [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanArm {
    /// Shoulder marker (at the robot's shoulder).
    pub shoulder: Vector3<f64>,
    /// Elbow marker.
    pub elbow: Vector3<f64>,
    /// Wrist marker.
    pub wrist: Vector3<f64>,
    /// Finger marker, where the recording has hand markers.
    pub finger: Option<Vector3<f64>>,
}

impl HumanArm {
    /// The markers in order along the arm.
    pub fn points(&self) -> Vec<Vector3<f64>> {
        let mut p = vec![self.shoulder, self.elbow, self.wrist];
        p.extend(self.finger);
        p
    }
}

/// The robot's points along the arm at q, world frame [m]: the base of the chain (joint_1's
/// origin), every joint's origin in kinematic order, then every fixed frame (gripper base,
/// payload) in the model's order.
pub fn robot_arm(model: &Model, data: &mut Data, q: &[f64; 7]) -> Vec<Vector3<f64>> {
    forward_kinematics(model, data, q).expect("7 finite joint angles");
    let mut p: Vec<Vector3<f64>> = data.link_pose.iter().map(|l| l.pos).collect();
    p.extend((0..model.frames.len()).map(|f| frame_pose(model, data, f).pos));
    p
}

/// The scale k of the map: the robot's shoulder-elbow-wrist length at q = 0 over the human's
/// mean upper arm plus forearm.
pub fn scale(model: &Model, demo: &Demonstration) -> f64 {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, &[0.0; 7]).expect("zeros are finite");
    let [s, e, w] = SHOULDER_ELBOW_WRIST.map(|i| data.link_pose[i].pos);
    let robot = (e - s).norm() + (w - e).norm();
    let n = demo.len() as f64;
    let human = demo.upper_arm().iter().zip(demo.forearm()).map(|(u, f)| u.norm() + f.norm()).sum::<f64>() / n;
    robot / human
}

/// Every frame of `demo` mapped onto the robot whose correspondence is `q` (one row per frame).
pub fn human_on_robot(model: &Model, demo: &Demonstration, q: &[[f64; 7]]) -> Vec<HumanArm> {
    let k = scale(model, demo);
    let r = model.base_pose.rot;
    let mut data = Data::new(model);
    (0..demo.len().min(q.len()))
        .map(|l| {
            forward_kinematics(model, &mut data, &q[l]).expect("finite joint angles");
            let anchor = data.link_pose[SHOULDER_ELBOW_WRIST[0]].pos;
            let s = demo.shoulder[l];
            let map = |p: &Vector3<f64>| anchor + k * (r * (p - s));
            HumanArm {
                shoulder: anchor,
                elbow: map(&demo.elbow[l]),
                wrist: map(&demo.wrist[l]),
                finger: demo.hand.as_ref().map(|h| map(&h.finger[l])),
            }
        })
        .collect()
}
