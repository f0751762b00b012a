//! The static torque certificate: before Algorithm 2, the torque the fitted motion cannot avoid
//! at the poses the method fixes, checked against the limits the fit imposes (eq. 14: the user's
//! limit and each motor's effort, less their margins). A limit below it is infeasible for every
//! timing and every path the fit may choose, so it is reported at once, naming the pose (frame),
//! the joint and the torque needed, instead of after the alternations (docs/psm.md, section 6).
//!
//! The poses, with the boundary rows on (eqs. 18-21 fix each sub-movement's first and last pose
//! and the path's direction there):
//! - the motion's start and its final goal, held at rest before and after the motion: the
//!   torque there is the gravity torque g(q), whatever the controller;
//! - the goal of every other sub-movement (a turning point of the phase), reached at eq. 22's
//!   speed sqrt(2 epsilon) along its fixed direction d = V [1, dir_end]: the torque there is
//!   g(q) + C(q, v d) + a M(q) d for the phase acceleration a the fit chooses, so the certificate
//!   is the least worst ratio |tau_j| / limit_j over every a (a 1-D minimax, solved exactly at the
//!   crossings of its lines). The path's curvature term M q'' v^2 is left out: at v^2 = 2 epsilon
//!   it is 2e-5 times M q''.
//!
//! The starts of later sub-movements are not certified: the demonstration's speed there (e0) is
//! not zero, so the curvature term is not negligible.
use serde::{Deserialize, Serialize};

use super::sub_demo::SubDemo;
use crate::phase_space::config::PsmConfig;
use crate::robot::rnea::{gravity, rnea, Terms};
use crate::robot::{Data, Model, Vec7};

/// Which fixed pose a certificate is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FixedPose {
    /// The motion's first pose, held before it starts.
    Start,
    /// The goal of sub-movement `index` (0-based), a turning point passed at eq. 22's speed.
    TurningPoint {
        /// The sub-movement.
        index: usize,
    },
    /// The last sub-movement's goal, held after the motion.
    Goal,
}

impl std::fmt::Display for FixedPose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Start => write!(f, "the start, held at rest before the motion"),
            Self::TurningPoint { index } => write!(f, "the goal of sub-movement {index}, a turning point passed at rest (eqs. 18-22), whatever the acceleration along the path"),
            Self::Goal => write!(f, "the goal, held at rest after the motion"),
        }
    }
}

/// The fixed pose and joint nearest to (or over) a limit of the fit; over it, no fit can meet it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// The pose's frame of the demonstration (0-based).
    pub frame: usize,
    /// Which pose it is.
    pub pose: FixedPose,
    /// The joint whose torque exceeds its limit (its URDF name).
    pub joint: String,
    /// The least torque that joint needs there [N m] (|g_j| at a held pose; at a turning point
    /// the value at the acceleration that minimises the worst ratio over the joints).
    pub needed_nm: f64,
    /// The limit the fit imposes on that joint [N m] (the user's limit or the motor's effort, less
    /// its margin).
    pub limit_nm: f64,
    /// needed_nm / limit_nm: above 1, no fit can meet the limit.
    pub ratio: f64,
}

impl Certificate {
    /// The pose needs more than the limit: the fit is infeasible.
    pub fn infeasible(&self) -> bool {
        self.ratio > 1.0
    }
}

impl std::fmt::Display for Certificate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.infeasible() {
            write!(f, "statically infeasible: at frame {} ({}) joint {} needs {:.2} N m, above the fit's limit of {:.2} N m there (the torque limit or the motor's effort, less its margin); raise the limit or lighten the payload", self.frame, self.pose, self.joint, self.needed_nm, self.limit_nm)
        } else {
            write!(f, "the fixed poses need at most {:.0}% of the fit's limits: at frame {} ({}) joint {} needs {:.2} N m of {:.2} N m", 100.0 * self.ratio, self.frame, self.pose, self.joint, self.needed_nm, self.limit_nm)
        }
    }
}

/// The fixed pose of the sub-movements `subs` (in order) nearest to, or furthest over, `cfg`'s
/// limits: the largest ratio |tau_j| / limit_j over the poses and joints (the first in time among
/// equals). `None` without limits or boundary rows. A ratio above 1 is a certificate: no fit can
/// meet the limit ([`Certificate::infeasible`]).
pub fn certify(model: &Model, data: &mut Data, subs: &[SubDemo], cfg: &PsmConfig) -> Option<Certificate> {
    let lim = cfg.constraints.fit_torque_limits(&model.effort())?;
    if !cfg.constraints.boundary || subs.is_empty() {
        return None;
    }
    let last = subs.len() - 1;
    let mut poses: Vec<(usize, FixedPose, Vec<f64>)> = Vec::new();
    let first = &subs[0];
    poses.push((first.frames.0, FixedPose::Start, held(model, data, &first.transform.from_phase(&first.qp[0]))?));
    for (k, sub) in subs.iter().enumerate() {
        let q = sub.transform.from_phase(&sub.qp[sub.qp.len() - 1]);
        if k == last {
            poses.push((sub.frames.1, FixedPose::Goal, held(model, data, &q)?));
        } else if cfg.constraints.final_energy {
            let mut dir = Vec7::zeros();
            dir[0] = 1.0;
            for i in 0..6 {
                dir[i + 1] = sub.dir_end[i];
            }
            let d = sub.transform.v * dir;
            poses.push((
                sub.frames.1,
                FixedPose::TurningPoint { index: k },
                passed(model, data, &q, &d, (2.0 * cfg.epsilon).sqrt(), &lim)?,
            ));
        }
    }
    let mut worst: Option<Certificate> = None;
    for (frame, pose, tau) in poses {
        for (j, t) in tau.iter().enumerate() {
            let ratio = t.abs() / lim[j];
            if worst.as_ref().is_none_or(|w| ratio > w.ratio) {
                worst = Some(Certificate {
                    frame,
                    pose,
                    joint: model.joints[j].name.clone(),
                    needed_nm: t.abs(),
                    limit_nm: lim[j],
                    ratio,
                });
            }
        }
    }
    worst
}

/// Whether the pose `q` can be held at rest within `cfg`'s limits (its gravity torque against
/// the fit's limit of each joint; true without limits): a pause of the controller there
/// (`SubMovement::pause_s`) would otherwise ask for more than the fit allows.
pub fn holdable(model: &Model, data: &mut Data, q: &Vec7, cfg: &PsmConfig) -> bool {
    match (cfg.constraints.fit_torque_limits(&model.effort()), held(model, data, q)) {
        (Some(lim), Some(tau)) => tau.iter().zip(&lim).all(|(t, l)| t.abs() <= *l),
        (None, _) => true,
        (_, None) => false,
    }
}

/// The gravity torque at a pose held at rest.
fn held(model: &Model, data: &mut Data, q: &Vec7) -> Option<Vec<f64>> {
    Some(gravity(model, data, q.as_slice()).ok()?.to_vec())
}

/// At a pose passed at speed `v` along `d`: tau(a) = b + a m with b = g + C(q, v d), m = M d, at
/// the a of the least worst ratio to `lim`.
fn passed(model: &Model, data: &mut Data, q: &Vec7, d: &Vec7, v: f64, lim: &[f64; 7]) -> Option<Vec<f64>> {
    let zero = [0.0; 7];
    let qd: Vec<f64> = d.iter().map(|x| x * v).collect();
    let b = rnea(model, data, q.as_slice(), &qd, &zero, Terms::FULL).ok()?.to_vec();
    let g = gravity(model, data, q.as_slice()).ok()?.to_vec();
    let md: Vec<f64> = rnea(model, data, q.as_slice(), &zero, d.as_slice(), Terms::NO_VELOCITY)
        .ok()?
        .iter()
        .zip(&g)
        .map(|(t, g)| t - g)
        .collect();
    let a = minimax_accel(&b, &md, lim);
    Some((0..7).map(|j| b[j] + a * md[j]).collect())
}

/// The a minimising max_j |b_j + a m_j| / lim_j: a convex piecewise-linear function, whose
/// minimum lies where two of its lines cross (or at a = 0 when no line has a slope).
pub fn minimax_accel(b: &[f64], m: &[f64], lim: &[f64; 7]) -> f64 {
    let worst = |a: f64| (0..7).map(|j| (b[j] + a * m[j]).abs() / lim[j]).fold(0.0, f64::max);
    let mut best = (worst(0.0), 0.0);
    for i in 0..7 {
        for k in 0..7 {
            for s in [1.0, -1.0] {
                // (b_i + a m_i) / l_i = s (b_k + a m_k) / l_k
                let den = m[i] / lim[i] - s * m[k] / lim[k];
                if den.abs() > 1e-12 {
                    let a = (s * b[k] / lim[k] - b[i] / lim[i]) / den;
                    let w = worst(a);
                    if w < best.0 {
                        best = (w, a);
                    }
                }
            }
        }
    }
    best.1
}
