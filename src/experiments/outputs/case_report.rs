//! `report.md` of one case (`validate --demo`, `--motion`, `--reference`): what was read and how,
//! the case, the fit, the runs side by side, the task, the plots, strip and logs written, and the
//! paper's figure only where the paper ran the same case. Nothing about runs that did not run.
use crate::correspondence::Mapping;
use crate::demo::corpus::DEFAULT_SCAPTION;
use crate::experiments::outputs::report::controllers_table;
use crate::experiments::run::case::{Case, RunSummary};
use crate::experiments::run::paper::PAPER_TABLE_III;
use crate::experiments::run::run_key::Controller;
use crate::experiments::run::task::Task;

/// The paper's Table III row for `case`, when the paper ran it: scaption on the default
/// recording or the synthetic pour, at 0 or 1 kg, no limit, the motion's own preset, no push.
pub fn paper_row(case: &Case) -> Option<(f64, f64)> {
    let plain = case.torque_limit_nm().is_none() && case.preset.is_none() && case.push.is_none();
    let file = case.demo.source.file_name().and_then(|n| n.to_str());
    let same_input = match case.motion.as_str() {
        "scaption" => !case.demo.synthetic && file == Some(DEFAULT_SCAPTION),
        "pour" => case.demo.synthetic,
        _ => false,
    };
    let row = PAPER_TABLE_III.iter().find(|(m, kg, ..)| *m == case.motion && *kg == case.payload_kg())?;
    (plain && same_input).then_some((row.2, row.3))
}

fn input_section(case: &Case) -> String {
    let d = &case.demo;
    let mut s = if d.synthetic {
        format!("**Input**: the synthetic motion `{}` (generated, no recording behind it): {} frames over {:.2} s, the {} arm.\n", d.source.display(), d.len(), d.duration(), d.arm)
    } else {
        let rate = d.uniform_rate().map_or("non-uniform time stamps".to_string(), |r| format!("{r:.0} Hz"));
        format!(
            "**Input**: `{}`, read as {}: {} frames at {rate} over {:.2} s, the {} arm, in the {} frame.\n",
            d.source.display(),
            d.format,
            d.len(),
            d.duration(),
            d.arm,
            d.frame
        )
    };
    let gaps: Vec<String> =
        d.gaps.iter().map(|g| format!("{} frames {}..={} ({:.3} s)", g.marker, g.first, g.last, g.seconds)).collect();
    if !gaps.is_empty() {
        s.push_str(&format!("Marker gaps filled by interpolation: {}.\n", gaps.join("; ")));
    }
    let repairs: Vec<String> = d
        .repairs
        .iter()
        .map(|r| format!("{} {} frames {}..={}: {}", r.check, r.marker, r.first, r.last, r.figure))
        .collect();
    if !repairs.is_empty() {
        s.push_str(&format!("Implausible marker data mended (`--implausible repair`): {}.\n", repairs.join("; ")));
    }
    if !d.notes.is_empty() {
        s.push_str(&format!("The reader's notes: {}.\n", d.notes.join("; ")));
    }
    s
}

fn case_section(case: &Case) -> String {
    let limit = case
        .torque_limit_nm()
        .map_or("no torque limit".to_string(), |l| format!("a torque limit of {l} N m in the fit"));
    let task = case.task.map_or(String::new(), |t| match t {
        Task::Pour => ", judged on the pour too".to_string(),
    });
    let push = case.push.map_or(String::new(), |_| ", pushed during the runs".to_string());
    let mapping = match case.mapping {
        Mapping::Hand => "hand",
        Mapping::Paper => "paper",
    };
    format!(
        "\n**Case** `{}`: learned with the preset `{}`, payload {} kg, {limit}, the `{mapping}` mapping{task}{push}. YuMi in MuJoCo 3.17 at 1 kHz, computed torque with our full inverse dynamics; PSM and DMP under the same law (docs/results.md).\n",
        case.stem(),
        case.preset.as_deref().unwrap_or(&case.motion),
        case.payload_kg(),
    )
}

fn task_lines(rows: &[RunSummary]) -> String {
    let lines: Vec<String> = rows
        .iter()
        .filter_map(|r| {
            let t = r.task.as_ref()?;
            Some(format!(
                "- {}: {} (pour pose within {:.3} m and {:.1} deg; dwell {:.2} s of the demonstration's {:.2} s; {})",
                r.controller.label(),
                if t.success { "done" } else { "failed" },
                t.pour_position_error_m,
                t.pour_tilt_error_deg,
                t.dwell_s,
                t.demo_dwell_s,
                if t.returned { "returned" } else { "did not return" }
            ))
        })
        .collect();
    if lines.is_empty() {
        String::new()
    } else {
        format!("\n## The task\n\n{}\n", lines.join("\n"))
    }
}

/// `report.md` of one case and its runs.
pub fn case_report(case: &Case, rows: &[RunSummary]) -> String {
    let mut s = String::from("# One case in MuJoCo (`cargo run --release --bin validate`)\n\n");
    s.push_str(&input_section(case));
    s.push_str(&case_section(case));
    s.push_str("\n## The fit and the runs\n\n");
    for r in rows {
        s.push_str(&format!("- {} (`{}`): {}\n", r.controller.label(), r.run, r.fit));
    }
    s.push('\n');
    s.push_str(&controllers_table(rows));
    s.push_str(&task_lines(rows));
    let ran: Vec<&RunSummary> = rows.iter().filter(|r| r.metrics.is_some()).collect();
    if !ran.is_empty() {
        let stem = case.stem();
        s.push_str(&format!("\n## Plots, strip and logs\n\n![joints](plots/{stem}-joints.svg)\n\n![torques](plots/{stem}-torques.svg)\n\n![the human and the robot](plots/{stem}-strip.svg)\n\n"));
        for r in &ran {
            s.push_str(&format!("- {}: `trajectories/{}.csv` (t, q_ref, q, tau), `mcap/{}.mcap` (Foxglove; layout docs/foxglove-layout.json)\n", r.controller.label(), r.run, r.run));
        }
    }
    if case.reference.is_some() {
        s.push_str("\nThe given trajectory beside PSM and DMP: `reference.md`.\n");
    }
    match paper_row(case) {
        Some((psm, dmp)) => {
            let ours = |c: Controller| {
                rows.iter().find(|r| r.controller == c).and_then(|r| r.metrics.as_ref()).map_or("no run".to_string(), |m| format!("{:.1}", m.mean_sq_torque_norm))
            };
            s.push_str(&format!("\n## Beside the paper\n\nThe paper ran this case (Table III, mean ||tau||^2 [N^2 m^2]): PSM {psm}, DMP {dmp}; ours PSM {}, DMP {}. Why they differ: docs/results.md.\n", ours(Controller::Psm), ours(Controller::Dmp)));
        }
        None => s.push_str("\nThe paper ran no case like this one (its Table III: scaption on its own recording and a pouring motion, at 0 and 1 kg), so no figure of the paper is set beside it.\n"),
    }
    s
}
