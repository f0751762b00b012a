//! What the runs and studies leave on disk, below the studies: a case's trajectories, logs, plots
//! and strips ([`output`]), the MCAP logs ([`mcap_log`] through Foxglove's SDK, the scene as its messages [`scene_messages`], the
//! URDF they carry [`robot_description`]), plots
//! ([`plots`], drawn on [`svg`]'s canvas), the human/robot strips ([`strips`]), report.md and
//! Table III ([`report`]), one case's report ([`case_report`]), and the documents' blocks of measured figures ([`doc_blocks`]).
pub mod case_report;
pub mod doc_blocks;
pub mod mcap_log;
pub mod output;
pub mod plots;
pub mod report;
pub mod robot_description;
pub mod scene_messages;
pub mod strips;
pub mod svg;
