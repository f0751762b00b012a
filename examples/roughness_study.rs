//! The measurement behind the roughness weight of a fit without imitation (docs/psm.md, section
//! 5): synthetic pouring at 0 and 1 kg, fitted with the torque-only weights the pour preset had
//! before it imitated (C4 = 0, no smoothing) at several roughness weights, each PSM run in MuJoCo
//! from its own start (`Psm::start_state`, as the harness runs it).
//!
//! `cargo run --release --example roughness_study`
use psm::closed_loop::{metrics, run, PsmPolicy, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::phase_space::config::{PsmConfig, Weights};
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::Vec7;
use psm::{Arm, Payload};

fn main() -> Result<(), String> {
    let demo = HumanArm::default()
        .demonstrate(Motion::Pour, Arm::Right)
        .and_then(|d| d.low_passed(&Default::default()))
        .map_err(|e| e.to_string())?;
    for mass in [0.0, 1.0] {
        let mut rig = Rig::yumi(Arm::Right, Payload::new(mass)).map_err(|e| e.to_string())?;
        let c = correspond(&rig.model, &demo, &Options::default());
        let goal = Vec7::from(c.q[c.q.len() - 1]);
        for roughness in [1e-8, 1e-6, 1e-5, 1e-4, 1e-3] {
            let torque_only = Weights { wp: [1.0, 1e-4, 1e-3], ws: [1.0, 10.0, 0.0] };
            let cfg = PsmConfig { roughness, weights: torque_only, smoothing_hz: None, ..PsmConfig::pour() }
                .with_payload(mass);
            let started = std::time::Instant::now();
            let (policy, report) = fit(&rig.model, &c.t, &c.q, &cfg).map_err(|e| e.to_string())?;
            let fit_s = started.elapsed().as_secs_f64();
            let c2: f64 = report.sub_movements.iter().map(|s| s.terms.c2).sum();
            let mut controller = PsmPolicy { controller: policy.controller(), duration: demo.duration() };
            let (q0, qd0) = policy.start_state();
            let rec = run(&mut rig, &mut controller, &q0, &qd0, &RunOptions::default());
            let m = metrics(&rec, &rig.model, &c.t, &c.q, &goal, None);
            println!(
                "{mass} kg, roughness {roughness:e}: fit {fit_s:.1} s, C2 {c2:.0}; MuJoCo mean ||tau||^2 {:.1}, saturations {}, time to goal {:?}, final error {:.2e} rad, tracking RMS {:.3} rad",
                m.mean_sq_torque_norm, m.saturations, m.time_to_goal_s, m.final_error_rad, m.tracking_rms_rad
            );
        }
    }
    Ok(())
}
