//! What names a run: its [`RunKey`] (the case's motion, recording, payload, limit, preset and push,
//! and the [`Controller`] that drove it). Run names, file names and rows come from the key; studies
//! and reports find runs by its fields (`experiments::case::run_of`, [`RunKey::matches`]), never by
//! parsing a run's name.
use serde::{Deserialize, Serialize};

/// Everything that tells one run from another.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunKey {
    /// The motion (`scaption`, `pour`, ...).
    pub motion: String,
    /// The recording (its path) or `synthetic:<motion>`.
    pub recording: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Torque limit of the fit [N m], if any.
    pub torque_limit_nm: Option<f64>,
    /// The preset's name when it is not the motion's own.
    pub preset: Option<String>,
    /// Whether the run was pushed.
    pub pushed: bool,
    /// The controller.
    pub controller: Controller,
}

impl RunKey {
    /// The case's stem: motion, payload, limit, preset and push (`scaption-1kg-16nm-push`); the
    /// recording is not in it (one folder of results holds one recording per motion).
    pub fn stem(&self) -> String {
        let lim = self.torque_limit_nm.map_or(String::new(), |l| format!("-{l}nm"));
        let preset = self.preset.as_ref().map_or(String::new(), |p| format!("-{p}-preset"));
        let push = if self.pushed { "-push" } else { "" };
        format!("{}-{}kg{lim}{preset}{push}", self.motion, self.payload_kg)
    }

    /// The run's name: the stem and the controller (`scaption-1kg-psm`), also its files' stem.
    pub fn name(&self) -> String {
        format!("{}-{}", self.stem(), self.controller)
    }

    /// Whether this is the plain run (no limit, no other preset, no push) of `controller` on
    /// `motion` at `payload_kg` [kg], on any recording.
    pub fn matches_plain(&self, motion: &str, payload_kg: f64, controller: Controller) -> bool {
        self.motion == motion
            && self.payload_kg == payload_kg
            && self.controller == controller
            && self.torque_limit_nm.is_none()
            && self.preset.is_none()
            && !self.pushed
    }
}

/// The controller of a run. In `summary.json`, CSV files and run names: `psm`, `dmp`,
/// `reference`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Controller {
    /// The phase space model learned from the demonstration (Algorithm 2).
    Psm,
    /// The dynamic movement primitive learned from the same joint trajectories.
    Dmp,
    /// A joint trajectory given with `--reference` (another method's output), under the DMP's law.
    Reference,
}

impl Controller {
    /// The learned controllers, in the order a case runs them (a given reference runs after them).
    pub const ALL: [Controller; 2] = [Controller::Psm, Controller::Dmp];

    /// The name in files and run names (`psm`, `dmp`).
    pub fn as_str(self) -> &'static str {
        match self {
            Controller::Psm => "psm",
            Controller::Dmp => "dmp",
            Controller::Reference => "reference",
        }
    }

    /// The name in tables and plots (`PSM`, `DMP`).
    pub fn label(self) -> &'static str {
        match self {
            Controller::Psm => "PSM",
            Controller::Dmp => "DMP",
            Controller::Reference => "reference",
        }
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
