//! SVG plots of the experiments (plotters): joint trajectories of the demonstration, the PSM and
//! the DMP over time, like the paper's Figs. 4-5, and the applied torques with the torque limit.
//! Each is drawn on [`super::svg`]'s canvas.
use std::path::Path;

use plotters::prelude::*;

use super::svg::{legend, render, Area, DrawError, PALETTE};
use crate::closed_loop::Record;
use crate::experiments::error::ExperimentError;
use crate::experiments::studies::coriolis_speed::SpeedRow;
use crate::experiments::studies::tradeoff::{Row, MAX_EE_PATH_ERROR_M};

/// ABB joint numbers in kinematic order.
const JOINTS: [&str; 7] = ["1", "2", "7", "3", "4", "5", "6"];

/// A run to draw.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Its legend entry.
    pub label: &'a str,
    /// The run.
    pub record: &'a Record,
    /// Its line's colour.
    pub colour: RGBColor,
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let pad = 0.05 * (hi - lo).max(1e-3);
    (lo - pad, hi + pad)
}

/// `panels` panels in two columns under `title`, panel `j` drawn by `body(j, area)`.
fn draw<F>(path: &Path, title: &str, panels: usize, body: F) -> Result<(), ExperimentError>
where
    F: Fn(usize, &Area) -> Result<(), DrawError>,
{
    render(path, (1400, 1000), |root| {
        let root = root.titled(title, ("sans-serif", 22))?;
        let areas = root.split_evenly((panels.div_ceil(2), 2));
        for (j, area) in areas.iter().enumerate().take(panels) {
            body(j, area)?;
        }
        Ok(())
    })
}

type Panel<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One panel: caption, time axis [0, t_end], y range, mesh drawn.
fn panel<'a, 'b>(
    area: &'a Area<'b>,
    caption: String,
    t_end: f64,
    lo: f64,
    hi: f64,
) -> Result<Panel<'a, 'b>, DrawError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(6)
        .x_label_area_size(24)
        .y_label_area_size(48)
        .build_cartesian_2d(0.0..t_end, lo..hi)?;
    chart.configure_mesh().x_desc("t [s]").label_style(("sans-serif", 12)).draw()?;
    Ok(chart)
}

/// Draws one line per run of `value(record, step)` on `chart`, with legend entries; the legend
/// itself on the first panel.
fn lines<'a, 'b: 'a>(
    chart: &mut Panel<'a, 'b>,
    runs: &[Series],
    value: impl Fn(&Record, usize) -> f64,
    with_legend: bool,
) -> Result<(), DrawError> {
    for Series { label, record: rec, colour } in runs {
        let c = *colour;
        chart
            .draw_series(LineSeries::new(
                (0..rec.t.len()).step_by(5).map(|k| (rec.t[k], value(rec, k))),
                c.stroke_width(1),
            ))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
    }
    if with_legend {
        legend(chart)?;
    }
    Ok(())
}

/// Joint angles over time: the demonstration (black) and each run, one panel per joint.
pub fn joints(
    path: &Path,
    title: &str,
    demo_t: &[f64],
    demo_q: &[[f64; 7]],
    runs: &[Series],
) -> Result<(), ExperimentError> {
    let t_end = runs.iter().map(|r| r.record.t[r.record.t.len() - 1]).fold(demo_t[demo_t.len() - 1], f64::max);
    draw(path, title, 7, |j, area| {
        let (lo, hi) =
            range(demo_q.iter().map(|q| q[j]).chain(runs.iter().flat_map(|r| r.record.q.iter().map(move |q| q[j]))));
        let mut chart = panel(area, format!("joint {} [rad]", JOINTS[j]), t_end, lo, hi)?;
        chart
            .draw_series(LineSeries::new(
                demo_t.iter().zip(demo_q).map(|(t, q)| (t - demo_t[0], q[j])),
                BLACK.stroke_width(2),
            ))?
            .label("demonstration (Q)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK));
        lines(&mut chart, runs, |r, k| r.q[k][j], j == 0)
    })
}

/// Applied torques over time per joint, each run, with +-limit drawn when given.
pub fn torques(path: &Path, title: &str, runs: &[Series], limit: Option<f64>) -> Result<(), ExperimentError> {
    let t_end = runs.iter().map(|r| r.record.t[r.record.t.len() - 1]).fold(0.0, f64::max);
    draw(path, title, 7, |j, area| {
        let (mut lo, mut hi) = range(runs.iter().flat_map(|r| r.record.tau.iter().map(move |t| t[j])));
        if let Some(l) = limit.filter(|l| *l < 2.0 * hi.abs().max(lo.abs())) {
            lo = lo.min(-l * 1.05);
            hi = hi.max(l * 1.05);
        }
        let mut chart = panel(area, format!("joint {} torque [N m]", JOINTS[j]), t_end, lo, hi)?;
        // The limit lines, where they fall inside this panel's range.
        if let Some(l) = limit {
            for s in [-l, l].into_iter().filter(|s| (lo..=hi).contains(s)) {
                chart.draw_series(LineSeries::new([(0.0, s), (t_end, s)], RED.stroke_width(1)))?;
            }
        }
        lines(&mut chart, runs, |r, k| r.tau[k][j], j == 0)
    })
}

/// One point of a line of four panels: x, and the four panels' values at it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// The swept value.
    pub x: f64,
    /// The four panels' values (a sweep's: mean ||tau||^2, peak |tau|, limit violations,
    /// tracking RMS).
    pub values: [f64; 4],
}

/// A line of four panels: its label and points.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSeries {
    /// Its legend entry.
    pub label: String,
    /// Its points, in order of x.
    pub points: Vec<SweepPoint>,
}

/// Four panels against the swept value `x_label`: mean ||tau||^2, peak |tau|, torque-limit
/// violations and tracking RMS, one line (with markers) per series.
pub fn sweep(path: &Path, title: &str, x_label: &str, series: &[SweepSeries]) -> Result<(), ExperimentError> {
    panels4(
        path,
        title,
        x_label,
        [
            "mean ||tau||^2 [N^2 m^2]",
            "peak |tau| [N m]",
            "torque-limit violations [steps]",
            "tracking RMS by time [rad]",
        ],
        series,
    )
}

/// Four panels of `series` against `x_label`, captioned `captions` (the four values of a point
/// in order), one line with markers per series.
pub fn panels4(
    path: &Path,
    title: &str,
    x_label: &str,
    captions: [&str; 4],
    series: &[SweepSeries],
) -> Result<(), ExperimentError> {
    let (x_lo, x_hi) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.x)));
    render(path, (1400, 900), |root| {
        let root = root.titled(title, ("sans-serif", 22))?;
        let areas = root.split_evenly((2, 2));
        for (m, area) in areas.iter().enumerate() {
            let (lo, hi) =
                range(series.iter().flat_map(|s| s.points.iter().map(move |p| p.values[m])).filter(|v| v.is_finite()));
            let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
            let mut chart = ChartBuilder::on(area)
                .caption(captions[m], ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(56)
                .build_cartesian_2d(x_lo..x_hi, lo..hi)?;
            chart.configure_mesh().x_desc(x_label).label_style(("sans-serif", 12)).draw()?;
            for (k, SweepSeries { label, points }) in series.iter().enumerate() {
                let c = PALETTE[k % PALETTE.len()];
                let pts: Vec<(f64, f64)> =
                    points.iter().map(|p| (p.x, p.values[m])).filter(|p| p.1.is_finite()).collect();
                chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                    .label(label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
            }
            if m == 0 {
                legend(&mut chart)?;
            }
        }
        Ok(())
    })
}

/// Saving against deviation: one line with markers per series of trade-off rows, the PSM's
/// saving in mean ||tau||^2 against the DMP [%] over its time-free end-effector path error [m],
/// each point labelled with its weight; the 3 cm bound of the pour preset's choice dashed.
pub fn tradeoff(path: &Path, title: &str, series: &[(String, &[Row])]) -> Result<(), ExperimentError> {
    let pts = |rows: &[Row]| -> Vec<(f64, f64, f64)> {
        rows.iter()
            .filter(|r| r.psm_msq.is_finite())
            .map(|r| (r.ee_path_error_mean_m, 100.0 * r.saving(), r.weight))
            .collect()
    };
    let all: Vec<(f64, f64, f64)> = series.iter().flat_map(|s| pts(s.1)).collect();
    let (x_lo, x_hi) = range(all.iter().map(|p| p.0).chain([0.0, MAX_EE_PATH_ERROR_M]));
    let (y_lo, y_hi) = range(all.iter().map(|p| p.1).chain([0.0]));
    render(path, (1100, 750), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .x_desc("time-free end-effector path error, mean [m]")
            .y_desc("saving in mean ||tau||^2 vs the DMP [%]")
            .label_style(("sans-serif", 12))
            .draw()?;
        let bound = MAX_EE_PATH_ERROR_M;
        chart.draw_series(DashedLineSeries::new([(bound, y_lo), (bound, y_hi)], 6, 4, BLACK.stroke_width(1)))?;
        for (k, (label, rows)) in series.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let p = pts(rows);
            chart
                .draw_series(LineSeries::new(p.iter().map(|q| (q.0, q.1)), c.stroke_width(2)))?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
            chart.draw_series(p.iter().map(|q| Circle::new((q.0, q.1), 4, c.filled())))?;
            chart.draw_series(
                p.iter().map(|q| Text::new(format!("{}", q.2), (q.0, q.1), ("sans-serif", 11).into_font().color(&c))),
            )?;
        }
        legend(&mut chart)
    })
}

/// `coriolis_speed.svg`: steps over, worst excess, Coriolis share and tracking against speed, per model.
pub fn coriolis_speed(path: &Path, rows: &[SpeedRow]) -> Result<(), ExperimentError> {
    let series: Vec<SweepSeries> = ["eq11", "full"]
        .iter()
        .map(|model| {
            let points = rows
                .iter()
                .filter(|r| r.model == *model)
                .map(|r| SweepPoint {
                    x: r.speed,
                    values: [
                        r.steps_over.map_or(f64::NAN, |v| v as f64),
                        r.worst_excess_nm.unwrap_or(f64::NAN),
                        r.coriolis_rms_share.map_or(f64::NAN, |v| 100.0 * v),
                        r.tracking_rms_rad.unwrap_or(f64::NAN),
                    ],
                })
                .collect();
            let label =
                format!("PSM fitted with {}", if *model == "eq11" { "eq. 11 (no Coriolis)" } else { "the full model" });
            SweepSeries { label, points }
        })
        .collect();
    panels4(
        path,
        "Coriolis against speed: the PSM under a binding limit in MuJoCo",
        "speed factor",
        [
            "steps over the limit",
            "worst excess [N m]",
            "Coriolis share of the torque, ratio of integrals [%]",
            "tracking RMS by time [rad]",
        ],
        &series,
    )
}
