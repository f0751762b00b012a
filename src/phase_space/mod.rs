//! The Phase Space Model (PSM) with optimised motion: the paper's section III-B..E.
//!
//! Two halves, so that executing a policy needs no QP code:
//! - [`policy`]: what a learned PSM is and how it runs: the phase transform (eq. 2), PSTFs
//!   (eq. 3, 10), splines (eqs. 5-8), the path they describe, the eq. 9 controller and its file
//!   format, the offline closed loop. Uses `robot` only.
//! - [`fit`]: how a PSM is learned: the basis objectives and constraints (Table II, eqs. 11-23) as
//!   rows of two least-squares problems on Clarabel, Algorithm 2, its report and status. Uses
//!   `policy` and `robot`.
//! - [`config`]: everything that defines a fit and a controller (weights, constraints, gains),
//!   presets, validation; read by both.
//!
//! `docs/psm.md` gives the method as implemented, equation by equation.
pub mod config;
pub mod fit;
pub mod policy;
