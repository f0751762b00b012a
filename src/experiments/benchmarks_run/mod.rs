//! The pipeline of the `benchmarks` command: results/benchmarks.md from criterion's own output
//! (`target/criterion/<group>/<bench>/new/{benchmark,estimates}.json`, the medians and their 95%
//! intervals), the closed loop's simulated time and step count from its bench's run
//! (`target/criterion/closed_loop/simulated.json`), the movement_primitives anchor from
//! `scripts/compare-dmp.sh` (`target/dmp-compare/comparison.json`) when it was run, and,
//! optionally, the wall time of the default `validate` and of the scaption payload sweep, timed
//! here. Every figure is read or measured; none is typed. A figure whose bench has not been run
//! is reported as missing, with the command that measures it.
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use super::error::ExperimentError;

mod commands;

/// One criterion estimate: the median [s] and its 95% interval.
#[derive(Clone, Copy)]
struct Estimate {
    median: f64,
    low: f64,
    high: f64,
}

/// Every estimate under `root`, by criterion's full id (`group/function`).
fn estimates(root: &Path) -> Result<BTreeMap<String, Estimate>, ExperimentError> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "benchmark.json")
                && path.parent().is_some_and(|p| p.ends_with("new"))
            {
                let read = |p: &Path| -> Result<serde_json::Value, ExperimentError> {
                    serde_json::from_str(&std::fs::read_to_string(p).map_err(ExperimentError::read(p))?)
                        .map_err(|e| ExperimentError::results(p, format!("not criterion's JSON: {e}")))
                };
                let b = read(&path)?;
                let est_path = path.with_file_name("estimates.json");
                let est = read(&est_path)?;
                let id =
                    b["full_id"].as_str().ok_or_else(|| ExperimentError::results(&path, "no full_id"))?.to_string();
                let m = &est["median"];
                let ns =
                    |v: &serde_json::Value| v.as_f64().ok_or_else(|| ExperimentError::results(&est_path, "no median"));
                out.insert(
                    id,
                    Estimate {
                        median: ns(&m["point_estimate"])? * 1e-9,
                        low: ns(&m["confidence_interval"]["lower_bound"])? * 1e-9,
                        high: ns(&m["confidence_interval"]["upper_bound"])? * 1e-9,
                    },
                );
            }
        }
    }
    Ok(out)
}

/// A duration in the unit that suits it.
pub(crate) fn time(s: f64) -> String {
    if s >= 1.0 {
        format!("{s:.2} s")
    } else if s >= 1e-3 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{:.2} us", s * 1e6)
    }
}

fn with_interval(e: &Estimate) -> String {
    format!("{} ({} .. {})", time(e.median), time(e.low), time(e.high))
}

/// The report's rows: benchmark, figure, baseline (same run), ratio, goal, reached.
struct Report {
    est: BTreeMap<String, Estimate>,
    rows: Vec<[String; 6]>,
    missing: Vec<String>,
}

impl Report {
    fn get(&mut self, id: &str, bench: &str) -> Option<Estimate> {
        let e = self.est.get(id).copied();
        let line = format!("`{id}` (`cargo bench --bench {bench}`)");
        if e.is_none() && !self.missing.contains(&line) {
            self.missing.push(line);
        }
        e
    }

    fn row(&mut self, cells: [String; 6]) {
        self.rows.push(cells);
    }

    /// A figure against a time goal: reached when its median is below `goal_s`.
    fn under(&mut self, id: &str, bench: &str, what: &str, goal_s: Option<f64>) {
        if let Some(e) = self.get(id, bench) {
            let (goal, reached) = match goal_s {
                Some(g) => (format!("< {}", time(g)), yes(e.median < g)),
                None => (String::new(), String::new()),
            };
            self.row([format!("`{id}`: {what}"), with_interval(&e), String::new(), String::new(), goal, reached]);
        }
    }

    /// A figure against a baseline of the same bench: ratio figure / baseline, with its goal
    /// (`at_most`: the ratio must not exceed it; otherwise it must reach it).
    fn ratio(&mut self, id: &str, base: &str, bench: &str, what: &str, goal: Option<(f64, bool)>) {
        if let (Some(e), Some(b)) = (self.get(id, bench), self.get(base, bench)) {
            let r = e.median / b.median;
            let (g, reached) = match goal {
                Some((v, true)) => (format!("<= {v:.3}"), yes(r <= v)),
                Some((v, false)) => (format!(">= {v:.3}"), yes(r >= v)),
                None => (String::new(), String::new()),
            };
            self.row([
                format!("`{id}`: {what}"),
                with_interval(&e),
                format!("`{base}`: {}", with_interval(&b)),
                format!("{r:.3}"),
                g,
                reached,
            ]);
        }
    }
}

pub(crate) fn yes(b: bool) -> String {
    if b {
        "yes".into()
    } else {
        "**no**".into()
    }
}

/// What this machine is, read off it.
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let mem = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("MemTotal")).and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or("?".into(), |kb| format!("{:.0} GiB", kb / 1024.0 / 1024.0));
    let rustc = Command::new("rustc")
        .arg("--version")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    format!("{cpu}, {cores} cores, {mem}; {rustc}, release profile; MuJoCo 3.17.0")
}

/// results/benchmarks.md's text from criterion's output under `criterion` and, with `commands`,
/// the wall time of the default `validate` and of the scaption payload sweep, timed here.
pub fn benchmarks_md(criterion: &Path, commands: bool) -> Result<String, ExperimentError> {
    let est = estimates(criterion)?;
    if est.is_empty() {
        return Err(ExperimentError::results(criterion, "no criterion estimates; run `cargo bench` first"));
    }
    let mut r = Report { est, rows: Vec::new(), missing: Vec::new() };
    dmp_row(&mut r);
    psm_rows(&mut r);
    let mut notes = Vec::new();
    closed_loop_rows(&mut r, criterion, &mut notes);
    other_rows(&mut r);
    let mut md = String::from("# Benchmarks\n\nWritten by `cargo run --release --bin benchmarks` from criterion's own output; no figure is typed. Medians with criterion's 95% interval; each ratio is figure / baseline, both measured in the same run of the same bench. Rerun: `cargo bench` (the benches one after another on an otherwise idle machine), `bash scripts/compare-dmp.sh` for the DMP's Python anchor, then this command.\n\n");
    md.push_str(&format!("Machine: {}.\n\n", machine()));
    md.push_str("| benchmark | figure | baseline (same run) | ratio | goal | reached |\n|---|---|---|---|---|---|\n");
    for row in &r.rows {
        md.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    if commands {
        md.push_str(&commands::commands_md()?);
    }
    if !notes.is_empty() {
        md.push('\n');
        md.push_str(&notes.join("\n\n"));
        md.push('\n');
    }
    if !r.missing.is_empty() {
        md.push_str(&format!("\nNot measured (no estimate in {}): {}.\n", criterion.display(), r.missing.join(", ")));
    }
    Ok(md)
}

/// The DMP against movement_primitives (its own run of the comparison script).
fn dmp_row(r: &mut Report) {
    // DMP against movement_primitives (its own run of the comparison script).
    let (fit, roll) = (r.get("dmp/fit", "dmp"), r.get("dmp/rollout", "dmp"));
    if let (Some(f), Some(ro)) = (fit, roll) {
        let ours = f.median + ro.median;
        let anchor = std::fs::read_to_string("target/dmp-compare/comparison.json")
            .ok()
            .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
        match anchor.as_ref().and_then(|a| {
            Some((
                a["movement_primitives"]["imitate_s"].as_f64()?,
                a["movement_primitives"]["open_loop_s"].as_f64()?,
                a["ours"]["fit_s"].as_f64()?,
                a["ours"]["rollout_s"].as_f64()?,
            ))
        }) {
            // The anchor counts only with the criterion figures of its own run.
            Some((imitate, open_loop, of, or)) if (of - f.median).abs() < 1e-12 && (or - ro.median).abs() < 1e-12 => {
                let ratio = (imitate + open_loop) / ours;
                r.row(["`dmp/fit` + `dmp/rollout`: DMP fit (7 joints, 50 basis functions, m10 s01 e01's Q) and rollout (tau + 3 s at 1 ms)".into(), format!("{} + {} = {}", time(f.median), time(ro.median), time(ours)), format!("movement_primitives 0.9.1 `imitate` + `open_loop` on the same Q and grid, same run (`scripts/compare-dmp.sh`): {} + {}", time(imitate), time(open_loop)), format!("{ratio:.1}x faster"), ">= 50x".into(), yes(ratio >= 50.0)]);
            }
            _ => {
                r.row([
                    "`dmp/fit` + `dmp/rollout`: DMP fit and rollout".into(),
                    format!("{} + {} = {}", with_interval(&f), with_interval(&ro), time(ours)),
                    "movement_primitives: not measured in this run (`bash scripts/compare-dmp.sh` runs both)".into(),
                    String::new(),
                    ">= 50x".into(),
                    String::new(),
                ]);
            }
        }
    }
}

/// The PSM fits and the QP back ends.
fn psm_rows(r: &mut Report) {
    // The PSM fits.
    r.under(
        "psm_fit/scaption repetition, scaption preset",
        "psm_fit",
        "PSM fit, real scaption repetition, imitation preset",
        Some(0.050),
    );
    r.under(
        "psm_fit/scaption repetition, pour preset",
        "psm_fit",
        "PSM fit, real scaption repetition, pour preset",
        Some(0.100),
    );
    r.under(
        "psm_fit/synthetic pouring, pour preset",
        "psm_fit",
        "PSM fit, synthetic pouring (721 frames), pour preset",
        Some(0.300),
    );
    r.under(
        "psm_fit/scaption repetition at 1 kg under 16 N m, infeasible verdict",
        "psm_fit",
        "the paper's 16 N m at 1 kg: Algorithm 2's infeasible verdict",
        None,
    );
    r.ratio(
        "qp_backend/spline/faer",
        "qp_backend/spline/qdldl",
        "qp_backend",
        "the pour preset's spline QP with Clarabel's faer LDL^T, against QDLDL (the default)",
        None,
    );
    r.ratio(
        "qp_backend/pstf/faer",
        "qp_backend/pstf/qdldl",
        "qp_backend",
        "the pour preset's PSTF QP with faer, against QDLDL",
        None,
    );
}

/// The closed loop against a bare mj_step loop of the same steps (the run's recorded torques on
/// both arms replayed, `benches/common`), and its real-time note.
fn closed_loop_rows(r: &mut Report, criterion: &Path, notes: &mut Vec<String>) {
    let sim = std::fs::read_to_string(criterion.join("closed_loop/simulated.json"))
        .ok()
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
    let simulated = sim.as_ref().and_then(|v| Some((v["simulated_s"].as_f64()?, v["steps"].as_u64()?)));
    let what = |ctl: &str| {
        match simulated {
        Some((s, n)) => format!("a whole closed-loop run in MuJoCo, {ctl}, m10 s01 e01 at 1 kg ({s:.3} s simulated, {n} steps: state, policy, computed torque with and without Coriolis, the other arm's hold, mj_step, record), against the run's torques on both arms replayed by bare mj_steps"),
        None => format!("a whole closed-loop run in MuJoCo, {ctl} (simulated time not recorded: rerun `cargo bench --bench closed_loop`)"),
    }
    };
    for (id, key, ctl) in [("closed_loop/psm_run", "psm_ratios", "PSM"), ("closed_loop/dmp_run", "dmp_ratios", "DMP")] {
        let ratios = interleaved(criterion, "closed_loop/interleaved.json", key);
        interleaved_row(r, (id, "closed_loop/bare_mj_step_loop"), "closed_loop", &what(ctl), ratios, 1.10);
    }
    plant_row(r, criterion);
    if let (Some((s, n)), Some(e)) = (simulated, r.est.get("closed_loop/psm_run").copied()) {
        notes.push(format!(
            "**Real time.** The PSM run simulates {s:.3} s ({n} steps of 1 ms) in {}: {:.0}x real time, {} per step.",
            time(e.median),
            s / e.median,
            time(e.median / n as f64)
        ));
    }
}

/// The ratios a bench timed in interleaved runs (`key` of `target/criterion/<file>`), or none.
fn interleaved(criterion: &Path, file: &str, key: &str) -> Option<Vec<f64>> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(criterion.join(file)).ok()?).ok()?;
    let ratios: Vec<f64> = v[key].as_array()?.iter().map(|x| x.as_f64()).collect::<Option<_>>()?;
    (!ratios.is_empty()).then_some(ratios)
}

/// A figure against its baseline with the ratio of interleaved runs (their median and range; the
/// ratio of criterion's two medians beside it) against `goal` (the ratio must not exceed it).
/// Without the interleaved ratios it is reported missing, with the bench that writes them.
fn interleaved_row(r: &mut Report, ids: (&str, &str), bench: &str, what: &str, ratios: Option<Vec<f64>>, goal: f64) {
    let (id, base) = ids;
    let (Some(e), Some(b)) = (r.get(id, bench), r.get(base, bench)) else { return };
    let Some(mut sorted) = ratios else {
        r.missing.push(format!("interleaved ratios of `{id}` (`cargo bench --bench {bench}`)"));
        return;
    };
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    r.row([
        format!("`{id}`: {what}"),
        with_interval(&e),
        format!("`{base}`: {}", with_interval(&b)),
        format!(
            "{median:.3} (median of {} interleaved runs, {:.3} .. {:.3}; criterion's medians {:.3})",
            sorted.len(),
            sorted[0],
            sorted[sorted.len() - 1],
            e.median / b.median
        ),
        format!("<= {goal:.3}"),
        yes(median <= goal),
    ]);
}

/// The Monte Carlo of a plant against its bare loops (`target/criterion/plant/interleaved.json`).
fn plant_row(r: &mut Report, criterion: &Path) {
    let what = "one case (m10 s01 e01 at 1 kg, fitted and learned once) on 8 draws of the `yumi` plant: each draw's rigs built from it, PSM and DMP closed-loop, against as many bare mj_step loops of the same steps on the drawn rigs (each run's torques on both arms replayed)";
    let ratios = interleaved(criterion, "plant/interleaved.json", "ratios");
    interleaved_row(r, ("plant/draws", "plant/bare_mj_step_loops"), "plant", what, ratios, 1.2);
}

/// The control step, the dynamics, the correspondence and the sweep against their baselines.
fn other_rows(r: &mut Report) {
    // The rest of the benches.
    r.ratio(
        "control_step/control step: PSM command + computed torque (full RNEA, clamp)",
        "control_step/MuJoCo: mj_step (YuMi 14 dof)",
        "control_step",
        "one control step (eq. 9 command, computed torque with full RNEA, clamp)",
        Some((0.25, true)),
    );
    r.ratio(
        "dynamics/ours: RNEA full (7 dof)",
        "dynamics/MuJoCo: mj_inverse (one arm 7 dof)",
        "dynamics",
        "our RNEA, full, 7 dof",
        Some((1.0, true)),
    );
    r.ratio(
        "dynamics/ours: CRBA M(q) (7 dof)",
        "dynamics/MuJoCo: mj_forward (one arm 7 dof)",
        "dynamics",
        "our CRBA M(q), 7 dof",
        None,
    );
    r.ratio(
        "correspondence/fast: warm-started frames",
        "correspondence/paper: warm-started frames",
        "correspondence",
        "the fast correspondence solver, warm-started frames of a repetition",
        None,
    );
    r.ratio(
        "correspondence/fast: whole repetition",
        "correspondence/paper: whole repetition",
        "correspondence",
        "the fast solver on a whole 162-frame repetition (first frame from a grid of starts)",
        None,
    );
    r.ratio("sweep/4-case payload sweep, 2 thread(s)", "sweep/4-case payload sweep, 1 thread(s)", "sweep", "a 4-case payload sweep (m10 s01 e01, imitation preset, 0 to 1.5 kg) on 2 threads, against 1 (ratio < 1: faster)", Some((1.0 / 1.8, true)));
}
