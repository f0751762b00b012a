//! The Phase Space Model (PSM) with optimised motion: the paper's section III-B..E.
//!
//! One concept per module, in the paper's order:
//! - [`config`]: everything that defines a fit (weights, constraints, gains), presets, validation;
//! - [`phase`]: the phase transform (eq. 2), the split into monotone sub-movements, cut points (eq. 4);
//! - [`pstf`]: phase space transition functions (eq. 3) and their energy (eq. 10);
//! - [`spline`]: the piecewise polynomials f_i (eqs. 5-8) and their derivatives;
//! - [`qp`]: least squares with linear constraints on Clarabel (the paper's `lsqlin`);
//! - [`problem`]: the basis objectives C1-C4 (Table II, eqs. 11-12) and constraints (eqs. 13-23)
//!   as rows of the two subproblems;
//! - [`algorithm2`]: the alternation of Algorithm 2 and its report;
//! - [`controller`]: the eq. 9 controller, the learned policy and its file format;
//! - [`rollout`]: the offline closed loop (integrating eq. 9 without a simulator).
//!
//! `docs/psm.md` gives the method as implemented, equation by equation.
pub mod algorithm2;
pub mod config;
pub mod controller;
pub mod phase;
pub mod problem;
pub mod pstf;
pub mod qp;
pub mod rollout;
pub mod spline;
