use psm::correspondence::*; use psm::model::*; use psm::uiprmd; use psm::phase_space::*;
fn main(){
  let path = std::env::args().nth(1).unwrap();
  let preset = std::env::args().nth(2).unwrap_or("scaption".into());
  let lim: Option<f64> = std::env::args().nth(3).map(|s| s.parse().unwrap());
  let mass: f64 = std::env::args().nth(4).map(|s| s.parse().unwrap()).unwrap_or(0.0);
  let d = uiprmd::read(path.as_ref(), &Default::default()).unwrap();
  let m = Model::yumi(d.arm).unwrap().with_payload(Payload::new(mass)).unwrap();
  let c = correspond(&m, &d, &Options::default());
  let cfg = config::PsmConfig::preset(&preset).unwrap().with_payload(mass).with_torque_limit(lim);
  let t0 = std::time::Instant::now();
  match algorithm2::fit(&m, &c.t, &c.q, &cfg) {
    Ok((psm, rep)) => {
      println!("fit {:.1} ms (assembly {:.1} solve {:.1}) status {}", t0.elapsed().as_secs_f64()*1e3, rep.assembly_s*1e3, rep.solve_s*1e3, rep.status());
      for s in &rep.sub_movements {
        println!(" sub {:?} rev {} depth {:.4} cuts {} alts {} terms {:?}", s.frames, s.reversals, s.reversal_depth, s.cut_points, s.alternations.len(), s.terms);
        println!("   ver {:?}", s.verification);
        for a in &s.alternations { println!("   alt {} change {:.2e} worst {:.2e} {:?} p {} {} it s {} {} it size {:?}", a.index, a.change, a.worst_violation, a.violation_family, a.pstf.status, a.pstf.iterations, a.spline.status, a.spline.iterations, a.spline.size); }
      }
      let (q0, qd0) = rollout::demo_start(&c.t, &c.q);
      let r = rollout::rollout(&psm, q0, qd0, 0.001, 3.0 * d.duration(), None);
      let rms = rollout::rms_by_time(&r, &c.t, &c.q);
      println!("rollout: time to goal {:?} (demo {:.2}), final err {:.2e}, rms by time {:.4} rad", r.time_to_goal_s, d.duration(), r.final_error_rad, rms);
    }
    Err(e) => println!("error: {e}"),
  }
}
#[allow(dead_code)]
fn trace(psm: &psm::phase_space::controller::Psm, q0: [f64;7]) {
  let mut c = psm.controller(); let (mut q, mut qd) = (nalgebra::SVector::<f64,7>::from(q0), nalgebra::SVector::<f64,7>::zeros());
  for k in 0..4000 { let a = c.command(&q, &qd); qd += a*0.001; q += qd*0.001; if k % 100 == 0 { let p = c.phase(&q,&qd); println!("t {:.1} sub {} x {:.4} xd {:.4} portrait {:.4} done {}", k as f64*0.001, p.sub_movement, p.x, p.xd, p.portrait, p.done); } }
}
