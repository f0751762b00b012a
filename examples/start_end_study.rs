//! Where the PSM's sharpest torque changes are (docs/psm.md, "Entry"): for every recording at
//! 0 kg, the PSM and the DMP in the closed loop; per run the entry T_e and start speed, the largest
//! 20 ms torque change in the first 0.1 s and when, the largest anywhere and when (and on which
//! joint), the largest about the arrival and when (relative to the arrival), the DMP's largest
//! anywhere, the entry's planned change against the demonstration's, the demonstration's rest
//! before its first sub-movement, the by-time tracking, the first portrait's acceleration at its
//! start and its first two cut points.
//!
//! `cargo run --release --example start_end_study [-- --set KEY=VALUE ... --only NAME --derive KIND
//! --hand --dump]` (`--hand`: the hand mapping) (`--dump`: every 10 ms of each run, its sub-movement, phase, torques and commands).
use psm::closed_loop::{metrics, run, DmpPolicy, PsmPolicy, Record, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::corpus::{part_of, vicon_files};
use psm::dmp::{Dmp, DmpConfig};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::{Payload, Vec7};

/// The largest |tau_j(k) - tau_j(k - 20)| over k in a..=b: (change [N m], time [s], joint).
fn sharpest(rec: &Record, held: &[f64; 7], a: usize, b: usize) -> (f64, f64, usize) {
    let mut best = (0.0, 0.0, 0);
    for k in a..=b.min(rec.tau.len() - 1) {
        let before = if k < 20 { held } else { &rec.tau[k - 20] };
        for (j, (now, was)) in rec.tau[k].iter().zip(before).enumerate() {
            if (now - was).abs() > best.0 {
                best = ((now - was).abs(), rec.t[k], j + 1);
            }
        }
    }
    best
}

fn main() -> Result<(), String> {
    let mut cfg = PsmConfig::scaption();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let only = args.windows(2).find(|w| w[0] == "--only").map(|w| w[1].clone());
    let kind = match args.windows(2).find(|w| w[0] == "--derive") {
        Some(w) => Some(psm::demo::derive::parse_list(&[w[1].clone()]).map_err(|e| e.to_string())?[0]),
        None => None,
    };
    for w in args.windows(2).filter(|w| w[0] == "--set") {
        let (k, v) = w[1].split_once('=').ok_or("--set KEY=VALUE")?;
        cfg = psm::sweep::grid::apply(&cfg, k, &serde_json::from_str(v).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    }
    println!("recording,part,entry_s,v0,start_nm,start_t,any_nm,any_t,any_joint,end_nm,end_t_rel,dmp_any_nm,dmp_any_t,time_to_goal_ratio,entry_change_nm,demo_change_nm,start_frame_s,tracking_rad,a0,demo_speed_at_0.1s_over_0.1s,cut1,cut2");
    for file in vicon_files(None).map_err(|e| e.to_string())? {
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let demo = psm::demo::derive::derived_recording(&file, &Default::default(), kind).map_err(|e| e.to_string())?;
        let mut rig = Rig::yumi(demo.arm, Payload::new(0.0)).map_err(|e| e.to_string())?;
        let mapping = if args.iter().any(|a| a == "--hand") {
            psm::correspondence::Mapping::Hand
        } else {
            psm::correspondence::Mapping::Paper
        };
        let c = correspond(&rig.model, &demo, &Options { mapping, ..Options::default() });
        let goal = Vec7::from(c.q[c.q.len() - 1]);
        let (policy, report) = match fit(&rig.model, &c.t, &c.q, &cfg) {
            Ok(f) => f,
            Err(e) => {
                println!("{name},fit failed: {e}");
                continue;
            }
        };
        if args.iter().any(|a| a == "--subs") {
            for (k, sm) in policy.sub_movements.iter().enumerate() {
                println!(
                    "# sub {k}: frames {:?} ({:.2}-{:.2} s), pause {:.3} s, portrait {:.3} s, V_1 {:?}",
                    sm.frames,
                    c.t[sm.frames.0],
                    c.t[sm.frames.1],
                    sm.pause_s,
                    sm.pstf.time_between(sm.pstf.cuts[0], -policy.gains.goal_region * sm.pstf.cuts[0].abs()),
                    sm.transform.v.column(0).iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
                );
            }
        }
        let opts = RunOptions::default();
        let mut pol = PsmPolicy { controller: policy.controller(), duration: demo.duration() };
        let (q0, qd0) = policy.start_state();
        let rec = run(&mut rig, &mut pol, &q0, &qd0, &opts);
        let m = metrics(&rec, &rig.model, &c.t, &c.q, &goal, None);
        let mut data = psm::robot::Data::new(&rig.model);
        let g: [f64; 7] = psm::robot::rnea::gravity(&rig.model, &mut data, &rec.q[0]).unwrap().try_into().unwrap();
        let start = sharpest(&rec, &g, 0, 100);
        let any = sharpest(&rec, &g, 0, rec.t.len() - 1);
        let arr = m.arrival_s.unwrap_or(rec.t[rec.t.len() - 1]);
        let ka = (arr * 1000.0) as usize;
        let end = sharpest(&rec, &g, ka.saturating_sub(200), ka + 100);
        let q: Vec<Vec<f64>> = c.q.iter().map(|r| r.to_vec()).collect();
        let dmp = Dmp::fit(&c.t, &q, DmpConfig::default());
        let reference = dmp.rollout(&dmp.y0, &[0.0; 7], &dmp.goal, dmp.tau, 0.001, dmp.tau + 3.01);
        let mut dpol = DmpPolicy { reference, dt: 0.001, gains: (cfg.gains.p, cfg.gains.d), tau: dmp.tau };
        let mut drig = Rig::yumi(demo.arm, Payload::new(0.0)).map_err(|e| e.to_string())?;
        let drec = run(&mut drig, &mut dpol, &Vec7::from(c.q[0]), &Vec7::zeros(), &opts);
        let dany = sharpest(&drec, &g, 0, drec.t.len() - 1);
        if args.iter().any(|a| a == "--dump") {
            let mut ctl = policy.controller();
            for k in 1..rec.t.len() - 1 {
                let q = Vec7::from(rec.q[k]);
                let qd = (Vec7::from(rec.q[k + 1]) - Vec7::from(rec.q[k - 1])) / (2.0 * (rec.t[1] - rec.t[0]));
                ctl.command(rec.t[k], &q, &qd);
                let ph = ctl.phase(&q, &qd);
                if k % 10 == 0 {
                    println!(
                        "# {:.3} sub {} done {} x {:.4} xd {:.3} tau {:?} qdd {:?}",
                        rec.t[k],
                        ph.sub_movement,
                        ph.done,
                        ph.x,
                        ph.xd,
                        rec.tau[k].iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>(),
                        rec.qdd_des[k].iter().map(|v| (v * 10.0).round() / 10.0).collect::<Vec<_>>()
                    );
                }
            }
        }
        let ttg = m.time_to_goal_s.unwrap_or(f64::NAN) / m.demo_time_to_goal_s;
        println!(
            "{name},{:?},{:.3},{:.3},{:.2},{:.3},{:.2},{:.3},{},{:.2},{:.3},{:.2},{:.3},{ttg:.3},{:.2},{:.2},{:.3},{:.3},{:.2},{:.2},{:.3},{:.3}",
            part_of(&name),
            report.entry.as_ref().map_or(0.0, |e| e.seconds),
            report.entry.as_ref().map_or(0.0, |e| e.start_speed),
            start.0,
            start.1,
            any.0,
            any.1,
            any.2,
            end.0,
            end.1 - arr,
            dany.0,
            dany.1,
            report.entry.as_ref().map_or(0.0, |e| e.torque_change_nm),
            report.entry.as_ref().map_or(0.0, |e| e.demo_torque_change_nm),
            c.t[policy.sub_movements[0].frames.0] - c.t[0],
            m.tracking_rms_rad,
            policy.sub_movements[0].pstf.accel(policy.sub_movements[0].pstf.cuts[0]),
            {
                let s0 = &policy.sub_movements[0];
                let f = s0.frames.0;
                let x = |l: usize| s0.transform.to_phase(&Vec7::from(c.q[l]))[0];
                let h = c.t[1] - c.t[0];
                let l = f + (0.1 / h).round() as usize;
                (x(l + 1) - x(l - 1)) / (2.0 * h) / 0.1
            },
            policy.sub_movements[0].pstf.cuts[0],
            policy.sub_movements[0].pstf.cuts[1]
        );
    }
    Ok(())
}
