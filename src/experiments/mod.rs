//! The paper's experiments in MuJoCo (section IV), in three roles whose imports point one way
//! (`tests/layering.rs`): [`run`] runs a case (a [`Case`] as a PSM and a DMP, each on its own
//! rig, at once: [`run_case`], each run a [`RunSummary`]); [`studies`] run cases and return
//! typed rows; [`outputs`], below them, write what the runs and studies leave on disk.
//! [`default_run`] is `validate`'s pipeline over all three, [`claims_run`] the `claims` command's,
//! [`tradeoff_run`] the `tradeoff` command's, [`robustness_run`] the `robustness` command's and
//! [`benchmarks_run`] the `benchmarks` command's. The modules are re-exported here
//! under their own names (`experiments::case`, `experiments::plots`, ...). Every fallible step
//! returns an [`ExperimentError`] ([`error`]).
//!
//! Owns: cases, their runs' rows and files. Uses every earlier stage.
pub mod benchmarks_run;
pub mod claims_run;
pub mod corpus_shards;
pub mod default_run;
pub mod error;
pub mod outputs;
pub mod robustness_run;
pub mod run;
pub mod shard_file;
pub mod studies;
pub mod tradeoff_run;

pub use outputs::{doc_blocks, mcap_log, output, plots, report, robot_description, scene_messages, strips, svg};
pub use run::{case, checks, paper, reference, run_key, task};
pub use studies::{
    ablation, claims, coriolis_speed, corpus_run, hand_error, hold, limits, optimising, perturbation, plant_trials,
    robustness, stats, table3, tradeoff,
};

pub use case::{read_summary, run_case, run_of, summary_json, Case, FitOutcome, RunSummary, SummaryRow};
pub use error::ExperimentError;
pub use report::{report, table_iii};
pub use run_key::{Controller, RunKey};
