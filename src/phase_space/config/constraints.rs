//! Which constraints a fit imposes ([`Constraints`], each switchable) and the torque limits they
//! give the two subproblems.
use serde::{Deserialize, Serialize};

use super::default_true;

/// Which constraints are imposed (each switchable).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Constraints {
    /// Eq. 13: joint limits at every sample, in the robot's joint coordinates.
    pub joint_limits: bool,
    /// Eq. 14: |tau_j| <= limit at every sample [N m]; one value for every joint, or `None`.
    pub torque_limit: Option<f64>,
    /// Eq. 14 with each joint's own motor effort (the model's, e.g. 2.5 and 1 N m for the YuMi's
    /// last two wrist motors) as its limit, `torque_limit` a further cap on every joint: a fit
    /// then never asks a motor for more than it has. Default true; false is eq. 14 as printed
    /// (one scalar, or none).
    #[serde(default = "default_true")]
    pub motor_efforts: bool,
    /// Fraction of each motor's effort the fit keeps free for the feedback (with
    /// `motor_efforts`): a motor at its effort clamps, and a clamped computed-torque loop loses
    /// the path. Default 0.10 (measured on the corpus: docs/psm.md, section 6).
    #[serde(default = "default_effort_margin")]
    pub effort_margin: f64,
    /// Fraction of `torque_limit` the fit keeps free (it imposes `limit (1 - margin)`): the
    /// closed loop's feedback, correcting the small drift of a 1 kHz discrete run from the learned
    /// path, adds torque where the limit binds (the need measured in docs/psm.md, section 6).
    /// Default 0.01; 0 is eq. 14 as printed.
    #[serde(default = "default_margin")]
    pub torque_margin: f64,
    /// Eqs. 15-17: value, first and second derivative continuous at the cut points.
    pub continuity: bool,
    /// The PSTF's acceleration `k_j q'_1 + c_j` continuous at the cut points (not in the paper:
    /// eq. 3's PSTFs are continuous in energy only, and the commanded acceleration would step
    /// at every cut point; docs/psm.md, section 3). Default true.
    #[serde(default = "default_true")]
    pub accel_continuity: bool,
    /// The PSTF's acceleration at the first cut point non-negative, `k_0 P'_1 + c_0 >= 0`: the
    /// motion leaves its start towards the goal instead of first braking (not in the paper; a
    /// sub-movement that starts near rest would otherwise dip to the eq. 23 floor and stall there
    /// for as long as epsilon lets it: docs/psm.md, section 3). Default true.
    #[serde(default = "default_true")]
    pub departure: bool,
    /// A floor under the learned phase speed, as a fraction of the demonstrated one: at every
    /// sample after the first and before the last segment, `E_1(Q'_l1) >= 1/2 (fraction
    /// Qd'_l1)^2` (not in the paper, whose eq. 23 only keeps E_1 > 0: C1, an error in energy,
    /// barely weighs a slow stretch, and the fit let E_1 fall to eq. 23's floor where the
    /// demonstrator paused, so the PSM stalled there for longer than the human did; docs/psm.md,
    /// section 3). Default 0.5; `None`: off.
    #[serde(default = "default_speed_floor")]
    pub speed_floor: Option<f64>,
    /// A ceiling over the learned phase speed, as a multiple of the demonstrated one: at every
    /// sample after the first, `E_1(Q'_l1) <= 1/2 (factor max(Qd'_l1, v_j))^2` with `v_j` the
    /// demonstration's mean phase speed over the sample's segment, frames dropped as held counted
    /// once (not in the paper: C1, an error in energy, barely weighs a slow stretch, and the
    /// portrait crossed a demonstrator's creep several times faster than the human did, ahead of
    /// the demonstration from there on; docs/psm.md, section 3). Default 2.5; `None`: off.
    #[serde(default = "default_speed_ceiling")]
    pub speed_ceiling: Option<f64>,
    /// Our addition to eq. 22: qdd'_1 = 0 at the final goal (the last sub-movement arrives with no
    /// acceleration left, and the goal's PD law takes over without a torque step). Default on;
    /// off in the `pour` preset.
    #[serde(default = "default_true")]
    pub arrival: bool,
    /// Eqs. 18-21: start and end position and path direction.
    pub boundary: bool,
    /// Eq. 22: E_1 at the goal = epsilon.
    pub final_energy: bool,
    /// Eq. 23: E_1 > 0 everywhere (imposed as E_1 >= epsilon / 2 on a grid).
    pub positive_energy: bool,
}

impl Default for Constraints {
    fn default() -> Self {
        Constraints {
            joint_limits: true,
            torque_limit: None,
            motor_efforts: true,
            effort_margin: default_effort_margin(),
            torque_margin: default_margin(),
            continuity: true,
            accel_continuity: true,
            departure: true,
            speed_floor: default_speed_floor(),
            speed_ceiling: default_speed_ceiling(),
            arrival: true,
            boundary: true,
            final_energy: true,
            positive_energy: true,
        }
    }
}

fn default_margin() -> f64 {
    0.01
}

fn default_speed_floor() -> Option<f64> {
    Some(0.5)
}

fn default_speed_ceiling() -> Option<f64> {
    Some(2.5)
}

fn default_effort_margin() -> f64 {
    0.10
}

impl Constraints {
    /// The torque limit the fit imposes on each joint [N m], given the motors' `effort`
    /// (`nv`): the smaller of `torque_limit (1 - torque_margin)` and, with `motor_efforts`,
    /// `effort_j (1 - effort_margin)`; `None` when nothing limits the torque.
    pub fn fit_torque_limits(&self, effort: &[f64]) -> Option<[f64; 7]> {
        if !self.motor_efforts && self.torque_limit.is_none() {
            return None;
        }
        let cap = self.torque_limit.map_or(f64::INFINITY, |l| l * (1.0 - self.torque_margin));
        Some(std::array::from_fn(|j| {
            let motor = if self.motor_efforts { effort[j] * (1.0 - self.effort_margin) } else { f64::INFINITY };
            motor.min(cap)
        }))
    }

    /// The limit the spline problem imposes [N m]: the user's `torque_limit` only (the motors'
    /// efforts bind the timing, which the PSTF problem decides exactly; the spline problem keeps
    /// the demonstrated path unless a user limit asks it to move: docs/psm.md, section 6).
    pub fn spline_torque_limits(&self) -> Option<[f64; 7]> {
        self.torque_limit.map(|l| [l * (1.0 - self.torque_margin); 7])
    }

    /// Whether eq. 14 is imposed at all (a user limit or the motors' efforts).
    pub fn limits_torque(&self) -> bool {
        self.motor_efforts || self.torque_limit.is_some()
    }
}
