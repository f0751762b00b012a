//! The pipeline of the `claims` command: the studies `validate` does not run (pushes, Coriolis
//! against speed, the ablation, the lowest feasible limits), then every claim judged on them and
//! on `validate`'s results read back typed (`summary.json`, `calibrated_limit.json`,
//! `corpus/table3.csv`). The command parses its arguments and prints the verdicts.
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::error::{read_validate_output, write_text as write, ExperimentError};
use super::outputs::doc_blocks::{write_doc_blocks, DocBlock};
use super::outputs::plots;
use super::run::case::read_summary;
use super::studies::{ablation, claims, coriolis_speed, limits, perturbation, tradeoff};
use crate::closed_loop::RunOptions;
use crate::demo::uiprmd::{read_any, ReadOptions};
use crate::demo::Demonstration;

/// What the claims are measured on and where they go.
#[derive(Debug, Clone)]
pub struct ClaimsSpec<'a> {
    /// The results folder: `validate`'s outputs are read from it, the claims' written to it.
    pub out: &'a Path,
    /// The recordings of the per-recording studies (lowest limits, ablation).
    pub recordings: &'a [PathBuf],
    /// The recording of the speed and push studies.
    pub demo: &'a Path,
    /// The repository's root, to write docs/results.md's blocks (`--write-docs`); none: only
    /// `out/blocks/`.
    pub docs: Option<&'a Path>,
}

fn load(path: &Path) -> Result<(String, Demonstration), ExperimentError> {
    let d = read_any(path, &ReadOptions::default())?;
    Ok((crate::demo::corpus::recording_name(path), d))
}

/// Measures the claims' studies, judges every claim and writes `claims.json`, `claims.md`, the
/// studies' files and the blocks under `spec.out`. `stage` is told each study as it starts.
/// `validate`'s outputs are read first: a missing one is an error before any long run.
pub fn measure_claims(spec: &ClaimsSpec, stage: &dyn Fn(&str)) -> Result<Vec<claims::Claim>, ExperimentError> {
    let out = spec.out;
    let table3_path = out.join("corpus/table3.csv");
    let table3 = claims::read_table3(&read_validate_output(&table3_path)?, &table3_path)?;
    let summary = read_summary(&out.join("summary.json"))?;
    let calibrated = limits::read_calibrated(&out.join("calibrated_limit.json"))?;
    let mut imitation_pour = Vec::new();
    for (kg, file) in [(0.0, "tradeoff/pour.csv"), (1.0, "tradeoff/pour-1kg.csv")] {
        let path = out.join(file);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            ExperimentError::results(&path, format!("cannot read: {e}; run `cargo run --release --bin tradeoff`"))
        })?;
        let (psm_msq, dmp_msq) = tradeoff::weight_zero(&text, &path)?;
        imitation_pour.push(claims::ImitationPour { payload_kg: kg, psm_msq, dmp_msq });
    }
    let demos: Vec<(String, Demonstration)> = spec.recordings.iter().map(|f| load(f)).collect::<Result<_, _>>()?;
    let one = load(spec.demo)?.1;
    let opts = RunOptions::default();

    stage("pushes");
    let pushes = perturbation::perturbation(&one, 0.0, &perturbation::FORCES_N, &opts)?;
    write(&out.join("perturbation.csv"), &perturbation::perturbation_csv(&pushes))?;

    stage("Coriolis against speed");
    let speed = coriolis_speed::coriolis_speed(&one, 1.0, &coriolis_speed::SPEEDS, &opts)?;
    write(&out.join("coriolis_speed.csv"), &coriolis_speed::coriolis_speed_csv(&speed))?;
    plots::coriolis_speed(&out.join("plots/coriolis_speed.svg"), &speed)?;

    stage(&format!("the method as printed against each repair ({} recordings)", demos.len()));
    let figs = ablation::figures(&ablation::ablation(&demos, 1.0, &opts));
    write(&out.join("ablation.csv"), &ablation::ablation_csv(&figs))?;
    write(&out.join("ablation.md"), &format!("# The method as printed against each repair (`cargo run --release --bin claims`)\n\nImitation preset, every scaption recording at 1 kg, PSM and DMP in MuJoCo (docs/results.md).\n\n{}", ablation::ablation_md(&figs)))?;

    stage(&format!("lowest feasible limits ({} recordings, bisection)", demos.len()));
    let lowest = lowest_limits(&demos, &opts)?;
    write(&out.join("limits/lowest_limits.csv"), &limits::lowest_limits_csv(&lowest))?;

    let judged = claims::judge(&claims::Inputs {
        table3: &table3,
        summary: &summary,
        calibrated: Some(&calibrated),
        lowest: &lowest,
        coriolis: &speed,
        pushes: &pushes,
        imitation_pour: &imitation_pour,
    });
    write(&out.join("claims.json"), &claims::claims_json(&judged))?;
    write(&out.join("claims.md"), &claims::claims_md(&judged))?;
    const RESULTS: &[&str] = &["docs/results.md"];
    let blocks = [
        DocBlock { name: "claims", docs: RESULTS, text: claims::claims_table(&judged) },
        DocBlock { name: "ablation", docs: RESULTS, text: ablation::ablation_md(&figs) },
        DocBlock { name: "coriolis-speed", docs: RESULTS, text: coriolis_speed::coriolis_speed_md(&speed) },
        DocBlock { name: "lowest-limits", docs: RESULTS, text: limits::lowest_limits_md(&lowest) },
        DocBlock { name: "perturbation", docs: RESULTS, text: perturbation::perturbation_md(&pushes) },
    ];
    write_doc_blocks(out, &blocks, spec.docs)?;
    Ok(judged)
}

/// The lowest feasible limit of each recording at 1 kg, in parallel with a progress bar; an error
/// names the recording.
fn lowest_limits(
    demos: &[(String, Demonstration)],
    opts: &RunOptions,
) -> Result<Vec<(String, limits::LowestLimit)>, ExperimentError> {
    let bar = indicatif::ProgressBar::new(demos.len() as u64);
    let named = |name: &str| {
        let name = name.to_string();
        move |e: ExperimentError| ExperimentError::run(name, e.to_string())
    };
    let lowest: Vec<Result<(String, limits::LowestLimit), ExperimentError>> = demos
        .par_iter()
        .map(|(name, d)| {
            let peak = limits::dmp_peak(d, 1.0, opts).map_err(named(name))?;
            let l = limits::lowest_feasible_limit(d, 1.0, peak, opts).map_err(named(name))?;
            bar.inc(1);
            Ok((name.clone(), l))
        })
        .collect();
    bar.finish_and_clear();
    lowest.into_iter().collect()
}
