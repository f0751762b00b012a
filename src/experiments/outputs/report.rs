//! `report.md` of the paper's experiments and the Table III analogue beside the paper's numbers.
use crate::experiments::run::case::RunSummary;
use crate::experiments::run::paper::PAPER_TABLE_III;
use crate::experiments::run::run_key::Controller;

/// The run of `controller` on the plain case of `motion` at `kg`: no limit, no other preset, no
/// push (what Table III and experiment 2 compare).
/// Every run of one case side by side (a row per controller): goal, time to goal, by-time
/// tracking, time-free path error, peak and mean squared torque, clamps, jerk.
pub fn controllers_table(rows: &[RunSummary]) -> String {
    let mut md = String::from("| controller | reaches the goal | time to goal [s] | by-time tracking RMS [rad] | path error [rad] | peak torque [N m] | mean ||tau||^2 [N^2 m^2] | motor clamps | jerk RMS [rad/s^3] |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let Some(m) = &r.metrics else {
            md.push_str(&format!("| {} | no run ({}) | - | - | - | - | - | - | - |\n", r.controller.label(), r.fit));
            continue;
        };
        md.push_str(&format!(
            "| {} | {} | {} | {:.4} | {:.4} | {:.2} | {:.1} | {} | {:.0} |\n",
            r.controller.label(),
            if m.time_to_goal_s.is_some() { "yes" } else { "no" },
            m.time_to_goal_s.map_or("-".into(), |t| format!("{t:.3}")),
            m.tracking_rms_rad,
            m.path_error_mean_rad,
            crate::closed_loop::metrics::peak(m),
            m.mean_sq_torque_norm,
            m.saturations,
            m.jerk_rms
        ));
    }
    md
}

fn plain<'a>(rows: &'a [RunSummary], motion: &str, kg: f64, controller: Controller) -> Option<&'a RunSummary> {
    rows.iter().find(|r| {
        r.motion == motion
            && r.payload_kg == kg
            && r.controller == controller
            && r.torque_limit_nm.is_none()
            && r.preset.is_none()
            && !r.pushed
    })
}

/// The Table III analogue as a Markdown table: ours (mean ||tau||^2 [N^2 m^2] of the plain cases,
/// no limit, no push) beside the paper's. `report.md` holds it, `validate` writes it as the block
/// `table-iii` that README.md and docs/results.md quote (`doc_blocks::write_doc_blocks`).
pub fn table_iii(rows: &[RunSummary]) -> String {
    let mut s = String::from(
        "| motion | payload | PSM (ours) | DMP (ours) | PSM (paper) | DMP (paper) |\n|---|---|---|---|---|---|\n",
    );
    let find = |m: &str, kg: f64, c: Controller| plain(rows, m, kg, c);
    let val = |r: Option<&RunSummary>| {
        r.and_then(|r| r.metrics.as_ref()).map_or("-".to_string(), |m| format!("{:.1}", m.mean_sq_torque_norm))
    };
    for (m, kg, p, d) in PAPER_TABLE_III {
        s.push_str(&format!(
            "| {m} | {kg} kg | {} | {} | {p} | {d} |\n",
            val(find(m, kg, Controller::Psm)),
            val(find(m, kg, Controller::Dmp))
        ));
    }
    s
}

/// Experiment 2 (optimised pouring) as a Markdown table: per payload, the PSM's saving in mean
/// ||tau||^2 against the DMP beside the paper's, the deviation from the demonstration (time-free
/// end-effector path error, tracking by time), jerk and the pour task (`experiments::task`).
pub fn experiment_2(rows: &[RunSummary]) -> String {
    let mut s = String::from("| payload | PSM / DMP mean ||tau||^2 | saving (ours) | saving (paper) | PSM ee path error [m] | PSM tracking RMS [rad] | jerk RMS PSM / DMP [rad/s^3] | pour: PSM (dwell [s]) | pour: DMP (dwell [s]) |\n|---|---|---|---|---|---|---|---|---|\n");
    let find = |kg: f64, c: Controller| plain(rows, "pour", kg, c);
    let task = |r: &RunSummary| {
        r.task.as_ref().map_or("-".to_string(), |t| {
            format!("{} ({:.2} of {:.2})", if t.success { "done" } else { "failed" }, t.dwell_s, t.demo_dwell_s)
        })
    };
    for (_, kg, pp, pd) in PAPER_TABLE_III.iter().filter(|p| p.0 == "pour") {
        let (Some(p), Some(d)) = (find(*kg, Controller::Psm), find(*kg, Controller::Dmp)) else { continue };
        let (Some(pm), Some(dm)) = (&p.metrics, &d.metrics) else {
            s.push_str(&format!(
                "| {kg} kg | no PSM run: {} | - | {:.0}% | - | - | - | - | {} |\n",
                p.fit,
                100.0 * (1.0 - pp / pd),
                task(d)
            ));
            continue;
        };
        s.push_str(&format!(
            "| {kg} kg | {:.1} / {:.1} | {:.1}% | {:.0}% | {:.4} | {:.3} | {:.1} / {:.1} | {} | {} |\n",
            pm.mean_sq_torque_norm,
            dm.mean_sq_torque_norm,
            100.0 * (1.0 - pm.mean_sq_torque_norm / dm.mean_sq_torque_norm),
            100.0 * (1.0 - pp / pd),
            pm.ee_path_error_mean_m,
            pm.tracking_rms_rad,
            pm.jerk_rms,
            dm.jerk_rms,
            task(p),
            task(d)
        ));
    }
    // How heavy the pour is beside scaption, for the DMP (which replays each demonstration).
    let dmp = |m: &str, kg: f64| {
        plain(rows, m, kg, Controller::Dmp).and_then(|r| r.metrics.as_ref()).map(|m| m.mean_sq_torque_norm)
    };
    let paper = |m: &str, kg: f64| PAPER_TABLE_III.iter().find(|p| p.0 == m && p.1 == kg).map(|p| p.3);
    let ratios: Vec<String> = [0.0, 1.0]
        .iter()
        .filter_map(|&kg| {
            Some(format!(
                "{kg} kg {:.2} (the paper's {:.2})",
                dmp("pour", kg)? / dmp("scaption", kg)?,
                paper("pour", kg)? / paper("scaption", kg)?
            ))
        })
        .collect();
    s.push_str(&format!("\nDMP mean ||tau||^2, pour over scaption: {}.\n", ratios.join(", ")));
    s
}

/// `report.md` for the runs.
pub fn report(rows: &[RunSummary], scaption_demo: &str) -> String {
    let mut s = String::from("# Experiments in MuJoCo (`cargo run --release --bin validate`)\n\n");
    s.push_str(&format!("Scaption: the real UI-PRMD repetition `{scaption_demo}`. Pouring: **synthetic** (no public recording exists). YuMi in MuJoCo 3.17 at 1 kHz, computed torque with our full inverse dynamics (Coriolis included); PSM and DMP under the same law. Schema and method: docs/results.md.\n\n"));
    s.push_str("## Table III analogue: mean of ||tau||^2 over the motion [N^2 m^2]\n\n");
    s.push_str(&table_iii(rows));
    s.push_str(&format!("\n## Experiment 2: optimised pouring (synthetic), saving and deviation\n\nThe pour preset is the trade-off's choice (weight {}, `cargo run --release --bin tradeoff`, results/tradeoff/): the largest saving whose end-effector path error stays within 3 cm and whose pour succeeds (the hand within 3 cm and 10 deg of the demonstration's pour pose for at least 80% of its dwell, then back).\n\n", crate::phase_space::config::POUR_WEIGHT));
    s.push_str(&experiment_2(rows));
    s.push_str("\n## Every run\n\n| run | fit | mean ||tau||^2 | peak |tau| [N m] | limit violations | saturations | tracking RMS / max [rad] | EE RMS [m] | time to goal [s] | final error [rad] | Coriolis share |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        match &r.metrics {
            Some(m) => s.push_str(&format!(
                "| {} | {} | {:.1} | {:.1} | {} | {} | {:.4} / {:.4} | {:.4} | {} | {:.2e} | {:.1}% |\n",
                r.run,
                r.fit,
                m.mean_sq_torque_norm,
                m.peak_abs_torque.iter().fold(0.0f64, |a, b| a.max(*b)),
                m.limit_violations,
                m.saturations,
                m.tracking_rms_rad,
                m.tracking_max_rad,
                m.ee_rms_m,
                m.time_to_goal_s.map_or("never".into(), |t| format!("{t:.2}")),
                m.final_error_rad,
                100.0 * m.coriolis_share
            )),
            None => s.push_str(&format!("| {} | {} | - | - | - | - | - | - | - | - | - |\n", r.run, r.fit)),
        }
    }
    s.push_str(&strips_section(rows));
    s.push_str("\nRuns named `-push` get a downward push of 60 N on the payload for 50 ms at 40% of the motion (MuJoCo xfrc_applied); their time to goal and final error show the recovery.\n");
    s.push_str("\nTracking is compared by time against the demonstration's Q (the PSM is time-invariant, so part of its error is timing).\n\nThe cases with a limit (`-16nm`, and those with two decimals): the limit is imposed in the PSM fit, whose torque model includes the Coriolis terms (docs/psm.md), and checked at every MuJoCo step; `limit violations` counts the steps over it. The DMP has no limit; its violations show what imitation without one costs. The paper's PSM peaked at 16 N m on scaption at 1 kg, its DMP at 19.5 N m; why our imitation fit finds no 16 N m solution: docs/results.md. The cases with a limit of two decimals are the model-calibrated ones, scaption and pour at 1 kg: the paper's fraction 16 / 19.5 of our DMP's peak on the same motion, or the lowest limit held where that fraction is infeasible (`calibrated_limit.json`, `calibrated_limit_pour.json`; the paper's 16 N m does not bind on our pour).\n\nThe same comparison over every recording of the corpus, with 95% bootstrap intervals: `corpus/table3.md`; each of the paper's claims with its verdict: `claims.md` (`cargo run --release --bin claims`).\n");
    s
}

/// The cases of `rows` in order (their stems).
fn cases(rows: &[RunSummary]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in rows {
        if !out.contains(&r.case) {
            out.push(r.case.clone());
        }
    }
    out
}

/// The strip of every case (`plots/<case>-strip.svg`, written with the case: `strips`).
pub fn strips_section(rows: &[RunSummary]) -> String {
    let mut s = String::from("\n## The human and the robot, side by side\n\nEach case at five instants of the demonstration (the run's clock starts at its first frame): the human's shoulder, elbow, wrist and finger markers mapped onto the robot's shoulder (top row, scaled to the robot's arm length; `correspondence::overlay`), and the robot's joint origins, gripper and payload in each run, with the human's arm in grey behind them; every panel in the same projection, the plane of the motion's two main directions. The 3D view of each run: its MCAP log in Foxglove (docs/results.md).\n\n");
    for case in cases(rows) {
        s.push_str(&format!("**{case}**\n\n![{case}: the human and the robot](plots/{case}-strip.svg)\n\n"));
    }
    s
}
