//! The paper's experiments in MuJoCo (section IV). A [`Case`] (demonstration, configuration,
//! push) runs as a PSM and a DMP, each on its own rig, at once ([`run_case`]), each run a [`RunSummary`];
//! [`paper`] lists the cases `validate` runs by default; [`report`] writes `report.md` and the
//! Table III analogue; [`corpus_run`] every recording of a set against the DMP; [`hand_error`] the hand's orientation under both mappings of the correspondence; [`table3`] Table III over a corpus run with bootstrap intervals; [`limits`] the lowest feasible torque limit and the calibrated case; [`coriolis_speed`] eq. 11 against the full model on time-scaled recordings; [`ablation`] the method as printed against each repair; [`perturbation`] pushes of growing force; [`claims`] each claim of the paper with its verdict; [`tradeoff`] the trade-off between imitation and torque and the pour preset chosen from it; [`task`] whether a run did the demonstration's task (pouring); [`stats`] mean and median; [`checks`] the checks `validate` prints of fits and runs; [`output`] the trajectories, MCAP logs ([`mcap_log`], Foxglove's schemas [`foxglove`]), plots ([`plots`]) and the human/robot strips ([`strips`]).
//!
//! Owns: cases, their runs' rows and files. Uses every earlier stage.
pub mod ablation;
pub mod case;
pub mod checks;
pub mod claims;
pub mod coriolis_speed;
pub mod corpus_run;
pub mod default_run;
pub mod foxglove;
pub mod hand_error;
pub mod limits;
pub mod mcap_log;
pub mod output;
pub mod paper;
pub mod perturbation;
pub mod plots;
pub mod report;
pub mod run_key;
pub mod stats;
pub mod strips;
pub mod table3;
pub mod task;
pub mod tradeoff;

pub use case::{run_case, run_of, summary_json, Case, FitOutcome, RunSummary};
pub use report::{report, table_iii};
pub use run_key::Controller;
