//! The Coriolis study of the claims: against speed on the default recording, on an evaluation
//! recording and for the method as printed.
use std::path::Path;

use super::{first_evaluation, PLANT, PLANT_DRAWS};
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::outputs::plots;
use crate::experiments::studies::{ablation, coriolis_speed, RigAt};
use crate::phase_space::config::PsmConfig;

/// The Coriolis study's rows: on the default recording, on the first evaluation recording (its
/// name), and of the method as printed on the default recording.
pub(super) type Speeds =
    (Vec<coriolis_speed::SpeedRow>, (String, Vec<coriolis_speed::SpeedRow>), Vec<coriolis_speed::SpeedRow>);

/// The Coriolis study at 1 kg on `one` (`coriolis_speed.csv` and its plot under `out`), on the
/// first evaluation recording among `demos` (`coriolis_speed_evaluation.csv`), and for the method
/// as printed on `one` (`coriolis_speed_printed.csv`).
pub(super) fn coriolis_studies(
    one: &Demonstration,
    demos: &[(String, Demonstration)],
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<Speeds, ExperimentError> {
    let opts = RunOptions::default();
    let run = |demo: &Demonstration, config: PsmConfig, file: &str| {
        let rows =
            coriolis_speed::coriolis_speed_with(demo, &config.with_payload(1.0), &coriolis_speed::SPEEDS, &opts)?;
        write(&out.join(file), &coriolis_speed::coriolis_speed_csv(&rows))?;
        Ok::<_, ExperimentError>(rows)
    };
    stage("Coriolis against speed");
    let speed = run(one, PsmConfig::scaption(), "coriolis_speed.csv")?;
    plots::coriolis_speed(&out.join("plots/coriolis_speed.svg"), &speed)?;
    let evaluation = match first_evaluation(demos) {
        Some((name, demo)) => {
            stage(&format!("Coriolis against speed on {name}"));
            (name.clone(), run(demo, PsmConfig::scaption(), "coriolis_speed_evaluation.csv")?)
        }
        None => (String::new(), Vec::new()),
    };
    stage("Coriolis against speed, the method as printed");
    let printed = run(one, ablation::printed(), "coriolis_speed_printed.csv")?;
    Ok((speed, evaluation, printed))
}

/// The Coriolis study at 1 kg on `one` (named `name`: the first evaluation recording) on
/// [`PLANT_DRAWS`] draws of [`PLANT`] (`plant/coriolis_speed.csv` under `out`, a `trial` column
/// first): its name for the runs and each draw's rows.
pub(super) fn coriolis_under_plant(
    (name, one): (&str, &Demonstration),
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<(String, Vec<Vec<coriolis_speed::SpeedRow>>), ExperimentError> {
    stage(&format!("Coriolis against speed under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    let factories = super::plant_rigs(one.arm)?;
    let rigs: Vec<RigAt> = factories.iter().map(|f| f.as_ref() as RigAt).collect();
    let config = PsmConfig::scaption().with_payload(1.0);
    let draws =
        coriolis_speed::coriolis_speed_on(one, &config, &coriolis_speed::SPEEDS, &RunOptions::default(), &rigs)?;
    let mut csv = String::new();
    for (trial, rows) in draws.iter().enumerate() {
        let text = coriolis_speed::coriolis_speed_csv(rows);
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        if trial == 0 {
            csv.push_str(&format!("trial,{header}\n"));
        }
        lines.for_each(|l| csv.push_str(&format!("{trial},{l}\n")));
    }
    write(&out.join("plant/coriolis_speed.csv"), &csv)?;
    Ok((format!("{name} on {PLANT_DRAWS} draws of the `{PLANT}` plant"), draws))
}
