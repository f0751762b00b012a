//! A motion-capture recording to a [`Demonstration`]: the file read by its format ([`Format`]:
//! UI-PRMD text, C3D, TRC, or the documented CSV), the markers screened for implausible data
//! ([`plausible`]), then, for the marker formats: pick the moving arm (the wrist that travels
//! most, or the one asked for); fill short marker gaps (reported) and refuse long ones; low-pass
//! the markers ([`LowPass`], zero phase); express shoulder, elbow and wrist centre (midpoint of
//! the wrist bar's two markers), and the hand's markers where the finger marker can be filled, in
//! the torso frame ([`torso_frames`]) or leave them in the lab frame.
use std::path::Path;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::demo::filter::LowPass;
use crate::demo::markers::{fill_gaps, torso_frames, wrist_travel, ArmLabels, MarkerSet, Markers};
use crate::demo::plausible::{self, Limits, OnImplausible};
use crate::demo::{Demonstration, HandMarkers};
use crate::error::DemoError;
use crate::robot::model::Arm;

/// Which frame the positions are expressed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum BodyFrame {
    /// The subject's thorax (ISB, [`torso_frames`]): z up, x forward, y to the subject's left.
    /// Maps one to one onto the robot's body frame.
    Torso,
    /// The capture system's frame, as recorded.
    Lab,
}

/// How to read a recording.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReadOptions {
    /// The arm to take; `None` picks the arm whose wrist travels most.
    pub arm: Option<Arm>,
    /// Longest marker gap that may be filled by interpolation [s].
    pub max_gap_s: f64,
    /// Sampling rate of a UI-PRMD text file, which does not say it [Hz] (UI-PRMD Vicon: 100);
    /// C3D and TRC files give their own.
    pub rate_hz: f64,
    /// The frame of the result.
    pub frame: BodyFrame,
    /// Low-pass of the marker positions; `None` leaves them raw.
    pub filter: Option<LowPass>,
    /// Which label carries each marker (Plug-in Gait by default).
    pub markers: MarkerSet,
    /// What to do with implausible marker data.
    pub implausible: OnImplausible,
    /// What counts as implausible.
    pub limits: Limits,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            arm: None,
            max_gap_s: 0.05,
            rate_hz: 100.0,
            frame: BodyFrame::Torso,
            filter: Some(LowPass::default()),
            markers: MarkerSet::default(),
            implausible: OnImplausible::Error,
            limits: Limits::default(),
        }
    }
}

/// The formats a recording may be in, told by the file's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// UI-PRMD's positions text (`.txt`, `.txt.gz`, anything not named below).
    UiPrmd,
    /// C3D (`.c3d`), read by the `c3dio` crate.
    C3d,
    /// OpenSim's marker text (`.trc`).
    Trc,
    /// The documented demonstration CSV (`.csv`).
    Csv,
}

impl Format {
    /// The format of `path`, by its extension (case-insensitive).
    pub fn of(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("c3d") => Format::C3d,
            Some("trc") => Format::Trc,
            Some("csv") => Format::Csv,
            _ => Format::UiPrmd,
        }
    }

    /// Its name in messages and reports.
    pub fn name(self) -> &'static str {
        match self {
            Format::UiPrmd => "UI-PRMD text",
            Format::C3d => "C3D",
            Format::Trc => "TRC",
            Format::Csv => crate::demo::csv::CSV_FORMAT,
        }
    }
}

/// The marker tracks of a marker file (UI-PRMD, C3D or TRC; not the CSV, which holds a
/// demonstration already).
pub fn read_markers(path: &Path, opts: &ReadOptions) -> Result<Markers, DemoError> {
    match Format::of(path) {
        Format::C3d => crate::demo::c3d::read_markers(path),
        Format::Trc => crate::demo::trc::read_markers(path),
        _ => crate::demo::uiprmd::read_markers(path, opts.rate_hz),
    }
}

fn filtered(track: Vec<Vector3<f64>>, rate_hz: f64, opts: &ReadOptions) -> Result<Vec<Vector3<f64>>, DemoError> {
    let Some(f) = opts.filter else { return Ok(track) };
    let rows: Vec<[f64; 3]> = track.iter().map(|p| [p.x, p.y, p.z]).collect();
    let out = f
        .filtfilt_rows(&rows, rate_hz)
        .map_err(|e| DemoError::Invalid { path: "filter".into(), message: e.to_string() })?;
    Ok(out.into_iter().map(Vector3::from).collect())
}

/// The arm to take and its labels: the one asked for, else the only one the set names, else,
/// of the arms whose shoulder, elbow and wrist markers the file has and sees at least once, the
/// one whose wrist travels most (the right arm, to name what is missing, when neither is).
pub fn moving_arm<'a>(m: &Markers, opts: &'a ReadOptions, path: &Path) -> Result<(Arm, &'a ArmLabels), DemoError> {
    let set = &opts.markers;
    let complete = |l: &ArmLabels| {
        [&l.shoulder, &l.elbow, &l.wrist_radial, &l.wrist_ulnar]
            .iter()
            .all(|x| m.track(x).is_some_and(|t| t.iter().any(Option::is_some)))
    };
    let arm = match (opts.arm, &set.right, &set.left) {
        (Some(a), _, _) => a,
        (None, Some(_), None) => Arm::Right,
        (None, None, Some(_)) => Arm::Left,
        (None, Some(r), Some(l)) => match (complete(r), complete(l)) {
            (false, true) => Arm::Left,
            (true, true) if wrist_travel(m, l) > wrist_travel(m, r) => Arm::Left,
            _ => Arm::Right,
        },
        (None, None, None) => unreachable!("MarkerSet::parse names an arm or keeps both"),
    };
    let labels = set.arm(arm).ok_or_else(|| DemoError::Invalid {
        path: path.into(),
        message: format!("--markers names the other arm's markers, not the {arm} arm's"),
    })?;
    Ok((arm, labels))
}

/// Reads a marker file (UI-PRMD, C3D or TRC) into a demonstration of one arm.
pub fn read(path: &Path, opts: &ReadOptions) -> Result<Demonstration, DemoError> {
    let mut m = read_markers(path, opts)?;
    let (arm, labels) = moving_arm(&m, opts, path)?;
    let side = arm.to_string();
    for (label, role) in [
        (&labels.shoulder, "shoulder"),
        (&labels.elbow, "elbow"),
        (&labels.wrist_radial, "radial wrist marker"),
        (&labels.wrist_ulnar, "ulnar wrist marker"),
    ] {
        m.require(label, &format!("{side} {role}"), path)?;
    }
    let t = &opts.markers.torso;
    let repairs = plausible::screen(&mut m, labels, &t.all(), &opts.limits, opts.implausible, path)?;
    let rate = m.rate_hz;
    let mut gaps = Vec::new();
    let mut notes = Vec::new();
    let mut take = |name: &str, role: &str| -> Result<Vec<Vector3<f64>>, DemoError> {
        let (track, g) = fill_gaps(m.require(name, role, path)?, rate, opts.max_gap_s, name, path)?;
        gaps.extend(g);
        filtered(track, rate, opts)
    };
    let sho = take(&labels.shoulder, "shoulder")?;
    let elb = take(&labels.elbow, "elbow")?;
    let wra = take(&labels.wrist_radial, "radial wrist marker")?;
    let wrb = take(&labels.wrist_ulnar, "ulnar wrist marker")?;
    let wrist: Vec<Vector3<f64>> = wra.iter().zip(&wrb).map(|(a, b)| (a + b) / 2.0).collect();
    // The finger marker, for the hand's orientation; missing or lost too long, the hand is left
    // out (the correspondence then holds the robot's wrist at rest) and the note says so.
    let fin = match labels.finger.as_deref().map(|f| (f, take(f, "finger marker"))) {
        Some((_, Ok(f))) => Some(f),
        Some((f, Err(e))) => {
            notes.push(format!("{f} unusable ({e}): no hand orientation"));
            None
        }
        None => None,
    };
    type Transform<'a> = &'a dyn Fn(&[Vector3<f64>]) -> Vec<Vector3<f64>>;
    let hand_of =
        |to: Transform| fin.as_ref().map(|f| HandMarkers { radial: to(&wra), ulnar: to(&wrb), finger: to(f) });
    let (shoulder, elbow, wrist, hand, frame) = match opts.frame {
        BodyFrame::Lab => (sho, elb, wrist, hand_of(&|v| v.to_vec()), "lab"),
        BodyFrame::Torso => {
            let thorax_hint =
                "the thorax frame needs C7 and T10 and one of CLAV, STRN; read with --frame lab to skip it";
            let c7 = take(&t.c7, "thorax C7").map_err(|e| with_hint(e, thorax_hint))?;
            let t10 = take(&t.t10, "thorax T10").map_err(|e| with_hint(e, thorax_hint))?;
            // A sternum marker that cannot be filled is left out of the frame for the whole
            // file (never mixed frame by frame), and the note says so.
            let clav = take(&t.clav, "thorax CLAV").ok();
            let strn = take(&t.strn, "thorax STRN").ok();
            match (&clav, &strn) {
                (None, None) => return Err(with_hint(take(&t.clav, "thorax CLAV").unwrap_err(), thorax_hint)),
                (None, Some(_)) => notes.push(format!("{} unusable: thorax from C7, STRN, T10", t.clav)),
                (Some(_), None) => notes.push(format!("{} unusable: thorax from CLAV, C7, T10", t.strn)),
                _ => {}
            }
            let frames = torso_frames(clav.as_deref(), &c7, strn.as_deref(), &t10);
            let to_torso = |v: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
                v.iter().zip(&frames).map(|(p, (r, o))| r.transpose() * (p - o)).collect()
            };
            (to_torso(&sho), to_torso(&elb), to_torso(&wrist), hand_of(&to_torso), "torso")
        }
    };
    let t = (0..m.frames()).map(|l| l as f64 / rate).collect();
    let mut d = Demonstration::new(path.into(), arm, frame, t, shoulder, elbow, wrist)?;
    if let Some(h) = hand {
        d = d.with_hand(h)?;
    }
    d.source = crate::demo::corpus::relative_to_repo(path);
    d.format = m.format.into();
    d.gaps = gaps;
    d.repairs = repairs;
    d.notes = notes;
    Ok(d)
}

fn with_hint(e: DemoError, hint: &str) -> DemoError {
    match e {
        DemoError::LongGap { path, marker, first, last, seconds, limit } => DemoError::Invalid {
            path: path.clone(),
            message: format!("{} ({hint})", DemoError::LongGap { path, marker, first, last, seconds, limit }),
        },
        DemoError::MissingMarker { path, label, role, available } => DemoError::Invalid {
            path: path.clone(),
            message: format!("{} ({hint})", DemoError::MissingMarker { path, label, role, available }),
        },
        other => other,
    }
}

/// Reads a demonstration file of any [`Format`]: the documented CSV (then low-passed by
/// `opts.filter` like the markers) or a marker file ([`read`]). `opts.arm` picks or overrides
/// the arm.
pub fn read_any(path: &Path, opts: &ReadOptions) -> Result<Demonstration, DemoError> {
    if Format::of(path) != Format::Csv {
        return read(path, opts);
    }
    let d = crate::demo::csv::read_csv(path, opts.arm)?;
    match &opts.filter {
        Some(f) => d.low_passed(f),
        None => Ok(d),
    }
}

/// What was read, for a run's `summary.json` (`input`): the file, its format, the arm, the
/// frames and their span, the gaps filled, the implausible data mended and the reader's notes.
pub fn input_summary(d: &Demonstration) -> serde_json::Value {
    serde_json::json!({
        "source": d.source.display().to_string(),
        "format": d.format,
        "arm": d.arm.to_string(),
        "frames": d.len(),
        "duration_s": d.duration(),
        "human_frame": d.frame,
        "synthetic": d.synthetic,
        "filled_gaps": d.gaps,
        "repairs": d.repairs,
        "notes": d.notes,
    })
}
