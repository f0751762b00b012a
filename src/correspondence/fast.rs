//! The default solver ([`super::Solver::Fast`]): Levenberg-Marquardt on eq. 1's residual with
//! its exact Jacobian, and on the hand's two axes for the wrist joints, joint limits kept by
//! projection, each frame warm started from the previous one (module docs of
//! `correspondence`).
use nalgebra::Vector3;

use super::axes::{angle, axes, hand_angle, robot_hand_axes, Targets, ELBOW_AXIS, HAND_LINK, WRIST_AXIS};
use super::Options;
use crate::demo::HandAxes;
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;

/// The joints eq. 1 sees (joint_1, joint_2, joint_7, joint_3).
const ARM_JOINTS: [usize; 4] = [0, 1, 2, 3];
/// The wrist joints the hand's frame sets (joint_4, joint_5, joint_6).
const HAND_JOINTS: [usize; 3] = [4, 5, 6];

/// The weight of the wrist joints' step from the previous frame in the hand's solve [1/rad^2,
/// against the axes' squared error]: near the wrist's singularity (joint_5 straight) the two
/// rolls trade off freely, and this picks the answer nearest the previous frame instead of a
/// drift along the free direction; elsewhere it moves the answer by ~1e-6 of a frame's step.
const STEP_WEIGHT: f64 = 1e-6;

/// Each joint's (lower, upper) limit [rad].
fn limits(model: &Model) -> [(f64, f64); 7] {
    std::array::from_fn(|j| (model.joints[j].lower, model.joints[j].upper))
}

/// The first frame has no previous answer. The objective has several local minima (elbow
/// "up" or "down" branches), so `Fast` tries x0 and a few spread starts and keeps the best.
pub(super) fn first_frame_start(model: &Model, data: &mut Data, tg: &Targets, opts: &Options) -> [f64; 7] {
    let mut best = (f64::INFINITY, opts.x0);
    let spread = [-1.5, 0.0, 1.5];
    let mut starts = vec![opts.x0];
    for &a in &spread {
        for &b in &spread {
            for &c in &spread {
                let mut s = opts.x0;
                s[0] = a;
                s[1] = b.clamp(model.joints[1].lower, model.joints[1].upper);
                s[2] = c;
                starts.push(s);
            }
        }
    }
    for mut s in starts {
        s[4..7].copy_from_slice(&opts.rest);
        solve_fast(model, data, tg, &mut s, opts);
        forward_kinematics_unchecked(model, data, &s);
        let (ae, aw) = axes(model, data);
        let cost = (tg.elbow - ae).norm_squared() + (tg.wrist - aw).norm_squared();
        // Prefer, among equally good answers, the one nearest x0.
        let dist: f64 = s.iter().zip(&opts.x0).map(|(a, b)| (a - b).powi(2)).sum::<f64>() * 1e-12;
        if cost + dist < best.0 {
            best = (cost + dist, s);
        }
    }
    best.1
}

/// Levenberg-Marquardt on the 6-vector residual over the 4 joints eq. 1 sees, projected onto the
/// joint limits. Returns (iterations, capped).
pub fn solve_fast(model: &Model, data: &mut Data, tg: &Targets, q: &mut [f64; 7], opts: &Options) -> (usize, bool) {
    let axes = [(ELBOW_AXIS, model.axis[ELBOW_AXIS]), (WRIST_AXIS, model.axis[WRIST_AXIS])];
    let problem =
        AxesProblem { joints: ARM_JOINTS, axes, targets: [tg.elbow, tg.wrist], bounds: limits(model), prior: None };
    solve_axes(model, data, &problem, q, opts)
}

/// Levenberg-Marquardt over the wrist joints 5-7 on the hand's two axes (module docs), projected
/// onto the joint limits and, given the time `dt` [s] since the frame `q` holds, onto what each
/// joint's velocity limit reaches in it (where the hand turns faster than the wrist can follow,
/// near its singularity, the error is reported); joints 1-4 stay. Returns (iterations, capped).
pub fn solve_hand(
    model: &Model,
    data: &mut Data,
    hand: &HandAxes,
    dt: Option<f64>,
    q: &mut [f64; 7],
    opts: &Options,
) -> (usize, bool) {
    let axes = [(HAND_LINK, Vector3::z()), (HAND_LINK, -Vector3::y())];
    let mut bounds = limits(model);
    if let Some(dt) = dt {
        for j in HAND_JOINTS {
            let reach = model.joints[j].velocity * dt;
            bounds[j] = (bounds[j].0.max(q[j] - reach), bounds[j].1.min(q[j] + reach));
        }
    }
    let problem = AxesProblem { joints: HAND_JOINTS, axes, targets: [hand.long, hand.across], bounds, prior: Some(*q) };
    solve_axes(model, data, &problem, q, opts)
}

/// Two link-fixed unit vectors to turn onto two targets with the joints `joints`: the problem of
/// [`solve_axes`].
struct AxesProblem<const K: usize> {
    /// The joints that move (kinematic indices).
    joints: [usize; K],
    /// Each vector: the link it is fixed in and its direction in that link's frame.
    axes: [(usize, Vector3<f64>); 2],
    /// The world directions they should take (unit vectors).
    targets: [Vector3<f64>; 2],
    /// Joint bounds [rad] (the limits, or tighter).
    bounds: [(f64, f64); 7],
    /// The previous frame's answer, pulled towards with [`STEP_WEIGHT`].
    prior: Option<[f64; 7]>,
}

impl<const K: usize> AxesProblem<K> {
    /// The two vectors in world coordinates at `data`'s pose.
    fn current(&self, data: &Data) -> [Vector3<f64>; 2] {
        let [a, b] = &self.axes;
        [data.link_pose[a.0].rot * a.1, data.link_pose[b.0].rot * b.1]
    }

    /// J^T J and J^T r over the joints at `data`'s pose with the vectors at `a`; column j of J:
    /// [z_j x a_1; z_j x a_2] (0 for a joint past the vector's link).
    fn normal_equations(
        &self,
        model: &Model,
        data: &Data,
        a: &[Vector3<f64>; 2],
    ) -> (nalgebra::SMatrix<f64, K, K>, nalgebra::SVector<f64, K>) {
        let mut jtj = nalgebra::SMatrix::<f64, K, K>::zeros();
        let mut jtr = nalgebra::SVector::<f64, K>::zeros();
        let r = [a[0] - self.targets[0], a[1] - self.targets[1]];
        let mut cols = [[Vector3::zeros(); 2]; K];
        for (col, &j) in cols.iter_mut().zip(&self.joints) {
            let z = data.link_pose[j].rot * model.axis[j];
            for i in 0..2 {
                col[i] = if j <= self.axes[i].0 { z.cross(&a[i]) } else { Vector3::zeros() };
            }
        }
        for i in 0..K {
            jtr[i] = cols[i][0].dot(&r[0]) + cols[i][1].dot(&r[1]);
            for k in 0..K {
                jtj[(i, k)] = cols[i][0].dot(&cols[k][0]) + cols[i][1].dot(&cols[k][1]);
            }
        }
        (jtj, jtr)
    }
}

/// Levenberg-Marquardt on r(q) = [a_1(q) - d_1; a_2(q) - d_2] over the problem's joints, where
/// a_i is the unit vector `axes[i].1` fixed in link `axes[i].0` (world coordinates after FK) and
/// d_i the target; the exact Jacobian column of joint j is z_j x a_i for a joint before or at
/// that link (0 after it). The damping is raised until a step lowers the cost; each step is
/// projected onto `bounds` [rad] (the joint limits, or tighter). With `prior` (the
/// previous frame's answer) the cost gains [`STEP_WEIGHT`] |q_J - prior_J|^2. Stops when both
/// angles are below `opts.tolerance_rad`, the gradient vanishes, or no step descends.
fn solve_axes<const K: usize>(
    model: &Model,
    data: &mut Data,
    p: &AxesProblem<K>,
    q: &mut [f64; 7],
    opts: &Options,
) -> (usize, bool) {
    let (joints, targets) = (p.joints, &p.targets);
    let (q0, rho) = p.prior.map_or((*q, 0.0), |prior| (prior, STEP_WEIGHT));
    let pull = |q: &[f64; 7]| rho * joints.iter().map(|&j| (q[j] - q0[j]).powi(2)).sum::<f64>();
    let axes_cost = |a: &[Vector3<f64>; 2]| (a[0] - targets[0]).norm_squared() + (a[1] - targets[1]).norm_squared();
    let mut mu = 1e-6;
    forward_kinematics_unchecked(model, data, q);
    let mut a = p.current(data);
    let mut cost = axes_cost(&a) + pull(q);
    for it in 0..opts.fast_max_iterations {
        if angle(&a[0], &targets[0]).max(angle(&a[1], &targets[1])) < opts.tolerance_rad {
            return (it, false);
        }
        let (mut jtj, mut jtr) = p.normal_equations(model, data, &a);
        if rho > 0.0 {
            for (i, &j) in joints.iter().enumerate() {
                jtr[i] += rho * (q[j] - q0[j]);
                jtj[(i, i)] += rho;
            }
            if jtr.amax() < 1e-15 {
                return (it, false);
            }
        }
        // Try steps, raising the damping until the cost falls.
        let mut accepted = false;
        for _ in 0..30 {
            let mut m = jtj;
            for i in 0..K {
                m[(i, i)] += mu * (1.0 + jtj[(i, i)]);
            }
            let Some(step) = m.cholesky().map(|c| c.solve(&(-jtr))) else {
                mu *= 10.0;
                continue;
            };
            let mut trial = *q;
            for (i, &j) in joints.iter().enumerate() {
                trial[j] = (trial[j] + step[i]).clamp(p.bounds[j].0, p.bounds[j].1);
            }
            forward_kinematics_unchecked(model, data, &trial);
            let ta = p.current(data);
            let tcost = axes_cost(&ta) + pull(&trial);
            if tcost < cost {
                *q = trial;
                (a, cost) = (ta, tcost);
                mu = (mu * 0.1).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 10.0;
        }
        if !accepted {
            // No descent left: a constrained (limit) or exact minimum.
            forward_kinematics_unchecked(model, data, q);
            return (it + 1, false);
        }
    }
    (opts.fast_max_iterations, true)
}

/// The hand's first frame has no previous answer either: the forearm and flange rolls (joints 5
/// and 7) turn about nearly the same axis when the wrist is straight, so several starts are
/// tried and the best kept, among equally good ones the nearest to `opts.rest`.
pub(super) fn first_hand_start(
    model: &Model,
    data: &mut Data,
    hand: &HandAxes,
    q: &[f64; 7],
    opts: &Options,
) -> [f64; 7] {
    let mut best = (f64::INFINITY, *q);
    for &a in &[-2.0, 0.0, 2.0] {
        for &b in &[-0.75, 0.0, 0.75] {
            for &c in &[-2.0, 0.0, 2.0] {
                let mut s = *q;
                for (k, v) in [a, b, c].into_iter().enumerate() {
                    s[4 + k] = (opts.rest[k] + v).clamp(model.joints[4 + k].lower, model.joints[4 + k].upper);
                }
                solve_hand(model, data, hand, None, &mut s, opts);
                forward_kinematics_unchecked(model, data, &s);
                let cost = hand_angle(&robot_hand_axes(data), hand);
                let dist: f64 = (0..3).map(|k| (s[4 + k] - opts.rest[k]).powi(2)).sum::<f64>() * 1e-9;
                if cost + dist < best.0 {
                    best = (cost + dist, s);
                }
            }
        }
    }
    best.1
}
