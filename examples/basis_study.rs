//! Measures which eigenbasis V (eq. 2) suits real demonstrations: for every scaption recording in data/ui-prmd,
//! the frames dropped because q'_1 did not advance, fit status and offline closed-loop RMS.
use psm::correspondence::*; use psm::model::*; use psm::uiprmd; use psm::phase_space::{config::*, *};
fn main(){
  let files = psm::corpus::vicon_files(Some("m10")).unwrap();
  for basis in [Basis::Uncentred, Basis::AboutGoal, Basis::Centred] {
    let (mut dropped, mut frames, mut ok, mut rms, mut worst) = (0usize, 0usize, 0usize, Vec::new(), 0.0f64);
    for f in &files {
      let d = uiprmd::read(f, &Default::default()).unwrap();
      let m = Model::yumi(d.arm).unwrap();
      let c = correspond(&m, &d, &Options::default());
      let cfg = PsmConfig { basis, ..PsmConfig::scaption() };
      frames += c.q.len();
      if let Ok((psm, rep)) = algorithm2::fit(&m, &c.t, &c.q, &cfg) {
        if rep.status() == "Solved" { ok += 1; }
        dropped += rep.sub_movements.iter().map(|s| s.reversals).sum::<usize>();
        let (q0, qd0) = rollout::demo_start(&c.t, &c.q);
        let r = rollout::rollout(&psm, q0, qd0, 0.001, 3.0 * d.duration(), None);
        let e = rollout::rms_by_time(&r, &c.t, &c.q); worst = worst.max(e); rms.push(e);
      }
    }
    rms.sort_by(f64::total_cmp);
    println!("{basis:?}: solved {ok}/{}, frames dropped {dropped}/{frames} ({:.1}%), rollout RMS by time median {:.4} rad, worst {:.4} rad", files.len(), 100.0*dropped as f64/frames as f64, rms[rms.len()/2], worst);
  }
}
