//! The robot as the learner sees it: spatial algebra, the YuMi arm model built from its URDF
//! ([`model`], read by the [`urdf`] adapter), the
//! workspace the algorithms write into, and the rigid-body algorithms (forward kinematics,
//! Jacobians, the mass matrix by CRBA, inverse dynamics by RNEA).
//!
//! Owns: everything about one serial arm's kinematics and dynamics. Uses: `error` only; nothing
//! here knows MuJoCo, demonstrations or controllers.
pub mod at_pose;
pub mod crba;
pub mod data;
pub mod fk;
pub mod jacobian;
pub mod model;
pub mod rnea;
pub mod spatial;
pub mod urdf;

/// A joint-space vector of one YuMi arm (7 joints, kinematic order).
pub type Vec7 = nalgebra::SVector<f64, 7>;
/// A 7 x 7 joint-space matrix.
pub type Mat7 = nalgebra::SMatrix<f64, 7, 7>;

pub use data::Data;
pub use model::{Arm, Model, Payload};
