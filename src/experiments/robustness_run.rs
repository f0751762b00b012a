//! The pipeline of `robustness`: the curves of `studies::robustness` on the paper's plain cases at
//! 1 kg (the real scaption repetition and the synthetic pour), written as one CSV and one SVG per
//! mismatch and `robustness.md`, whose compact table is also docs/results.md's block.
use std::path::Path;

use super::error::{write_text as write, ExperimentError};
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::outputs::plots::{panels4, SweepPoint, SweepSeries};
use super::run::case::Case;
use super::run::paper;
use super::studies::robustness::{curve_csv, curves, series_of, CurvePoint, Mismatch, PANELS};

/// The outcome a mismatch's compact table shows (an index of [`PANELS`]): the believed payload
/// moves the tracking by time, friction the final distance to the goal, the period, damping,
/// armature and the encoders' noise the loop's following of its own reference.
fn headline(m: Mismatch) -> usize {
    match m {
        Mismatch::PayloadBelief => 1,
        Mismatch::Friction => 2,
        Mismatch::Period | Mismatch::Damping | Mismatch::Armature | Mismatch::EncoderNoise => 0,
    }
}

/// Runs every curve on the paper's plain 1 kg cases and writes `out/<mismatch>.csv`,
/// `out/<mismatch>.svg`, `out/robustness.md` and the block `plant-robustness` (with `docs`, into
/// docs/results.md); the compact table. `progress` is called after each size.
pub fn robustness_curves(
    out: &Path,
    docs: Option<&Path>,
    progress: &(dyn Fn(Mismatch, f64) + Sync),
) -> Result<String, ExperimentError> {
    let cases = paper::paper_cases()?;
    let plain: Vec<Case> = ["scaption", "pour"]
        .iter()
        .map(|m| paper::plain_1kg(&cases, m).cloned())
        .collect::<Result<_, ExperimentError>>()?;
    std::fs::create_dir_all(out).map_err(ExperimentError::write(out))?;
    let points = curves(&plain, &Mismatch::ALL, progress)?;
    let mut md = String::new();
    for m in Mismatch::ALL {
        let of: Vec<CurvePoint> = points.iter().filter(|p| p.mismatch == m).cloned().collect();
        write(&out.join(format!("{}.csv", m.name())), &curve_csv(&of))?;
        let series: Vec<SweepSeries> = series_of(&of)
            .into_iter()
            .map(|s| SweepSeries {
                label: s.label,
                points: s.points.into_iter().map(|(x, values)| SweepPoint { x, values }).collect(),
            })
            .collect();
        let title = format!("PSM and DMP against one mismatch: {}", m.name());
        panels4(&out.join(format!("{}.svg", m.name())), &title, m.x_label(), PANELS, &series)?;
        md.push_str(&compact_table(m, &series));
    }
    write(
        &out.join("robustness.md"),
        &format!("# Robustness curves (`cargo run --release --bin robustness`)\n\nOne mismatch at a time between MuJoCo's YuMi and the controller's model, the rest ideal; scaption (m10 s01 e01) and the synthetic pour at 1 kg; one run per controller and size. Every outcome per point: `<mismatch>.csv`; four panels per mismatch: `<mismatch>.svg`. Method: docs/plants.md.\n\n{md}"),
    )?;
    write_doc_blocks(
        out,
        &[DocBlock { name: "plant-robustness", docs: &["docs/results.md"], text: md.clone() }],
        docs,
    )?;
    Ok(md)
}

/// A mismatch's headline outcome per size (rows) and series (columns).
fn compact_table(m: Mismatch, series: &[SweepSeries]) -> String {
    let k = headline(m);
    let mut md = format!("**{}**: {} against {}\n\n| size |", m.name(), PANELS[k], m.x_label());
    for s in series {
        md.push_str(&format!(" {} |", s.label));
    }
    md.push_str(&format!("\n|---|{}\n", "---|".repeat(series.len())));
    for (i, size) in m.sizes().iter().enumerate() {
        md.push_str(&format!("| {size} |"));
        for s in series {
            md.push_str(&s.points.get(i).map_or(" - |".into(), |p| format!(" {:.4} |", p.values[k])));
        }
        md.push('\n');
    }
    md.push('\n');
    md
}
