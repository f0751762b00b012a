//! The model checks `validate` prints, in its order: for each arm and payload (0, 1 kg) the
//! compiled MJCF against our model, FK, M, inverse dynamics against MuJoCo, CRBA against RNEA,
//! Jacobians against finite differences, gravity compensation; per arm the payload change and the
//! energy drift of RK4 and Euler.
use mujoco_rs::mujoco_c::mjtIntegrator;

use super::agreement::mjcf_agreement;
use super::checks::{self, tol, CheckResult};
use super::physics::{energy_drift, gravity_compensation_holds};
use crate::error::ModelError;
use crate::robot::model::{Arm, Model, Payload};

/// Every model check at `states` random states per check, arm and payload, seeded by `seed`.
pub fn model_checks(states: usize, seed: u64) -> Result<Vec<CheckResult>, ModelError> {
    let mut all = Vec::new();
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0] {
            all.extend(per_payload(arm, mass, states, seed)?);
        }
        all.push(checks::payload_change_vs_mujoco(arm, 1.0, states, seed + 6)?);
        all.extend(energy_checks(arm, seed + 7)?);
    }
    Ok(all)
}

fn per_payload(arm: Arm, mass: f64, n: usize, seed: u64) -> Result<Vec<CheckResult>, ModelError> {
    let p = Payload::new(mass);
    let (model, sim) = checks::setup(arm, p)?;
    // Agreement of names, order, axes, origins, limits, masses, COMs, inertias.
    let worst = mjcf_agreement(&sim, arm, &model, tol::MJCF_AGREEMENT)?;
    let mut all = vec![CheckResult {
        name: format!("URDF vs compiled MJCF ({arm}, {mass} kg)"),
        worst,
        tolerance: tol::MJCF_AGREEMENT,
        passed: true,
        samples: 1,
        unit: "SI, abs".into(),
        detail: "names, order, axes, origins, limits, motors, masses, COMs, inertias".into(),
        open: false,
    }];
    let seed = seed ^ (mass as u64) ^ ((arm == Arm::Left) as u64) << 8;
    all.push(checks::fk_vs_mujoco(arm, p, n, seed)?);
    all.push(checks::mass_matrix_vs_mujoco(arm, p, n, seed + 1)?);
    all.extend(checks::inverse_dynamics_vs_mujoco(arm, p, n, seed + 2)?);
    let m = Model::yumi(arm)?.with_payload(p).expect("valid");
    all.push(checks::crba_vs_rnea(&m, n, seed + 3));
    all.push(checks::jacobian_vs_finite_differences(&m, n / 10, seed + 4));
    all.push(gravity_compensation_holds(arm, p, 5, 2.0, seed + 5)?);
    Ok(all)
}

fn energy_checks(arm: Arm, seed: u64) -> Result<Vec<CheckResult>, ModelError> {
    let mut all = Vec::new();
    for (name, integrator, min_order) in [
        ("RK4", mjtIntegrator::mjINT_RK4, tol::ENERGY_ORDER_RK4),
        ("Euler", mjtIntegrator::mjINT_EULER, tol::ENERGY_ORDER_EULER),
    ] {
        let d = energy_drift(arm, Payload::new(1.0), integrator, 5, 1.0, seed)?;
        // Reported as the shortfall of the observed order below the accepted one.
        all.push(CheckResult {
            name: format!("energy drift, free fall 1 s, {name} ({arm}, 1 kg): order {:.2}", d.order),
            worst: (min_order - d.order).max(0.0),
            tolerance: 0.0,
            passed: d.order >= min_order,
            samples: 5,
            unit: "order shortfall".into(),
            detail: format!("relative drift {:.2e} at 1 ms, {:.2e} at 0.5 ms", d.drift, d.drift_half_step),
            open: false,
        });
    }
    Ok(all)
}
