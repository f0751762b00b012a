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
//! roll), 6th (joint_5, wrist bend) and 7th (joint_6, flange roll) are unobserved. Rule: they are
//! held at [`Options::rest`] (default 0, mid-range for each; the gripper in line with the
//! forearm). The 3rd joint (joint_7, humeral rotation) is seen only through a bent elbow: with a
//! straight arm it is undetermined, and the damping keeps it at the previous frame's value.
use nalgebra::{Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use crate::robot::data::Data;
use crate::demo::Demonstration;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;

/// Index of the elbow axis (joint_7, the 3rd in kinematic order).
pub const ELBOW_AXIS: usize = 2;
/// Index of the wrist axis (joint_4, the 5th in kinematic order).
pub const WRIST_AXIS: usize = 4;
/// The joints the objective sees (joint_1, joint_2, joint_7, joint_3).
const SEEN: usize = 4;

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
    /// Values of the unobserved joints 5, 6, 7 [rad].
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
        Options { solver: Solver::Fast, rest: [0.0; 3], x0: [0.0; 7], theta: 0.001, lambda: 0.0001, u: 0.005, paper_max_iterations: 1_000_000, tolerance_rad: 1e-10, fast_max_iterations: 100 }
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
    /// Iterations used.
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
        Summary {
            frames: self.frames.len(),
            arm,
            solver,
            mean_axis_error_deg: errs.clone().sum::<f64>() / (2.0 * n),
            max_axis_error_deg: errs.fold(0.0, f64::max),
            limit_contacts: self.frames.iter().filter(|f| !f.limit_contacts.is_empty()).count(),
            limit_violations: self.frames.iter().filter(|f| !f.limit_violations.is_empty()).count(),
            capped_frames: self.frames.iter().filter(|f| f.capped).count(),
            mean_iterations: self.frames.iter().map(|f| f.iterations as f64).sum::<f64>() / n,
            seconds,
        }
    }

    /// Per-frame report CSV.
    pub fn frames_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("t,elbow_axis_error_deg,wrist_axis_error_deg,objective,iterations,capped,limit_contacts,limit_violations\n");
        for (t, f) in self.t.iter().zip(&self.frames) {
            let list = |v: &[usize]| v.iter().map(|j| (j + 1).to_string()).collect::<Vec<_>>().join(" ");
            writeln!(s, "{t:?},{:?},{:?},{:?},{},{},{},{}", f.elbow_axis_error_deg, f.wrist_axis_error_deg, f.objective, f.iterations, f.capped, list(&f.limit_contacts), list(&f.limit_violations)).unwrap();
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
}

/// The targets of every frame: D^e, D^w normalised and turned from the demonstration's body
/// frame into world coordinates (the robot body frame's axes are the world's).
pub fn targets(model: &Model, demo: &Demonstration) -> Vec<Targets> {
    let r = model.base_pose.rot;
    demo.upper_arm().iter().zip(demo.forearm()).map(|(e, w)| Targets { elbow: r * e.normalize(), wrist: r * w.normalize() }).collect()
}

/// The two axes at q (needs `data` FK'd at q): a_e, a_w in world coordinates.
fn axes(model: &Model, data: &Data) -> (Vector3<f64>, Vector3<f64>) {
    (data.link_pose[ELBOW_AXIS].rot * model.axis[ELBOW_AXIS], data.link_pose[WRIST_AXIS].rot * model.axis[WRIST_AXIS])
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
    let mut out = Correspondence { t: demo.t.clone(), q: Vec::with_capacity(targets.len()), frames: Vec::with_capacity(targets.len()) };
    for (l, tg) in targets.iter().enumerate() {
        if l == 0 && opts.solver == Solver::Fast {
            q = first_frame_start(model, &mut data, tg, opts);
        }
        let (iterations, capped) = match opts.solver {
            Solver::Fast => solve_fast(model, &mut data, tg, &mut q, opts),
            Solver::Paper => solve_paper(model, &mut data, tg, &mut q, opts),
        };
        forward_kinematics_unchecked(model, &mut data, &q);
        let (ae, aw) = axes(model, &data);
        let limit_contacts = (0..7).filter(|&i| q[i] <= model.joints[i].lower + 1e-9 || q[i] >= model.joints[i].upper - 1e-9).collect();
        let limit_violations = (0..7).filter(|&i| q[i] < model.joints[i].lower - 1e-9 || q[i] > model.joints[i].upper + 1e-9).collect();
        out.frames.push(FrameReport {
            elbow_axis_error_deg: angle(&ae, &tg.elbow).to_degrees(),
            wrist_axis_error_deg: angle(&aw, &tg.wrist).to_degrees(),
            objective: (tg.elbow - ae).norm() + (tg.wrist - aw).norm(),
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

/// Levenberg-Marquardt on the 6-vector residual over the 4 seen joints, projected onto the
/// joint limits. Returns (iterations, capped).
pub fn solve_fast(model: &Model, data: &mut Data, tg: &Targets, q: &mut [f64; 7], opts: &Options) -> (usize, bool) {
    let mut mu = 1e-6;
    forward_kinematics_unchecked(model, data, q);
    let (mut ae, mut aw) = axes(model, data);
    let mut cost = (ae - tg.elbow).norm_squared() + (aw - tg.wrist).norm_squared();
    for it in 0..opts.fast_max_iterations {
        if angle(&ae, &tg.elbow).max(angle(&aw, &tg.wrist)) < opts.tolerance_rad {
            return (it, false);
        }
        // J^T J and J^T r over the seen joints; column j: [z_j x a_e (j <= 2); z_j x a_w].
        let mut jtj = Matrix4::zeros();
        let mut jtr = Vector4::zeros();
        let re = ae - tg.elbow;
        let rw = aw - tg.wrist;
        let mut cols = [[Vector3::zeros(); 2]; SEEN];
        for (j, col) in cols.iter_mut().enumerate() {
            let z = data.link_pose[j].rot * model.axis[j];
            col[0] = if j < ELBOW_AXIS { z.cross(&ae) } else { Vector3::zeros() };
            col[1] = z.cross(&aw);
        }
        for i in 0..SEEN {
            jtr[i] = cols[i][0].dot(&re) + cols[i][1].dot(&rw);
            for k in 0..SEEN {
                jtj[(i, k)] = cols[i][0].dot(&cols[k][0]) + cols[i][1].dot(&cols[k][1]);
            }
        }
        // Try steps, raising the damping until the cost falls.
        let mut accepted = false;
        for _ in 0..30 {
            let mut a = jtj;
            for i in 0..SEEN {
                a[(i, i)] += mu * (1.0 + jtj[(i, i)]);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-jtr))) else {
                mu *= 10.0;
                continue;
            };
            let mut trial = *q;
            for i in 0..SEEN {
                trial[i] = (trial[i] + step[i]).clamp(model.joints[i].lower, model.joints[i].upper);
            }
            forward_kinematics_unchecked(model, data, &trial);
            let (te, tw) = axes(model, data);
            let tcost = (te - tg.elbow).norm_squared() + (tw - tg.wrist).norm_squared();
            if tcost < cost {
                *q = trial;
                (ae, aw, cost) = (te, tw, tcost);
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
