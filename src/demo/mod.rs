//! A human demonstration of one arm: time stamps and shoulder, elbow and wrist positions, in SI
//! units, in a named frame. Everything downstream (correspondence, learners) reads this type;
//! readers of recordings (UI-PRMD, CSV) and the synthetic generator produce it.
//!
//! Validated on construction: finite values, strictly increasing time, at least
//! [`MIN_FRAMES`] frames, and limb vectors no shorter than [`MIN_LIMB`].
//!
//! The stage's folder: [`uiprmd`] (UI-PRMD Vicon reader), the CSV reader and writer (here),
//! [`synthetic`] (parametric human arm and motions), [`filter`] (zero-phase low-pass),
//! [`corpus`] (the recordings shipped in `data/`), [`input`] (the demonstration a command reads).
//! Owns: human motion in SI units. Uses: `robot` (the arm names), `error`, `io`.
pub mod corpus;
pub mod filter;
pub mod input;
pub mod synthetic;
pub mod uiprmd;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Serialize;

use crate::error::DemoError;
use crate::robot::model::Arm;

/// The fewest frames a demonstration may have.
pub const MIN_FRAMES: usize = 10;
/// The shortest shoulder-elbow or elbow-wrist distance accepted [m]: a shorter one means
/// swapped or wrong markers (adult upper arms are ~0.3 m, forearms ~0.25 m).
pub const MIN_LIMB: f64 = 0.05;

/// A lost-marker gap that was filled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// Marker name.
    pub marker: String,
    /// First lost frame (0-based).
    pub first: usize,
    /// Last lost frame (0-based).
    pub last: usize,
    /// Its length [s].
    pub seconds: f64,
}

/// One arm's motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// Where it came from: a file path (relative to the repository root for a file inside it,
    /// `corpus::relative_to_repo`), or `synthetic:<motion>`.
    pub source: PathBuf,
    /// The human arm that moved.
    pub arm: Arm,
    /// The frame the positions are in: `torso` (x forward, y left, z up, from trunk markers),
    /// `lab` (the capture system's), or what a CSV declares.
    pub frame: String,
    /// Time stamps [s] (`m`), strictly increasing.
    pub t: Vec<f64>,
    /// Shoulder positions [m] (`m`).
    pub shoulder: Vec<Vector3<f64>>,
    /// Elbow positions [m] (`m`).
    pub elbow: Vec<Vector3<f64>>,
    /// Wrist positions [m] (`m`).
    pub wrist: Vec<Vector3<f64>>,
    /// Lost-marker gaps that the reader filled.
    pub gaps: Vec<Gap>,
    /// True for generated motions, which no recording backs.
    pub synthetic: bool,
    /// What the reader had to decide (e.g. a marker left out of the torso frame).
    pub notes: Vec<String>,
}

impl Demonstration {
    /// Builds and validates a demonstration.
    #[allow(clippy::too_many_arguments)]
    pub fn new(source: PathBuf, arm: Arm, frame: &str, t: Vec<f64>, shoulder: Vec<Vector3<f64>>, elbow: Vec<Vector3<f64>>, wrist: Vec<Vector3<f64>>) -> Result<Self, DemoError> {
        let d = Demonstration { source, arm, frame: frame.into(), t, shoulder, elbow, wrist, gaps: Vec::new(), synthetic: false, notes: Vec::new() };
        d.validate()?;
        Ok(d)
    }

    /// Checks every rule of the type; the error names the frame.
    pub fn validate(&self) -> Result<(), DemoError> {
        let bad = |message: String| Err(DemoError::Invalid { path: self.source.clone(), message });
        let m = self.t.len();
        if self.shoulder.len() != m || self.elbow.len() != m || self.wrist.len() != m {
            return bad(format!("{} time stamps but {} shoulder, {} elbow, {} wrist positions", m, self.shoulder.len(), self.elbow.len(), self.wrist.len()));
        }
        if m < MIN_FRAMES {
            return bad(format!("{m} frames; a demonstration needs at least {MIN_FRAMES}"));
        }
        for l in 0..m {
            if !self.t[l].is_finite() {
                return bad(format!("frame {l}: time is {}", self.t[l]));
            }
            for (name, p) in [("shoulder", &self.shoulder[l]), ("elbow", &self.elbow[l]), ("wrist", &self.wrist[l])] {
                if p.iter().any(|x| !x.is_finite()) {
                    return bad(format!("frame {l}: {name} position {p:?} is not finite"));
                }
            }
            if l > 0 && self.t[l].partial_cmp(&self.t[l - 1]) != Some(std::cmp::Ordering::Greater) {
                return bad(format!("frame {l}: time {} s does not increase (previous {} s)", self.t[l], self.t[l - 1]));
            }
            let ue = (self.elbow[l] - self.shoulder[l]).norm();
            let fw = (self.wrist[l] - self.elbow[l]).norm();
            if ue < MIN_LIMB || fw < MIN_LIMB {
                return bad(format!("frame {l}: upper arm {ue:.3} m, forearm {fw:.3} m; each must be at least {MIN_LIMB} m (wrong or swapped markers?)"));
            }
        }
        Ok(())
    }

    /// Number of frames `m`.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false: a valid demonstration has frames.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Duration [s].
    pub fn duration(&self) -> f64 {
        self.t[self.len() - 1] - self.t[0]
    }

    /// D^e: shoulder -> elbow vectors [m] (`m`).
    pub fn upper_arm(&self) -> Vec<Vector3<f64>> {
        self.elbow.iter().zip(&self.shoulder).map(|(e, s)| e - s).collect()
    }

    /// D^w: elbow -> wrist vectors [m] (`m`).
    pub fn forearm(&self) -> Vec<Vector3<f64>> {
        self.wrist.iter().zip(&self.elbow).map(|(w, e)| w - e).collect()
    }

    /// The mirror image through the frame's x-z plane (y -> -y): a left-arm motion becomes
    /// the same motion of the right arm, and the other way round.
    pub fn mirrored(&self) -> Demonstration {
        let flip = |v: &Vec<Vector3<f64>>| v.iter().map(|p| Vector3::new(p.x, -p.y, p.z)).collect();
        Demonstration {
            arm: match self.arm {
                Arm::Left => Arm::Right,
                Arm::Right => Arm::Left,
            },
            shoulder: flip(&self.shoulder),
            elbow: flip(&self.elbow),
            wrist: flip(&self.wrist),
            ..self.clone()
        }
    }

    /// The sampling rate [Hz] if the time stamps are uniform (within 1% of the mean step).
    pub fn uniform_rate(&self) -> Option<f64> {
        let dt = self.duration() / (self.len() - 1) as f64;
        self.t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= 0.01 * dt).then_some(1.0 / dt)
    }

    /// The same motion with every marker coordinate low-passed by `filter` (zero phase).
    /// Needs uniform sampling.
    pub fn low_passed(&self, filter: &crate::demo::filter::LowPass) -> Result<Demonstration, DemoError> {
        let rate = self.uniform_rate().ok_or_else(|| DemoError::Invalid { path: self.source.clone(), message: "time stamps are not uniform (within 1%), so the low-pass cannot run; resample the recording or pass --no-filter".into() })?;
        let run = |v: &Vec<Vector3<f64>>| -> Result<Vec<Vector3<f64>>, DemoError> {
            let mut out = v.clone();
            for c in 0..3 {
                let x: Vec<f64> = v.iter().map(|p| p[c]).collect();
                let y = filter.filtfilt(&x, rate).map_err(|e| DemoError::Invalid { path: self.source.clone(), message: e.to_string() })?;
                for (o, yv) in out.iter_mut().zip(y) {
                    o[c] = yv;
                }
            }
            Ok(out)
        };
        let d = Demonstration { shoulder: run(&self.shoulder)?, elbow: run(&self.elbow)?, wrist: run(&self.wrist)?, ..self.clone() };
        d.validate()?;
        Ok(d)
    }

    /// Writes the documented CSV (README, "Demonstration CSV"): a `# arm:` line, the header,
    /// one row per frame, seconds and metres.
    pub fn to_csv(&self) -> String {
        let mut s = format!("# arm: {}\n{CSV_HEADER}\n", self.arm);
        for l in 0..self.len() {
            let (a, b, c) = (self.shoulder[l], self.elbow[l], self.wrist[l]);
            writeln!(s, "{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}", self.t[l], a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z).unwrap();
        }
        s
    }

    /// Writes [`Self::to_csv`] to `path` through a temporary file and a rename.
    pub fn write_csv(&self, path: &Path) -> Result<(), DemoError> {
        crate::io::write_atomic(path, self.to_csv().as_bytes()).map_err(|source| DemoError::Io { path: path.into(), source })
    }
}

/// The CSV header, exactly.
pub const CSV_HEADER: &str = "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,wrist_x,wrist_y,wrist_z";

/// Reads the documented demonstration CSV. `arm` overrides the file's `# arm:` line; without
/// either, the arm is `right`. The frame is taken to be the robot's body frame (x forward,
/// y left, z up), named `csv`.
pub fn read_csv(path: &Path, arm: Option<Arm>) -> Result<Demonstration, DemoError> {
    let text = std::fs::read_to_string(path).map_err(|source| DemoError::Io { path: path.into(), source })?;
    let mut d = parse_csv(&text, path, arm)?;
    d.source = crate::demo::corpus::relative_to_repo(path);
    Ok(d)
}

/// Parses CSV text (see [`read_csv`]); `path` names it in errors.
pub fn parse_csv(text: &str, path: &Path, arm: Option<Arm>) -> Result<Demonstration, DemoError> {
    let perr = |line: usize, message: String| DemoError::Parse { path: path.into(), line, message };
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let mut file_arm = None;
    let (mut n, mut first) = match lines.next() {
        Some(x) => x,
        None => return Err(perr(1, format!("the file is empty; expected the header `{CSV_HEADER}`"))),
    };
    if let Some(rest) = first.strip_prefix('#') {
        let rest = rest.trim();
        let value = rest.strip_prefix("arm:").map(str::trim).ok_or_else(|| perr(n, format!("expected `# arm: left|right`, got `{first}`")))?;
        file_arm = Some(match value {
            "left" => Arm::Left,
            "right" => Arm::Right,
            other => return Err(perr(n, format!("arm `{other}`: expected left or right"))),
        });
        (n, first) = lines.next().ok_or_else(|| perr(n + 1, format!("no header; expected `{CSV_HEADER}`")))?;
    }
    if first.trim() != CSV_HEADER {
        let got: Vec<&str> = first.split(',').map(str::trim).collect();
        let want: Vec<&str> = CSV_HEADER.split(',').collect();
        let missing: Vec<&str> = want.iter().filter(|w| !got.contains(w)).copied().collect();
        let hint = if missing.is_empty() { String::new() } else { format!(" (missing: {})", missing.join(", ")) };
        return Err(perr(n, format!("header is `{first}`, expected exactly `{CSV_HEADER}`{hint}")));
    }
    let (mut t, mut s, mut e, mut w) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != 10 {
            return Err(perr(n, format!("{} columns, expected 10 ({CSV_HEADER})", cols.len())));
        }
        let mut v = [0.0; 10];
        for (k, c) in cols.iter().enumerate() {
            v[k] = c.trim().parse::<f64>().map_err(|_| perr(n, format!("column {} (`{}`) is `{c}`, not a number", k + 1, CSV_HEADER.split(',').nth(k).unwrap())))?;
            if !v[k].is_finite() {
                return Err(perr(n, format!("column {} (`{}`) is {}; every value must be finite", k + 1, CSV_HEADER.split(',').nth(k).unwrap(), v[k])));
            }
        }
        t.push(v[0]);
        s.push(Vector3::new(v[1], v[2], v[3]));
        e.push(Vector3::new(v[4], v[5], v[6]));
        w.push(Vector3::new(v[7], v[8], v[9]));
    }
    if t.is_empty() {
        return Err(perr(n + 1, "no data rows after the header".into()));
    }
    Demonstration::new(path.into(), arm.or(file_arm).unwrap_or(Arm::Right), "csv", t, s, e, w)
}
