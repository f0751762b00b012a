//! The documented demonstration CSV (README, "Demonstration CSV"): its reader and writer.
use std::fmt::Write as _;
use std::path::Path;

use nalgebra::Vector3;

use crate::demo::{Demonstration, HandMarkers};
use crate::error::DemoError;
use crate::robot::model::Arm;

impl Demonstration {
    /// Writes the documented CSV (README, "Demonstration CSV"): a `# arm:` line, the header
    /// (with the hand's columns [`CSV_HAND_COLUMNS`] when it has hand markers), one row per frame,
    /// seconds and metres.
    pub fn to_csv(&self) -> String {
        let header =
            if self.hand.is_some() { format!("{CSV_HEADER},{CSV_HAND_COLUMNS}") } else { CSV_HEADER.to_string() };
        let mut s = format!("# arm: {}\n{header}\n", self.arm);
        for l in 0..self.len() {
            let (a, b, c) = (self.shoulder[l], self.elbow[l], self.wrist[l]);
            write!(
                s,
                "{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
                self.t[l], a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z
            )
            .unwrap();
            if let Some(h) = &self.hand {
                for p in [h.radial[l], h.ulnar[l], h.finger[l]] {
                    write!(s, ",{:?},{:?},{:?}", p.x, p.y, p.z).unwrap();
                }
            }
            s.push('\n');
        }
        s
    }

    /// Writes [`Self::to_csv`] to `path` through a temporary file and a rename.
    pub fn write_csv(&self, path: &Path) -> Result<(), DemoError> {
        crate::io::write_atomic(path, self.to_csv().as_bytes())
            .map_err(|source| DemoError::Io { path: path.into(), source })
    }
}

/// The format's name in reports and `summary.json`.
pub const CSV_FORMAT: &str = "demonstration CSV";

/// The CSV header, exactly.
pub const CSV_HEADER: &str = "t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,wrist_x,wrist_y,wrist_z";
/// The optional hand columns that may follow [`CSV_HEADER`] (all nine or none): the radial and
/// ulnar wrist markers and the finger marker ([`HandMarkers`]) [m].
pub const CSV_HAND_COLUMNS: &str = "radial_x,radial_y,radial_z,ulnar_x,ulnar_y,ulnar_z,finger_x,finger_y,finger_z";

/// Reads the documented demonstration CSV. `arm` overrides the file's `# arm:` line; without
/// either, the arm is `right`. The frame is taken to be the robot's body frame (x forward,
/// y left, z up), named `csv`.
pub fn read_csv(path: &Path, arm: Option<Arm>) -> Result<Demonstration, DemoError> {
    let text = std::fs::read_to_string(path).map_err(|source| DemoError::Io { path: path.into(), source })?;
    let mut d = parse_csv(&text, path, arm)?;
    d.format = CSV_FORMAT.into();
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
        let value = rest
            .strip_prefix("arm:")
            .map(str::trim)
            .ok_or_else(|| perr(n, format!("expected `# arm: left|right`, got `{first}`")))?;
        file_arm = Some(match value {
            "left" => Arm::Left,
            "right" => Arm::Right,
            other => return Err(perr(n, format!("arm `{other}`: expected left or right"))),
        });
        (n, first) = lines.next().ok_or_else(|| perr(n + 1, format!("no header; expected `{CSV_HEADER}`")))?;
    }
    let with_hand = format!("{CSV_HEADER},{CSV_HAND_COLUMNS}");
    let has_hand = first.trim() == with_hand;
    if first.trim() != CSV_HEADER && !has_hand {
        let got: Vec<&str> = first.split(',').map(str::trim).collect();
        let want: Vec<&str> = CSV_HEADER.split(',').collect();
        let missing: Vec<&str> = want.iter().filter(|w| !got.contains(w)).copied().collect();
        let hint = if missing.is_empty() { String::new() } else { format!(" (missing: {})", missing.join(", ")) };
        return Err(perr(n, format!("header is `{first}`, expected exactly `{CSV_HEADER}`, optionally followed by the hand's `,{CSV_HAND_COLUMNS}`{hint}")));
    }
    let names: Vec<&str> = if has_hand { with_hand.split(',').collect() } else { CSV_HEADER.split(',').collect() };
    let (mut t, mut s, mut e, mut w) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut hand = HandMarkers { radial: Vec::new(), ulnar: Vec::new(), finger: Vec::new() };
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let cols: Vec<&str> = line.split(',').collect();
        if cols.len() != names.len() {
            return Err(perr(n, format!("{} columns, expected {} ({})", cols.len(), names.len(), names.join(","))));
        }
        let mut v = [0.0; 19];
        for (k, c) in cols.iter().enumerate() {
            v[k] = c
                .trim()
                .parse::<f64>()
                .map_err(|_| perr(n, format!("column {} (`{}`) is `{c}`, not a number", k + 1, names[k])))?;
            if !v[k].is_finite() {
                return Err(perr(
                    n,
                    format!("column {} (`{}`) is {}; every value must be finite", k + 1, names[k], v[k]),
                ));
            }
        }
        let at = |k: usize| Vector3::new(v[k], v[k + 1], v[k + 2]);
        t.push(v[0]);
        s.push(at(1));
        e.push(at(4));
        w.push(at(7));
        if has_hand {
            hand.radial.push(at(10));
            hand.ulnar.push(at(13));
            hand.finger.push(at(16));
        }
    }
    if t.is_empty() {
        return Err(perr(n + 1, "no data rows after the header".into()));
    }
    let d = Demonstration::new(path.into(), arm.or(file_arm).unwrap_or(Arm::Right), "csv", t, s, e, w)?;
    if has_hand {
        d.with_hand(hand)
    } else {
        Ok(d)
    }
}
