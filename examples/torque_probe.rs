use psm::correspondence::*; use psm::model::*; use psm::uiprmd; use psm::phase_space::*;
fn main(){
  let d = uiprmd::read("../shared/data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz".as_ref(), &Default::default()).unwrap();
  let m = Model::yumi(d.arm).unwrap().with_payload(Payload::new(1.0)).unwrap();
  let mut data = psm::Data::new(&m);
  let c = correspond(&m, &d, &Options::default());
  let mut mx = 0.0f64; let mut at = 0;
  for (l, q) in c.q.iter().enumerate() { let g = psm::rnea::gravity(&m, &mut data, q).unwrap(); let a = g.iter().fold(0.0f64, |a,b| a.max(b.abs())); if a > mx { mx = a; at = l; } }
  println!("max static gravity torque along the demo at 1 kg: {mx:.2} N m at frame {at}");
  let m0 = Model::yumi(d.arm).unwrap(); let mut d0 = psm::Data::new(&m0);
  let g0 = psm::rnea::gravity(&m0, &mut d0, &c.q[at]).unwrap().to_vec(); println!("at 0 kg there: {:?}", g0.iter().map(|v| (v*100.0).round()/100.0).collect::<Vec<_>>());
  for (name, cfg) in [("pour no-grad", { let mut c = config::PsmConfig::pour(); c.gravity_gradient = false; c }), ("pour C2 only", { let mut c = config::PsmConfig::pour(); c.weights.ws = [1.0, 0.0, 0.0]; c }), ("pour C3 only", { let mut c = config::PsmConfig::pour(); c.weights.ws = [0.0, 1.0, 0.0]; c })] {
     match algorithm2::fit(&m0, &c.t, &c.q, &cfg) { Ok((_, r)) => println!("{name}: ok {} {:.0} ms", r.status(), r.seconds*1e3), Err(e) => println!("{name}: {e}") }
  }
}
