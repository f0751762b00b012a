//! The phase transform (eq. 2), the split of a demonstration into monotone sub-movements, and
//! the cut points (eq. 4).
//!
//! `Q' = V^-1 (Q - Q_m 1^T)`: joint space turned so that its first axis carries the motion
//! (V orthogonal, so V^-1 = V^T), with its origin at the goal Q_m (the last frame). The sign
//! rule makes q'_1 increase to 0 at the goal: if q'_1 starts positive, V is negated. With
//! `PsmConfig::inertia_metric` the same is done in joint coordinates scaled by the square roots of the
//! joint-space inertia's diagonal (`z = S q`), so that the direction of most motion is measured
//! in kinetic energy, not in radians: then `V = S^-1 U D`, `V^-1 = D^-1 U^T S` (D: unit columns) (docs/psm.md, "Phase
//! metric").
use serde::{Deserialize, Serialize};

use crate::phase_space::config::Basis;
use crate::robot::{Mat7, Vec7};

/// The joint scale of the paper's transform: radians (all ones).
pub const RADIANS: Vec7 = Vec7::from_array_storage(nalgebra::ArrayStorage([[1.0; 7]]));

/// The transform of one sub-movement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// V: the map from transformed to joint coordinates, `q = V q' + Q_m`. The eigenvectors as
    /// columns, sorted by decreasing eigenvalue, signed by the sign rule; in scaled joint
    /// coordinates (`PsmConfig::inertia_metric`) `V = S^-1 U D` with U the eigenvectors there and
    /// D scaling each column to unit length.
    pub v: Mat7,
    /// Q_m: the goal [rad], origin of the transformed coordinates.
    pub goal: Vec7,
    /// V^-1 when V is not orthogonal (`D^-1 U^T S`); none: V^-1 = V^T.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inverse: Option<Mat7>,
}

impl Transform {
    /// The transform of the frames `q` (rows, kinematic order) with `basis`, in joint coordinates
    /// scaled by `scale` (S = diag(scale); all ones: the paper's radians).
    pub fn fit(q: &[[f64; 7]], basis: Basis, scale: &Vec7) -> Transform {
        let goal = Vec7::from(q[q.len() - 1]);
        let mean = q.iter().fold(Vec7::zeros(), |a, r| a + Vec7::from(*r)) / q.len() as f64;
        let centre = match basis {
            Basis::Uncentred => Vec7::zeros(),
            Basis::AboutGoal => goal,
            Basis::Centred => mean,
        };
        let mut s = Mat7::zeros();
        for r in q {
            let d = (Vec7::from(*r) - centre).component_mul(scale);
            s += d * d.transpose();
        }
        let eig = s.symmetric_eigen();
        let mut order: Vec<usize> = (0..7).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let mut u = Mat7::from_fn(|r, c| eig.eigenvectors[(r, order[c])]);
        // Sign rule: q'_1 must start negative and rise to 0.
        let first = (u.transpose() * (Vec7::from(q[0]) - goal).component_mul(scale))[0];
        if first > 0.0 {
            u = -u;
        }
        if *scale == RADIANS {
            return Transform { v: u, goal, inverse: None };
        }
        // V = S^-1 U D, with D making each column a unit vector in joint space (so each q'_i
        // counts radians along its direction, as with the paper's V), and V^-1 = D^-1 U^T S.
        let s = Mat7::from_diagonal(scale);
        let mut v = Mat7::from_diagonal(&scale.map(|w| 1.0 / w)) * u;
        let mut inverse = u.transpose() * s;
        for i in 0..7 {
            let n = v.column(i).norm();
            v.column_mut(i).unscale_mut(n);
            inverse.row_mut(i).scale_mut(n);
        }
        Transform { v, goal, inverse: Some(inverse) }
    }

    /// V^-1.
    pub fn inverse(&self) -> Mat7 {
        self.inverse.unwrap_or_else(|| self.v.transpose())
    }

    /// q' = V^-1 (q - Q_m).
    pub fn to_phase(&self, q: &Vec7) -> Vec7 {
        self.phase_velocity(&(q - self.goal))
    }

    /// qd' = V^-1 qd (the linear part of [`Transform::to_phase`]).
    pub fn phase_velocity(&self, qd: &Vec7) -> Vec7 {
        match &self.inverse {
            Some(inv) => inv * qd,
            None => self.v.transpose() * qd,
        }
    }

    /// q = V q' + Q_m.
    pub fn from_phase(&self, qp: &Vec7) -> Vec7 {
        self.v * qp + self.goal
    }
}

/// Frame ranges (inclusive) of the monotone sub-movements of `q`: q'_1 along the first principal
/// axis of the whole demonstration (centred, the direction of most motion) is cut at its turning
/// points. A reversal smaller than `fraction` of the range of q'_1 is noise, not a turning point
/// (a peak detector with that hysteresis). `scale` as for [`Transform::fit`].
pub fn split(q: &[[f64; 7]], fraction: f64, scale: &Vec7) -> Vec<(usize, usize)> {
    let tr = Transform::fit(q, Basis::Centred, scale);
    let x: Vec<f64> = q.iter().map(|r| tr.to_phase(&Vec7::from(*r))[0]).collect();
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let threshold = fraction * (hi - lo);
    let mut turns = vec![0usize];
    // Direction not known yet: find the first move beyond the threshold.
    let mut ext = 0usize;
    let mut dir = 0i8;
    for i in 1..x.len() {
        match dir {
            0 => {
                if (x[i] - x[0]).abs() > threshold {
                    dir = if x[i] > x[0] { 1 } else { -1 };
                    ext = i;
                }
            }
            1 => {
                if x[i] > x[ext] {
                    ext = i;
                } else if x[ext] - x[i] > threshold {
                    turns.push(ext);
                    dir = -1;
                    ext = i;
                }
            }
            _ => {
                if x[i] < x[ext] {
                    ext = i;
                } else if x[i] - x[ext] > threshold {
                    turns.push(ext);
                    dir = 1;
                    ext = i;
                }
            }
        }
    }
    turns.push(x.len() - 1);
    turns.dedup();
    turns.windows(2).map(|w| (w[0], w[1])).filter(|(a, b)| b > a).collect()
}

/// Cut points: `s` samples of q'_1 uniform in time (first and last frame included); repeated
/// values (a stationary phase) are dropped so that every segment has positive length.
pub fn cut_points(x: &[f64], s: usize) -> Vec<f64> {
    let m = x.len();
    let range = x[m - 1] - x[0];
    let mut cuts: Vec<f64> =
        (0..s).map(|k| x[((k as f64) * (m - 1) as f64 / (s - 1) as f64).round() as usize]).collect();
    cuts.dedup_by(|b, a| *b - *a <= 1e-9 * range.abs().max(1e-12));
    cuts
}

/// Segment index j(x) of eq. 4, 0-based: the last cut point below x, clamped to the segments
/// (x before the first cut point is in the first segment, after the last in the last).
pub fn segment(cuts: &[f64], x: f64) -> usize {
    let last = cuts.len() - 2;
    match cuts.iter().rposition(|&p| x > p) {
        Some(r) => r.min(last),
        None => 0,
    }
}
