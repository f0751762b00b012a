//! What a case leaves on disk besides its rows: each run's trajectory
//! (`trajectories/<run>.csv`: `t,qref1..qref7,q1..q7,tau1..tau7` at 1 kHz), its MCAP log
//! (`mcap/<run>.mcap`) and the case's plots (`plots/<case>-joints.svg`, `-torques.svg`). A file
//! that cannot be written is reported on stderr with its path; the rows stand.
use std::path::Path;

use plotters::style::RGBColor;

use super::case::{Case, RunSummary};
use crate::closed_loop::{Metrics, Record};
use crate::correspondence::Correspondence;
use crate::io::write_atomic;

/// The colours of the runs in a case's plots, in order (PSM, DMP).
const RUN_COLOURS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40)];

/// A run's trajectory as CSV.
pub fn trajectory_csv(rec: &Record) -> String {
    let mut s = String::from("t");
    for p in ["qref", "q", "tau"] {
        for j in 1..=7 {
            s.push_str(&format!(",{p}{j}"));
        }
    }
    s.push('\n');
    for k in 0..rec.t.len() {
        s.push_str(&format!("{:.3}", rec.t[k]));
        for row in [&rec.q_ref[k], &rec.q[k], &rec.tau[k]] {
            for v in row.iter() {
                s.push_str(&format!(",{v:.9}"));
            }
        }
        s.push('\n');
    }
    s
}

/// One run that took place: its label in the plots, its row (name, metrics) and its record.
pub type Ran<'a> = (&'a str, &'a RunSummary, &'a Metrics, &'a Record);

/// Writes every file of one case under `out`: per run, its trajectory and log; then the case's
/// plots of the runs.
pub fn write_case(out: &Path, case: &Case, c: &Correspondence, runs: &[Ran]) {
    for (_, row, metrics, rec) in runs {
        let path = out.join("trajectories").join(format!("{}.csv", row.run));
        if let Err(e) = write_atomic(&path, trajectory_csv(rec).as_bytes()) {
            eprintln!("validate: cannot write {}: {e}", path.display());
        }
        if let Err(e) = super::mcap_log::write(&out.join("mcap").join(format!("{}.mcap", row.run)), rec, metrics) {
            eprintln!("validate: mcap: {e}");
        }
    }
    let series: Vec<super::plots::Series> = runs.iter().enumerate().map(|(k, (label, _, _, rec))| (*label, *rec, RUN_COLOURS[k % 2])).collect();
    let stem = case.run_name("").trim_end_matches('-').to_string();
    let d = &case.demo;
    let synthetic = if d.synthetic { " (synthetic)" } else { "" };
    let source = d.source.file_name().and_then(|n| n.to_str()).map_or_else(|| d.source.display().to_string(), str::to_string);
    let title = format!("{}{synthetic}, {} kg{}: {source}", case.motion, case.payload_kg(), case.torque_limit_nm().map_or(String::new(), |l| format!(", {l} N m limit")));
    for result in [
        super::plots::joints(&out.join("plots").join(format!("{stem}-joints.svg")), &title, &c.t, &c.q, &series),
        super::plots::torques(&out.join("plots").join(format!("{stem}-torques.svg")), &title, &series, case.torque_limit_nm()),
    ] {
        if let Err(e) = result {
            eprintln!("validate: plot: {e}");
        }
    }
}
