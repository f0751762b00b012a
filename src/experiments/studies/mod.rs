//! The paper's studies over cases: every recording against the DMP ([`corpus_run`]), Table III
//! over a corpus ([`table3`]), the hand under both mappings ([`hand_error`]), the recordings against the limits of plausible marker data ([`marker_margins`]), the lowest feasible
//! torque limit ([`limits`]), eq. 11 against the full model at speed ([`coriolis_speed`]), the
//! method as printed against each repair ([`ablation`]), pushes ([`perturbation`]), the arm held still ([`hold`]), payload adaptation under a binding limit against the PSM not refitted ([`payload_refit`]), the imitation-
//! torque trade-off ([`tradeoff`]), the optimising claim on a recording against weight 0 and the DMP
//! ([`optimising`]), each claim's verdict ([`claims`]), Monte Carlo over a plant the
//! controller does not know ([`plant_trials`]) and one mismatch at a time ([`robustness`]);
//! [`stats`] means, medians and intervals.
//! Studies run cases and return typed rows and their tables as text; the commands write them
//! (only `tradeoff::write_csv` writes a file itself).
pub mod ablation;
pub mod claims;
pub mod coriolis_speed;
pub mod corpus_run;
pub mod hand_error;
pub mod hold;
pub mod limits;
pub mod marker_margins;
pub mod optimising;
pub mod payload_refit;
pub mod perturbation;
pub mod plant_trials;
pub mod robustness;
pub mod stats;
pub mod table3;
pub mod tradeoff;

/// A factory of rigs for one payload [kg] (MuJoCo and the controller's model, the committed model
/// or a draw of a plant), each call a fresh one.
pub type RigAt<'a> =
    &'a (dyn Fn(f64) -> Result<crate::closed_loop::Rig, crate::experiments::error::ExperimentError> + Sync);
