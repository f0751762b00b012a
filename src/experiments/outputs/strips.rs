//! The human arm and the robot arm side by side at a few instants of a case (an SVG strip for
//! report.md): row 1 the demonstration's shoulder, elbow, wrist (and finger) markers mapped onto
//! the robot (`correspondence::overlay`), then one row per run with the robot's joint origins,
//! gripper and payload (our FK of the executed q at the same instant, on the run's clock: the
//! demonstration's first frame is t = 0), the human's arm drawn faintly behind it. Every panel
//! has the same projection and scale: the plane of the two main directions of all the points
//! drawn (their principal components), the one nearer the world's vertical drawn upwards, so the
//! motion's own plane is seen whatever the motion.
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use plotters::prelude::*;

use super::svg::render;
use crate::correspondence::overlay::HumanArm;
use crate::experiments::error::ExperimentError;

/// Instants per strip.
pub const INSTANTS: usize = 5;
/// Pixels per panel side.
const PANEL: u32 = 230;
/// Pixels of the row labels' column.
const LABELS: u32 = 125;

/// A run to draw in a row of the strip.
#[derive(Debug, Clone)]
pub struct RobotRow<'a> {
    /// The row's label.
    pub label: &'a str,
    /// The arm's colour.
    pub colour: RGBColor,
    /// The robot's points along the arm [m], at each instant shown.
    pub points: Vec<Vec<Vector3<f64>>>,
}

/// The demonstration frames shown: [`INSTANTS`] evenly spaced from the first to the last.
pub fn instants(frames: usize) -> Vec<usize> {
    (0..INSTANTS).map(|i| ((i * (frames.max(1) - 1)) as f64 / (INSTANTS - 1) as f64).round() as usize).collect()
}

/// The projection onto the plane of the two main directions of `points`: (origin, right, up).
fn projection(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    let c = points.iter().sum::<Vector3<f64>>() / n;
    let cov: Matrix3<f64> = points.iter().map(|p| (p - c) * (p - c).transpose()).sum::<Matrix3<f64>>() / n;
    let eig = cov.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let (a, b) = (eig.eigenvectors.column(order[0]).into_owned(), eig.eigenvectors.column(order[1]).into_owned());
    // Up: of the two, the one nearer the world's z, pointing up.
    let (mut up, right) = if a.z.abs() >= b.z.abs() { (a, b) } else { (b, a) };
    if up.z < 0.0 {
        up = -up;
    }
    // Right: seen from the side the robot faces (+x), with up as drawn.
    let toward_viewer = right.cross(&up);
    let right = if toward_viewer.x >= 0.0 { right } else { -right };
    (c, right, up)
}

/// Writes the strip to `path`: `human` at the demonstration frames `frames` (times `times` [s]
/// on the run's clock) and each run's robot points at the same instants.
pub fn strip(
    path: &Path,
    title: &str,
    times: &[f64],
    human: &[HumanArm],
    runs: &[RobotRow],
) -> Result<(), ExperimentError> {
    let mut all: Vec<Vector3<f64>> = human.iter().flat_map(|h| h.points()).collect();
    all.extend(runs.iter().flat_map(|r| r.points.iter().flatten().copied()));
    let (c, right, up) = projection(&all);
    let to2 = |p: &Vector3<f64>| ((p - c).dot(&right), (p - c).dot(&up));
    let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
    for p in &all {
        let (x, y) = to2(p);
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    // One square window for every panel (same scale on both axes).
    let half = 0.55 * (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-3);
    let mid = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let rows = 1 + runs.len();
    let size = (PANEL * times.len() as u32 + LABELS, PANEL * rows as u32 + 40);
    render(path, size, |root| {
        let root = root.titled(title, ("sans-serif", 18))?;
        let (labels, panels) = root.split_horizontally(LABELS);
        let label_rows = labels.split_evenly((rows, 1));
        let grey = RGBColor(190, 190, 190);
        for (r, area) in label_rows.iter().enumerate() {
            let text = if r == 0 { "human (mapped)" } else { runs[r - 1].label };
            area.draw_text(text, &("sans-serif", 15).into_text_style(area), (6, PANEL as i32 / 2))?;
        }
        let cells = panels.split_evenly((rows, times.len()));
        for (i, cell) in cells.iter().enumerate() {
            let (r, col) = (i / times.len(), i % times.len());
            let caption = if r == 0 { format!("t = {:.2} s", times[col]) } else { String::new() };
            let mut chart = ChartBuilder::on(cell)
                .caption(caption, ("sans-serif", 14))
                .margin(4)
                .build_cartesian_2d((mid.0 - half)..(mid.0 + half), (mid.1 - half)..(mid.1 + half))?;
            chart.plotting_area().fill(&RGBColor(248, 248, 248))?;
            let h: Vec<(f64, f64)> = human[col].points().iter().map(to2).collect();
            let (pts, colour, width) = if r == 0 {
                (h.clone(), RGBColor(217, 84, 26), 3)
            } else {
                (runs[r - 1].points[col].iter().map(to2).collect(), runs[r - 1].colour, 4)
            };
            if r > 0 {
                chart.draw_series(LineSeries::new(h.iter().copied(), grey.stroke_width(2)))?;
            }
            chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(width)))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
        Ok(())
    })
}
