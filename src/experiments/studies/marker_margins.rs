//! How close the recordings come to the limits of plausible marker data
//! (`demo::plausible::Limits`): per check, the limit and the largest (for the swap ratio, the
//! smallest) figure over the recordings, with the recording that reaches it
//! (docs/correspondence.md's block `marker-margins`).
use std::path::PathBuf;

use crate::demo::plausible::{margins, Limits, Margins, SEGMENTS};
use crate::demo::recording::{moving_arm, read_markers, ReadOptions};
use crate::experiments::error::ExperimentError;

/// The margins of every file of `files`, read as the default reader reads them (their moving arm).
pub fn marker_margins(files: &[PathBuf]) -> Result<Vec<(String, Margins)>, ExperimentError> {
    let opts = ReadOptions::default();
    files
        .iter()
        .map(|f| {
            let m = read_markers(f, &opts)?;
            let (_, arm) = moving_arm(&m, &opts, f)?;
            let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            Ok((name, margins(&m, arm, &opts.markers.torso.all(), &opts.limits)))
        })
        .collect()
}

/// The table: one row per check, its limit, the extreme over `rows` and where.
pub fn marker_margins_md(rows: &[(String, Margins)]) -> String {
    let limits = Limits::default();
    let mut s = format!("Over {} recordings, each read as the reader reads it (its moving arm and the thorax markers):\n\n| check | limit | the recordings reach | where |\n|---|---|---|---|\n", rows.len());
    let extreme = |f: &dyn Fn(&Margins) -> f64, largest: bool| {
        rows.iter()
            .filter(|(_, m)| !f(m).is_nan())
            .max_by(|a, b| if largest { f(&a.1).total_cmp(&f(&b.1)) } else { f(&b.1).total_cmp(&f(&a.1)) })
            .map(|(name, m)| (f(m), name.clone(), m.fastest.clone()))
    };
    if let Some((v, name, label)) = extreme(&|m| m.max_speed_m_s, true) {
        s.push_str(&format!(
            "| marker speed over {:.0} ms | {} m/s | {v:.2} m/s ({label}) | {name} |\n",
            1000.0 * limits.speed_window_s,
            limits.max_speed_m_s
        ));
    }
    for (k, segment) in SEGMENTS.iter().enumerate() {
        if let Some((v, name, _)) = extreme(&|m| m.segment_departure[k], true) {
            s.push_str(&format!(
                "| {segment} length off its median | {:.0}% | {:.1}% | {name} |\n",
                100.0 * limits.segment_tolerance[k],
                100.0 * v
            ));
        }
    }
    if let Some((v, name, _)) = extreme(&|m| m.min_swap_ratio, false).filter(|(v, ..)| v.is_finite()) {
        s.push_str(&format!("| exchanged / direct motion of two arm markers (moving > {} m) | below {} | {v:.2} (smallest) | {name} |\n", limits.swap_min_m, limits.swap_ratio));
    }
    s
}
