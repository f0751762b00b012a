use psm::correspondence::*; use psm::model::*; use psm::uiprmd; use psm::phase_space::*;
fn main(){
  let f = std::env::args().nth(1).unwrap();
  let d = uiprmd::read(f.as_ref(), &Default::default()).unwrap();
  let m = Model::yumi(d.arm).unwrap();
  let c = correspond(&m, &d, &Options::default());
  let (psm, _) = algorithm2::fit(&m, &c.t, &c.q, &config::PsmConfig::scaption()).unwrap();
  let (q0, qd0) = rollout::demo_start(&c.t, &c.q);
  let mut ctl = psm.controller(); let (mut q, mut qd) = (q0, qd0);
  for k in 0..3000 { let a = ctl.command(&q, &qd); qd += a*0.001; q += qd*0.001; if k % 50 == 0 { let p = ctl.phase(&q,&qd); println!("t {:.2} sub {} x {:.4} xd {:.4} portrait {:.4} |a| {:.1} |q| {:.2}", k as f64*0.001, p.sub_movement, p.x, p.xd, p.portrait, a.norm(), q.norm()); } }
}
