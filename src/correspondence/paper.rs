//! The paper's Algorithm 1 ([`super::Solver::Paper`]): alternating damped steps for the elbow
//! axis and the wrist axis, with the fixes it needs to terminate (module docs of
//! `correspondence`).
use nalgebra::Vector3;

use super::axes::{axes, Targets, ELBOW_AXIS, WRIST_AXIS};
use super::Options;
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;

/// Algorithm 1 of the paper for one frame, starting from `q` (the previous frame's answer).
/// Returns (iterations, capped).
pub fn solve_paper(model: &Model, data: &mut Data, tg: &Targets, q: &mut [f64; 7], opts: &Options) -> (usize, bool) {
    for it in 0..opts.paper_max_iterations {
        forward_kinematics_unchecked(model, data, q);
        let (ae, _) = axes(model, data);
        let ee = tg.elbow - ae;
        paper_step(model, data, q, ELBOW_AXIS, &ae.cross(&tg.elbow), opts);
        forward_kinematics_unchecked(model, data, q);
        let (_, aw) = axes(model, data);
        let ew = tg.wrist - aw;
        paper_step(model, data, q, WRIST_AXIS, &aw.cross(&tg.wrist), opts);
        if ee.norm() + ew.norm() < opts.u {
            return (it + 1, false);
        }
    }
    (opts.paper_max_iterations, true)
}

/// One damped step `q += theta (J^T J + lambda I)^-1 J^T e` with J the rotational Jacobian of
/// link `link` (columns z_j for j <= link) and `e` a rotation error [rad].
pub fn paper_step(model: &Model, data: &Data, q: &mut [f64; 7], link: usize, e: &Vector3<f64>, opts: &Options) {
    // Fixed 5 x 5 system; rows past `link` are identity with a zero right-hand side.
    let mut jtj = nalgebra::Matrix5::<f64>::identity();
    let mut jte = nalgebra::Vector5::<f64>::zeros();
    let mut z = [Vector3::zeros(); 5];
    for (j, zj) in z.iter_mut().enumerate().take(link + 1) {
        *zj = data.link_pose[j].rot * model.axis[j];
    }
    for i in 0..=link {
        jte[i] = z[i].dot(e);
        for k in 0..=link {
            jtj[(i, k)] = z[i].dot(&z[k]);
        }
        jtj[(i, i)] += opts.lambda;
    }
    if let Some(c) = jtj.cholesky() {
        let step = c.solve(&jte);
        for i in 0..=link {
            q[i] += opts.theta * step[i];
        }
    }
}
