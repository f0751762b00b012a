//! Learning a PSM from one demonstration: [`qp`] (least squares with constraints on Clarabel, the
//! paper's `lsqlin`), [`sub_demo`] (a monotone piece in its phase coordinates), [`torque_rows`]
//! (the torque along the path as rows), [`problem`] (C1-C4 and eqs. 13-23 as rows of the two
//! subproblems), [`algorithm2`] (the alternation), [`report`] (its report, the typed status and
//! errors), [`verify`] (the checks of a result), [`certificate`] (the torque at the poses the
//! method fixes, checked before Algorithm 2), [`entry`] (how long the policy takes to enter its
//! portrait from rest), [`entry_rows`] (that entry planned in the fit where the torque limits
//! lengthen it), [`arrival`] (how fast it may enter its stop at the goal). Uses `policy`, `robot`,
//! `phase_space::config`.
pub mod algorithm2;
pub mod arrival;
pub mod certificate;
pub mod entry;
pub mod entry_rows;
pub mod problem;
pub mod qp;
pub mod report;
pub mod sub_demo;
mod sub_fit;
pub mod torque_rows;
pub mod verify;
