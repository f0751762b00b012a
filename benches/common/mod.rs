//! What the closed-loop benches start from: the default scaption repetition (m10 s01 e01) on the
//! robot at a payload, its PSM fitted with the imitation preset and its DMP learned, once.
use psm::correspondence::{correspond, Options};
use psm::demo::recording::{read, ReadOptions};
use psm::demo::Demonstration;
use psm::dmp::{Dmp, DmpConfig};
use psm::phase_space::policy::controller::Psm;
use psm::phase_space::{config::PsmConfig, fit::algorithm2::fit};
use psm::robot::model::{Model, Payload};

/// The case, learned.
pub struct ScaptionCase {
    /// The recording.
    pub demo: Demonstration,
    /// The payload.
    pub payload: Payload,
    /// The correspondence's time stamps [s].
    pub t: Vec<f64>,
    /// The correspondence's joint angles [rad], one row per time stamp.
    pub q: Vec<[f64; 7]>,
    /// The fitted PSM.
    pub psm: Psm,
    /// The learned DMP.
    pub dmp: Dmp,
}

/// The default scaption repetition at `kg` [kg], fitted and learned.
pub fn scaption_case(kg: f64) -> ScaptionCase {
    let path = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let demo = read(&path, &ReadOptions::default()).unwrap();
    let payload = Payload::new(kg);
    let model = Model::yumi(demo.arm).unwrap().with_payload(payload).unwrap();
    let cc = correspond(&model, &demo, &Options::default());
    let rows: Vec<Vec<f64>> = cc.q.iter().map(|r| r.to_vec()).collect();
    let (psm, _) = fit(&model, &cc.t, &cc.q, &PsmConfig::scaption().with_payload(kg)).unwrap();
    let dmp = Dmp::fit(&cc.t, &rows, DmpConfig::default());
    ScaptionCase { demo, payload, t: cc.t, q: cc.q, psm, dmp }
}

/// The physical limit of a closed-loop run: `rec`'s controls replayed on the rig from (q0, qd0)
/// by bare `mj_step`s, both arms' recorded torques (the moving arm's and the held arm's), so the
/// same motion with nothing of ours. Returns a coordinate of the end state (to be kept).
pub fn replay(rig: &mut psm::closed_loop::Rig, rec: &psm::closed_loop::Record, q0: &[f64], qd0: &[f64]) -> f64 {
    let (arm, other) = (rig.arm, rig.arm.other());
    rig.sim.data.reset_keyframe(0).unwrap();
    rig.sim.set_arm_state(arm, q0, qd0).unwrap();
    for (tau, hold) in rec.tau[..rec.t.len() - 1].iter().zip(&rec.other_tau) {
        rig.sim.set_arm_ctrl(arm, tau).unwrap();
        rig.sim.set_arm_ctrl(other, hold).unwrap();
        rig.sim.data.step();
    }
    rig.sim.data.qpos()[0]
}
