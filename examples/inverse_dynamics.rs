//! Torques for one state of the YuMi's right arm holding 1 kg: our RNEA with and without the
//! Coriolis terms (the paper's eq. 11), and MuJoCo's mj_inverse for the same state.
//!
//! `cargo run --release --example inverse_dynamics`
use psm::mujoco::sim::Sim;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::rnea::{rnea, Terms};
use psm::Data;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = Arm::Right;
    let payload = Payload::new(1.0);
    let model = Model::yumi(arm)?.with_payload(payload)?;
    let mut data = Data::new(&model);
    let q = psm::mujoco::mjcf::YUMI_HOME_RIGHT; // [rad], kinematic order joint_1, 2, 7, 3, 4, 5, 6
    let qd = [0.5, -0.4, 0.3, 0.8, -0.2, 0.6, 0.1]; // [rad/s]
    let qdd = [1.0, 2.0, -1.0, 0.5, 0.0, -2.0, 1.0]; // [rad/s^2]

    let full = rnea(&model, &mut data, &q, &qd, &qdd, Terms::FULL)?.to_vec();
    let eq11 = rnea(&model, &mut data, &q, &qd, &qdd, Terms::NO_VELOCITY)?.to_vec();
    let mut sim = Sim::yumi()?;
    sim.set_payload(arm, payload)?;
    sim.data.model_opt_mut().disableflags |= mujoco_rs::mujoco_c::mjtDisableBit::mjDSBL_CONSTRAINT as i32;
    let mj = sim.inverse(arm, &q, &qd, &qdd)?;

    println!("{:<16} {:>12} {:>12} {:>12}", "joint", "ours [N m]", "eq.11 [N m]", "MuJoCo [N m]");
    for (k, j) in model.joints.iter().enumerate() {
        println!("{:<16} {:>12.6} {:>12.6} {:>12.6}", j.name, full[k], eq11[k], mj[k]);
    }
    Ok(())
}
