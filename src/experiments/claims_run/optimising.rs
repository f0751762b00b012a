//! The optimising claim's studies on recordings: the pour preset's weight against weight 0 and the
//! DMP on every evaluation recording (ours and the method as printed), and on the first of them
//! under the plant.
use std::path::Path;

use rayon::prelude::*;

use super::{first_evaluation, PLANT, PLANT_DRAWS};
use crate::closed_loop::{Rig, RunOptions};
use crate::demo::corpus::{part_of, Part};
use crate::demo::Demonstration;
use crate::experiments::error::{write_text as write, ExperimentError};
use crate::experiments::studies::optimising::{optimising_csv, optimising_on, OptimisingRow, PAYLOADS_KG};
use crate::experiments::studies::RigAt;
use crate::robot::Payload;

/// A study's name for its rows (in the claims' findings) and the rows.
pub(super) type Named = (String, Vec<OptimisingRow>);

/// The optimising study on every evaluation recording among `demos` on the committed model, ours
/// and the method as printed (`optimising.csv` under `out`), and on the first of them on
/// [`PLANT_DRAWS`] draws of [`PLANT`], ours (`plant/optimising.csv`).
pub(super) fn optimising_studies(
    demos: &[(String, Demonstration)],
    out: &Path,
    stage: &dyn Fn(&str),
) -> Result<(Named, Named), ExperimentError> {
    let opts = RunOptions::default();
    let held_out: Vec<&(String, Demonstration)> =
        demos.iter().filter(|(n, _)| part_of(n) == Part::Evaluation).collect();
    stage(&format!("the optimising claim on {} evaluation recordings", held_out.len()));
    let runs: Vec<Result<Vec<OptimisingRow>, ExperimentError>> = held_out
        .par_iter()
        .map(|(name, demo)| {
            let rig = |kg: f64| {
                Rig::yumi(demo.arm, Payload::new(kg)).map_err(|e| ExperimentError::run(name.clone(), e.to_string()))
            };
            optimising_on((name, demo), &PAYLOADS_KG, true, &opts, &[&rig])
        })
        .collect();
    let mut evaluation = Vec::new();
    for r in runs {
        evaluation.extend(r?);
    }
    write(&out.join("optimising.csv"), &optimising_csv(&evaluation))?;
    let on_evaluation = format!("on the {} evaluation recordings", held_out.len());
    let Some((name, demo)) = first_evaluation(demos) else {
        return Ok(((on_evaluation, evaluation), (String::new(), Vec::new())));
    };
    stage(&format!("the optimising claim on {name} under the `{PLANT}` plant ({PLANT_DRAWS} draws)"));
    let factories = super::plant_rigs(demo.arm)?;
    let rigs: Vec<RigAt> = factories.iter().map(|f| f.as_ref() as RigAt).collect();
    let rows = optimising_on((name, demo), &PAYLOADS_KG, false, &opts, &rigs)?;
    write(&out.join("plant/optimising.csv"), &optimising_csv(&rows))?;
    Ok(((on_evaluation, evaluation), (format!("on {name}, {PLANT_DRAWS} draws of the `{PLANT}` plant"), rows)))
}
