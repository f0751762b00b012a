//! The directions eq. 1 and the hand's solve compare: the human's, per frame ([`targets`]), and
//! the robot's at q (its elbow and wrist axes, its hand frame), with the angles between them.
use nalgebra::Vector3;

use crate::demo::{Demonstration, HandAxes};
use crate::robot::data::Data;
use crate::robot::model::Model;

/// Index of the elbow axis (joint_7, the 3rd in kinematic order).
pub const ELBOW_AXIS: usize = 2;
/// Index of the wrist axis (joint_4, the 5th in kinematic order).
pub const WRIST_AXIS: usize = 4;
/// The link whose frame is the robot's hand (link 7, the flange; index in kinematic order).
pub(super) const HAND_LINK: usize = 6;

/// Unit target directions of one frame, in the robot's world coordinates.
#[derive(Debug, Clone, Copy)]
pub struct Targets {
    /// Upper-arm direction d_e.
    pub elbow: Vector3<f64>,
    /// Forearm direction d_w.
    pub wrist: Vector3<f64>,
    /// The human hand's axes, where recorded.
    pub hand: Option<HandAxes>,
}

/// The targets of every frame: D^e, D^w normalised and turned from the demonstration's body
/// frame into world coordinates (the robot body frame's axes are the world's).
pub fn targets(model: &Model, demo: &Demonstration) -> Vec<Targets> {
    let r = model.base_pose.rot;
    let hand = demo.hand_axes();
    demo.upper_arm()
        .iter()
        .zip(demo.forearm())
        .enumerate()
        .map(|(l, (e, w))| Targets {
            elbow: r * e.normalize(),
            wrist: r * w.normalize(),
            hand: hand.as_ref().map(|h| HandAxes { long: r * h[l].long, across: r * h[l].across }),
        })
        .collect()
}

/// The robot hand's axes at q (needs `data` FK'd at q), in world coordinates: the gripper's
/// approach axis (link 7's z) and the gripper base's y (link 7's -y).
pub fn robot_hand_axes(data: &Data) -> HandAxes {
    let r = data.link_pose[HAND_LINK].rot;
    HandAxes { long: r * Vector3::z(), across: -(r * Vector3::y()) }
}

/// The angle of the rotation between two hand frames [rad]: each frame is (across, long,
/// across x long), orthonormal.
pub fn hand_angle(a: &HandAxes, b: &HandAxes) -> f64 {
    let frame = |h: &HandAxes| nalgebra::Matrix3::from_columns(&[h.across, h.long, h.across.cross(&h.long)]);
    let c = ((frame(a).transpose() * frame(b)).trace() - 1.0) / 2.0;
    c.clamp(-1.0, 1.0).acos()
}

/// The two axes at q (needs `data` FK'd at q): a_e, a_w in world coordinates.
pub(super) fn axes(model: &Model, data: &Data) -> (Vector3<f64>, Vector3<f64>) {
    (data.link_pose[ELBOW_AXIS].rot * model.axis[ELBOW_AXIS], data.link_pose[WRIST_AXIS].rot * model.axis[WRIST_AXIS])
}

/// The angle between two directions [rad].
pub(super) fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}
