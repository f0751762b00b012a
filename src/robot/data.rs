//! The workspace the algorithms write into: built once per [`Model`], reused on every call,
//! so that no algorithm allocates after construction (docs/conventions.md, items 1 and 8).
use nalgebra::{DMatrix, Matrix6xX};

use crate::robot::model::Model;
use crate::robot::spatial::{ForceVector, Inertia, MotionVector, Pose};

/// Buffers for one model. Fields are valid after the algorithm that fills them has run.
#[derive(Debug, Clone)]
pub struct Data {
    /// Pose of each link frame in the world (filled by FK) (`nv`).
    pub link_pose: Vec<Pose>,
    /// Pose of each link frame in its parent's frame at the current q (filled by FK) (`nv`).
    pub rel_pose: Vec<Pose>,
    /// Spatial velocity of each link, link coordinates (RNEA) (`nv`).
    pub v: Vec<MotionVector>,
    /// Spatial acceleration of each link, link coordinates, gravity included as a base
    /// acceleration when asked (RNEA) (`nv`).
    pub a: Vec<MotionVector>,
    /// Spatial force each link receives from its parent, link coordinates (RNEA) (`nv`).
    pub f: Vec<ForceVector>,
    /// Joint torques [N m] (RNEA output) (`nv`).
    pub tau: Vec<f64>,
    /// Composite rigid-body inertia of each subtree, link coordinates (CRBA) (`nv`).
    pub composite: Vec<Inertia>,
    /// Joint-space mass matrix M(q) [kg m^2] (CRBA output) (`nv x nv`).
    pub mass_matrix: DMatrix<f64>,
    /// Geometric Jacobian, rows: linear velocity of the point [m/s], then angular velocity
    /// [rad/s], world coordinates (`6 x nv`).
    pub jacobian: Matrix6xX<f64>,
    /// Scratch: a zero vector of length `nv`.
    pub(crate) zeros: Vec<f64>,
    /// Scratch: the accelerations and forces of eq. 11's pass beside the full one
    /// (`rnea::rnea_full_and_eq11`) (`nv` each).
    pub(crate) eq11_a: Vec<MotionVector>,
    pub(crate) eq11_f: Vec<ForceVector>,
}

impl Data {
    /// Buffers sized for `model`.
    pub fn new(model: &Model) -> Data {
        let nv = model.nv();
        Data {
            link_pose: vec![Pose::identity(); nv],
            rel_pose: vec![Pose::identity(); nv],
            v: vec![MotionVector::zero(); nv],
            a: vec![MotionVector::zero(); nv],
            f: vec![ForceVector::default(); nv],
            tau: vec![0.0; nv],
            composite: vec![Inertia::zero(); nv],
            mass_matrix: DMatrix::zeros(nv, nv),
            jacobian: Matrix6xX::zeros(nv),
            zeros: vec![0.0; nv],
            eq11_a: vec![MotionVector::zero(); nv],
            eq11_f: vec![ForceVector::default(); nv],
        }
    }
}
