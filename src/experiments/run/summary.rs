//! A run's row: [`RunSummary`] (the case's key, the fit's [`FitOutcome`], the metrics), as
//! `summary.json` holds it ([`SummaryRow`], [`summary_json`]) and as `claims` reads it back
//! ([`read_summary`]); [`run_of`] finds a controller's row.
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::run_key::{Controller, RunKey};
use super::task::PourOutcome;
use crate::closed_loop::Metrics;
use crate::experiments::error::{not_validate_output, read_validate_json, ExperimentError};
use crate::phase_space::fit::algorithm2::{FitError, FitStatus};
use crate::phase_space::fit::qp::Family;

/// What became of a run's learning step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FitOutcome {
    /// The PSM fit returned a policy, with this status.
    Fitted {
        /// How the fit went.
        status: FitStatus,
    },
    /// The PSM fit is infeasible because of these constraint families.
    Infeasible {
        /// The families whose removal alone makes it feasible.
        families: Vec<Family>,
        /// The fit's message (sub-movement, alternation, subproblem).
        message: String,
    },
    /// The solver broke down.
    SolverFailed {
        /// The fit's message.
        message: String,
    },
    /// The demonstration or configuration cannot be learned (no run).
    BadInput {
        /// What is wrong.
        message: String,
    },
    /// The DMP: weights by least squares, no status.
    LeastSquares,
    /// A trajectory given, not learned (`--reference`).
    Given {
        /// Its file.
        source: String,
    },
}

impl FitOutcome {
    pub(crate) fn of(e: &FitError) -> Self {
        match e {
            FitError::Infeasible { families, .. } => {
                Self::Infeasible { families: families.clone(), message: e.to_string() }
            }
            FitError::StaticallyInfeasible(_) => {
                Self::Infeasible { families: vec![Family::TorqueLimits], message: e.to_string() }
            }
            FitError::Solver { .. } => Self::SolverFailed { message: e.to_string() },
            _ => Self::BadInput { message: e.to_string() },
        }
    }

    /// The fit ended infeasible.
    pub fn is_infeasible(&self) -> bool {
        matches!(self, Self::Infeasible { .. })
    }

    /// Fitted, but only with the torque limits relaxed (infeasible under them).
    pub fn limits_relaxed(&self) -> bool {
        matches!(self, Self::Fitted { status: FitStatus::LimitsRelaxed { .. } })
    }
}

impl std::fmt::Display for FitOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Fitted { status } => write!(f, "{status}"),
            Self::Infeasible { message, .. } => write!(f, "infeasible: {message}"),
            Self::SolverFailed { message } => write!(f, "solver failed: {message}"),
            Self::BadInput { message } => write!(f, "bad input: {message}"),
            Self::LeastSquares => write!(f, "n/a (least squares)"),
            Self::Given { source } => write!(f, "given ({source})"),
        }
    }
}

/// One run (PSM or DMP on one case): the case, the fit's outcome, the metrics.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunSummary {
    /// Run name (file stem of its trajectory).
    pub run: String,
    /// The motion.
    pub motion: String,
    /// The demonstration (path relative to the repository, or `synthetic:<motion>`).
    pub demo: String,
    /// The controller of the run.
    pub controller: Controller,
    /// Robot arm.
    pub arm: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Torque limit of the fit [N m] (null if none).
    pub torque_limit_nm: Option<f64>,
    /// The learning step's outcome.
    pub fit: FitOutcome,
    /// Mean hand orientation error of the case's correspondence [deg] (null without hand
    /// markers; docs/correspondence.md).
    #[serde(default)]
    pub hand_error_mean_deg: Option<f64>,
    /// Largest hand orientation error of the correspondence [deg] (null without hand markers).
    #[serde(default)]
    pub hand_error_max_deg: Option<f64>,
    /// The task measure of the run (null when the case has no task or there was no run).
    #[serde(default)]
    pub task: Option<PourOutcome>,
    /// The metrics (null when there was no run).
    pub metrics: Option<Metrics>,
    /// The case's stem (`Case::stem`): the run's name without its controller.
    #[serde(default)]
    pub case: String,
    /// The preset's name when it is not the motion's own (`Case::preset`).
    #[serde(default)]
    pub preset: Option<String>,
    /// Whether the run was pushed (`Case::push`).
    #[serde(default)]
    pub pushed: bool,
}

/// The key of a row that has the key's fields under their names (a [`RunSummary`], a
/// [`SummaryRow`]; the recording is `demo`).
macro_rules! key_of {
    ($row:expr) => {
        RunKey {
            motion: $row.motion.clone(),
            recording: $row.demo.clone(),
            payload_kg: $row.payload_kg,
            torque_limit_nm: $row.torque_limit_nm,
            preset: $row.preset.clone(),
            pushed: $row.pushed,
            controller: $row.controller,
        }
    };
}

/// A [`RunSummary`] as `summary.json` holds it (schema: docs/results.md): the outcome as text in
/// `fit_status`, the metrics inline. `claims` reads validate's runs back as these.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SummaryRow {
    /// Run name ([`RunKey::name`]).
    pub run: String,
    /// The motion.
    pub motion: String,
    /// The demonstration (path, or `synthetic:<motion>`).
    pub demo: String,
    /// The controller.
    pub controller: Controller,
    /// Robot arm.
    pub arm: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Torque limit of the fit [N m] (null if none).
    pub torque_limit_nm: Option<f64>,
    /// The preset's name when it is not the motion's own (null if it is).
    pub preset: Option<String>,
    /// Whether the run was pushed.
    pub pushed: bool,
    /// The learning step's outcome, as text.
    pub fit_status: String,
    /// Mean hand orientation error of the correspondence [deg].
    pub hand_error_mean_deg: Option<f64>,
    /// Largest hand orientation error of the correspondence [deg].
    pub hand_error_max_deg: Option<f64>,
    /// The run did the case's task (null without a task or a run).
    pub task_success: Option<bool>,
    /// The task's parts.
    pub task: Option<PourOutcome>,
    /// The metrics (absent when there was no run).
    #[serde(flatten)]
    pub metrics: Option<Metrics>,
}

impl SummaryRow {
    /// The run's key.
    pub fn key(&self) -> RunKey {
        key_of!(self)
    }
}

impl RunSummary {
    /// The run's key.
    pub fn key(&self) -> RunKey {
        key_of!(self)
    }

    /// The row as `summary.json` holds it.
    pub fn to_row(&self) -> SummaryRow {
        SummaryRow {
            run: self.run.clone(),
            motion: self.motion.clone(),
            demo: self.demo.clone(),
            controller: self.controller,
            arm: self.arm.clone(),
            payload_kg: self.payload_kg,
            torque_limit_nm: self.torque_limit_nm,
            preset: self.preset.clone(),
            pushed: self.pushed,
            fit_status: self.fit.to_string(),
            hand_error_mean_deg: self.hand_error_mean_deg,
            hand_error_max_deg: self.hand_error_max_deg,
            task_success: self.task.as_ref().map(|t| t.success),
            task: self.task.clone(),
            metrics: self.metrics.clone(),
        }
    }

    /// The row as `summary.json` holds it, as JSON (keys in alphabetical order).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self.to_row()).expect("serialisable")
    }
}

/// `summary.json`'s format name and version.
pub const SUMMARY_FORMAT: (&str, u32) = ("psm-validate-summary", 2);

/// `summary.json`: its format and its runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SummaryFile {
    format: String,
    version: u32,
    runs: Vec<SummaryRow>,
}

/// The runs of `summary.json` at `path`, typed; the error names the file and says to run
/// `validate` (a missing file, another format or version, a row that is not a run).
pub fn read_summary(path: &Path) -> Result<Vec<SummaryRow>, ExperimentError> {
    let file: SummaryFile = read_validate_json(path, "a summary of runs")?;
    if (file.format.as_str(), file.version) != SUMMARY_FORMAT {
        return Err(not_validate_output(
            path,
            &format!(
                "format {} version {}, expected {} version {}",
                file.format, file.version, SUMMARY_FORMAT.0, SUMMARY_FORMAT.1
            ),
        ));
    }
    Ok(file.runs)
}

/// The run of `controller` among `rows` (the first, when a slice holds several cases).
pub fn run_of(rows: &[RunSummary], controller: Controller) -> Option<&RunSummary> {
    rows.iter().find(|r| r.controller == controller)
}

/// `summary.json`'s object for the runs.
fn summary_value(rows: &[RunSummary]) -> serde_json::Value {
    let runs: Vec<serde_json::Value> = rows.iter().map(RunSummary::to_json).collect();
    let (format, version) = SUMMARY_FORMAT;
    serde_json::json!({ "format": format, "version": version, "runs": runs })
}

/// `summary.json` for the runs.
pub fn summary_json(rows: &[RunSummary]) -> String {
    serde_json::to_string_pretty(&summary_value(rows)).expect("serialisable")
}

/// `summary.json` of one case: the runs and what was read (`input`:
/// [`crate::demo::recording::input_summary`], the gaps filled and the data mended among it).
pub fn summary_json_with_input(rows: &[RunSummary], demo: &crate::demo::Demonstration) -> String {
    let mut summary = summary_value(rows);
    summary["input"] = crate::demo::recording::input_summary(demo);
    serde_json::to_string_pretty(&summary).expect("serialisable")
}
