//! What names a run: the [`Controller`] that drove it. Studies and reports find a case's runs by
//! this value (`experiments::case::run_of`), never by parsing a run's name.
use serde::{Deserialize, Serialize};

/// The controller of a run. In `summary.json`, CSV files and run names: `psm`, `dmp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Controller {
    /// The phase space model learned from the demonstration (Algorithm 2).
    Psm,
    /// The dynamic movement primitive learned from the same joint trajectories.
    Dmp,
}

impl Controller {
    /// Every controller, in the order a case runs them.
    pub const ALL: [Controller; 2] = [Controller::Psm, Controller::Dmp];

    /// The name in files and run names (`psm`, `dmp`).
    pub fn as_str(self) -> &'static str {
        match self {
            Controller::Psm => "psm",
            Controller::Dmp => "dmp",
        }
    }

    /// The name in tables and plots (`PSM`, `DMP`).
    pub fn label(self) -> &'static str {
        match self {
            Controller::Psm => "PSM",
            Controller::Dmp => "DMP",
        }
    }
}

impl std::fmt::Display for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
