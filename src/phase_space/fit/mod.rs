//! Learning a PSM from one demonstration: [`qp`] (least squares with constraints on Clarabel,
//! the paper's `lsqlin`), [`problem`] (C1-C4 and eqs. 13-23 as rows of the two subproblems),
//! [`algorithm2`] (the alternation, its report, the typed fit status). Uses `policy`, `robot`,
//! `phase_space::config`.
pub mod algorithm2;
pub mod problem;
pub mod qp;
