//! The paper's experiments (section IV) as `validate` runs them by default: scaption from the
//! real UI-PRMD repetition [`corpus::DEFAULT_SCAPTION`] and **synthetic** milk pouring (no public
//! recording exists; its hand mapped and its runs judged on the pour, [`Task::Pour`]), each at 0
//! and 1 kg; scaption at 0 kg with a push; scaption at 1 kg with the paper's 16 N m torque limit;
//! and, after these, scaption and pouring at 1 kg under the paper's ratio of limit to DMP peak
//! (the calibrated cases: a fitted limit checked in the physics; the paper's 16 N m does not bind
//! on our pour, which needs less than our scaption).
use super::case::Case;
use super::task::Task;
use crate::closed_loop::Push;
use crate::demo::recording::{read, ReadOptions};
use crate::demo::synthetic::{HumanArm, Motion};
use crate::demo::{corpus, input};
use crate::experiments::error::ExperimentError;

/// The paper's torque limit on scaption at 1 kg [N m].
pub const PAPER_TORQUE_LIMIT_NM: f64 = 16.0;

/// The push of the perturbation experiment: 60 N down on the payload for 50 ms, at 40% of the
/// motion of length `duration_s` [s].
pub fn downward_push(duration_s: f64) -> Push {
    Push { at_s: 0.4 * duration_s, duration_s: 0.05, force: [0.0, 0.0, -60.0] }
}

/// The cases, in the order `summary.json` lists them. An error names the recording that cannot
/// be read.
pub fn paper_cases() -> Result<Vec<Case>, ExperimentError> {
    let scaption = read(&corpus::vicon(corpus::DEFAULT_SCAPTION), &ReadOptions::default())?;
    let pour = input::load(None, Some(Motion::Pour), &ReadOptions::default(), &HumanArm::default())?;
    let case = |motion: &str, demo: &crate::demo::Demonstration, kg: f64, limit: Option<f64>| {
        Case::new(motion, demo.clone(), kg, limit)
    };
    let mut cases = Vec::new();
    for kg in [0.0, 1.0] {
        cases.push(case("scaption", &scaption, kg, None)?);
        cases.push(case("pour", &pour, kg, None)?.with_task(Task::Pour));
    }
    // Perturbation: both controllers must still reach the goal.
    let mut pushed = case("scaption", &scaption, 0.0, None)?;
    pushed.push = Some(downward_push(scaption.duration()));
    cases.push(pushed);
    // The paper's 16 N m case. With the imitation preset our Algorithm 2 finds no feasible fit
    // (docs/results.md): the fit's error is reported.
    cases.push(case("scaption", &scaption, 1.0, Some(PAPER_TORQUE_LIMIT_NM))?);
    // The calibrated cases (the paper's ratio of limit to DMP peak, scaption and pour at 1 kg)
    // depend on the DMP's runs: `validate` builds them from [`plain_1kg`] and `limits::calibrated`.
    Ok(cases)
}

/// The plain case of `motion` at 1 kg (no limit, no push): the template of its calibrated case.
pub fn plain_1kg<'a>(cases: &'a [Case], motion: &str) -> Result<&'a Case, ExperimentError> {
    cases
        .iter()
        .find(|c| c.motion == motion && c.payload_kg() == 1.0 && c.torque_limit_nm().is_none() && c.push.is_none())
        .ok_or_else(|| ExperimentError::run(format!("the plain {motion} case at 1 kg"), "not among the cases"))
}

/// The paper's Table III [N^2 m^2]: (motion, payload kg, PSM, DMP).
pub const PAPER_TABLE_III: [(&str, f64, f64, f64); 4] = [
    ("scaption", 0.0, 107.9, 109.9),
    ("scaption", 1.0, 188.9, 190.6),
    ("pour", 0.0, 31.4, 38.2),
    ("pour", 1.0, 84.6, 110.6),
];
