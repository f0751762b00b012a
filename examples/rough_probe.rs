use psm::closed_loop::*; use psm::correspondence::*; use psm::model::*; use psm::phase_space::{*, phase::Vec7, rollout::demo_start}; use psm::synthetic::*;
fn main(){
  let d = HumanArm::default().demonstrate(Motion::Pour, Arm::Right).unwrap().low_passed(&Default::default()).unwrap();
  for mass in [0.0, 1.0] {
  let m = Model::yumi(Arm::Right).unwrap().with_payload(Payload::new(mass)).unwrap();
  let c = correspond(&m, &d, &Options::default());
  let (q0, qd0) = demo_start(&c.t, &c.q); let goal = Vec7::from(c.q[c.q.len()-1]);
  for r in [1e-8, 1e-6, 1e-5, 1e-4, 1e-3] {
    let cfg = config::PsmConfig { roughness: r, ..config::PsmConfig::pour() }.with_payload(mass);
    let t0 = std::time::Instant::now();
    let (psm, rep) = algorithm2::fit(&m, &c.t, &c.q, &cfg).unwrap();
    let ft = t0.elapsed().as_secs_f64();
    let c2: f64 = rep.sub_movements.iter().map(|s| s.terms.c2).sum();
    let mut p = PsmPolicy { controller: psm.controller(), duration: d.duration() };
    let rec = run(Arm::Right, Payload::new(mass), &mut p, &q0, &qd0, &RunOptions::default()).unwrap();
    let mt = metrics(&rec, &m, &c.t, &c.q, &goal, None);
    println!("{mass} kg roughness {r:e}: fit {ft:.1} s C2 {c2:.0}; MuJoCo mean|tau|^2 {:.1} sat {} goal {:?} final {:.2e} track {:.3}", mt.mean_sq_torque_norm, mt.saturations, mt.time_to_goal_s, mt.final_error_rad, mt.tracking_rms_rad);
  }}
}
