//! RNEA, the recursive Newton-Euler algorithm (Featherstone 2008, table 5.1): inverse
//! dynamics `tau = M(q) qdd + c(q, qd) + g(q)` in O(n), in link coordinates, gravity entered
//! as an upward base acceleration.
//!
//! [`Terms`] switches the velocity-product (Coriolis and centrifugal) terms off: that is the
//! paper's eq. 11, `tau = M qdd + g`, which the learner uses. Joint terms of the model are
//! added on top: armature `a_i qdd_i` always, viscous damping `d_i qd_i` with the velocity terms.
use crate::error::{check_vector, InputError};
use crate::robot::data::Data;
use crate::robot::fk::{forward_kinematics_unchecked, relative_poses_unchecked};
use crate::robot::model::Model;
use crate::robot::spatial::MotionVector;

/// Which terms of the equation of motion to include.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms {
    /// Coriolis, centrifugal and damping terms (everything that depends on qd).
    pub velocity: bool,
    /// Gravity.
    pub gravity: bool,
}

impl Terms {
    /// Everything: `M qdd + c(q, qd) + g(q)`.
    pub const FULL: Terms = Terms { velocity: true, gravity: true };
    /// The paper's eq. 11: `M qdd + g(q)`, no Coriolis or centrifugal terms.
    pub const NO_VELOCITY: Terms = Terms { velocity: false, gravity: true };
}

/// Joint torques [N m] for state `q` [rad], `qd` [rad/s] and acceleration `qdd` [rad/s^2]
/// (each `nv`), with the chosen `terms`. Runs FK; the result is also in `data.tau`.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    terms: Terms,
) -> Result<&'d [f64], InputError> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("qd", qd, nv)?;
    check_vector("qdd", qdd, nv)?;
    forward_kinematics_unchecked(model, data, q);
    rnea_after_fk(model, data, qd, qdd, terms);
    Ok(&data.tau)
}

/// Full inverse dynamics and the paper's eq. 11 at one state, in one pass over the links:
/// (`M qdd + c(q, qd) + g`, `M qdd + g`) [N m] (each `nv`, written into `full` and `eq11`), the
/// same figures as [`rnea`] with [`Terms::FULL`] and [`Terms::NO_VELOCITY`]. The closed loop needs
/// both every step (the torque, and the Coriolis share). Only the links' relative poses are
/// computed (`data.link_pose` is left as it was); `data.v`, `a` and `f` are the full pass's.
pub fn rnea_full_and_eq11(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    full: &mut [f64],
    eq11: &mut [f64],
) -> Result<(), InputError> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("qd", qd, nv)?;
    check_vector("qdd", qdd, nv)?;
    check_vector("full", full, nv)?;
    check_vector("eq11", eq11, nv)?;
    relative_poses_unchecked(model, data, q);
    full_and_eq11_after_fk(model, data, qd, qdd, full, eq11);
    Ok(())
}

/// [`rnea_after_fk`] with [`Terms::FULL`] and with [`Terms::NO_VELOCITY`] at once, the same
/// operations in the same order for each (so the same bits), into `full` and `eq11`.
fn full_and_eq11_after_fk(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64], full: &mut [f64], eq11: &mut [f64]) {
    let nv = model.nv();
    let base_acc =
        MotionVector { ang: nalgebra::Vector3::zeros(), lin: -(model.base_pose.rot.transpose() * model.gravity) };
    for i in 0..nv {
        let x = &data.rel_pose[i];
        let s = model.axis[i];
        let (v_parent, a_parent, a11_parent) = match model.parent[i] {
            Some(p) => (data.v[p], data.a[p], data.eq11_a[p]),
            None => (MotionVector::zero(), base_acc, base_acc),
        };
        let vj = MotionVector { ang: s * qd[i], lin: nalgebra::Vector3::zeros() };
        let v = x.motion_to_child(&v_parent).add(&vj);
        let mut a = x.motion_to_child(&a_parent);
        a.ang += s * qdd[i];
        a = a.add(&v.cross_motion(&vj));
        let mut a11 = x.motion_to_child(&a11_parent);
        a11.ang += s * qdd[i];
        let inertia = model.body_inertia(i);
        let f = inertia.apply(&a).add(&v.cross_force(&inertia.apply(&v)));
        data.v[i] = v;
        data.a[i] = a;
        data.f[i] = f;
        data.eq11_a[i] = a11;
        data.eq11_f[i] = inertia.apply(&a11);
    }
    for i in (0..nv).rev() {
        let armature = model.armature[i] * qdd[i];
        full[i] = model.axis[i].dot(&data.f[i].ang) + armature + model.joints[i].damping * qd[i];
        eq11[i] = model.axis[i].dot(&data.eq11_f[i].ang) + armature;
        data.tau[i] = full[i];
        if let Some(p) = model.parent[i] {
            let x = &data.rel_pose[i];
            let (fp, fp11) = (x.force_to_parent(&data.f[i]), x.force_to_parent(&data.eq11_f[i]));
            data.f[p] = data.f[p].add(&fp);
            data.eq11_f[p] = data.eq11_f[p].add(&fp11);
        }
    }
}

/// Gravity torques g(q) [N m] (`nv`).
pub fn gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], InputError> {
    check_vector("q", q, model.nv())?;
    forward_kinematics_unchecked(model, data, q);
    let zeros = std::mem::take(&mut data.zeros);
    rnea_after_fk(model, data, &zeros, &zeros, Terms { velocity: false, gravity: true });
    data.zeros = zeros;
    Ok(&data.tau)
}

/// Coriolis and centrifugal torques c(q, qd) [N m] (`nv`), damping excluded: `C(q, qd) qd`.
pub fn coriolis<'d>(model: &Model, data: &'d mut Data, q: &[f64], qd: &[f64]) -> Result<&'d [f64], InputError> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("qd", qd, nv)?;
    forward_kinematics_unchecked(model, data, q);
    let zeros = std::mem::take(&mut data.zeros);
    rnea_after_fk(model, data, qd, &zeros, Terms { velocity: true, gravity: false });
    data.zeros = zeros;
    for ((tau, joint), v) in data.tau.iter_mut().zip(&model.joints).zip(qd) {
        *tau -= joint.damping * v;
    }
    Ok(&data.tau)
}

/// The two passes of RNEA on poses FK has already put in `data.rel_pose`.
pub(crate) fn rnea_after_fk(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64], terms: Terms) {
    let nv = model.nv();
    // Gravity as a base acceleration of -g, expressed in the base frame.
    let base_acc = if terms.gravity {
        MotionVector { ang: nalgebra::Vector3::zeros(), lin: -(model.base_pose.rot.transpose() * model.gravity) }
    } else {
        MotionVector::zero()
    };
    for i in 0..nv {
        let x = &data.rel_pose[i];
        let s = model.axis[i];
        let (v_parent, a_parent) = match model.parent[i] {
            Some(p) => (data.v[p], data.a[p]),
            None => (MotionVector::zero(), base_acc),
        };
        let qd_i = if terms.velocity { qd[i] } else { 0.0 };
        let vj = MotionVector { ang: s * qd_i, lin: nalgebra::Vector3::zeros() };
        let v = x.motion_to_child(&v_parent).add(&vj);
        let mut a = x.motion_to_child(&a_parent);
        a.ang += s * qdd[i];
        if terms.velocity {
            a = a.add(&v.cross_motion(&vj));
        }
        let inertia = model.body_inertia(i);
        let mut f = inertia.apply(&a);
        if terms.velocity {
            f = f.add(&v.cross_force(&inertia.apply(&v)));
        }
        data.v[i] = v;
        data.a[i] = a;
        data.f[i] = f;
    }
    for i in (0..nv).rev() {
        let mut tau = model.axis[i].dot(&data.f[i].ang) + model.armature[i] * qdd[i];
        if terms.velocity {
            tau += model.joints[i].damping * qd[i];
        }
        data.tau[i] = tau;
        if let Some(p) = model.parent[i] {
            let fp = data.rel_pose[i].force_to_parent(&data.f[i]);
            data.f[p] = data.f[p].add(&fp);
        }
    }
}

/// The derivatives of the velocity-product torques `c(q, qd) = C(q, qd) qd` (damping excluded)
/// at velocity `u` [rad/s] along each direction of `directions` (`nv` each, one after another),
/// into `out` (the same layout) [N m per rad/s], on poses FK has already put in `data`.
///
/// c is quadratic in the velocity, `c(u) = B(u, u)` with the symmetric bilinear form of RNEA's
/// velocity terms, so its derivative along w is `2 B(u, w)`: one RNEA pass with both velocities,
/// the bias acceleration `v_u x vj_w + v_w x vj_u` and the bias force
/// `v_u x* I v_w + v_w x* I v_u` (Featherstone 2008, table 5.1, differentiated). The same as
/// `(c(u + w) - c(u - w)) / 2`, which is exact for a quadratic, in one pass instead of two.
pub(crate) fn coriolis_derivatives_after_fk(
    model: &Model,
    data: &mut Data,
    u: &[f64],
    directions: &[f64],
    out: &mut [f64],
) {
    let nv = model.nv();
    let joint_motion =
        |i: usize, rate: f64| MotionVector { ang: model.axis[i] * rate, lin: nalgebra::Vector3::zeros() };
    // The bodies' velocities at u (kept for every direction), then per direction w: their
    // velocities at w and the bilinear bias accelerations.
    let mut vu = vec![MotionVector::zero(); nv];
    let (mut vw, mut acc) = (vec![MotionVector::zero(); nv], vec![MotionVector::zero(); nv]);
    for i in 0..nv {
        let v_parent = model.parent[i].map_or(MotionVector::zero(), |p| vu[p]);
        vu[i] = data.rel_pose[i].motion_to_child(&v_parent).add(&joint_motion(i, u[i]));
    }
    for (w, dc) in directions.chunks_exact(nv).zip(out.chunks_exact_mut(nv)) {
        for i in 0..nv {
            let x = &data.rel_pose[i];
            let (vw_parent, a_parent) =
                model.parent[i].map_or((MotionVector::zero(), MotionVector::zero()), |p| (vw[p], acc[p]));
            let (vju, vjw) = (joint_motion(i, u[i]), joint_motion(i, w[i]));
            vw[i] = x.motion_to_child(&vw_parent).add(&vjw);
            acc[i] = x.motion_to_child(&a_parent).add(&vu[i].cross_motion(&vjw)).add(&vw[i].cross_motion(&vju));
            let inertia = model.body_inertia(i);
            data.f[i] = inertia
                .apply(&acc[i])
                .add(&vu[i].cross_force(&inertia.apply(&vw[i])))
                .add(&vw[i].cross_force(&inertia.apply(&vu[i])));
        }
        for i in (0..nv).rev() {
            dc[i] = model.axis[i].dot(&data.f[i].ang);
            if let Some(p) = model.parent[i] {
                let fp = data.rel_pose[i].force_to_parent(&data.f[i]);
                data.f[p] = data.f[p].add(&fp);
            }
        }
    }
}
