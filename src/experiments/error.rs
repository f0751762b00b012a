//! What can stop an experiment, a study or a command: one typed error for the experiments layer
//! and the binaries, each variant naming the file, flag, run or block and what to do (like the
//! core's `ModelError`, `DemoError` and `FitError`, which it wraps).
use std::path::{Path, PathBuf};

use crate::error::{ConfigError, DemoError, InputError, ModelError};
use crate::phase_space::fit::report::FitError;
use crate::phase_space::policy::controller::PolicyError;

/// An experiment, study or command that cannot go on.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A recording that cannot be used.
    #[error(transparent)]
    Demo(#[from] DemoError),
    /// A robot description that cannot be used.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A value or name out of its range (a preset, a configuration, a flag's value).
    #[error(transparent)]
    Input(#[from] InputError),
    /// A PSM configuration that cannot be used (a file, a preset, a flag).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A policy that cannot be run or read.
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// A fit that failed where the study needs it, with what was fitted.
    #[error("{what}: {source}")]
    Fit {
        /// What was fitted (the recording, the case).
        what: String,
        /// Why it failed.
        #[source]
        source: FitError,
    },
    /// A file or folder that cannot be read or listed.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file or folder.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A file or folder that cannot be written or created.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A plot that cannot be drawn (plotters' message).
    #[error("cannot draw {path}: {message}")]
    Draw {
        /// The SVG file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A log (MCAP) that cannot be written.
    #[error("cannot write the log {path}: {message}")]
    Log {
        /// The MCAP file.
        path: PathBuf,
        /// What went wrong (the step, the channel).
        message: String,
    },
    /// A command-line flag whose value cannot be used.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag with its value as given (`--payload 3`).
        flag: String,
        /// What is wrong and what to give instead.
        message: String,
    },
    /// A results file (written by another command) that is missing a figure or is malformed.
    #[error("{path}: {message}")]
    Results {
        /// The file.
        path: PathBuf,
        /// What is wrong, the line or key, and which command writes it.
        message: String,
    },
    /// A document's marked block that cannot be found.
    #[error("{path}: block `{block}`: {message}")]
    DocBlock {
        /// The document.
        path: PathBuf,
        /// The block's marker name.
        block: String,
        /// The missing marker.
        message: String,
    },
    /// A run a study needs that did not happen (a fit that failed, a run that diverged).
    #[error("{what}: {message}")]
    Run {
        /// The run (case, controller, limit or push).
        what: String,
        /// Why it is missing.
        message: String,
    },
    /// A command the harness runs (the benchmarks' `validate`, `sweep`) that failed.
    #[error("`{command}` failed: {message}")]
    Command {
        /// The command line.
        command: String,
        /// Its error output.
        message: String,
    },
}

impl ExperimentError {
    /// The error of writing `path`, for `map_err`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self::Write { path: path.to_path_buf(), source }
    }

    /// The error of reading `path`, for `map_err`.
    pub fn read(path: &Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| Self::Read { path: path.to_path_buf(), source }
    }

    /// A flag (with its value) that cannot be used, and why.
    pub fn flag(flag: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Flag { flag: flag.into(), message: message.into() }
    }

    /// A run that did not happen, and why.
    pub fn run(what: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Run { what: what.into(), message: message.into() }
    }

    /// A results file that cannot be used, and why.
    pub fn results(path: &Path, message: impl Into<String>) -> Self {
        Self::Results { path: path.to_path_buf(), message: message.into() }
    }
}

/// Writes `text` to `path` atomically; the error names the file.
pub fn write_text(path: &Path, text: &str) -> Result<(), ExperimentError> {
    crate::io::write_atomic(path, text.as_bytes()).map_err(ExperimentError::write(path))
}

/// What to do about a missing or malformed file that `validate` writes.
const RERUN_VALIDATE: &str = "run `cargo run --release --bin validate` to write it";

/// The text of `path`, a file `validate` writes; the error names it and says to run `validate`.
pub fn read_validate_output(path: &Path) -> Result<String, ExperimentError> {
    std::fs::read_to_string(path)
        .map_err(|e| ExperimentError::results(path, format!("cannot read: {e}; {RERUN_VALIDATE}")))
}

/// `path`, a JSON file `validate` writes, read as a `what` (`T`); the error names the file, says
/// what it is not and to run `validate`.
pub fn read_validate_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T, ExperimentError> {
    serde_json::from_str(&read_validate_output(path)?)
        .map_err(|e| ExperimentError::results(path, format!("not {what}: {e}; {RERUN_VALIDATE}")))
}

/// A results file of `validate`'s at `path` that is not what it should be (`message`); the error
/// says to run `validate`.
pub fn not_validate_output(path: &Path, message: &str) -> ExperimentError {
    ExperimentError::results(path, format!("{message}; {RERUN_VALIDATE}"))
}

/// The text of `path`; the error names the file.
pub fn read_text(path: &Path) -> Result<String, ExperimentError> {
    std::fs::read_to_string(path).map_err(ExperimentError::read(path))
}
