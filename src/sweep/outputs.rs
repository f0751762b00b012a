//! What a sweep writes from its finished cases, in grid order: `sweep.csv` (one row per case
//! and controller, every metric), `sweep.svg` (four panels against the first axis) and
//! `report.md` (where the PSM fit first becomes infeasible and where each controller first
//! breaks the limit).
use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

use super::{file_error, write_file, Axis, CaseFile, SweepError};
use crate::closed_loop::metric_cells::{metric_cells, METRIC_COLUMNS};
use crate::closed_loop::metrics::peak;
use crate::experiments::plots::{SweepPoint, SweepSeries};
use crate::experiments::Controller;
use crate::experiments::RunSummary;
use crate::io::csv_text;

/// A swept value as a CSV cell (numbers as JSON has them, none empty, text quoted if needed).
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::Number(n) => n
            .as_f64()
            .map_or_else(|| n.to_string(), |f| if n.is_u64() || n.is_i64() { n.to_string() } else { format!("{f:?}") }),
        Value::Bool(b) => b.to_string(),
        Value::String(s) => csv_text(s),
        other => other.to_string(),
    }
}

/// A text cell, quoted if needed.
/// `sweep.csv`, the plots and `report.md` from the finished cases (sorted by grid index).
pub fn write_outputs(out: &Path, axes: &[Axis], found: &[CaseFile], limit: Option<f64>) -> Result<(), SweepError> {
    let mut found: Vec<&CaseFile> = found.iter().collect();
    found.sort_by_key(|c| c.index);
    write_file(&out.join("sweep.csv"), csv(axes, &found).as_bytes())?;
    if let Some(x_axis) = axes.first() {
        let series = series(&found);
        let title = format!("sweep over {}: {} cases", x_axis.key, found.len());
        crate::experiments::plots::sweep(&out.join("sweep.svg"), &title, &x_axis.key, &series)
            .map_err(|e| file_error(&out.join("sweep.svg"), e))?;
    }
    write_file(&out.join("report.md"), report(axes, &found, limit).as_bytes())
}

fn csv(axes: &[Axis], found: &[&CaseFile]) -> String {
    let mut csv = String::from("case,key");
    for a in axes {
        csv.push(',');
        csv.push_str(&a.key);
    }
    csv.push_str(",controller,fit_status");
    for c in METRIC_COLUMNS {
        csv.push(',');
        csv.push_str(c);
    }
    csv.push('\n');
    for c in found {
        for row in &c.rows {
            let mut cells = vec![c.index.to_string(), c.key.clone()];
            cells.extend(c.values.iter().map(|(_, v)| cell(v)));
            cells.push(csv_text(row.controller.as_str()));
            cells.push(csv_text(&row.fit.to_string()));
            cells.extend(metric_cells(row.metrics.as_ref()));
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
    }
    csv
}

/// Lines to plot against the first axis: one per controller and combination of the other axes'
/// values; points (x, [mean ||tau||^2, peak |tau|, violations, tracking RMS]) where the run has metrics.
fn series(found: &[&CaseFile]) -> Vec<SweepSeries> {
    let mut lines: BTreeMap<(String, String), Vec<SweepPoint>> = BTreeMap::new();
    for c in found {
        let Some(x) = c.values.first().and_then(|(_, v)| v.as_f64()) else { continue };
        let rest = c.values.iter().skip(1).map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        for row in &c.rows {
            let Some(m) = &row.metrics else { continue };
            let label = format!(
                "{}{}",
                row.controller.label(),
                if rest.is_empty() { String::new() } else { format!(" {rest}") }
            );
            lines.entry((rest.clone(), label)).or_default().push(SweepPoint {
                x,
                values: [m.mean_sq_torque_norm, peak(m), m.limit_violations as f64, m.tracking_rms_rad],
            });
        }
    }
    lines.into_iter().map(|((_, label), points)| SweepSeries { label, points }).collect()
}

/// `report.md`: the table of cases, and under a torque limit where the PSM fit first becomes
/// infeasible and where the DMP first breaks the limit, along the first axis.
fn report(axes: &[Axis], found: &[&CaseFile], limit: Option<f64>) -> String {
    let mut s = String::from("# Sweep report\n\n");
    s.push_str(&format!("Axes: {}. Cases finished: {}. Every case: a PSM fitted under its configuration and the DMP, both run closed-loop in MuJoCo (docs/sweeps.md); all metrics in `sweep.csv`, plots in `sweep.svg`.\n\n", axes.iter().map(|a| format!("`{}` ({} values)", a.key, a.values.len())).collect::<Vec<_>>().join(" x "), found.len()));
    let first = |pred: &dyn Fn(&RunSummary) -> bool, controller: Controller| -> Option<String> {
        found
            .iter()
            .find(|c| c.rows.iter().any(|r| r.controller == controller && pred(r)))
            .map(|c| c.values.iter().map(|(k, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", "))
    };
    let any_limit = limit.is_some() || found.iter().any(|c| c.config.constraints.torque_limit.is_some());
    if any_limit {
        let never = || "never in this grid".to_string();
        let infeasible = first(&|r| r.fit.is_infeasible(), Controller::Psm);
        let relaxed = first(&|r| r.fit.limits_relaxed(), Controller::Psm);
        let dmp_breaks = first(&|r| r.metrics.as_ref().is_some_and(|m| m.limit_violations > 0), Controller::Dmp);
        let psm_breaks = first(&|r| r.metrics.as_ref().is_some_and(|m| m.limit_held == Some(false)), Controller::Psm);
        s.push_str("## Torque limit\n\n");
        s.push_str(&format!(
            "- PSM fit first solved only with the torque limits relaxed at: {}\n",
            relaxed.unwrap_or_else(never)
        ));
        s.push_str(&format!("- PSM fit first infeasible under the limit at: {}\n", infeasible.unwrap_or_else(never)));
        s.push_str(&format!("- DMP first breaks the limit at: {}\n", dmp_breaks.unwrap_or_else(never)));
        s.push_str(&format!(
            "- PSM breaks the limit it was fitted with in MuJoCo at: {}\n\n",
            psm_breaks.unwrap_or_else(never)
        ));
    }
    s.push_str("## Cases\n\n| ");
    for a in axes {
        s.push_str(&format!("{} | ", a.key));
    }
    s.push_str("controller | fit | mean ||tau||^2 [N^2 m^2] | peak |tau| [N m] | violations | tracking RMS [rad] | time to goal [s] |\n|");
    for _ in 0..axes.len() + 7 {
        s.push_str("---|");
    }
    s.push('\n');
    for c in found {
        for r in &c.rows {
            s.push_str(&report_row(c, r));
        }
    }
    s
}

fn report_row(c: &CaseFile, r: &RunSummary) -> String {
    let vals: String = c.values.iter().map(|(_, v)| format!("{} | ", cell(v))).collect();
    let m = r.metrics.as_ref();
    let fixed = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
    let peak = m.map_or("-".to_string(), |m| format!("{:.1}", peak(m)));
    let fit = r.fit.to_string();
    let status = fit.split(':').next().unwrap_or("");
    let violations = m.map_or(String::new(), |m| m.limit_violations.to_string());
    format!(
        "| {vals}{} | {status} | {} | {peak} | {violations} | {} | {} |\n",
        r.controller,
        fixed(m.map(|m| m.mean_sq_torque_norm), 1),
        fixed(m.map(|m| m.tracking_rms_rad), 4),
        fixed(m.and_then(|m| m.time_to_goal_s), 2)
    )
}
