//! Task measures: whether a run did what the demonstration was for, beside how closely it
//! followed it. One task so far, pouring: the hand reaches the demonstration's pour pose (its
//! position within [`POUR_POSITION_TOL_M`] and its tilt within [`POUR_TILT_TOL_DEG`]), stays
//! there for at least [`POUR_DWELL_FRACTION`] of the time the demonstration stays, and returns to
//! the demonstration's last pose within the same tolerances.
//!
//! Positions are the robot's: the demonstration's at a frame is the payload point at the
//! corresponded joint angles Q (FK), the run's at its executed joint angles. Orientations are the
//! human's hand against the robot's (`correspondence::robot_hand_axes`, the frame the hand mapping
//! matches to the human's): the tilt to reach is the human's, so a mapping that holds the wrist
//! still cannot pass. The pour pose is the demonstration's frame whose hand is turned furthest from
//! its first frame's (the tilt); the dwells count every sample within both tolerances of it.
use serde::{Deserialize, Serialize};

use crate::closed_loop::Record;
use crate::correspondence::{hand_angle, robot_hand_axes};
use crate::demo::HandAxes;
use crate::experiments::error::ExperimentError;
use crate::robot::fk::payload_position;
use crate::robot::{Data, Model};

/// The pour pose's position tolerance [m].
pub const POUR_POSITION_TOL_M: f64 = 0.03;
/// The pour pose's tilt (hand orientation) tolerance [deg].
pub const POUR_TILT_TOL_DEG: f64 = 10.0;
/// The share of the demonstrated dwell a run must stay at the pour pose.
pub const POUR_DWELL_FRACTION: f64 = 0.8;

/// The task a case is judged on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    /// Pouring (module docs).
    Pour,
}

impl Task {
    /// The task of a command's case: `flag` if given, else the pour for the synthetic pour
    /// (`synthetic`, the motion generated when no recording is read), else none. An error, naming
    /// the recording, when the task needs hand markers that `demo` does not have.
    pub fn of_input(
        flag: Option<Task>,
        synthetic: Option<crate::demo::synthetic::Motion>,
        demo: &crate::demo::Demonstration,
    ) -> Result<Option<Task>, ExperimentError> {
        let task = flag.or((synthetic == Some(crate::demo::synthetic::Motion::Pour)).then_some(Task::Pour));
        match (task, &demo.hand) {
            (Some(Task::Pour), None) => Err(ExperimentError::flag(
                "--task pour",
                format!(
                    "{} has no hand markers (the pour is judged on the hand's tilt; UI-PRMD's WRA, WRB, FIN or the CSV's hand columns)",
                    demo.source.display()
                ),
            )),
            _ => Ok(task),
        }
    }
}

/// How a run did at the pour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PourOutcome {
    /// Reached, dwelt and returned.
    pub success: bool,
    /// Some sample within both tolerances of the pour pose.
    pub reached: bool,
    /// At the run's sample nearest the pour pose (the largest of position / tolerance and tilt /
    /// tolerance smallest): its distance [m] ...
    pub pour_position_error_m: f64,
    /// ... and its hand's angle to the pour pose's [deg].
    pub pour_tilt_error_deg: f64,
    /// The demonstration's tilt at the pour pose: its hand's angle to its first frame's [deg].
    pub demo_tilt_deg: f64,
    /// Time the run stays within both tolerances of the pour pose [s].
    pub dwell_s: f64,
    /// Time the demonstration stays within them [s].
    pub demo_dwell_s: f64,
    /// The run's last sample within both tolerances of the demonstration's last pose.
    pub returned: bool,
    /// That last sample's distance to the demonstration's last pose [m].
    pub return_error_m: f64,
}

/// A hand pose on the robot: the payload point [m] and the hand's axes.
struct Pose {
    pos: nalgebra::Vector3<f64>,
    hand: HandAxes,
}

fn pose(model: &Model, data: &mut Data, q: &[f64; 7]) -> Pose {
    let pos = payload_position(model, data, q).unwrap_or_else(|_| nalgebra::Vector3::repeat(f64::NAN));
    Pose { pos, hand: robot_hand_axes(data) }
}

/// The run's distance and angle [m, deg] to `target`.
fn error(p: &Pose, target: &Pose) -> (f64, f64) {
    ((p.pos - target.pos).norm(), hand_angle(&p.hand, &target.hand).to_degrees())
}

fn within((d, a): (f64, f64)) -> bool {
    d <= POUR_POSITION_TOL_M && a <= POUR_TILT_TOL_DEG
}

/// The pour measure of `rec` against the demonstration: its joint angles `q_demo` at times
/// `t_demo` [s] on the arm of `model`, and its human hand's axes `hand` (one per frame, in the
/// frame the correspondence maps to the robot's base).
pub fn pour(rec: &Record, model: &Model, t_demo: &[f64], q_demo: &[[f64; 7]], hand: &[HandAxes]) -> PourOutcome {
    let mut data = Data::new(model);
    let demo: Vec<Pose> =
        q_demo.iter().zip(hand).map(|(q, h)| Pose { hand: *h, ..pose(model, &mut data, q) }).collect();
    let tilt: Vec<f64> = demo.iter().map(|p| hand_angle(&demo[0].hand, &p.hand).to_degrees()).collect();
    let at = (0..demo.len()).fold(0, |b, l| if tilt[l] > tilt[b] { l } else { b });
    let target = &demo[at];
    let demo_dt = (t_demo[t_demo.len() - 1] - t_demo[0]) / (t_demo.len() - 1).max(1) as f64;
    let demo_dwell_s = demo.iter().filter(|p| within(error(p, target))).count() as f64 * demo_dt;
    let run_dt = if rec.t.len() > 1 { rec.t[1] - rec.t[0] } else { 0.0 };
    let (mut dwell, mut nearest) = (0usize, (f64::INFINITY, f64::INFINITY));
    let mut last = None;
    for q in &rec.q {
        let p = pose(model, &mut data, q);
        let e = error(&p, target);
        dwell += within(e) as usize;
        if (e.0 / POUR_POSITION_TOL_M).max(e.1 / POUR_TILT_TOL_DEG)
            < (nearest.0 / POUR_POSITION_TOL_M).max(nearest.1 / POUR_TILT_TOL_DEG)
        {
            nearest = e;
        }
        last = Some(p);
    }
    let back = error(&last.expect("a run has samples"), &demo[demo.len() - 1]);
    let (reached, returned, dwell_s) = (within(nearest), within(back), dwell as f64 * run_dt);
    PourOutcome {
        success: reached && returned && dwell_s >= POUR_DWELL_FRACTION * demo_dwell_s,
        reached,
        pour_position_error_m: nearest.0,
        pour_tilt_error_deg: nearest.1,
        demo_tilt_deg: tilt[at],
        dwell_s,
        demo_dwell_s,
        returned,
        return_error_m: back.0,
    }
}
