//! The time-invariance claim's studies: pushes and holds on the default recording, on an
//! evaluation recording, for the method as printed and under the plant.
use std::path::Path;

use super::{first_evaluation, PLANT, PLANT_DRAWS};
use crate::closed_loop::RunOptions;
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::run::run_key::Controller;
use crate::experiments::studies::{ablation, claims, hold, perturbation};
use crate::phase_space::config::PsmConfig;

/// One study's pushes and holds.
pub(super) type Runs = (Vec<perturbation::PushRow>, Vec<hold::HoldRow>);

/// The time-invariance claim's pushes and holds: on the default recording, on the first
/// evaluation recording (its name), of the method as printed, and under the plant.
pub(super) struct RecoveryRuns {
    pub default: Runs,
    pub evaluation: (String, Runs),
    pub printed: Runs,
    pub plant: (String, Runs),
}

pub(super) fn borrow(r: &Runs) -> claims::Recovery<'_> {
    claims::Recovery { pushes: &r.0, holds: &r.1 }
}

/// Every study of [`RecoveryRuns`]: on `one` (the default recording), on the first evaluation
/// recording among `demos`, of the method as printed on `one` and under [`PLANT`] on the first
/// evaluation recording (`one` when there is none).
pub(super) fn recovery_studies(
    one: &Demonstration,
    demos: &[(String, Demonstration)],
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<RecoveryRuns, ExperimentError> {
    stage("pushes and holds");
    let default = recovery(one, &PsmConfig::scaption(), true, out, "")?;
    let evaluation = match first_evaluation(demos) {
        Some((name, demo)) => {
            stage(&format!("pushes and holds on {name}"));
            (name.clone(), recovery(demo, &PsmConfig::scaption(), true, out, "_evaluation")?)
        }
        None => (String::new(), (Vec::new(), Vec::new())),
    };
    stage("pushes and holds of the method as printed");
    let printed = recovery(one, &ablation::printed(), false, out, "_printed")?;
    stage(&format!("pushes and holds under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    let (name, held_out) = first_evaluation(demos).map_or(("the default recording", one), |(n, d)| (n.as_str(), d));
    let plant = (name.to_string(), recovery_under_plant(held_out, out)?);
    Ok(RecoveryRuns { default, evaluation, printed, plant })
}

/// The pushes and holds of the time-invariance claim on `demo` learned under `config`, written to
/// `perturbation{suffix}.csv` and `hold{suffix}.csv` under `out`; without `dmp`, the PSM's rows
/// only (a variant's gains, such as the printed d = 0, would leave the DMP's tracking undamped;
/// its controls are the default run's).
fn recovery(
    demo: &Demonstration,
    config: &PsmConfig,
    dmp: bool,
    out: &Path,
    suffix: &str,
) -> Result<Runs, ExperimentError> {
    let mut pushes = perturbation::perturbation(demo, config, &perturbation::FORCES_N, &RunOptions::default())?;
    let mut holds = hold::hold(demo, config, &hold::HOLD_S, &hold::AT)?;
    if !dmp {
        pushes.retain(|r| r.controller == Controller::Psm);
        holds.retain(|r| r.controller == hold::HoldController::Psm);
    }
    write(&out.join(format!("perturbation{suffix}.csv")), &perturbation::perturbation_csv(&pushes))?;
    write(&out.join(format!("hold{suffix}.csv")), &hold::hold_csv(&holds))?;
    Ok((pushes, holds))
}

/// The pushes and holds of the time-invariance claim on `demo` (the imitation preset, 0 kg) on
/// each of [`PLANT_DRAWS`] seeded draws of [`PLANT`], the PSM fitted and the DMP learned on the
/// controller's model; `plant/perturbation.csv` and `plant/hold.csv` under `out`.
fn recovery_under_plant(demo: &Demonstration, out: &Path) -> Result<Runs, ExperimentError> {
    let config = PsmConfig::scaption();
    let (mut pushes, mut holds) = (Vec::new(), Vec::new());
    for (trial, at) in super::plant_rigs(demo.arm)?.iter().enumerate() {
        let rig = || at(config.payload_kg);
        let opts = RunOptions::default();
        pushes.extend(perturbation::perturbation_on(demo, &config, &perturbation::FORCES_N, &opts, (&rig, trial))?);
        holds.extend(hold::hold_on(demo, &config, (&hold::HOLD_S, &hold::AT), &rig, trial)?);
    }
    write(&out.join("plant/perturbation.csv"), &perturbation::perturbation_csv(&pushes))?;
    write(&out.join("plant/hold.csv"), &hold::hold_csv(&holds))?;
    Ok((pushes, holds))
}
