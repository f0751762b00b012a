//! Running a case: a [`case::Case`] and its runs ([`case::run_case`]), what names a run
//! ([`run_key::Controller`]), the task a run is judged on ([`task`]), the paper's default cases
//! and figures ([`paper`]), the checks `validate` prints of fits and runs ([`checks`]).
pub mod case;
pub mod checks;
pub mod paper;
pub mod run_key;
pub mod task;
