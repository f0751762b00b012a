//! The paper's experiments in MuJoCo (section IV), as `validate` runs them: scaption from a real
//! UI-PRMD repetition and synthetic milk pouring, each at 0 and 1 kg, PSM and DMP, and scaption
//! at 1 kg with the 16 N m torque limit. Each run: fit, closed loop, metrics; written as
//! `summary.json`, `report.md` and `trajectories/<run>.csv`.
use std::path::Path;

use serde::Serialize;

use crate::closed_loop::{metrics, run, DmpPolicy, Metrics, PsmPolicy, RunOptions};
use crate::correspondence::{correspond, Options};
use crate::demo::Demonstration;
use crate::dmp::{Dmp, DmpConfig};
use crate::io::write_atomic;
use crate::model::{Model, Payload};
use crate::phase_space::algorithm2::fit;
use crate::phase_space::config::PsmConfig;
use crate::phase_space::phase::Vec7;
use crate::phase_space::rollout::demo_start;

/// One case: a demonstration, a preset, a payload, a torque limit.
#[derive(Debug, Clone)]
pub struct Case {
    /// `scaption` or `pour`: the motion, and the preset unless `preset` says otherwise.
    pub motion: String,
    /// The PSM preset, when not the motion's own.
    pub preset: Option<String>,
    /// The demonstration.
    pub demo: Demonstration,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Torque limit imposed in the PSM fit [N m].
    pub torque_limit_nm: Option<f64>,
    /// A push during the runs, if any.
    pub push: Option<crate::closed_loop::Push>,
}

/// One run's entry of `summary.json` (schema: docs/results.md).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Run name (file stem of its trajectory).
    pub run: String,
    /// The preset.
    pub motion: String,
    /// The demonstration (path, or `synthetic:<motion>`).
    pub demo: String,
    /// `psm` or `dmp`.
    pub controller: String,
    /// Robot arm.
    pub arm: String,
    /// Payload [kg].
    pub payload_kg: f64,
    /// Torque limit of the fit [N m] (null if none).
    pub torque_limit_nm: Option<f64>,
    /// `Solved`, the worst solver status, or the fit's error (then no run).
    pub fit_status: String,
    /// The metrics (null when the fit failed).
    #[serde(flatten)]
    pub metrics: Option<Metrics>,
}

fn name(case: &Case, controller: &str) -> String {
    let lim = case.torque_limit_nm.map_or(String::new(), |l| format!("-{l}nm"));
    let preset = case.preset.as_ref().map_or(String::new(), |p| format!("-{p}-preset"));
    let push = if case.push.is_some() { "-push" } else { "" };
    format!("{}-{}kg{lim}{preset}{push}-{controller}", case.motion, case.payload_kg)
}

fn csv(rec: &crate::closed_loop::Record) -> String {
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

/// Runs PSM and DMP on `case`; writes each trajectory under `out/trajectories/`.
pub fn run_case(case: &Case, opts: &RunOptions, out: &Path) -> Vec<RunSummary> {
    run_case_with(case, opts, Some(out))
}

/// As [`run_case`]; `out: None` writes no trajectory.
pub fn run_case_with(case: &Case, opts: &RunOptions, out: Option<&Path>) -> Vec<RunSummary> {
    let cfg = PsmConfig::preset(case.preset.as_deref().unwrap_or(&case.motion)).unwrap_or_else(|_| PsmConfig::scaption()).with_payload(case.payload_kg).with_torque_limit(case.torque_limit_nm);
    run_case_config(case, &cfg, opts, out)
}

/// As [`run_case_with`] with the PSM fitted under `cfg` (a sweep's case) instead of the case's
/// preset; `case.payload_kg` and `case.torque_limit_nm` should be `cfg`'s.
pub fn run_case_config(case: &Case, cfg: &PsmConfig, opts: &RunOptions, out: Option<&Path>) -> Vec<RunSummary> {
    let with_push = RunOptions { push: case.push.or(opts.push), ..opts.clone() };
    let opts = &with_push;
    let d = &case.demo;
    let payload = Payload::new(case.payload_kg);
    let mut rows = Vec::new();
    let mut records: Vec<(String, crate::closed_loop::Record)> = Vec::new();
    let base = |controller: &str, fit_status: String, metrics: Option<Metrics>| RunSummary {
        run: name(case, controller),
        motion: case.motion.clone(),
        demo: d.source.display().to_string(),
        controller: controller.into(),
        arm: d.arm.to_string(),
        payload_kg: case.payload_kg,
        torque_limit_nm: case.torque_limit_nm,
        fit_status,
        metrics,
    };
    let model = match Model::yumi(d.arm).map(|m| m.with_payload(payload).expect("valid payload")) {
        Ok(m) => m,
        Err(e) => return vec![base("psm", e.to_string(), None), base("dmp", e.to_string(), None)],
    };
    let c = correspond(&model, d, &Options::default());
    let (q0, qd0) = demo_start(&c.t, &c.q);
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let write = |run: &str, rec: &crate::closed_loop::Record| {
        let Some(out) = out else { return };
        let path = out.join("trajectories").join(format!("{run}.csv"));
        if let Err(e) = write_atomic(&path, csv(rec).as_bytes()) {
            eprintln!("validate: cannot write {}: {e}", path.display());
        }
    };
    let log = |run: &str, rec: &crate::closed_loop::Record, m: &Metrics| {
        let Some(out) = out else { return };
        if let Err(e) = crate::mcap_log::write(&out.join("mcap").join(format!("{run}.mcap")), rec, m) {
            eprintln!("validate: mcap: {e}");
        }
    };
    // PSM.
    match fit(&model, &c.t, &c.q, cfg) {
        Ok((policy, report)) => {
            let mut p = PsmPolicy { controller: policy.controller(), duration: d.duration() };
            // The PSM starts at the demonstration's first frame on its learned portrait
            // (`Psm::start_state`, docs/results.md); the DMP at the demonstration's raw state.
            let (q0_psm, qd0_psm) = policy.start_state();
            match run(d.arm, payload, &mut p, &q0_psm, &qd0_psm, opts) {
                Ok(rec) => {
                    write(&name(case, "psm"), &rec);
                    let m = metrics(&rec, &model, &c.t, &c.q, &goal, case.torque_limit_nm);
                    log(&name(case, "psm"), &rec, &m);
                    rows.push(base("psm", report.status(), Some(m)));
                    records.push(("PSM".into(), rec));
                }
                Err(e) => rows.push(base("psm", format!("{} (run failed: {e})", report.status()), None)),
            }
        }
        Err(e) => rows.push(base("psm", format!("infeasible: {e}"), None)),
    }
    // DMP, learned from the same Q (it knows no payload or limit; the limit is checked against it).
    let q: Vec<Vec<f64>> = c.q.iter().map(|r| r.to_vec()).collect();
    let dmp = Dmp::fit(&c.t, &q, DmpConfig::default());
    let reference = dmp.reproduce(0.001, dmp.tau + opts.settle_s + 0.01);
    let mut p = DmpPolicy { reference, dt: 0.001, gains: (cfg.gains.p, cfg.gains.d), tau: dmp.tau };
    match run(d.arm, payload, &mut p, &q0, &qd0, opts) {
        Ok(rec) => {
            write(&name(case, "dmp"), &rec);
            let m = metrics(&rec, &model, &c.t, &c.q, &goal, case.torque_limit_nm);
            log(&name(case, "dmp"), &rec, &m);
            rows.push(base("dmp", "n/a (least squares)".into(), Some(m)));
            records.push(("DMP".into(), rec));
        }
        Err(e) => rows.push(base("dmp", format!("run failed: {e}"), None)),
    }
    if let Some(out) = out {
        let colours = [plotters::style::RGBColor(31, 119, 180), plotters::style::RGBColor(214, 39, 40)];
        let series: Vec<crate::plots::Series> = records.iter().enumerate().map(|(k, (l, r))| (l.as_str(), r, colours[k % 2])).collect();
        let stem = name(case, "").trim_end_matches('-').to_string();
        let synthetic = if d.synthetic { " (synthetic)" } else { "" };
        let source = d.source.file_name().and_then(|n| n.to_str()).map_or_else(|| d.source.display().to_string(), str::to_string);
        let title = format!("{}{synthetic}, {} kg{}: {source}", case.motion, case.payload_kg, case.torque_limit_nm.map_or(String::new(), |l| format!(", {l} N m limit")));
        for result in [
            crate::plots::joints(&out.join("plots").join(format!("{stem}-joints.svg")), &title, &c.t, &c.q, &series),
            crate::plots::torques(&out.join("plots").join(format!("{stem}-torques.svg")), &title, &series, case.torque_limit_nm),
        ] {
            if let Err(e) = result {
                eprintln!("validate: plot: {e}");
            }
        }
    }
    rows
}

/// The paper's Table III [N^2 m^2]: (motion, payload kg, PSM, DMP).
pub const PAPER_TABLE_III: [(&str, f64, f64, f64); 4] = [("scaption", 0.0, 107.9, 109.9), ("scaption", 1.0, 188.9, 190.6), ("pour", 0.0, 31.4, 38.2), ("pour", 1.0, 84.6, 110.6)];

/// The Table III analogue as a Markdown table: ours (mean ||tau||^2 [N^2 m^2] of the plain cases,
/// no limit, no push) beside the paper's. `report.md` holds it, and `validate` writes it into
/// the README and docs/results.md (`io::replace_marked_block`).
pub fn table_iii(rows: &[RunSummary]) -> String {
    let mut s = String::from("| motion | payload | PSM (ours) | DMP (ours) | PSM (paper) | DMP (paper) |\n|---|---|---|---|---|---|\n");
    let find = |m: &str, kg: f64, c: &str| rows.iter().find(|r| r.motion == m && r.payload_kg == kg && r.controller == c && r.torque_limit_nm.is_none() && !r.run.contains("-preset") && !r.run.contains("-push"));
    let val = |r: Option<&RunSummary>| r.and_then(|r| r.metrics.as_ref()).map_or("-".to_string(), |m| format!("{:.1}", m.mean_sq_torque_norm));
    for (m, kg, p, d) in PAPER_TABLE_III {
        s.push_str(&format!("| {m} | {kg} kg | {} | {} | {p} | {d} |\n", val(find(m, kg, "psm")), val(find(m, kg, "dmp"))));
    }
    s
}

/// `report.md` for the runs.
pub fn report(rows: &[RunSummary], scaption_demo: &str) -> String {
    let mut s = String::from("# Experiments in MuJoCo (`cargo run --release --bin validate`)\n\n");
    s.push_str(&format!("Scaption: the real UI-PRMD repetition `{scaption_demo}`. Pouring: **synthetic** (no public recording exists). YuMi in MuJoCo 3.17 at 1 kHz, computed torque with our full inverse dynamics (Coriolis included); PSM and DMP under the same law. Schema and method: docs/results.md.\n\n"));
    s.push_str("## Table III analogue: mean of ||tau||^2 over the motion [N^2 m^2]\n\n");
    s.push_str(&table_iii(rows));
    s.push_str("\n## Every run\n\n| run | fit | mean ||tau||^2 | peak |tau| [N m] | limit violations | saturations | tracking RMS / max [rad] | EE RMS [m] | time to goal [s] | final error [rad] | Coriolis share |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        match &r.metrics {
            Some(m) => s.push_str(&format!(
                "| {} | {} | {:.1} | {:.1} | {} | {} | {:.4} / {:.4} | {:.4} | {} | {:.2e} | {:.1}% |\n",
                r.run, r.fit_status, m.mean_sq_torque_norm, m.peak_abs_torque.iter().fold(0.0f64, |a, b| a.max(*b)),
                m.limit_violations, m.saturations, m.tracking_rms_rad, m.tracking_max_rad, m.ee_rms_m,
                m.time_to_goal_s.map_or("never".into(), |t| format!("{t:.2}")), m.final_error_rad, 100.0 * m.coriolis_share
            )),
            None => s.push_str(&format!("| {} | {} | - | - | - | - | - | - | - | - | - |\n", r.run, r.fit_status)),
        }
    }
    s.push_str("\nRuns named `-push` get a downward push of 60 N on the payload for 50 ms at 40% of the motion (MuJoCo xfrc_applied); their time to goal and final error show the recovery.\n");
    s.push_str("\nTracking is compared by time against the demonstration's Q (the PSM is time-invariant, so part of its error is timing).\n\nThe 16 N m cases (`-16nm`): the limit is imposed in the PSM fit, whose torque model includes the Coriolis terms (docs/psm.md), and checked at every MuJoCo step; `limit violations` counts the steps over it. The DMP has no limit; its violations show what imitation without one costs. The paper's PSM peaked at 16 N m on scaption at 1 kg, its DMP at 19.5 N m; why our imitation fit finds no 16 N m solution: docs/results.md.\n");
    s
}
