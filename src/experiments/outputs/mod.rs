//! What the runs and studies leave on disk, below the studies: a case's trajectories, logs, plots
//! and strips ([`output`]), the MCAP logs ([`mcap_log`], Foxglove's schemas [`foxglove`]), plots
//! ([`plots`], drawn on [`svg`]'s canvas), the human/robot strips ([`strips`]), report.md and
//! Table III ([`report`]), and the documents' blocks of measured figures ([`doc_blocks`]).
pub mod doc_blocks;
pub mod foxglove;
pub mod mcap_log;
pub mod output;
pub mod plots;
pub mod report;
pub mod strips;
pub mod svg;
