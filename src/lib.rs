//! A research harness for the Phase Space Model (PSM) of Gesel et al., "Learning Optimized
//! Human Motion via Phase Space Analysis": human demonstrations to ABB YuMi joint trajectories,
//! a PSM learner and a DMP baseline, checked closed-loop in MuJoCo 3.17.
//!
//! This first layer is the robot: [`model::Model`] (one YuMi arm from the URDF, with its payload)
//! and [`data::Data`] (the workspace), with [`fk`], [`jacobian`], [`crba`] and [`rnea`];
//! [`mjcf`] writes the MuJoCo model from the same URDF; [`sim`] wraps MuJoCo; [`checks`] are the
//! agreement checks that `validate` reports. See `docs/architecture.md`.
#![warn(missing_docs)]

pub mod checks;
pub mod closed_loop;
pub mod corpus;
pub mod correspondence;
pub mod crba;
pub mod data;
pub mod demo;
pub mod dmp;
pub mod error;
pub mod experiments;
pub mod filter;
pub mod fk;
pub mod input;
pub mod io;
pub mod jacobian;
pub mod mcap_log;
pub mod mjcf;
pub mod model;
pub mod phase_space;
pub mod plots;
pub mod rnea;
pub mod sim;
pub mod spatial;
pub mod sweep;
pub mod synthetic;
pub mod uiprmd;

pub use data::Data;
pub use model::{Arm, Model, Payload};
pub use rnea::Terms;
