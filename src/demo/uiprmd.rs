//! Reader of the UI-PRMD Vicon position files (Vakanski et al., *Data* 2018): gzip or plain
//! text, comma-separated, no header, 117 numbers a row (39 Plug-in-Gait markers x, y, z), mm,
//! 100 Hz, lab frame (X forward, Y to the subject's left, Z up). A marker the cameras lost is
//! written as exactly `0,0,0`.
//!
//! From a file to a [`Demonstration`]: pick the moving arm (the wrist that travels most, or the
//! one asked for); fill short marker gaps (reported) and refuse long ones; low-pass the markers
//! ([`LowPass`], zero phase); express shoulder (SHO), elbow (ELB) and wrist centre (midpoint of
//! WRA and WRB), and the hand's markers (WRA, WRB, FIN) where FIN can be filled, in the torso
//! frame ([`torso_frames`]) or leave them in the lab frame.
use std::io::Read;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::demo::filter::LowPass;
use crate::demo::{Demonstration, Gap, HandMarkers};
use crate::error::DemoError;
use crate::robot::model::Arm;

/// Plug-in-Gait marker names, in file order (marker k: columns 3k..3k+2).
pub const MARKERS: [&str; 39] = [
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LUPA", "LELB", "LFRM", "LWRA",
    "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI", "RPSI", "LTHI",
    "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE",
];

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
    /// Sampling rate [Hz] (UI-PRMD Vicon: 100).
    pub rate_hz: f64,
    /// The frame of the result.
    pub frame: BodyFrame,
    /// Low-pass of the marker positions; `None` leaves them raw.
    pub filter: Option<LowPass>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            arm: None,
            max_gap_s: 0.05,
            rate_hz: 100.0,
            frame: BodyFrame::Torso,
            filter: Some(LowPass::default()),
        }
    }
}

/// Raw marker tracks of a recording [m]; `None` where a marker was lost.
pub struct Markers {
    /// One track per marker of [`MARKERS`], one entry per frame.
    pub tracks: Vec<Vec<Option<Vector3<f64>>>>,
}

impl Markers {
    /// The track of marker `name`.
    pub fn track(&self, name: &str) -> &[Option<Vector3<f64>>] {
        &self.tracks[MARKERS.iter().position(|m| *m == name).expect("known marker")]
    }
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.tracks[0].len()
    }
}

/// Reads the marker tracks of a UI-PRMD file (`.txt` or `.txt.gz`).
pub fn read_markers(path: &Path) -> Result<Markers, DemoError> {
    let bytes = std::fs::read(path).map_err(|source| DemoError::Io { path: path.into(), source })?;
    let text = if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut s = String::new();
        flate2::read::MultiGzDecoder::new(&bytes[..]).read_to_string(&mut s).map_err(|e| DemoError::Parse {
            path: path.into(),
            line: 0,
            message: format!("gzip stream is damaged or truncated ({e}); re-copy the file"),
        })?;
        s
    } else {
        String::from_utf8(bytes).map_err(|_| DemoError::Parse {
            path: path.into(),
            line: 0,
            message: "not text (and not gzip)".into(),
        })?
    };
    let mut tracks: Vec<Vec<Option<Vector3<f64>>>> = vec![Vec::new(); MARKERS.len()];
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != 3 * MARKERS.len() {
            return Err(DemoError::Parse {
                path: path.into(),
                line: i + 1,
                message: format!(
                    "{} columns, expected {} (39 markers x, y, z); a truncated or foreign file?",
                    cols.len(),
                    3 * MARKERS.len()
                ),
            });
        }
        let mut v = [0.0f64; 117];
        for (k, c) in cols.iter().enumerate() {
            v[k] = c.trim().parse().map_err(|_| DemoError::Parse {
                path: path.into(),
                line: i + 1,
                message: format!(
                    "column {} (marker {} {}) is `{c}`, not a number",
                    k + 1,
                    MARKERS[k / 3],
                    ["x", "y", "z"][k % 3]
                ),
            })?;
            if !v[k].is_finite() {
                return Err(DemoError::Parse {
                    path: path.into(),
                    line: i + 1,
                    message: format!(
                        "column {} (marker {} {}) is {}",
                        k + 1,
                        MARKERS[k / 3],
                        ["x", "y", "z"][k % 3],
                        v[k]
                    ),
                });
            }
        }
        for (k, tr) in tracks.iter_mut().enumerate() {
            let p = Vector3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
            tr.push(if p == Vector3::zeros() { None } else { Some(p / 1000.0) });
        }
    }
    if tracks[0].is_empty() {
        return Err(DemoError::Parse { path: path.into(), line: 1, message: "no data rows".into() });
    }
    Ok(Markers { tracks })
}

/// Fills the lost stretches of `track` by linear interpolation between the frames around them
/// (holding the nearest value at the ends); a stretch longer than `max_gap_s` is an error.
pub fn fill_gaps(
    track: &[Option<Vector3<f64>>],
    rate_hz: f64,
    max_gap_s: f64,
    marker: &str,
    path: &Path,
) -> Result<(Vec<Vector3<f64>>, Vec<Gap>), DemoError> {
    let n = track.len();
    let mut out = vec![Vector3::zeros(); n];
    let mut gaps = Vec::new();
    let mut l = 0;
    while l < n {
        if let Some(p) = track[l] {
            out[l] = p;
            l += 1;
            continue;
        }
        let first = l;
        while l < n && track[l].is_none() {
            l += 1;
        }
        let last = l - 1;
        let seconds = (last - first + 1) as f64 / rate_hz;
        if seconds > max_gap_s + 1e-9 || (first == 0 && l == n) {
            return Err(DemoError::LongGap {
                path: path.into(),
                marker: marker.into(),
                first,
                last,
                seconds,
                limit: max_gap_s,
            });
        }
        let before = first.checked_sub(1).map(|k| track[k].expect("valid before the gap"));
        let after = track.get(l).map(|p| p.expect("valid after the gap"));
        for (k, o) in out.iter_mut().enumerate().take(last + 1).skip(first) {
            *o = match (before, after) {
                (Some(a), Some(b)) => {
                    let s = (k - first + 1) as f64 / (last - first + 2) as f64;
                    a + (b - a) * s
                }
                (Some(a), None) => a,
                (None, Some(b)) => b,
                (None, None) => unreachable!("whole-track gaps are refused above"),
            };
        }
        gaps.push(Gap { marker: marker.into(), first, last, seconds });
    }
    Ok((out, gaps))
}

/// Total path length [m] of the wrist centre of `side` over the frames where it is seen.
pub fn wrist_travel(m: &Markers, side: Arm) -> f64 {
    let p = if side == Arm::Left { "L" } else { "R" };
    let (a, b) = (m.track(&format!("{p}WRA")), m.track(&format!("{p}WRB")));
    let pos: Vec<Option<Vector3<f64>>> = a
        .iter()
        .zip(b)
        .map(|(x, y)| match (x, y) {
            (Some(x), Some(y)) => Some((x + y) / 2.0),
            (Some(x), None) | (None, Some(x)) => Some(*x),
            _ => None,
        })
        .collect();
    pos.windows(2).filter_map(|w| Some((w[1]? - w[0]?).norm())).sum()
}

/// Thorax frame at every frame, after the ISB recommendation (Wu et al., J. Biomech. 38, 2005):
/// up (z) from the midpoint of STRN and T10 (xiphoid and T8 in the ISB text) to the midpoint of
/// CLAV and C7 (incisura jugularis and C7); left (y) normal to the mid-sagittal plane through the
/// sternum marker, C7 and that lower midpoint; forward x = y x z. All four markers lie on the
/// mid-sagittal plane. Without CLAV the upper point is C7 and the sternum marker STRN; without
/// STRN the lower point is T10. Returns (axes in lab coordinates, origin at C7) per frame.
pub fn torso_frames(
    clav: Option<&[Vector3<f64>]>,
    c7: &[Vector3<f64>],
    strn: Option<&[Vector3<f64>]>,
    t10: &[Vector3<f64>],
) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    (0..c7.len())
        .map(|l| {
            let upper = clav.map_or(c7[l], |c| (c[l] + c7[l]) / 2.0);
            let lower = strn.map_or(t10[l], |s| (s[l] + t10[l]) / 2.0);
            let front = clav.or(strn).expect("a sternum marker")[l];
            let z = (upper - lower).normalize();
            let y = (front - c7[l]).cross(&(lower - c7[l])).normalize();
            let x = y.cross(&z).normalize();
            let y = z.cross(&x);
            (Matrix3::from_columns(&[x, y, z]), c7[l])
        })
        .collect()
}

fn filtered(track: Vec<Vector3<f64>>, opts: &ReadOptions) -> Result<Vec<Vector3<f64>>, DemoError> {
    let Some(f) = opts.filter else { return Ok(track) };
    let mut cols = [vec![], vec![], vec![]];
    for (c, col) in cols.iter_mut().enumerate() {
        *col = f
            .filtfilt(&track.iter().map(|p| p[c]).collect::<Vec<_>>(), opts.rate_hz)
            .map_err(|e| DemoError::Invalid { path: "filter".into(), message: e.to_string() })?;
    }
    Ok((0..track.len()).map(|l| Vector3::new(cols[0][l], cols[1][l], cols[2][l])).collect())
}

/// Reads a UI-PRMD file into a demonstration of one arm.
pub fn read(path: &Path, opts: &ReadOptions) -> Result<Demonstration, DemoError> {
    let m = read_markers(path)?;
    let arm = opts.arm.unwrap_or_else(|| {
        if wrist_travel(&m, Arm::Left) > wrist_travel(&m, Arm::Right) {
            Arm::Left
        } else {
            Arm::Right
        }
    });
    let p = if arm == Arm::Left { "L" } else { "R" };
    let mut gaps = Vec::new();
    let mut notes = Vec::new();
    let mut take = |name: &str| -> Result<Vec<Vector3<f64>>, DemoError> {
        let (track, g) = fill_gaps(m.track(name), opts.rate_hz, opts.max_gap_s, name, path)?;
        gaps.extend(g);
        filtered(track, opts)
    };
    let sho = take(&format!("{p}SHO"))?;
    let elb = take(&format!("{p}ELB"))?;
    let wra = take(&format!("{p}WRA"))?;
    let wrb = take(&format!("{p}WRB"))?;
    let wrist: Vec<Vector3<f64>> = wra.iter().zip(&wrb).map(|(a, b)| (a + b) / 2.0).collect();
    // The finger marker, for the hand's orientation; lost too long, the hand is left out (the
    // correspondence then holds the robot's wrist at rest) and the note says so.
    let fin = match take(&format!("{p}FIN")) {
        Ok(f) => Some(f),
        Err(e) => {
            notes.push(format!("{p}FIN unusable ({e}): no hand orientation"));
            None
        }
    };
    type Transform<'a> = &'a dyn Fn(&[Vector3<f64>]) -> Vec<Vector3<f64>>;
    let hand_of =
        |to: Transform| fin.as_ref().map(|f| HandMarkers { radial: to(&wra), ulnar: to(&wrb), finger: to(f) });
    let (shoulder, elbow, wrist, hand, frame) = match opts.frame {
        BodyFrame::Lab => (sho, elb, wrist, hand_of(&|v| v.to_vec()), "lab"),
        BodyFrame::Torso => {
            let thorax_hint =
                "the thorax frame needs C7 and T10 and one of CLAV, STRN; read with --frame lab to skip it";
            let c7 = take("C7").map_err(|e| with_hint(e, thorax_hint))?;
            let t10 = take("T10").map_err(|e| with_hint(e, thorax_hint))?;
            // A sternum marker that cannot be filled is left out of the frame for the whole
            // file (never mixed frame by frame), and the note says so.
            let clav = take("CLAV").ok();
            let strn = take("STRN").ok();
            match (&clav, &strn) {
                (None, None) => return Err(with_hint(take("CLAV").unwrap_err(), thorax_hint)),
                (None, Some(_)) => notes.push("CLAV lost too long: thorax from C7, STRN, T10".to_string()),
                (Some(_), None) => notes.push("STRN lost too long: thorax from CLAV, C7, T10".to_string()),
                _ => {}
            }
            let frames = torso_frames(clav.as_deref(), &c7, strn.as_deref(), &t10);
            let to_torso = |v: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
                v.iter().zip(&frames).map(|(p, (r, o))| r.transpose() * (p - o)).collect()
            };
            (to_torso(&sho), to_torso(&elb), to_torso(&wrist), hand_of(&to_torso), "torso")
        }
    };
    let t = (0..m.frames()).map(|l| l as f64 / opts.rate_hz).collect();
    let mut d = Demonstration::new(path.into(), arm, frame, t, shoulder, elbow, wrist)?;
    if let Some(h) = hand {
        d = d.with_hand(h)?;
    }
    d.source = crate::demo::corpus::relative_to_repo(path);
    d.gaps = gaps;
    d.notes = notes;
    Ok(d)
}

fn with_hint(e: DemoError, hint: &str) -> DemoError {
    match e {
        DemoError::LongGap { path, marker, first, last, seconds, limit } => DemoError::Invalid {
            path: path.clone(),
            message: format!("{} ({hint})", DemoError::LongGap { path, marker, first, last, seconds, limit }),
        },
        other => other,
    }
}

/// Whether `path` is taken as a UI-PRMD file (anything but `.csv`).
pub fn is_uiprmd(path: &Path) -> bool {
    path.extension().and_then(|e| e.to_str()) != Some("csv")
}

/// Reads a demonstration file of either kind: the documented CSV (`.csv`, then low-passed by
/// `opts.filter` like the UI-PRMD markers) or UI-PRMD (anything else). `opts.arm` picks or
/// overrides the arm.
pub fn read_any(path: &Path, opts: &ReadOptions) -> Result<Demonstration, DemoError> {
    if is_uiprmd(path) {
        return read(path, opts);
    }
    let d = crate::demo::read_csv(path, opts.arm)?;
    match &opts.filter {
        Some(f) => d.low_passed(f),
        None => Ok(d),
    }
}
