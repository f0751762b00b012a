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
use serde::{Deserialize, Serialize};

mod axes;
mod fast;
pub mod overlay;
mod paper;

pub use axes::{hand_angle, robot_hand_axes, targets, Targets, ELBOW_AXIS, WRIST_AXIS};
pub use fast::{solve_fast, solve_hand};
pub use paper::{paper_step, solve_paper};

use crate::demo::Demonstration;
use crate::robot::data::Data;
use crate::robot::fk::forward_kinematics_unchecked;
use crate::robot::model::Model;
use axes::{angle, axes};
use fast::{first_frame_start, first_hand_start};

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
