//! The hand's orientation over a corpus: every recording with hand markers mapped by
//! the paper's three markers (the wrist at rest, the pipeline's default) and by the hand mapping
//! (`correspondence::Mapping`), the hand's orientation error of each [deg]; per recording
//! (`hand_error.csv`) and per subject (`hand_error.md`, docs/correspondence.md's block).
use std::collections::BTreeMap;
use std::path::PathBuf;

use super::stats::mean;
use crate::correspondence::{correspond, Mapping, Options};
use crate::demo::corpus::{movement_of as movement, subject_of as subject};
use crate::demo::recording::{read_any, ReadOptions};
use crate::experiments::error::ExperimentError;
use crate::io::csv_text;
use crate::robot::model::Model;

/// One recording under both mappings.
#[derive(Debug, Clone)]
pub struct HandRow {
    /// File name.
    pub recording: String,
    /// Mean hand orientation error with the wrist at rest (the paper's mapping) [deg].
    pub paper_mean_deg: f64,
    /// Its largest [deg].
    pub paper_max_deg: f64,
    /// Mean hand orientation error with the hand mapping [deg].
    pub hand_mean_deg: f64,
    /// Its largest [deg] (where the wrist's rolls meet their velocity limits).
    pub hand_max_deg: f64,
}

/// Both mappings on every recording of `files` that has hand markers (the others are skipped:
/// the error is not defined there). An unreadable file is an error naming it.
pub fn hand_errors(files: &[PathBuf]) -> Result<Vec<HandRow>, ExperimentError> {
    let mut rows = Vec::new();
    for f in files {
        let demo = read_any(f, &ReadOptions::default())?;
        if demo.hand.is_none() {
            continue;
        }
        let model = Model::yumi(demo.arm)?;
        // The demonstration has hand markers, so either mapping reports the error.
        let of = |mapping: Mapping| {
            correspond(&model, &demo, &Options { mapping, ..Default::default() })
                .hand_error_deg()
                .expect("hand markers")
        };
        let ((paper_mean_deg, paper_max_deg), (hand_mean_deg, hand_max_deg)) = (of(Mapping::Paper), of(Mapping::Hand));
        let recording = crate::demo::corpus::recording_name(f);
        rows.push(HandRow { recording, paper_mean_deg, paper_max_deg, hand_mean_deg, hand_max_deg });
    }
    Ok(rows)
}

/// `hand_error.csv`: one row per recording.
pub fn hand_error_csv(rows: &[HandRow]) -> String {
    let mut s = String::from("recording,movement,subject,paper_mean_deg,paper_max_deg,hand_mean_deg,hand_max_deg\n");
    for r in rows {
        s.push_str(&format!(
            "{},{},{},{:?},{:?},{:?},{:?}\n",
            csv_text(&r.recording),
            movement(&r.recording),
            subject(&r.recording),
            r.paper_mean_deg,
            r.paper_max_deg,
            r.hand_mean_deg,
            r.hand_max_deg
        ));
    }
    s
}

/// The per-subject table (movement, subject, recordings, the mean over recordings of each mean
/// error and the largest error, both mappings), rows for every movement and subject, then `all`.
pub fn hand_error_md(rows: &[HandRow]) -> String {
    let mut groups: BTreeMap<(String, String), Vec<&HandRow>> = BTreeMap::new();
    for r in rows {
        groups.entry((movement(&r.recording).to_string(), subject(&r.recording))).or_default().push(r);
        groups.entry((movement(&r.recording).to_string(), "all".to_string())).or_default().push(r);
    }
    let mut s = String::from("| movement | subject | recordings | wrist at rest (paper): mean / max [deg] | hand mapping: mean / max [deg] |\n|---|---|---|---|---|\n");
    for ((motion, who), g) in &groups {
        let m = |f: fn(&HandRow) -> f64| mean(&g.iter().map(|r| f(r)).collect::<Vec<_>>());
        let x = |f: fn(&HandRow) -> f64| g.iter().map(|r| f(r)).fold(0.0, f64::max);
        s.push_str(&format!(
            "| {motion} | {who} | {} | {:.1} / {:.1} | {:.2} / {:.1} |\n",
            g.len(),
            m(|r| r.paper_mean_deg),
            x(|r| r.paper_max_deg),
            m(|r| r.hand_mean_deg),
            x(|r| r.hand_max_deg)
        ));
    }
    s
}
