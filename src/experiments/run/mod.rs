//! Running a case: a [`case::Case`] and its runs ([`case::run_case`]), what names a run
//! ([`run_key::RunKey`], [`run_key::Controller`]), a run's row ([`summary`]), the task a run is judged on ([`task`]), the paper's default cases
//! and figures ([`paper`]), the checks `validate` prints of fits and runs ([`checks`]), the fits shared between a run's studies ([`fit_memo`]), any joint
//! trajectory run beside them ([`reference`]).
pub mod case;
pub mod checks;
pub mod fit_memo;
pub mod paper;
pub mod reference;
pub mod run_key;
pub mod summary;
pub mod task;
