//! Reader of the UI-PRMD Vicon position files (Vakanski et al., *Data* 2018): gzip or plain
//! text, comma-separated, no header, 117 numbers a row (39 Plug-in-Gait markers x, y, z), mm,
//! 100 Hz, lab frame (X forward, Y to the subject's left, Z up). A marker the cameras lost is
//! written as exactly `0,0,0`.
//!
//! The file has no header, so its labels are [`MARKERS`] and its rate the one the reader is
//! given (100 Hz). From the markers to a demonstration: [`crate::demo::recording`].
use std::io::Read;
use std::path::Path;

use nalgebra::Vector3;

use crate::demo::markers::Markers;
use crate::error::DemoError;

/// Plug-in-Gait marker names, in file order (marker k: columns 3k..3k+2).
pub const MARKERS: [&str; 39] = [
    "LFHD", "RFHD", "LBHD", "RBHD", "C7", "T10", "CLAV", "STRN", "RBAK", "LSHO", "LUPA", "LELB", "LFRM", "LWRA",
    "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI", "RPSI", "LTHI",
    "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE",
];

/// Reads the marker tracks of a UI-PRMD file (`.txt` or `.txt.gz`), sampled at `rate_hz`.
pub fn read_markers(path: &Path, rate_hz: f64) -> Result<Markers, DemoError> {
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
    Ok(Markers { labels: MARKERS.map(String::from).to_vec(), tracks, rate_hz, format: "UI-PRMD text" })
}
