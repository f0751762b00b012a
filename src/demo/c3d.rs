//! Reader of C3D files (the binary format Vicon, Qualisys and most capture systems export),
//! through the `c3dio` crate: the 3D points under their labels (a `Subject:` prefix, as Vicon
//! Nexus writes it, removed), in the units of `POINT:UNITS`, at the header's frame rate. A point
//! is lost where its residual is negative (the C3D standard's "invalid"), where it is NaN, or at
//! exactly (0, 0, 0); the analog channels and force plates are not read.
use std::path::Path;

use nalgebra::Vector3;

use crate::demo::markers::{metres_per, Markers};
use crate::error::DemoError;

/// Reads the marker tracks of a C3D file.
pub fn read_markers(path: &Path) -> Result<Markers, DemoError> {
    let bad = |message: String| DemoError::Invalid { path: path.into(), message };
    if !path.is_file() {
        let source = std::fs::metadata(path).err().unwrap_or_else(|| std::io::Error::other("not a file"));
        return Err(DemoError::Io { path: path.into(), source });
    }
    let c3d = c3dio::C3d::load_path(path.to_path_buf())
        .map_err(|e| bad(format!("not a readable C3D file ({e:?}); export it again from the capture software")))?;
    let p = &c3d.points;
    let units: String = p.units.iter().collect();
    let scale = metres_per(&units)
        .ok_or_else(|| bad(format!("POINT:UNITS is `{}`; the reader knows mm, cm and m", units.trim())))?;
    let rate_hz = f64::from(p.frame_rate);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(bad(format!("the frame rate in the header is {rate_hz} Hz; it must be above 0")));
    }
    let (frames, markers) = (p.points.rows(), p.points.cols());
    if frames == 0 || markers == 0 {
        return Err(bad(format!("{frames} frames of {markers} points: no marker data")));
    }
    if p.labels.len() < markers {
        return Err(bad(format!("{markers} points but {} labels in POINT:LABELS", p.labels.len())));
    }
    let labels: Vec<String> =
        p.labels[..markers].iter().map(|l| l.rsplit(':').next().unwrap_or(l).trim().to_string()).collect();
    let tracks = (0..markers)
        .map(|k| {
            (0..frames)
                .map(|l| {
                    let m = &p.points[l][k];
                    let v = Vector3::new(m.point[0], m.point[1], m.point[2]).map(f64::from);
                    let lost = m.residual < 0.0 || !v.iter().all(|x| x.is_finite()) || v == Vector3::zeros();
                    (!lost).then(|| v * scale)
                })
                .collect()
        })
        .collect();
    Ok(Markers { labels, tracks, rate_hz, format: "C3D" })
}
