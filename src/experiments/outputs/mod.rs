//! What the runs and studies leave on disk, below the studies: a case's trajectories, logs, plots
//! and strips ([`output`]), the MCAP logs ([`mcap_log`], Foxglove's schemas [`foxglove`]), plots
//! ([`plots`]), the human/robot strips ([`strips`]), report.md and Table III ([`report`]).
pub mod foxglove;
pub mod mcap_log;
pub mod output;
pub mod plots;
pub mod report;
pub mod strips;
