//! A learned PSM and how it runs, one concept per module in the paper's order:
//! [`phase`] (eq. 2 transform, split into monotone sub-movements, cut points, eq. 4), [`pstf`]
//! (eq. 3 and its energy, eq. 10), [`spline`] (eqs. 5-8), [`path`] (the joint path they describe),
//! [`controller`] (eq. 9, the `Psm` policy and its JSON file), [`rollout`] (the offline closed
//! loop). Uses `robot` and `phase_space::config`; never the fit.
pub mod controller;
pub mod path;
pub mod phase;
pub mod pstf;
pub mod rollout;
pub mod spline;
