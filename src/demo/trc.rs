//! Reader of TRC files (OpenSim's marker text, as `TRCFileAdapter` and most exporters write it):
//! tab-separated; line 2 names the header fields and line 3 gives them (`DataRate`, `NumFrames`,
//! `NumMarkers`, `Units` are read); line 4 is `Frame#`, `Time` and one label per marker (three
//! columns each), line 5 the coordinate names; then one row per frame. A marker whose three cells
//! are empty (or short rows' missing cells) or `NaN` is lost in that frame. The time column must
//! step by 1 / `DataRate`.
use std::path::Path;

use nalgebra::Vector3;

use crate::demo::markers::{metres_per, Markers};
use crate::error::DemoError;

/// Reads the marker tracks of a TRC file.
pub fn read_markers(path: &Path) -> Result<Markers, DemoError> {
    let text = std::fs::read_to_string(path).map_err(|source| DemoError::Io { path: path.into(), source })?;
    parse(&text, path)
}

/// The header's figures: frame rate [Hz], metres per unit, and the marker labels.
fn header(lines: &[&str], path: &Path) -> Result<(f64, f64, Vec<String>), DemoError> {
    let perr = |line: usize, message: String| DemoError::Parse { path: path.into(), line, message };
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(perr(1, "not a TRC file: expected `PathFileType` on line 1 and five header lines".into()));
    }
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let values: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let field = |name: &str| -> Result<&str, DemoError> {
        keys.iter()
            .position(|k| *k == name)
            .and_then(|i| values.get(i).copied())
            .ok_or_else(|| perr(2, format!("the header has no `{name}` (fields: {})", keys.join(", "))))
    };
    let rate_hz: f64 = field("DataRate")?.parse().map_err(|_| perr(3, "DataRate is not a number".into()))?;
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(perr(3, format!("DataRate is {rate_hz} Hz; it must be above 0")));
    }
    let units = field("Units")?;
    let scale =
        metres_per(units).ok_or_else(|| perr(3, format!("Units is `{units}`; the reader knows mm, cm and m")))?;
    let declared: usize =
        field("NumMarkers")?.parse().map_err(|_| perr(3, "NumMarkers is not a whole number".into()))?;
    let names: Vec<&str> = lines[3].split('\t').collect();
    if names.first().map(|s| s.trim()) != Some("Frame#") {
        return Err(perr(4, "expected `Frame#`, `Time` and the marker labels".into()));
    }
    let labels: Vec<String> =
        names.iter().skip(2).map(|s| s.trim()).filter(|s| !s.is_empty()).map(String::from).collect();
    if labels.len() != declared {
        return Err(perr(4, format!("{} labels, but NumMarkers is {declared}", labels.len())));
    }
    Ok((rate_hz, scale, labels))
}

/// Parses TRC text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<Markers, DemoError> {
    let perr = |line: usize, message: String| DemoError::Parse { path: path.into(), line, message };
    let lines: Vec<&str> = text.lines().map(|l| l.trim_end_matches('\r')).collect();
    let (rate_hz, scale, labels) = header(&lines, path)?;
    let mut tracks: Vec<Vec<Option<Vector3<f64>>>> = vec![Vec::new(); labels.len()];
    let mut t0 = None;
    for (i, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let n = i + 1;
        let cols: Vec<&str> = line.split('\t').map(str::trim).collect();
        if cols.len() > 2 + 3 * labels.len() && cols[2 + 3 * labels.len()..].iter().any(|c| !c.is_empty()) {
            return Err(perr(
                n,
                format!("{} columns, more than Frame#, Time and 3 per marker ({})", cols.len(), 2 + 3 * labels.len()),
            ));
        }
        let time: f64 = cols
            .get(1)
            .and_then(|c| c.parse().ok())
            .ok_or_else(|| perr(n, "the Time column is not a number".into()))?;
        let frame = tracks[0].len();
        let start = *t0.get_or_insert(time);
        if ((time - start) * rate_hz - frame as f64).abs() > 0.01 {
            return Err(perr(
                n,
                format!(
                    "time {time} s, but frame {frame} at DataRate {rate_hz} Hz is at {} s: resampled or missing rows?",
                    start + frame as f64 / rate_hz
                ),
            ));
        }
        for (k, track) in tracks.iter_mut().enumerate() {
            let cell = |c: usize| cols.get(2 + 3 * k + c).copied().unwrap_or("");
            let xyz = [cell(0), cell(1), cell(2)];
            if xyz.iter().all(|c| c.is_empty() || c.eq_ignore_ascii_case("nan")) {
                track.push(None);
                continue;
            }
            let mut v = [0.0; 3];
            for (c, s) in xyz.iter().enumerate() {
                v[c] = s.parse().ok().filter(|x: &f64| x.is_finite()).ok_or_else(|| {
                    perr(
                        n,
                        format!(
                            "marker {} {} is `{s}`, not a number (a lost marker leaves all three cells empty)",
                            labels[k],
                            ["x", "y", "z"][c]
                        ),
                    )
                })?;
            }
            track.push(Some(Vector3::from(v) * scale));
        }
    }
    if tracks.first().is_none_or(Vec::is_empty) {
        return Err(perr(6, "no data rows".into()));
    }
    Ok(Markers { labels, tracks, rate_hz, format: "TRC" })
}
