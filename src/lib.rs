//! A research harness for the Phase Space Model (PSM) of Gesel et al., "Learning Optimized
//! Human Motion via Phase Space Analysis": human demonstrations to ABB YuMi joint trajectories,
//! a PSM learner and a DMP baseline, checked closed-loop in MuJoCo 3.17.
//!
//! One folder per stage of the pipeline; imports point from later stages to earlier ones only
//! (`docs/architecture.md` has the diagram):
//!
//! | stage | module | may use |
//! |---|---|---|
//! | the robot's kinematics and dynamics | [`robot`] | `error` |
//! | MuJoCo: MJCF, simulator, agreement checks | [`mujoco`] | `robot` |
//! | human demonstrations: readers, synthetic motions, filter | [`demo`] | `robot` (arm names), `io` |
//! | human motion to joint trajectories (eq. 1, Algorithm 1) | [`correspondence`] | `robot`, `demo` |
//! | the PSM: a policy and how it runs; how it is fitted | [`phase_space`] | `robot`, `demo` (filter) |
//! | the DMP baseline | [`dmp`] | `demo` (filter) |
//! | closed-loop execution in MuJoCo, metrics | [`closed_loop`] | `robot`, `mujoco`, `phase_space::policy`, `dmp` |
//! | the paper's experiments: cases, report, plots, logs | [`experiments`] | all of the above |
//! | grids of cases | [`sweep`] | `experiments` and below |
//!
//! `error` (typed errors) and `io` (atomic writes) serve every stage.
#![warn(missing_docs)]

pub mod closed_loop;
pub mod correspondence;
pub mod demo;
pub mod dmp;
pub mod error;
pub mod experiments;
pub mod io;
pub mod mujoco;
pub mod phase_space;
pub mod robot;
pub mod sweep;

pub use robot::data::Data;
pub use robot::model::{Arm, Model, Payload};
pub use robot::rnea::Terms;
