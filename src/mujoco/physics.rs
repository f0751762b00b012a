//! Checks of MuJoCo's physics itself on the YuMi, with our model as the reference: energy
//! conservation in free fall (the drift must shrink at the integrator's order) and gravity
//! compensation by our g(q).
use mujoco_rs::mujoco_c::{mjtEnableBit, mjtIntegrator};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::checks::{random_state, setup, tol, CheckResult};
use crate::error::ModelError;
use crate::robot::data::Data;
use crate::robot::model::{Arm, Payload};
use crate::robot::rnea::gravity;

/// Energy drift of one integrator: the worst drift at the model's timestep and at half of it,
/// and the order of convergence that the two show.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyDrift {
    /// Worst |E(t) - E(0)| over the largest kinetic energy, at the model's timestep.
    pub drift: f64,
    /// The same at half the timestep.
    pub drift_half_step: f64,
    /// log2(drift / drift_half_step): 4 for RK4, about 1 for Euler.
    pub order: f64,
}

/// MuJoCo alone, zero torque, no damping, no constraints: total energy over `seconds` from
/// random rest poses, with `integrator`, at the model's timestep and at half of it. Energy is
/// conserved by the physics, so what drifts is the integrator's error, which must shrink at the
/// integrator's order when the step is halved.
pub fn energy_drift(
    arm: Arm,
    payload: Payload,
    integrator: mjtIntegrator,
    runs: usize,
    seconds: f64,
    seed: u64,
) -> Result<EnergyDrift, ModelError> {
    let (model, mut sim) = setup(arm, payload)?;
    sim.data.model_opt_mut().integrator = integrator as i32;
    sim.data.model_opt_mut().enableflags |= mjtEnableBit::mjENBL_ENERGY as i32;
    let dt = sim.model().opt().timestep;
    let mut worst = [0.0f64; 2];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let starts: Vec<Vec<f64>> = (0..runs).map(|_| random_state(&model, &mut rng).0).collect();
    for (k, step) in [dt, dt / 2.0].into_iter().enumerate() {
        sim.data.model_opt_mut().timestep = step;
        let steps = (seconds / step).round() as usize;
        for q in &starts {
            sim.data.reset();
            sim.set_arm_state(arm, q, &[0.0; 7]).expect("sized");
            sim.set_arm_ctrl(arm, &[0.0; 7]).expect("sized");
            sim.data.forward();
            let e0 = sim.data.energy()[0] + sim.data.energy()[1];
            let (mut drift, mut kmax) = (0.0f64, 0.0f64);
            for _ in 0..steps {
                sim.data.step();
                // After mj_step, mjData's energy belongs to the last RK stage evaluated (or, for
                // Euler, to the state before the step): evaluate it at the state reached.
                sim.data.forward();
                let e = sim.data.energy();
                drift = drift.max((e[0] + e[1] - e0).abs());
                kmax = kmax.max(e[1]);
            }
            worst[k] = worst[k].max(drift / kmax.max(1e-12));
        }
    }
    Ok(EnergyDrift { drift: worst[0], drift_half_step: worst[1], order: (worst[0] / worst[1]).log2() })
}

/// MuJoCo with the motors applying our g(q) at every step, from random rest poses: the arm
/// must stay where it is. Worst joint motion [rad] over `seconds`.
pub fn gravity_compensation_holds(
    arm: Arm,
    payload: Payload,
    runs: usize,
    seconds: f64,
    seed: u64,
) -> Result<CheckResult, ModelError> {
    let (model, mut sim) = setup(arm, payload)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let steps = (seconds / sim.model().opt().timestep).round() as usize;
    let mut worst = 0.0f64;
    for _ in 0..runs {
        sim.data.reset();
        let (q0, _, _) = random_state(&model, &mut rng);
        sim.set_arm_state(arm, &q0, &[0.0; 7]).expect("sized");
        // The other arm is left unactuated: the YuMi's base is fixed, so it does not act on this one.
        for _ in 0..steps {
            let q = sim.arm_q(arm);
            let g = gravity(&model, &mut data, &q).expect("sized").to_vec();
            sim.set_arm_ctrl(arm, &g).expect("sized");
            sim.data.step();
        }
        let q = sim.arm_q(arm);
        worst = worst.max(q.iter().zip(&q0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    Ok(CheckResult::new(
        &format!("gravity compensation by our g(q) holds in MuJoCo {seconds} s ({arm}, {} kg)", payload.mass),
        worst,
        tol::GRAVITY_HOLD,
        runs,
        "rad",
        String::new(),
    ))
}
