//! What a solve ended with ([`SolveStatus`], from Clarabel's status) and which constraint family
//! a row belongs to ([`Family`], by the paper's equations).
use clarabel::solver::SolverStatus;
use serde::{Deserialize, Serialize};

/// The constraint families of the paper, by equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Eq. 13.
    JointLimits,
    /// Eq. 14.
    TorqueLimits,
    /// Eqs. 15-17.
    Continuity,
    /// qdd'_1 continuous at the cut points (our addition to eq. 3).
    AccelContinuity,
    /// qdd'_1 >= 0 at the first cut point (our addition).
    Departure,
    /// Eqs. 18-21.
    Boundary,
    /// Eq. 22.
    FinalEnergy,
    /// Eq. 23.
    PositiveEnergy,
    /// The PSTF's speed at least a fraction of the demonstrated one (our addition to eq. 23).
    SpeedFloor,
    /// The PSTF's speed at most a multiple of the demonstrated one (our addition).
    SpeedCeiling,
    /// qdd'_1 = 0 at the final goal (our addition to eq. 22).
    Arrival,
    /// E_1 at the last cut point at most the energy whose minimum-jerk stop changes torque no
    /// faster than `arrival_torque_change` allows (our addition, `fit::arrival`).
    ArrivalStep,
    /// Eq. 14 on the entry from rest: the first sub-movement's torque where the entry's ramp
    /// reaches it, held below the limits by what the ramp adds (our addition, `fit::entry_rows`).
    EntryTorque,
}

impl Family {
    /// What it is, with its equations.
    pub fn describe(self) -> &'static str {
        match self {
            Family::JointLimits => "joint limits (eq. 13)",
            Family::TorqueLimits => "torque limits (eq. 14)",
            Family::Continuity => "continuity at the cut points (eqs. 15-17)",
            Family::AccelContinuity => "continuous phase acceleration k x + c at the cut points (added to eq. 3)",
            Family::Departure => "departure qdd'_1 >= 0 at the start (added to eq. 3)",
            Family::Boundary => "start and end position and direction (eqs. 18-21)",
            Family::FinalEnergy => "final energy E_1 = epsilon (eq. 22)",
            Family::PositiveEnergy => "positive energy E_1 > 0 (eq. 23)",
            Family::SpeedFloor => "speed floor: qd'_1 at least a fraction of the demonstrated speed (added to eq. 23)",
            Family::SpeedCeiling => {
                "speed ceiling: qd'_1 at most a multiple of the demonstrated speed (added to eq. 23)"
            }
            Family::Arrival => "arrival qdd'_1 = 0 at the final goal (added to eq. 22)",
            Family::ArrivalStep => {
                "arrival's torque change: the stop at the goal no faster than the demonstration changes torque (added to eq. 22)"
            }
            Family::EntryTorque => "the entry's torque from rest within the torque limits (eq. 14 along the entry)",
        }
    }
}

/// How one solve ended: Clarabel's status (its names, as Clarabel prints them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolveStatus {
    /// Solved to the tolerances.
    Solved,
    /// Solved to the reduced tolerances.
    AlmostSolved,
    /// No point satisfies the constraints.
    PrimalInfeasible,
    /// As `PrimalInfeasible`, to the reduced tolerances.
    AlmostPrimalInfeasible,
    /// The objective is unbounded below on the constraints.
    DualInfeasible,
    /// As `DualInfeasible`, to the reduced tolerances.
    AlmostDualInfeasible,
    /// The iteration cap was met; the iterate is usable but not converged.
    MaxIterations,
    /// The time limit was met.
    MaxTime,
    /// The interior-point method broke down numerically.
    NumericalError,
    /// The method stopped making progress.
    InsufficientProgress,
    /// Clarabel refused the problem's data (sizes, non-finite entries).
    SetupError,
    /// Not solved (Clarabel's initial status).
    Unsolved,
    /// Stopped by a user callback (none is set here).
    CallbackTerminated,
}

impl SolveStatus {
    /// Solved, to the full or the reduced tolerances: the solution is used.
    pub fn is_ok(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }

    /// Infeasible (primal, to either tolerance): the constraints contradict each other.
    pub fn is_infeasible(self) -> bool {
        matches!(self, Self::PrimalInfeasible | Self::AlmostPrimalInfeasible)
    }

    /// A breakdown that leaves no usable iterate.
    pub fn is_failure(self) -> bool {
        matches!(
            self,
            Self::NumericalError
                | Self::SetupError
                | Self::DualInfeasible
                | Self::AlmostDualInfeasible
                | Self::InsufficientProgress
        )
    }

    pub(super) fn from_clarabel(status: SolverStatus) -> Self {
        match status {
            SolverStatus::Solved => Self::Solved,
            SolverStatus::AlmostSolved => Self::AlmostSolved,
            SolverStatus::PrimalInfeasible => Self::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => Self::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            SolverStatus::MaxIterations => Self::MaxIterations,
            SolverStatus::MaxTime => Self::MaxTime,
            SolverStatus::NumericalError => Self::NumericalError,
            SolverStatus::InsufficientProgress => Self::InsufficientProgress,
            SolverStatus::Unsolved => Self::Unsolved,
            SolverStatus::CallbackTerminated => Self::CallbackTerminated,
        }
    }
}

impl std::fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}
