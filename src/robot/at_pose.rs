//! The dynamics terms at one pose with one forward-kinematics pass: the mass matrix M(q), the
//! gravity torques g(q) and the velocity-product torques c(q, qd_k) for several velocities,
//! what a learner evaluates at every sample of a path, and the gravity torques' Jacobian dg/dq in
//! closed form. M, g and c are the same values as
//! [`crate::robot::crba::mass_matrix`], [`crate::robot::rnea::gravity`] and
//! [`crate::robot::rnea::coriolis`] called one by one (each of which runs FK again), to the bit.
use nalgebra::{DMatrix, Vector3};

use crate::error::{check_vector, InputError};
use crate::robot::crba::crba_after_fk;
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;
use crate::robot::rnea::{coriolis_derivatives_after_fk, rnea_after_fk, Terms};

/// At joint angles `q` [rad] (`nv`): M(q) [kg m^2] (returned; also in `data.mass_matrix`), g(q)
/// [N m] into `g` (`nv`), and c(q, qd_k) = C(q, qd_k) qd_k [N m], damping excluded, for each
/// velocity qd_k [rad/s] of `velocities` (`nv` each, one after another) into `c` (the same
/// layout); with `dg` (`nv x nv`, row-major), dg_i/dq_j ([`gravity_jacobian_after_fk`]).
pub fn terms_at_pose<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    velocities: &[f64],
    g: &mut [f64],
    c: &mut [f64],
    dg: Option<&mut [f64]>,
) -> Result<&'d DMatrix<f64>, InputError> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    if g.len() != nv {
        return Err(InputError::LengthMismatch { name: "g", expected: nv, got: g.len() });
    }
    if !velocities.len().is_multiple_of(nv) {
        return Err(InputError::LengthMismatch {
            name: "velocities",
            expected: nv * (velocities.len() / nv + 1),
            got: velocities.len(),
        });
    }
    if c.len() != velocities.len() {
        return Err(InputError::LengthMismatch { name: "c", expected: velocities.len(), got: c.len() });
    }
    for qd in velocities.chunks_exact(nv) {
        check_vector("velocities", qd, nv)?;
    }
    if let Some(dg) = &dg {
        if dg.len() != nv * nv {
            return Err(InputError::LengthMismatch { name: "dg", expected: nv * nv, got: dg.len() });
        }
    }
    forward_kinematics_unchecked(model, data, q);
    if let Some(dg) = dg {
        gravity_jacobian_after_fk(model, data, dg);
    }
    let zeros = std::mem::take(&mut data.zeros);
    rnea_after_fk(model, data, &zeros, &zeros, Terms { velocity: false, gravity: true });
    g.copy_from_slice(&data.tau);
    for (qd, out) in velocities.chunks_exact(nv).zip(c.chunks_exact_mut(nv)) {
        rnea_after_fk(model, data, qd, &zeros, Terms { velocity: true, gravity: false });
        for (((o, tau), joint), v) in out.iter_mut().zip(&data.tau).zip(&model.joints).zip(qd) {
            *o = tau - joint.damping * v;
        }
    }
    data.zeros = zeros;
    crba_after_fk(model, data);
    Ok(&data.mass_matrix)
}

/// Where [`path_torque_parts`] writes [N m each, `nv`].
#[derive(Debug)]
pub struct PathTorqueParts<'a> {
    /// M(q) u.
    pub mu: &'a mut [f64],
    /// M(q) w + c(q, u), damping excluded (M(q) w without the velocity terms).
    pub mwc: &'a mut [f64],
    /// g(q).
    pub g: &'a mut [f64],
}

/// The parts of the torque along a path at joint angles `q` [rad] (`nv`), for a motion whose
/// velocity is `u s` and acceleration `u a + w s^2` (u, w per unit of a path speed s and
/// acceleration a; `nv` each): `tau = a M(q) u + s^2 (M(q) w + c(q, u)) + g(q)`, written into
/// `out` (c(q, u) only with `velocity_terms`): three RNEA passes after one forward-kinematics
/// pass, instead of M by CRBA and the products.
pub fn path_torque_parts(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    u: &[f64],
    w: &[f64],
    velocity_terms: bool,
    out: PathTorqueParts,
) -> Result<(), InputError> {
    let PathTorqueParts { mu, mwc, g } = out;
    let nv = model.nv();
    for (name, v) in [("q", q), ("u", u), ("w", w)] {
        check_vector(name, v, nv)?;
    }
    for (name, v) in [("mu", &*mu), ("mwc", &*mwc), ("g", &*g)] {
        if v.len() != nv {
            return Err(InputError::LengthMismatch { name, expected: nv, got: v.len() });
        }
    }
    forward_kinematics_unchecked(model, data, q);
    let zeros = std::mem::take(&mut data.zeros);
    rnea_after_fk(model, data, &zeros, u, Terms { velocity: false, gravity: false });
    mu.copy_from_slice(&data.tau);
    if velocity_terms {
        rnea_after_fk(model, data, u, w, Terms { velocity: true, gravity: false });
        for (((o, tau), joint), v) in mwc.iter_mut().zip(&data.tau).zip(&model.joints).zip(u) {
            *o = tau - joint.damping * v;
        }
    } else {
        rnea_after_fk(model, data, &zeros, w, Terms { velocity: false, gravity: false });
        mwc.copy_from_slice(&data.tau);
    }
    rnea_after_fk(model, data, &zeros, &zeros, Terms { velocity: false, gravity: true });
    g.copy_from_slice(&data.tau);
    data.zeros = zeros;
    Ok(())
}

/// At joint angles `q` [rad] and velocity `u` [rad/s] (each `nv`): the derivative of the
/// velocity-product torques c(q, qd) = C(q, qd) qd (damping excluded) with respect to qd at u,
/// along each direction of `directions` (`nv` each, one after another), into `out` (the same
/// layout) [N m s / rad]; one RNEA pass per direction (c is quadratic in qd, so this is
/// `(c(u + w) - c(u - w)) / 2` exactly; checked against it in the tests).
pub fn coriolis_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    u: &[f64],
    directions: &[f64],
    out: &mut [f64],
) -> Result<(), InputError> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("u", u, nv)?;
    if !directions.len().is_multiple_of(nv) || out.len() != directions.len() {
        return Err(InputError::LengthMismatch {
            name: "directions and out",
            expected: nv * (directions.len() / nv),
            got: out.len(),
        });
    }
    for w in directions.chunks_exact(nv) {
        check_vector("directions", w, nv)?;
    }
    forward_kinematics_unchecked(model, data, q);
    coriolis_derivatives_after_fk(model, data, u, directions, out);
    Ok(())
}

/// dg/dq [N m / rad] (`nv x nv`, row-major, symmetric) at the pose FK has put in `data`, in closed
/// form for revolute joints. With the potential U = -sum_k m_k g . c_k (g the world's gravity,
/// c_k body k's centre of mass), g_i = dU/dq_i = -g . (z_i x S_i), where z_i is joint i's axis
/// and S_i = sum over the bodies k moved by joint i of m_k (c_k - o_i), o_i a point of the axis.
/// Joint j moves z_i and S_i rigidly when it is i or an ancestor (d/dq_j (z_i x S_i) =
/// z_j x (z_i x S_i)), and moves S_i by z_j x S_j when it is a descendant; other joints do not
/// act. Checked against central differences of [`crate::robot::rnea::gravity`] (tests).
pub fn gravity_jacobian_after_fk(model: &Model, data: &Data, dg: &mut [f64]) {
    let nv = model.nv();
    // First moments and masses of each subtree, world frame.
    let mut moment: Vec<Vector3<f64>> = Vec::with_capacity(nv);
    let mut mass: Vec<f64> = Vec::with_capacity(nv);
    for i in 0..nv {
        let b = model.body_inertia(i);
        let pose = &data.link_pose[i];
        moment.push((pose.rot * b.com + pose.pos) * b.mass);
        mass.push(b.mass);
    }
    for i in (0..nv).rev() {
        if let Some(p) = model.parent[i] {
            let (m, f) = (mass[i], moment[i]);
            mass[p] += m;
            moment[p] += f;
        }
    }
    let z: Vec<Vector3<f64>> = (0..nv).map(|i| data.link_pose[i].rot * model.axis[i]).collect();
    let s: Vec<Vector3<f64>> = (0..nv).map(|i| moment[i] - data.link_pose[i].pos * mass[i]).collect();
    dg.iter_mut().for_each(|v| *v = 0.0);
    let gw = model.gravity;
    for i in 0..nv {
        let zs = z[i].cross(&s[i]);
        // j = i and its ancestors.
        let mut j = Some(i);
        while let Some(a) = j {
            let h = -gw.dot(&z[a].cross(&zs));
            dg[i * nv + a] = h;
            dg[a * nv + i] = h;
            j = model.parent[a];
        }
    }
}
