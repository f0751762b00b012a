//! Geometric Jacobians: joint velocities to the linear velocity of a point fixed on a link
//! and that link's angular velocity, both in world coordinates.
//!
//! Column j (joint j supporting the link): `[z_j x (p - o_j); z_j]`, with `z_j` the joint
//! axis and `o_j` the joint frame origin in the world (Siciliano et al., *Robotics*, eq. 3.30).
use nalgebra::Vector3;

use crate::robot::data::Data;
use crate::robot::model::Model;

/// Fills `data.jacobian` (6 x nv: linear rows first, then angular) for the point `point`
/// (in `link`'s frame [m]) of link `link`. Needs FK to have run for the current q.
pub fn link_jacobian(model: &Model, data: &mut Data, link: usize, point: &Vector3<f64>) {
    let p = data.link_pose[link].transform_point(point);
    data.jacobian.fill(0.0);
    let mut j = Some(link);
    while let Some(k) = j {
        let pose = &data.link_pose[k];
        let z = pose.rot * model.axis[k];
        let lin = z.cross(&(p - pose.pos));
        let mut col = data.jacobian.column_mut(k);
        col[0] = lin.x;
        col[1] = lin.y;
        col[2] = lin.z;
        col[3] = z.x;
        col[4] = z.y;
        col[5] = z.z;
        j = model.parent[k];
    }
}
