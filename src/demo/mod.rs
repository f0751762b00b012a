//! A human demonstration of one arm: time stamps and shoulder, elbow and wrist positions, in SI
//! units, in a named frame. Everything downstream (correspondence, learners) reads this type;
//! readers of recordings (UI-PRMD, CSV) and the synthetic generator produce it.
//!
//! Validated on construction: finite values, strictly increasing time, at least
//! [`MIN_FRAMES`] frames, and limb vectors no shorter than [`MIN_LIMB`].
//!
//! The stage's folder: [`recording`] (a marker file to a demonstration, any format), the
//! marker readers [`uiprmd`] (UI-PRMD Vicon text), [`c3d`] (C3D, through `c3dio`) and [`trc`]
//! (OpenSim's TRC) into [`markers`] (labelled tracks, the label set, gap filling, the thorax
//! frame), [`plausible`] (implausible marker data caught or mended), the CSV reader and writer ([`csv`]),
//! [`synthetic`] (parametric human arm and motions), [`filter`] (zero-phase low-pass),
//! [`corpus`] (the recordings shipped in `data/`), [`input`] (the demonstration a command reads).
//! Owns: human motion in SI units. Uses: `robot` (the arm names), `error`, `io`.
pub mod c3d;
pub mod corpus;
pub mod csv;
pub mod derive;
pub mod filter;
pub mod input;
pub mod markers;
pub mod plausible;
pub mod recording;
pub mod synthetic;
pub mod trc;
pub mod uiprmd;

use std::path::PathBuf;

use nalgebra::Vector3;
use serde::Serialize;

use crate::error::DemoError;
use crate::robot::model::Arm;

/// The fewest frames a demonstration may have.
pub const MIN_FRAMES: usize = 10;
/// The shortest shoulder-elbow or elbow-wrist distance accepted [m]: a shorter one means
/// swapped or wrong markers (adult upper arms are ~0.3 m, forearms ~0.25 m).
pub const MIN_LIMB: f64 = 0.05;

/// The narrowest wrist bar (radial to ulnar marker) and the shortest wrist-centre to finger
/// distance accepted [m]: adult wrists are ~0.06 m wide, the finger marker ~0.08 m beyond them.
pub const MIN_HAND: f64 = 0.02;

/// The hand's markers (Plug-in-Gait: the wrist bar's thumb-side end WRA, its little-finger-side
/// end WRB, and FIN on the back of the hand below the second knuckle) [m], one per frame, in the
/// demonstration's frame. The hand frame built from them: [`Demonstration::hand_axes`].
#[derive(Debug, Clone, PartialEq)]
pub struct HandMarkers {
    /// Radial (thumb-side) wrist marker [m] (`m`).
    pub radial: Vec<Vector3<f64>>,
    /// Ulnar (little-finger-side) wrist marker [m] (`m`).
    pub ulnar: Vec<Vector3<f64>>,
    /// Finger marker [m] (`m`).
    pub finger: Vec<Vector3<f64>>,
}

impl HandMarkers {
    fn map(
        &self,
        f: impl Fn(&Vec<Vector3<f64>>) -> Result<Vec<Vector3<f64>>, DemoError>,
    ) -> Result<HandMarkers, DemoError> {
        Ok(HandMarkers { radial: f(&self.radial)?, ulnar: f(&self.ulnar)?, finger: f(&self.finger)? })
    }
}

/// The hand's direction at one frame (unit vectors in the demonstration's frame): `long` from the
/// wrist centre towards the finger marker, `across` from the ulnar to the radial wrist marker,
/// `long` made orthogonal to `across`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandAxes {
    /// Along the hand, wrist to fingers (unit).
    pub long: Vector3<f64>,
    /// Across the wrist, little-finger side to thumb side (unit, orthogonal to `long`).
    pub across: Vector3<f64>,
}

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
    /// The hand's markers, where the recording has them (`None`: shoulder, elbow and wrist
    /// only; the correspondence then holds the robot's wrist joints at rest).
    pub hand: Option<HandMarkers>,
    /// The file's format (`UI-PRMD text`, `C3D`, `TRC`, `demonstration CSV`, `synthetic`).
    pub format: String,
    /// Lost-marker gaps that the reader filled.
    pub gaps: Vec<Gap>,
    /// Implausible marker data the reader mended (`--implausible repair`).
    pub repairs: Vec<crate::demo::plausible::Repair>,
    /// True for generated motions, which no recording backs.
    pub synthetic: bool,
    /// What the reader had to decide (e.g. a marker left out of the torso frame).
    pub notes: Vec<String>,
}

impl Demonstration {
    /// Builds and validates a demonstration.
    pub fn new(
        source: PathBuf,
        arm: Arm,
        frame: &str,
        t: Vec<f64>,
        shoulder: Vec<Vector3<f64>>,
        elbow: Vec<Vector3<f64>>,
        wrist: Vec<Vector3<f64>>,
    ) -> Result<Self, DemoError> {
        let d = Demonstration {
            source,
            arm,
            frame: frame.into(),
            t,
            shoulder,
            elbow,
            wrist,
            hand: None,
            format: String::new(),
            gaps: Vec::new(),
            repairs: Vec::new(),
            synthetic: false,
            notes: Vec::new(),
        };
        d.validate()?;
        Ok(d)
    }

    /// The same demonstration with the hand's markers, validated.
    pub fn with_hand(self, hand: HandMarkers) -> Result<Self, DemoError> {
        let d = Demonstration { hand: Some(hand), ..self };
        d.validate()?;
        Ok(d)
    }

    /// Checks every rule of the type; the error names the frame.
    pub fn validate(&self) -> Result<(), DemoError> {
        let bad = |message: String| Err(DemoError::Invalid { path: self.source.clone(), message });
        let m = self.t.len();
        if self.shoulder.len() != m || self.elbow.len() != m || self.wrist.len() != m {
            return bad(format!(
                "{} time stamps but {} shoulder, {} elbow, {} wrist positions",
                m,
                self.shoulder.len(),
                self.elbow.len(),
                self.wrist.len()
            ));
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
                return bad(format!(
                    "frame {l}: time {} s does not increase (previous {} s)",
                    self.t[l],
                    self.t[l - 1]
                ));
            }
            let ue = (self.elbow[l] - self.shoulder[l]).norm();
            let fw = (self.wrist[l] - self.elbow[l]).norm();
            if ue < MIN_LIMB || fw < MIN_LIMB {
                return bad(format!("frame {l}: upper arm {ue:.3} m, forearm {fw:.3} m; each must be at least {MIN_LIMB} m (wrong or swapped markers?)"));
            }
        }
        if let Some(h) = &self.hand {
            if h.radial.len() != m || h.ulnar.len() != m || h.finger.len() != m {
                return bad(format!(
                    "{m} time stamps but {} radial, {} ulnar, {} finger marker positions",
                    h.radial.len(),
                    h.ulnar.len(),
                    h.finger.len()
                ));
            }
            for l in 0..m {
                for (name, p) in [
                    ("radial wrist marker", &h.radial[l]),
                    ("ulnar wrist marker", &h.ulnar[l]),
                    ("finger marker", &h.finger[l]),
                ] {
                    if p.iter().any(|x| !x.is_finite()) {
                        return bad(format!("frame {l}: {name} position {p:?} is not finite"));
                    }
                }
                let across = h.radial[l] - h.ulnar[l];
                let centre = (h.radial[l] + h.ulnar[l]) / 2.0;
                let to_finger = h.finger[l] - centre;
                let off_bar =
                    (to_finger - across * (to_finger.dot(&across) / across.norm_squared().max(1e-300))).norm();
                if across.norm() < MIN_HAND || off_bar < MIN_HAND {
                    return bad(format!("frame {l}: wrist bar {:.3} m wide, finger marker {off_bar:.3} m off its line; each must be at least {MIN_HAND} m (wrong or swapped hand markers?)", across.norm()));
                }
            }
        }
        Ok(())
    }

    /// The hand's axes at every frame (`None` without hand markers).
    pub fn hand_axes(&self) -> Option<Vec<HandAxes>> {
        let h = self.hand.as_ref()?;
        Some(
            (0..self.len())
                .map(|l| {
                    let across = (h.radial[l] - h.ulnar[l]).normalize();
                    let to_finger = h.finger[l] - (h.radial[l] + h.ulnar[l]) / 2.0;
                    let long = (to_finger - across * to_finger.dot(&across)).normalize();
                    HandAxes { long, across }
                })
                .collect(),
        )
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

    /// The same demonstration with every marker track replaced by `f` of it, called on the
    /// shoulder, elbow and wrist, then the hand's radial, ulnar and finger markers, in that order
    /// (not validated: a caller that changes the frames sets `t` to match).
    pub fn map_tracks(&self, mut f: impl FnMut(&[Vector3<f64>]) -> Vec<Vector3<f64>>) -> Demonstration {
        let (shoulder, elbow, wrist) = (f(&self.shoulder), f(&self.elbow), f(&self.wrist));
        let hand =
            self.hand.as_ref().map(|h| HandMarkers { radial: f(&h.radial), ulnar: f(&h.ulnar), finger: f(&h.finger) });
        Demonstration { shoulder, elbow, wrist, hand, ..self.clone() }
    }

    /// The mirror image through the frame's x-z plane (y -> -y): a left-arm motion becomes
    /// the same motion of the right arm, and the other way round.
    pub fn mirrored(&self) -> Demonstration {
        let arm = match self.arm {
            Arm::Left => Arm::Right,
            Arm::Right => Arm::Left,
        };
        Demonstration { arm, ..self.map_tracks(|v| v.iter().map(|p| Vector3::new(p.x, -p.y, p.z)).collect()) }
    }

    /// The sampling rate [Hz] if the time stamps are uniform (within 1% of the mean step).
    pub fn uniform_rate(&self) -> Option<f64> {
        crate::demo::filter::uniform_rate(&self.t)
    }

    /// The same motion with every marker coordinate low-passed by `filter` (zero phase).
    /// Needs uniform sampling.
    pub fn low_passed(&self, filter: &crate::demo::filter::LowPass) -> Result<Demonstration, DemoError> {
        let rate = self.uniform_rate().ok_or_else(|| DemoError::Invalid { path: self.source.clone(), message: "time stamps are not uniform (within 1%), so the low-pass cannot run; resample the recording or pass --no-filter".into() })?;
        let run = |v: &Vec<Vector3<f64>>| -> Result<Vec<Vector3<f64>>, DemoError> {
            let rows: Vec<[f64; 3]> = v.iter().map(|p| [p.x, p.y, p.z]).collect();
            let out = filter
                .filtfilt_rows(&rows, rate)
                .map_err(|e| DemoError::Invalid { path: self.source.clone(), message: e.to_string() })?;
            Ok(out.into_iter().map(Vector3::from).collect())
        };
        let hand = match &self.hand {
            Some(h) => Some(h.map(run)?),
            None => None,
        };
        let d = Demonstration {
            shoulder: run(&self.shoulder)?,
            elbow: run(&self.elbow)?,
            wrist: run(&self.wrist)?,
            hand,
            ..self.clone()
        };
        d.validate()?;
        Ok(d)
    }
}
