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
