use psm::correspondence::*; use psm::model::*; use psm::phase_space::*; use psm::synthetic::*;
fn main(){
  for motion in Motion::ALL { for preset in ["scaption", "pour"] {
    let d = HumanArm::default().demonstrate(motion, Arm::Right).unwrap();
    let m = Model::yumi(Arm::Right).unwrap();
    let c = correspond(&m, &d, &Options::default());
    let cfg = config::PsmConfig::preset(preset).unwrap();
    match algorithm2::fit(&m, &c.t, &c.q, &cfg) {
      Ok((psm, rep)) => {
        let (q0, qd0) = rollout::demo_start(&c.t, &c.q);
        let r = rollout::rollout(&psm, q0, qd0, 0.001, 3.0 * d.duration(), None);
        println!("{motion} {preset}: subs {} fit {:.0} ms {} goal {:?}/{:.2} rms {:.4} C2 {:.0}", rep.sub_movements.len(), rep.seconds*1e3, rep.status(), r.time_to_goal_s, d.duration(), rollout::rms_by_time(&r, &c.t, &c.q), rep.sub_movements.iter().map(|s| s.terms.c2).sum::<f64>());
      }
      Err(e) => println!("{motion} {preset}: {e}"),
    }
  }}
}
