//! Labelled marker tracks, as every motion-capture reader produces them ([`Markers`]: UI-PRMD
//! text, C3D, TRC), and which label carries each marker the correspondence needs ([`MarkerSet`]:
//! Plug-in Gait's names by default, `--markers role=LABEL,...` for any other set), and the files'
//! units ([`metres_per`]). Gap filling ([`fill_gaps`]), the moving arm ([`wrist_travel`]) and the
//! thorax frame ([`torso_frames`]) work on them.
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::demo::Gap;
use crate::error::{DemoError, InputError};
use crate::robot::model::Arm;

/// Raw marker tracks of a recording [m], in the capture system's frame; `None` where a marker
/// was lost (UI-PRMD's `0,0,0`, C3D's negative residual, TRC's empty cell or NaN).
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// The file's label of each track (a C3D label's `Subject:` prefix removed, blanks trimmed).
    pub labels: Vec<String>,
    /// One track per label, one entry per frame [m].
    pub tracks: Vec<Vec<Option<Vector3<f64>>>>,
    /// Frame rate [Hz].
    pub rate_hz: f64,
    /// The file's format, for messages and reports (`UI-PRMD text`, `C3D`, `TRC`).
    pub format: &'static str,
}

impl Markers {
    /// The index of the track labelled `label`, if the file has one.
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
    /// The track labelled `label`, if the file has one.
    pub fn track(&self, label: &str) -> Option<&[Option<Vector3<f64>>]> {
        self.index(label).map(|k| &self.tracks[k][..])
    }
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.tracks.first().map_or(0, Vec::len)
    }
    /// The track labelled `label`, or an error naming the label, what it is for and the labels
    /// the file has.
    pub fn require(&self, label: &str, role: &str, path: &Path) -> Result<&[Option<Vector3<f64>>], DemoError> {
        self.track(label).ok_or_else(|| DemoError::MissingMarker {
            path: path.into(),
            label: label.into(),
            role: role.into(),
            available: self.labels.join(", "),
        })
    }
}

/// The labels of one arm's markers.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArmLabels {
    /// On the acromion (Plug-in Gait `SHO`).
    pub shoulder: String,
    /// On the lateral epicondyle (`ELB`).
    pub elbow: String,
    /// The wrist bar's thumb-side end (`WRA`).
    pub wrist_radial: String,
    /// The wrist bar's little-finger-side end (`WRB`).
    pub wrist_ulnar: String,
    /// On the back of the hand (`FIN`); `None`: no hand orientation.
    pub finger: Option<String>,
}

impl ArmLabels {
    /// The labels of the arm's markers: shoulder, elbow, the wrist bar's two ends and, if
    /// named, the finger.
    pub fn all(&self) -> Vec<&str> {
        [
            Some(&self.shoulder),
            Some(&self.elbow),
            Some(&self.wrist_radial),
            Some(&self.wrist_ulnar),
            self.finger.as_ref(),
        ]
        .into_iter()
        .flatten()
        .map(String::as_str)
        .collect()
    }

    /// Plug-in Gait's labels of `arm` (`RSHO`, `RELB`, `RWRA`, `RWRB`, `RFIN` or `L...`).
    pub fn plug_in_gait(arm: Arm) -> Self {
        let p = if arm == Arm::Left { "L" } else { "R" };
        ArmLabels {
            shoulder: format!("{p}SHO"),
            elbow: format!("{p}ELB"),
            wrist_radial: format!("{p}WRA"),
            wrist_ulnar: format!("{p}WRB"),
            finger: Some(format!("{p}FIN")),
        }
    }
}

/// The labels of the thorax markers ([`torso_frames`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TorsoLabels {
    /// The 7th cervical vertebra.
    pub c7: String,
    /// The 10th thoracic vertebra.
    pub t10: String,
    /// The clavicles' junction with the sternum.
    pub clav: String,
    /// The xiphoid process of the sternum.
    pub strn: String,
}

impl TorsoLabels {
    /// The four labels: C7, T10, CLAV, STRN.
    pub fn all(&self) -> [&str; 4] {
        [&self.c7, &self.t10, &self.clav, &self.strn]
    }
}

/// Metres per unit of a marker file's unit string (`mm`, `cm`, `m`; case-insensitive), as C3D's
/// `POINT:UNITS` and TRC's `Units` give it.
pub fn metres_per(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(0.001),
        "cm" => Some(0.01),
        "m" => Some(1.0),
        _ => None,
    }
}

/// Which label carries each marker: one or both arms and the thorax.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MarkerSet {
    /// The right arm's labels, if the set names them.
    pub right: Option<ArmLabels>,
    /// The left arm's labels, if the set names them.
    pub left: Option<ArmLabels>,
    /// The thorax's labels.
    pub torso: TorsoLabels,
}

impl Default for MarkerSet {
    /// Plug-in Gait (Vicon's upper-body model; UI-PRMD's names): both arms and the thorax.
    fn default() -> Self {
        MarkerSet {
            right: Some(ArmLabels::plug_in_gait(Arm::Right)),
            left: Some(ArmLabels::plug_in_gait(Arm::Left)),
            torso: TorsoLabels { c7: "C7".into(), t10: "T10".into(), clav: "CLAV".into(), strn: "STRN".into() },
        }
    }
}

/// The roles `--markers` takes, in the order the help lists them.
pub const ROLES: [&str; 9] =
    ["shoulder", "elbow", "wrist_radial", "wrist_ulnar", "finger", "c7", "t10", "clav", "strn"];

impl MarkerSet {
    /// The labels of `arm`, if the set names them.
    pub fn arm(&self, arm: Arm) -> Option<&ArmLabels> {
        if arm == Arm::Left {
            self.left.as_ref()
        } else {
            self.right.as_ref()
        }
    }

    /// The set of `--markers role=LABEL,...` ([`ROLES`]): thorax roles replace Plug-in Gait's
    /// labels one by one; arm roles name one arm's markers (shoulder, elbow, wrist_radial and
    /// wrist_ulnar all needed, finger optional), the arm `arm` (`--arm`), which must be given.
    pub fn parse(spec: &str, arm: Option<Arm>) -> Result<MarkerSet, InputError> {
        let bad = |message: String| InputError::Flag { flag: "--markers".into(), message };
        let mut set = MarkerSet::default();
        let mut arm_roles: Vec<(&str, String)> = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (role, label) = item
                .split_once('=')
                .map(|(r, l)| (r.trim(), l.trim().to_string()))
                .filter(|(_, l)| !l.is_empty())
                .ok_or_else(|| bad(format!("`{item}` is not ROLE=LABEL (roles: {})", ROLES.join(", "))))?;
            match role {
                "c7" => set.torso.c7 = label,
                "t10" => set.torso.t10 = label,
                "clav" => set.torso.clav = label,
                "strn" => set.torso.strn = label,
                r if ROLES[..5].contains(&r) => {
                    if arm_roles.iter().any(|(seen, _)| *seen == r) {
                        return Err(bad(format!("role `{r}` is given twice")));
                    }
                    arm_roles.push((ROLES[..5].iter().find(|x| **x == r).expect("listed"), label))
                }
                other => return Err(bad(format!("unknown role `{other}`; one of: {}", ROLES.join(", ")))),
            }
        }
        if arm_roles.is_empty() {
            return Ok(set);
        }
        let arm = arm.ok_or_else(|| {
            bad("it names one arm's markers: say which arm they are with --arm left|right".to_string())
        })?;
        let get = |r: &str| arm_roles.iter().find(|(x, _)| *x == r).map(|(_, l)| l.clone());
        let need = |r: &str| {
            get(r).ok_or_else(|| bad(format!("the arm's `{r}` is missing (give shoulder, elbow, wrist_radial and wrist_ulnar; finger is optional)")))
        };
        let labels = ArmLabels {
            shoulder: need("shoulder")?,
            elbow: need("elbow")?,
            wrist_radial: need("wrist_radial")?,
            wrist_ulnar: need("wrist_ulnar")?,
            finger: get("finger"),
        };
        let (right, left) = if arm == Arm::Left { (None, Some(labels)) } else { (Some(labels), None) };
        Ok(MarkerSet { right, left, ..set })
    }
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

/// Total path length [m] of the wrist centre of the arm labelled `arm` over the frames where it
/// is seen; 0 where the file lacks its wrist markers.
pub fn wrist_travel(m: &Markers, arm: &ArmLabels) -> f64 {
    let (Some(a), Some(b)) = (m.track(&arm.wrist_radial), m.track(&arm.wrist_ulnar)) else { return 0.0 };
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
