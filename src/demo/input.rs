//! The demonstration a command reads: a recording (UI-PRMD or the documented CSV) or a synthetic
//! motion, both low-passed the same way, and the PSM configuration it is learned with. Shared by
//! `correspond`, `learn`, `validate` and `sweep`.
use std::path::{Path, PathBuf};

use crate::demo::synthetic::{HumanArm, Motion};
use crate::demo::uiprmd::{read_any, ReadOptions};
use crate::demo::Demonstration;
use crate::error::{DemoError, InputError};
use crate::robot::model::Arm;

/// Command-line arguments naming a demonstration (flattened into each binary's own).
#[derive(Debug, Clone, clap::Args)]
pub struct DemoArgs {
    /// A recording: UI-PRMD Vicon positions (.txt or .txt.gz) or the documented CSV (.csv).
    #[arg(long, conflicts_with = "motion", required_unless_present = "motion")]
    pub demo: Option<PathBuf>,
    /// A synthetic motion instead of a recording.
    #[arg(long, value_enum)]
    pub motion: Option<Motion>,
    /// The human arm to take (default: the one whose wrist travels most; `right` for synthetic).
    #[arg(long, value_enum)]
    pub arm: Option<Arm>,
}

/// The recording at `path` read with `opts` (UI-PRMD markers low-passed on reading, CSV after),
/// or else `motion` performed by `human` with `opts.arm` (right by default) and low-passed by
/// `opts.filter` like a recording.
pub fn load(
    path: Option<&Path>,
    motion: Option<Motion>,
    opts: &ReadOptions,
    human: &HumanArm,
) -> Result<Demonstration, DemoError> {
    match (path, motion) {
        (Some(p), _) => read_any(p, opts),
        (None, Some(m)) => {
            let d = human.demonstrate(m, opts.arm.unwrap_or(Arm::Right))?;
            match &opts.filter {
                Some(f) => d.low_passed(f),
                None => Ok(d),
            }
        }
        (None, None) => Err(DemoError::Invalid {
            path: PathBuf::from("<arguments>"),
            message: "give a recording (--demo PATH) or a synthetic motion (--motion NAME)".into(),
        }),
    }
}

impl DemoArgs {
    /// [`load`] with these arguments.
    pub fn load(&self, opts: ReadOptions, human: &HumanArm) -> Result<Demonstration, DemoError> {
        load(self.demo.as_deref(), self.motion, &ReadOptions { arm: self.arm, ..opts }, human)
    }
}

/// The synthetic motion named by `--motion NAME` (the error lists the names, and the way to give
/// a recording instead).
pub fn synthetic_motion(name: &str) -> Result<Motion, InputError> {
    Motion::from_name(name).ok_or_else(|| InputError::UnknownChoice {
        what: "synthetic motion (--motion)",
        name: name.into(),
        valid: format!("{}; or give a recording with --demo PATH", Motion::ALL.map(|m| m.name()).join(", ")),
    })
}
