//! The demonstration a command reads: a recording (UI-PRMD, C3D, TRC or the documented CSV) or
//! a synthetic motion, both low-passed the same way, with the flags that say how to read a
//! marker file ([`MarkerArgs`]). Shared by `correspond`, `learn`, `validate` and `sweep`.
use std::path::{Path, PathBuf};

use crate::demo::markers::MarkerSet;
use crate::demo::plausible::OnImplausible;
use crate::demo::recording::{read_any, ReadOptions};
use crate::demo::synthetic::{HumanArm, Motion};
use crate::demo::Demonstration;
use crate::error::{DemoError, InputError};
use crate::robot::model::Arm;

/// How to read a marker file (flattened into each command that takes `--demo`).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct MarkerArgs {
    /// The labels of the markers, for a file that does not use Plug-in Gait's names (RSHO, RELB,
    /// RWRA, RWRB, RFIN or L..., C7, T10, CLAV, STRN): ROLE=LABEL pairs, roles shoulder, elbow,
    /// wrist_radial, wrist_ulnar, finger (one arm's, with --arm; finger optional) and c7, t10,
    /// clav, strn. Example: --arm right --markers shoulder=R_Acromion,elbow=R_LatEpi,...
    #[arg(long, value_name = "ROLE=LABEL,...")]
    pub markers: Option<String>,
    /// Marker data no arm can produce (a jump faster than 10 m/s, a segment that stretches, two
    /// labels exchanged): `error` refuses the file naming frame, marker and figure; `repair`
    /// mends it (labels exchanged back, frames dropped and filled like gaps) and lists every
    /// repair in summary.json.
    #[arg(long, value_enum, default_value_t = OnImplausible::Error)]
    pub implausible: OnImplausible,
}

impl MarkerArgs {
    /// `opts` with these flags and `arm` applied; a bad `--markers` is an error naming it.
    pub fn apply(&self, arm: Option<Arm>, opts: ReadOptions) -> Result<ReadOptions, InputError> {
        let markers = match &self.markers {
            Some(spec) => MarkerSet::parse(spec, arm)?,
            None => opts.markers.clone(),
        };
        Ok(ReadOptions { arm, markers, implausible: self.implausible, ..opts })
    }
}

/// Command-line arguments naming a demonstration (flattened into each binary's own).
#[derive(Debug, Clone, clap::Args)]
pub struct DemoArgs {
    /// A recording: UI-PRMD Vicon positions (.txt or .txt.gz), C3D (.c3d), TRC (.trc) or the
    /// documented CSV (.csv).
    #[arg(long, conflicts_with = "motion", required_unless_present = "motion")]
    pub demo: Option<PathBuf>,
    /// A synthetic motion instead of a recording.
    #[arg(long, value_enum)]
    pub motion: Option<Motion>,
    /// The human arm to take (default: the one whose wrist travels most; `right` for synthetic).
    #[arg(long, value_enum)]
    pub arm: Option<Arm>,
    /// How to read a marker file.
    #[command(flatten)]
    pub read: MarkerArgs,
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
        let opts = self
            .read
            .apply(self.arm, opts)
            .map_err(|e| DemoError::Invalid { path: PathBuf::from("<arguments>"), message: e.to_string() })?;
        load(self.demo.as_deref(), self.motion, &opts, human)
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
