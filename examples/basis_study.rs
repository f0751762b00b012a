//! The measurement behind the choice of the eigenbasis V (eq. 2; docs/psm.md, section 1): for
//! every scaption recording in data/ui-prmd and each basis, the frames dropped because q'_1 did
//! not advance, how many fits are solved, and the offline closed loop's RMS by time, started as
//! the harness starts the PSM (on its learned portrait, `Psm::start_state`).
//!
//! `cargo run --release --example basis_study`
use psm::correspondence::{correspond, Options};
use psm::demo::{corpus, recording};
use psm::phase_space::config::{Basis, PsmConfig};
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::policy::rollout::{rms_by_time, rollout};
use psm::Model;

fn main() -> Result<(), String> {
    let files = corpus::vicon_files(Some("m10")).map_err(|e| e.to_string())?;
    for basis in [Basis::Uncentred, Basis::AboutGoal, Basis::Centred] {
        let (mut dropped, mut frames, mut solved) = (0usize, 0usize, 0usize);
        let mut rms = Vec::new();
        for file in &files {
            let demo = recording::read(file, &Default::default()).map_err(|e| e.to_string())?;
            let model = Model::yumi(demo.arm).map_err(|e| e.to_string())?;
            let c = correspond(&model, &demo, &Options::default());
            let cfg = PsmConfig { basis, ..PsmConfig::scaption() };
            frames += c.q.len();
            let Ok((policy, report)) = fit(&model, &c.t, &c.q, &cfg) else { continue };
            solved += usize::from(report.status().is_solved());
            dropped += report.sub_movements.iter().map(|s| s.reversals).sum::<usize>();
            let (q0, qd0) = policy.start_state();
            let run = rollout(&policy, q0, qd0, 0.001, 3.0 * demo.duration(), None);
            rms.push(rms_by_time(&run, &c.t, &c.q));
        }
        rms.sort_by(f64::total_cmp);
        let median = rms.get(rms.len() / 2).copied().unwrap_or(f64::NAN);
        let worst = rms.last().copied().unwrap_or(f64::NAN);
        println!(
            "{basis:?}: solved {solved}/{}, frames dropped {dropped}/{frames} ({:.1}%), rollout RMS by time median {median:.4} rad, worst {worst:.4} rad",
            files.len(),
            100.0 * dropped as f64 / frames as f64
        );
    }
    Ok(())
}
