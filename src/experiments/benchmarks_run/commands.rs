//! The whole commands `benchmarks` times (wall time, one run each): the default `validate`, a
//! Monte Carlo of the `yumi` plant over the corpus, the scaption payload sweep and `claims`.
use std::process::Command;
use std::time::Instant;

use super::{time, yes};
use crate::experiments::error::ExperimentError;

/// Wall time of a command of this repository's release build [s], or the error.
fn wall(bin: &str, args: &[&str]) -> Result<f64, ExperimentError> {
    let command = format!("{bin} {}", args.join(" "));
    let failed = |message: String| ExperimentError::Command { command: command.clone(), message };
    let exe = std::env::current_exe().map_err(|e| failed(e.to_string()))?.with_file_name(bin);
    let start = Instant::now();
    let out = Command::new(&exe)
        .args(args)
        .output()
        .map_err(|e| failed(format!("{}: {e} (build it: cargo build --release)", exe.display())))?;
    if !out.status.success() {
        return Err(failed(String::from_utf8_lossy(&out.stderr).into_owned()));
    }
    Ok(start.elapsed().as_secs_f64())
}

/// Draws per case of the timed Monte Carlo over the corpus.
const PLANT_TRIALS: usize = 5;

/// The whole commands' section: `validate`, the Monte Carlo over the corpus, the scaption
/// payload sweep and `claims`, each timed once.
pub(super) fn commands_md() -> Result<String, ExperimentError> {
    let mut md = String::new();
    md.push_str("\n## Whole commands (wall time, timed by this command, one run each)\n\n| command | wall | goal | reached |\n|---|---|---|---|\n");
    let dir = std::env::temp_dir().join(format!("psm-benchmarks-{}", std::process::id()));
    let validate_out = dir.join("validate");
    let v = wall("validate", &["--out", &validate_out.to_string_lossy()])?;
    md.push_str(&format!(
        "| `cargo run --release --bin validate` (default run, corpus included) | {} | < 30 s | {} |\n",
        time(v),
        yes(v < 30.0)
    ));
    // The Monte Carlo at scale: every recording x 2 payloads x 5 draws x PSM and DMP.
    let plant_out = dir.join("plant");
    let recordings = crate::demo::corpus::vicon_files(None)?.len();
    let runs = recordings * 2 * PLANT_TRIALS * 2;
    let trials = PLANT_TRIALS.to_string();
    let m = wall(
        "validate",
        &[
            "--corpus",
            "data/ui-prmd/vicon",
            "--plant",
            "yumi",
            "--trials",
            &trials,
            "--out",
            &plant_out.to_string_lossy(),
        ],
    )?;
    md.push_str(&format!("| `validate --corpus data/ui-prmd/vicon --plant yumi --trials {PLANT_TRIALS}`: {runs} closed-loop runs on draws of the plant ({recordings} recordings x 0 and 1 kg x {PLANT_TRIALS} draws x PSM and DMP; the corpus's {} runs on the ideal plant besides) | {} | < 180 s | {} |\n", recordings * 2 * 2, time(m), yes(m < 180.0)));
    let sweep_out = dir.join("sweep");
    let s = wall(
        "sweep",
        &[
            "--motion",
            "scaption",
            "--demo",
            "data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz",
            "--payload",
            "0:1:0.1",
            "--torque-limit",
            "16",
            "--out",
            &sweep_out.to_string_lossy(),
        ],
    )?;
    md.push_str(&format!("| `sweep --motion scaption --demo m10_s01_e01 --payload 0:1:0.1 --torque-limit 16` (11 cases, {} threads) | {} | < 15 s | {} |\n", std::thread::available_parallelism().map_or(0, |n| n.get()), time(s), yes(s < 15.0)));
    // `claims` reads `validate`'s, the derived run's and TOPP-RA's outputs from its `--out`: a
    // copy of the committed results/, so that it writes nothing of the repository's.
    let claims_out = dir.join("claims");
    let results = crate::demo::corpus::repo_root().join("results");
    copy_tree(&results, &claims_out).map_err(|e| ExperimentError::Command {
        command: format!("copy {} to {}", results.display(), claims_out.display()),
        message: e.to_string(),
    })?;
    let c = wall("claims", &["--out", &claims_out.to_string_lossy()])?;
    md.push_str(&format!(
        "| `cargo run --release --bin claims` (every study of the verdicts, on a copy of results/) | {} | < 300 s | {} |\n",
        time(c),
        yes(c < 300.0)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    Ok(md)
}

/// Copies the folder `from` into `to` (created), files and subfolders.
fn copy_tree(from: &std::path::Path, to: &std::path::Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)?;
        }
    }
    Ok(())
}
