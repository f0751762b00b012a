//! What a case leaves on disk besides its rows: each run's trajectory
//! (`trajectories/<run>.csv`: `t,qref1..qref7,q1..q7,tau1..tau7` at 1 kHz), its MCAP log
//! (`mcap/<run>.mcap`, for Foxglove: [`super::mcap_log`]) and the case's plots
//! (`plots/<case>-joints.svg`, `-torques.svg`, and `-strip.svg`, the human and the robot side by
//! side: [`super::strips`]). A file that cannot be written is reported on stderr with its path;
//! the rows stand.
use std::path::Path;

use plotters::style::RGBColor;

use super::mcap_log::{self, Demonstrated, RobotScene};
use super::plots::Series;
use super::strips;
use super::svg::PALETTE;
use crate::closed_loop::{Record, RunOptions};
use crate::correspondence::overlay::{human_on_robot, robot_arm, HumanArm};
use crate::experiments::error::{write_text, ExperimentError};
use crate::experiments::run::case::{run_case_kept, Case, CaseRuns, Ran, RunSummary};
use crate::experiments::run::run_key::Controller;
use crate::mujoco::sim::Sim;
use crate::robot::Data;

/// The colour of a controller's runs in a case's plots (the palette's first three).
fn colour(controller: Controller) -> RGBColor {
    match controller {
        Controller::Psm => PALETTE[0],
        Controller::Dmp => PALETTE[1],
        Controller::Reference => PALETTE[2],
    }
}

/// Runs PSM and DMP on `case` (`experiments::case::run_case`) and writes their files under `out`
/// ([`write_case`]): their rows.
pub fn run_and_write(case: &Case, opts: &RunOptions, out: &Path) -> Result<Vec<RunSummary>, ExperimentError> {
    let runs = run_case_kept(case, opts);
    write_case(out, case, &runs)?;
    Ok(runs.rows)
}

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

/// Writes every file of one case under `out`: per run, its trajectory and log; then the case's
/// plots of the runs and its strip of the human and the robot (`plots/<case>-strip.svg`).
/// Nothing when no rig could be built for the case. The first file that cannot be written is the
/// error (the files before it stay: each is whole, written atomically).
pub fn write_case(out: &Path, case: &Case, case_runs: &CaseRuns) -> Result<(), ExperimentError> {
    let Some((runs, target, model)) = case_runs.ran() else { return Ok(()) };
    let c = &target.c;
    let human = human_on_robot(model, &case.demo, &c.q);
    let end_effector = mcap_log::end_effector_path(model, &c.q);
    let demo = Demonstrated { t: &c.t, human: &human, end_effector: &end_effector };
    let mut sim = Sim::yumi()?;
    for Ran { row, metrics, record: rec } in &runs {
        write_text(&out.join("trajectories").join(format!("{}.csv", row.run)), &trajectory_csv(rec))?;
        let scene = RobotScene::of_run(&mut sim, case.demo.arm, rec)?;
        mcap_log::write(&out.join("mcap").join(format!("{}.mcap", row.run)), rec, metrics, &scene, model, &demo)?;
    }
    let series: Vec<Series> = runs
        .iter()
        .map(|r| Series { label: r.row.controller.label(), record: r.record, colour: colour(r.row.controller) })
        .collect();
    let stem = case.stem();
    // The human beside each run, at a few instants on the run's clock.
    let frames = strips::instants(c.t.len());
    let times: Vec<f64> = frames.iter().map(|&l| c.t[l] - c.t[0]).collect();
    let mut data = Data::new(model);
    let rows: Vec<strips::RobotRow> = runs
        .iter()
        .map(|Ran { row, record: rec, .. }| {
            let dt = if rec.t.len() > 1 { rec.t[1] - rec.t[0] } else { 1.0 };
            strips::RobotRow {
                label: row.controller.label(),
                colour: colour(row.controller),
                points: times
                    .iter()
                    .map(|t| robot_arm(model, &mut data, &rec.q[((t / dt).round() as usize).min(rec.q.len() - 1)]))
                    .collect(),
            }
        })
        .collect();
    let shown: Vec<HumanArm> = frames.iter().map(|&l| human[l]).collect();
    let d = &case.demo;
    let synthetic = if d.synthetic { " (synthetic)" } else { "" };
    let source =
        d.source.file_name().and_then(|n| n.to_str()).map_or_else(|| d.source.display().to_string(), str::to_string);
    let title = format!(
        "{}{synthetic}, {} kg{}: {source}",
        case.motion,
        case.payload_kg(),
        case.torque_limit_nm().map_or(String::new(), |l| format!(", {l} N m limit"))
    );
    strips::strip(
        &out.join("plots").join(format!("{stem}-strip.svg")),
        &format!("{title}: the human and the robot"),
        &times,
        &shown,
        &rows,
    )?;
    super::plots::joints(&out.join("plots").join(format!("{stem}-joints.svg")), &title, &c.t, &c.q, &series)?;
    super::plots::torques(
        &out.join("plots").join(format!("{stem}-torques.svg")),
        &title,
        &series,
        case.torque_limit_nm(),
    )
}
