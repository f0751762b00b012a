//! What a fit reports: its typed status ([`FitStatus`]) or error ([`FitError`], naming the
//! constraint family), every alternation's objective terms and solver outcomes, and the checks
//! of its result ([`Verification`]).
use serde::{Deserialize, Serialize};

use super::certificate::Certificate;
use super::qp::{Family, Solution, SolveStatus};
use crate::phase_space::config::PsmConfig;

/// Why a fit failed.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// A subproblem has no solution: the families named make it so.
    #[error("sub-movement {sub_movement}, alternation {alternation}: the {subproblem} problem is infeasible because of {} (relax or switch off that constraint, e.g. a higher torque limit){}", families.iter().map(|f| f.describe()).collect::<Vec<_>>().join(" and "), certificate.as_ref().map_or(String::new(), |c| format!("; not statically infeasible: {c}")))]
    Infeasible {
        /// Sub-movement (0-based).
        sub_movement: usize,
        /// Alternation (0 = the initial spline fit).
        alternation: usize,
        /// `PSTF (k, c)` or `spline (A)`.
        subproblem: &'static str,
        /// The families whose removal alone makes it feasible.
        families: Vec<Family>,
        /// The fixed pose nearest to the torque limits (below them: `certificate`), if any.
        certificate: Option<Box<Certificate>>,
    },
    /// A pose the method fixes needs more torque than a limit of the fit allows (found before
    /// Algorithm 2, `certificate`): no fit can meet the limit.
    #[error("{0}")]
    StaticallyInfeasible(Box<Certificate>),
    /// The solver broke down (no usable iterate).
    #[error("sub-movement {sub_movement}: the {subproblem} problem ended with status {status}")]
    Solver {
        /// Sub-movement.
        sub_movement: usize,
        /// Which problem.
        subproblem: &'static str,
        /// How the solve ended.
        status: SolveStatus,
    },
    /// The demonstration cannot be learned (too short, a sub-movement that does not move).
    #[error("{0}")]
    BadDemonstration(String),
    /// The configuration is invalid or does not match the model (payload).
    #[error("{0}")]
    BadConfig(String),
}

/// How a fit that returned a policy went: the worst solver outcome met on the way, for the user
/// to see (the fit is usable in every case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FitStatus {
    /// Every subproblem solved to the tolerances.
    Solved,
    /// An intermediate PSTF problem could not meet the torque limit with the current path and
    /// was solved without it (`status`; `with_limits`: how the problem with it ended); the last
    /// PSTF problem met the limit.
    LimitsRelaxed {
        /// The solve without the torque-limit rows.
        status: SolveStatus,
        /// The solve with them.
        with_limits: SolveStatus,
    },
    /// A subproblem stopped at Clarabel's iteration cap; its iterate was used.
    IterationCap,
    /// A subproblem ended otherwise short of `Solved` (e.g. `AlmostSolved`) with a usable iterate.
    Inaccurate {
        /// How it ended.
        status: SolveStatus,
    },
    /// A sub-movement was infeasible with rows this implementation adds to the paper's problem
    /// and was fitted without those that the infeasibility named; the paper's constraints hold.
    AddedRowsDropped {
        /// Without the arrival's torque-change bound (`fit::arrival`).
        #[serde(default)]
        arrival_step: bool,
        /// Without the departure row (qdd'_1 >= 0 at the start).
        departure: bool,
        /// Without the arrival row (qdd'_1 = 0 at the final goal).
        arrival: bool,
        /// Without the speed floor.
        speed_floor: bool,
        /// Without the speed ceiling.
        #[serde(default)]
        speed_ceiling: bool,
        /// Without the acceleration continuity at the cut points.
        accel_continuity: bool,
    },
}

impl FitStatus {
    /// Which of this implementation's rows a fit with this status was made without, but the
    /// departure row: the arrival's torque-change bound, the arrival row, the speed floor, the
    /// speed ceiling, the acceleration continuity.
    pub fn rows_dropped_but_departure(&self) -> [bool; 5] {
        match *self {
            FitStatus::AddedRowsDropped {
                arrival_step, arrival, speed_floor, speed_ceiling, accel_continuity, ..
            } => [arrival_step, arrival, speed_floor, speed_ceiling, accel_continuity],
            _ => [false; 5],
        }
    }

    /// The status one solve contributes.
    pub fn of(solution: &Solution) -> Self {
        match (solution.relaxed_from, solution.status) {
            (Some(with_limits), status) => Self::LimitsRelaxed { status, with_limits },
            (None, SolveStatus::Solved) => Self::Solved,
            (None, SolveStatus::MaxIterations) => Self::IterationCap,
            (None, status) => Self::Inaccurate { status },
        }
    }

    /// Every subproblem solved to the tolerances.
    pub fn is_solved(self) -> bool {
        self == Self::Solved
    }

    /// The first status in `statuses` that is not `Solved`, else `Solved`.
    pub fn worst(statuses: impl IntoIterator<Item = Self>) -> Self {
        statuses.into_iter().find(|s| !s.is_solved()).unwrap_or(Self::Solved)
    }
}

impl std::fmt::Display for FitStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Solved => write!(f, "Solved"),
            Self::LimitsRelaxed { status, with_limits } => write!(f, "{status} (torque limits relaxed: {with_limits})"),
            Self::IterationCap => write!(f, "{}", SolveStatus::MaxIterations),
            Self::Inaccurate { status } => write!(f, "{status}"),
            Self::AddedRowsDropped {
                arrival_step,
                departure,
                arrival,
                speed_floor,
                speed_ceiling,
                accel_continuity,
            } => {
                let names: Vec<&str> = [
                    (*arrival_step, "arrival's torque change"),
                    (*departure, "departure"),
                    (*arrival, "arrival"),
                    (*speed_floor, "speed floor"),
                    (*speed_ceiling, "speed ceiling"),
                    (*accel_continuity, "acceleration continuity"),
                ]
                .iter()
                .filter(|(on, _)| *on)
                .map(|(_, n)| *n)
                .collect();
                write!(f, "Solved without the added rows that made it infeasible: {}", names.join(", "))
            }
        }
    }
}

/// The basis objective values at a solution.
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct ObjectiveTerms {
    /// C1: energy difference [rad^4/s^4].
    pub c1: f64,
    /// C2: squared torque, model of eq. 11 [N^2 m^2], summed over samples.
    pub c2: f64,
    /// C3: squared torque change [N^2 m^2].
    pub c3: f64,
    /// C4: squared spline error [rad^2].
    pub c4: f64,
}

/// One alternation.
#[derive(Debug, Clone, Serialize)]
pub struct Alternation {
    /// 1-based.
    pub index: usize,
    /// Objective terms after it.
    pub terms: ObjectiveTerms,
    /// Worst violation of any constraint at the samples after it, and its family.
    pub worst_violation: f64,
    /// See `worst_violation`.
    pub violation_family: Option<Family>,
    /// The PSTF solve.
    pub pstf: Solution,
    /// The spline solve.
    pub spline: Solution,
    /// Relative change of (k, c) and A.
    pub change: f64,
    /// Wall time [s].
    pub seconds: f64,
}

/// What the fit verified of its result, at the samples and on a dense grid (10 points between
/// consecutive samples).
#[derive(Debug, Clone, Serialize, Default)]
pub struct Verification {
    /// Largest joint-limit excess at the samples [rad] (<= 0 when held).
    pub joint_limit_samples: f64,
    /// The same on the dense grid.
    pub joint_limit_dense: f64,
    /// Largest |tau_j| - limit at the samples [N m] (the learner's torque model; the limit the fit
    /// imposes on each joint, `Constraints::fit_torque_limits`), if a limit is set.
    pub torque_limit_samples: f64,
    /// The same on the dense grid.
    pub torque_limit_dense: f64,
    /// Largest |tau_j| at the samples [N m].
    pub peak_torque: f64,
    /// Largest jump of f, f', f'' at the cut points.
    pub continuity: f64,
    /// Largest jump of the PSTF's acceleration k x + c at the cut points, relative to its size
    /// (0 when `accel_continuity` is off and not imposed: then it is not checked).
    pub accel_continuity: f64,
    /// How far qdd'_1 at the first cut point is below 0 [rad/s^2] (0 when `departure` is off).
    pub departure: f64,
    /// |qdd'_1| at the final goal [rad/s^2] (0 when `arrival` is off or not the last sub-movement).
    #[serde(default)]
    pub arrival: f64,
    /// Largest error of eqs. 18-21.
    pub boundary: f64,
    /// |E_1(goal) - epsilon|.
    pub final_energy: f64,
    /// Smallest E_1 at the samples and on the dense grid.
    pub min_energy: f64,
    /// Largest shortfall of E_1 below the speed floor at its samples [rad^2/s^2] (0 when held or
    /// off).
    pub speed_floor: f64,
    /// Largest excess of E_1 over the speed ceiling at its samples [rad^2/s^2] (0 when held or
    /// off).
    #[serde(default)]
    pub speed_ceiling: f64,
}

impl Verification {
    /// The worst residual of the hard constraints at the samples: joint-limit excess, continuity
    /// (splines and PSTF acceleration),
    /// boundary and final-energy errors, and 1 if E_1 is not positive somewhere.
    pub fn worst_residual(&self) -> f64 {
        let energy = if self.min_energy > 0.0 { 0.0 } else { 1.0 };
        self.joint_limit_samples
            .max(0.0)
            .max(self.continuity)
            .max(self.accel_continuity)
            .max(self.departure)
            .max(self.arrival)
            .max(self.speed_floor)
            .max(self.speed_ceiling)
            .max(self.boundary)
            .max(self.final_energy)
            .max(energy)
    }
}

/// The report of one sub-movement's fit.
#[derive(Debug, Clone, Serialize)]
pub struct SubReport {
    /// Frames of the demonstration (inclusive).
    pub frames: (usize, usize),
    /// Noise reversals of q'_1 flattened, and the deepest [rad].
    pub reversals: usize,
    /// See `reversals`.
    pub reversal_depth: f64,
    /// Cut points used.
    pub cut_points: usize,
    /// The initial (imitation) spline solve.
    pub initial_spline: Solution,
    /// Each alternation.
    pub alternations: Vec<Alternation>,
    /// The last PSTF solve.
    pub final_pstf: Solution,
    /// Objective terms of the result.
    pub terms: ObjectiveTerms,
    /// Checks of the result.
    pub verification: Verification,
    /// `Solved`, or the worst status met (e.g. the iteration cap), for the user to see.
    pub status: FitStatus,
}

/// The report of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// The configuration used.
    pub config: PsmConfig,
    /// The fixed pose nearest to a torque limit (`certificate`; none without limits).
    pub certificate: Option<Certificate>,
    /// How long the policy takes to enter its portrait from rest, and why (`fit::entry`).
    #[serde(default)]
    pub entry: Option<super::entry::Entry>,
    /// One per sub-movement.
    pub sub_movements: Vec<SubReport>,
    /// Wall time of the whole fit [s].
    pub seconds: f64,
    /// Building the QPs (dynamics, rows) [s], summed over the sub-movements (fitted side by side,
    /// so with several threads the sum can exceed `seconds`).
    pub assembly_s: f64,
    /// In Clarabel [s], summed as `assembly_s`.
    pub solve_s: f64,
}

impl FitReport {
    /// The overall status: `Solved` if every sub-movement is, else the first other one.
    pub fn status(&self) -> FitStatus {
        FitStatus::worst(self.sub_movements.iter().map(|s| s.status))
    }
}
