//! Human-to-robot correspondence, the paper's section III-A: for every frame l, joint angles q
//! whose 3rd joint axis (joint_7, along the robot's upper arm) and 5th joint axis (joint_4,
//! along its forearm) point along the human's upper-arm vector D^e_l and forearm vector D^w_l:
//!
//! ```text
//! min_q || D^e_l/|D^e_l| - R^e(q) z || + || D^w_l/|D^w_l| - R^w(q) z ||        (eq. 1)
//! ```
//!
//! Two solvers of that one objective ([`Solver`]):
//! - `Paper`: Algorithm 1 as printed (theta 0.001, lambda 0.0001, u 0.005, x0 = 0), alternating a
//!   damped step for the elbow axis and one for the wrist axis until the sum of the two errors
//!   is below u, with the fixes it needs to terminate: each frame starts from the previous
//!   frame's answer, an iteration cap, the residual reported; and the error turned into a
//!   rotation (a x d) before the rotational Jacobian is applied to it (as printed, J^w is applied
//!   to the difference of two unit vectors, which turns the axis at right angles to its error;
//!   `tests/correspondence.rs` shows the printed form does not converge).
//! - `Fast` (default): Levenberg-Marquardt on the residual r(q) = [a_e(q) - d_e; a_w(q) - d_w]
//!   with its exact Jacobian, da/dq_j = z_j x a for every joint j before the axis, joint limits
//!   kept by projection, warm started.
//!
//! Joints the objective does not see: an axis does not move when its own joint turns, so a_e
//! depends on joints 1-2 (joint_1, joint_2) only and a_w on joints 1-4; the 5th (joint_4, forearm
//! roll), 6th (joint_5, wrist bend) and 7th (joint_6, flange roll) are unobserved by eq. 1. The
//! 3rd joint (joint_7, humeral rotation) is seen only through a bent elbow: with a straight arm it
//! is undetermined, and the damping keeps it at the previous frame's value.
//!
//! The hand ([`Mapping::Hand`], where the demonstration has hand markers; on request, not the
//! pipeline's default: docs/correspondence.md gives the measurement): after
//! eq. 1 has set joints 1-4, the wrist joints 5-7 are solved so that the robot's hand frame
//! follows the human's, by the same Levenberg-Marquardt on two axes:
//!
//! ```text
//! min_{q5, q6, q7} || d_long - R_7(q) z ||^2 + || d_across - R_7(q) (-y) ||^2
//! ```
//!
//! with d_long the human hand's wrist-to-finger direction and d_across its little-finger-to-thumb
//! direction across the wrist bar ([`crate::demo::HandAxes`]), and the robot's hand frame the
//! gripper's: its approach axis (link 7's z, along which the fingers point) and the gripper
//! base's y (link 7's -y; the gripper mount turns it by pi about z). Joint limits are kept by
//! projection, and each frame's step within what the joints' velocity limits reach in a frame
//! (near the wrist's singularity, joint_5 straight, the two rolls must turn fast; where they
//! cannot, the hand's error shows it). [`Mapping::Paper`] (the paper's three markers, the
//! default) holds joints 5-7 at [`Options::rest`] (default 0: the gripper in line with the
//! forearm). Either way the hand's orientation error is reported where the demonstration has
//! hand markers.
//!
//! [`overlay`]: the human's markers placed on the robot, for pictures and 3D views.
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub mod overlay;

use crate::demo::{Demonstration, HandAxes};
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;

/// Index of the elbow axis (joint_7, the 3rd in kinematic order).
pub const ELBOW_AXIS: usize = 2;
/// Index of the wrist axis (joint_4, the 5th in kinematic order).
pub const WRIST_AXIS: usize = 4;
/// The joints eq. 1 sees (joint_1, joint_2, joint_7, joint_3).
const ARM_JOINTS: [usize; 4] = [0, 1, 2, 3];
/// The wrist joints the hand's frame sets (joint_4, joint_5, joint_6).
const HAND_JOINTS: [usize; 3] = [4, 5, 6];
/// The link whose frame is the robot's hand (link 7, the flange; index in kinematic order).
const HAND_LINK: usize = 6;

/// How the human arm is mapped onto the robot's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Mapping {
    /// Eq. 1 for joints 1-4, then the wrist joints so that the robot's hand frame follows the
    /// human's, where the demonstration has hand markers (without them, as `Paper`).
    Hand,
    /// The paper's three markers (eq. 1): joints 5-7 held at [`Options::rest`].
    Paper,
}

/// Which solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Levenberg-Marquardt with the exact derivative, limits respected.
    Fast,
    /// Algorithm 1 of the paper, with the fixes it needs to terminate.
    Paper,
}

/// Solver settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Options {
    /// The solver.
    pub solver: Solver,
    /// What is mapped: the arm, or the arm and the hand.
    pub mapping: Mapping,
    /// Values of joints 5, 6, 7 where the hand does not set them, and the first frame's start
    /// for them where it does [rad].
    pub rest: [f64; 3],
    /// Start of the first frame [rad] (the paper's x0 = 0).
    pub x0: [f64; 7],
    /// `Paper`: step size theta.
    pub theta: f64,
    /// `Paper`: damping lambda.
    pub lambda: f64,
    /// `Paper`: stop when ||e_e|| + ||e_w|| < u.
    pub u: f64,
    /// `Paper`: iteration cap per frame.
    pub paper_max_iterations: usize,
    /// `Fast`: stop when the angle of both axes to their targets is below this [rad].
    pub tolerance_rad: f64,
    /// `Fast`: iteration cap per frame.
    pub fast_max_iterations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            solver: Solver::Fast,
            mapping: Mapping::Paper,
            rest: [0.0; 3],
            x0: [0.0; 7],
            theta: 0.001,
            lambda: 0.0001,
            u: 0.005,
            paper_max_iterations: 1_000_000,
            tolerance_rad: 1e-10,
            fast_max_iterations: 100,
        }
    }
}

/// What happened at one frame.
#[derive(Debug, Clone, Serialize)]
pub struct FrameReport {
    /// Angle between the robot's elbow axis (joint_7) and D^e [deg].
    pub elbow_axis_error_deg: f64,
    /// Angle between the robot's wrist axis (joint_4) and D^w [deg].
    pub wrist_axis_error_deg: f64,
    /// Eq. 1 at the answer: ||d_e - a_e|| + ||d_w - a_w||.
    pub objective: f64,
    /// Angle of the rotation between the robot's hand frame and the human's [deg] (`None`
    /// without hand markers).
    pub hand_error_deg: Option<f64>,
    /// Iterations used (eq. 1's solve and the hand's).
    pub iterations: usize,
    /// Joints (0-based, kinematic order) at or beyond a limit.
    pub limit_contacts: Vec<usize>,
    /// Joints beyond a limit by more than 1e-9 rad.
    pub limit_violations: Vec<usize>,
    /// True when the iteration cap stopped the solver.
    pub capped: bool,
}

/// Q and its reports.
#[derive(Debug, Clone)]
pub struct Correspondence {
    /// Time stamps [s] (`m`).
    pub t: Vec<f64>,
    /// Joint angles [rad], one row of 7 (kinematic order) per frame: the transpose of the
    /// paper's Q (n x m).
    pub q: Vec<[f64; 7]>,
    /// Per-frame reports.
    pub frames: Vec<FrameReport>,
    /// What was mapped (`Hand` only where the demonstration has hand markers).
    pub mapping: Mapping,
}

/// Summary of a correspondence, the `summary.json` of `correspond`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Frames.
    pub frames: usize,
    /// Robot arm.
    pub arm: crate::robot::model::Arm,
    /// Solver.
    pub solver: Solver,
    /// What was mapped (`hand` only where the demonstration has hand markers).
    pub mapping: Mapping,
    /// Mean over frames of the hand's orientation error [deg] (null without hand markers).
    pub hand_error_mean_deg: Option<f64>,
    /// Largest hand orientation error [deg] (null without hand markers).
    pub hand_error_max_deg: Option<f64>,
    /// Mean over frames and both axes of the axis angle error [deg].
    pub mean_axis_error_deg: f64,
    /// Largest axis angle error [deg].
    pub max_axis_error_deg: f64,
    /// Frames where some joint sits at a limit.
    pub limit_contacts: usize,
    /// Frames where some joint is beyond a limit (only `Paper`, which knows no limits).
    pub limit_violations: usize,
    /// Frames the iteration cap stopped.
    pub capped_frames: usize,
    /// Mean iterations per frame.
    pub mean_iterations: f64,
    /// Wall time of the solve [s].
    pub seconds: f64,
}

impl Correspondence {
    /// Summary figures.
    pub fn summary(&self, arm: crate::robot::model::Arm, solver: Solver, seconds: f64) -> Summary {
        let n = self.frames.len() as f64;
        let errs = self.frames.iter().flat_map(|f| [f.elbow_axis_error_deg, f.wrist_axis_error_deg]);
        let (hand_error_mean_deg, hand_error_max_deg) = self.hand_error_deg().unzip();
        Summary {
            frames: self.frames.len(),
            arm,
            solver,
            mapping: self.mapping,
            hand_error_mean_deg,
            hand_error_max_deg,
            mean_axis_error_deg: errs.clone().sum::<f64>() / (2.0 * n),
            max_axis_error_deg: errs.fold(0.0, f64::max),
            limit_contacts: self.frames.iter().filter(|f| !f.limit_contacts.is_empty()).count(),
            limit_violations: self.frames.iter().filter(|f| !f.limit_violations.is_empty()).count(),
            capped_frames: self.frames.iter().filter(|f| f.capped).count(),
            mean_iterations: self.frames.iter().map(|f| f.iterations as f64).sum::<f64>() / n,
            seconds,
        }
    }

    /// The hand's orientation error over the frames, (mean, largest) [deg]; `None` without hand
    /// markers.
    pub fn hand_error_deg(&self) -> Option<(f64, f64)> {
        let hand: Vec<f64> = self.frames.iter().filter_map(|f| f.hand_error_deg).collect();
        (!hand.is_empty())
            .then(|| (hand.iter().sum::<f64>() / hand.len() as f64, hand.iter().copied().fold(0.0, f64::max)))
    }

    /// Per-frame report CSV.
    pub fn frames_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t,elbow_axis_error_deg,wrist_axis_error_deg,hand_error_deg,objective,iterations,capped,limit_contacts,limit_violations\n");
        for (t, f) in self.t.iter().zip(&self.frames) {
            let list = |v: &[usize]| v.iter().map(|j| (j + 1).to_string()).collect::<Vec<_>>().join(" ");
            let hand = f.hand_error_deg.map_or(String::new(), |h| format!("{h:?}"));
            writeln!(
                s,
                "{t:?},{:?},{:?},{hand},{:?},{},{},{},{}",
                f.elbow_axis_error_deg,
                f.wrist_axis_error_deg,
                f.objective,
                f.iterations,
                f.capped,
                list(&f.limit_contacts),
                list(&f.limit_violations)
            )
            .unwrap();
        }
        s
    }

    /// `t,q1,...,q7` CSV, radians, kinematic order.
    pub fn to_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t,q1,q2,q3,q4,q5,q6,q7\n");
        for (t, q) in self.t.iter().zip(&self.q) {
            write!(s, "{t:?}").unwrap();
            for v in q {
                write!(s, ",{v:?}").unwrap();
            }
            s.push('\n');
        }
        s
    }
}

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
fn axes(model: &Model, data: &Data) -> (Vector3<f64>, Vector3<f64>) {
    (data.link_pose[ELBOW_AXIS].rot * model.axis[ELBOW_AXIS], data.link_pose[WRIST_AXIS].rot * model.axis[WRIST_AXIS])
}

/// The weight of the wrist joints' step from the previous frame in the hand's solve [1/rad^2,
/// against the axes' squared error]: near the wrist's singularity (joint_5 straight) the two
/// rolls trade off freely, and this picks the answer nearest the previous frame instead of a
/// drift along the free direction; elsewhere it moves the answer by ~1e-6 of a frame's step.
const STEP_WEIGHT: f64 = 1e-6;

/// Each joint's (lower, upper) limit [rad].
fn limits(model: &Model) -> [(f64, f64); 7] {
    std::array::from_fn(|j| (model.joints[j].lower, model.joints[j].upper))
}

fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// Solves every frame of `demo` for `model`'s arm.
pub fn correspond(model: &Model, demo: &Demonstration, opts: &Options) -> Correspondence {
    let targets = targets(model, demo);
    let mut data = Data::new(model);
    let mut q = opts.x0;
    q[4..7].copy_from_slice(&opts.rest);
    let mapping = if opts.mapping == Mapping::Hand && demo.hand.is_some() { Mapping::Hand } else { Mapping::Paper };
    let mut out = Correspondence {
        t: demo.t.clone(),
        q: Vec::with_capacity(targets.len()),
        frames: Vec::with_capacity(targets.len()),
        mapping,
    };
    for (l, tg) in targets.iter().enumerate() {
        if l == 0 && opts.solver == Solver::Fast {
            q = first_frame_start(model, &mut data, tg, opts);
        }
        let (mut iterations, mut capped) = match opts.solver {
            Solver::Fast => solve_fast(model, &mut data, tg, &mut q, opts),
            Solver::Paper => solve_paper(model, &mut data, tg, &mut q, opts),
        };
        if let (Mapping::Hand, Some(hand)) = (mapping, &tg.hand) {
            if l == 0 {
                q = first_hand_start(model, &mut data, hand, &q, opts);
            }
            let dt = (l > 0).then(|| demo.t[l] - demo.t[l - 1]);
            let (it, cap) = solve_hand(model, &mut data, hand, dt, &mut q, opts);
            iterations += it;
            capped |= cap;
        }
        forward_kinematics_unchecked(model, &mut data, &q);
        let (ae, aw) = axes(model, &data);
        let limit_contacts =
            (0..7).filter(|&i| q[i] <= model.joints[i].lower + 1e-9 || q[i] >= model.joints[i].upper - 1e-9).collect();
        let limit_violations =
            (0..7).filter(|&i| q[i] < model.joints[i].lower - 1e-9 || q[i] > model.joints[i].upper + 1e-9).collect();
        out.frames.push(FrameReport {
            elbow_axis_error_deg: angle(&ae, &tg.elbow).to_degrees(),
            wrist_axis_error_deg: angle(&aw, &tg.wrist).to_degrees(),
            objective: (tg.elbow - ae).norm() + (tg.wrist - aw).norm(),
            hand_error_deg: tg.hand.as_ref().map(|h| hand_angle(&robot_hand_axes(&data), h).to_degrees()),
            iterations,
            limit_contacts,
            limit_violations,
            capped,
        });
        out.q.push(q);
    }
    out
}

/// The first frame has no previous answer. The objective has several local minima (elbow
/// "up" or "down" branches), so `Fast` tries x0 and a few spread starts and keeps the best.
fn first_frame_start(model: &Model, data: &mut Data, tg: &Targets, opts: &Options) -> [f64; 7] {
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
    solve_axes(model, data, ARM_JOINTS, &axes, &[tg.elbow, tg.wrist], &limits(model), None, q, opts)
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
    let prev = *q;
    solve_axes(model, data, HAND_JOINTS, &axes, &[hand.long, hand.across], &bounds, Some(&prev), q, opts)
}

/// Levenberg-Marquardt on r(q) = [a_1(q) - d_1; a_2(q) - d_2] over the joints `joints`, where
/// a_i is the unit vector `axes[i].1` fixed in link `axes[i].0` (world coordinates after FK) and
/// d_i the target; the exact Jacobian column of joint j is z_j x a_i for a joint before or at
/// that link (0 after it). The damping is raised until a step lowers the cost; each step is
/// projected onto `bounds` [rad] (the joint limits, or tighter). With `prior` (the
/// previous frame's answer) the cost gains [`STEP_WEIGHT`] |q_J - prior_J|^2. Stops when both
/// angles are below `opts.tolerance_rad`, the gradient vanishes, or no step descends.
#[allow(clippy::too_many_arguments)]
fn solve_axes<const K: usize>(
    model: &Model,
    data: &mut Data,
    joints: [usize; K],
    axes: &[(usize, Vector3<f64>); 2],
    targets: &[Vector3<f64>; 2],
    bounds: &[(f64, f64); 7],
    prior: Option<&[f64; 7]>,
    q: &mut [f64; 7],
    opts: &Options,
) -> (usize, bool) {
    let current = |data: &Data| -> [Vector3<f64>; 2] {
        [data.link_pose[axes[0].0].rot * axes[0].1, data.link_pose[axes[1].0].rot * axes[1].1]
    };
    let (q0, rho) = prior.map_or((*q, 0.0), |p| (*p, STEP_WEIGHT));
    let pull = |q: &[f64; 7]| rho * joints.iter().map(|&j| (q[j] - q0[j]).powi(2)).sum::<f64>();
    let axes_cost = |a: &[Vector3<f64>; 2]| (a[0] - targets[0]).norm_squared() + (a[1] - targets[1]).norm_squared();
    let mut mu = 1e-6;
    forward_kinematics_unchecked(model, data, q);
    let mut a = current(data);
    let mut cost = axes_cost(&a) + pull(q);
    for it in 0..opts.fast_max_iterations {
        if angle(&a[0], &targets[0]).max(angle(&a[1], &targets[1])) < opts.tolerance_rad {
            return (it, false);
        }
        // J^T J and J^T r over the joints; column j: [z_j x a_1; z_j x a_2] (0 past the link).
        let mut jtj = nalgebra::SMatrix::<f64, K, K>::zeros();
        let mut jtr = nalgebra::SVector::<f64, K>::zeros();
        let r = [a[0] - targets[0], a[1] - targets[1]];
        let mut cols = [[Vector3::zeros(); 2]; K];
        for (col, &j) in cols.iter_mut().zip(&joints) {
            let z = data.link_pose[j].rot * model.axis[j];
            for i in 0..2 {
                col[i] = if j <= axes[i].0 { z.cross(&a[i]) } else { Vector3::zeros() };
            }
        }
        for i in 0..K {
            jtr[i] = cols[i][0].dot(&r[0]) + cols[i][1].dot(&r[1]);
            for k in 0..K {
                jtj[(i, k)] = cols[i][0].dot(&cols[k][0]) + cols[i][1].dot(&cols[k][1]);
            }
        }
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
                trial[j] = (trial[j] + step[i]).clamp(bounds[j].0, bounds[j].1);
            }
            forward_kinematics_unchecked(model, data, &trial);
            let ta = current(data);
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
fn first_hand_start(model: &Model, data: &mut Data, hand: &HandAxes, q: &[f64; 7], opts: &Options) -> [f64; 7] {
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
