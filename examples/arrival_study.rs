//! The last sub-movement's PSTF about the arrival (docs/psm.md, "Arrival"): per recording at 0 kg,
//! the last cut points, phase speed there, and the phase jerk `k qd'_1` on each side of each.
//!
//! `cargo run --release --example arrival_study [-- --only NAME --set KEY=VALUE]`
use psm::correspondence::{correspond, Options};
use psm::demo::corpus::vicon_files;
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::Payload;

fn main() -> Result<(), String> {
    let mut cfg = PsmConfig::scaption();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let only = args.windows(2).find(|w| w[0] == "--only").map(|w| w[1].clone());
    for w in args.windows(2).filter(|w| w[0] == "--set") {
        let (k, v) = w[1].split_once('=').ok_or("--set KEY=VALUE")?;
        cfg = psm::sweep::grid::apply(&cfg, k, &serde_json::from_str(v).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    }
    for file in vicon_files(None).map_err(|e| e.to_string())? {
        let name = file.file_name().unwrap().to_string_lossy().to_string();
        if only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let demo = psm::demo::derive::derived_recording(&file, &Default::default(), None).map_err(|e| e.to_string())?;
        let rig = psm::closed_loop::Rig::yumi(demo.arm, Payload::new(0.0)).map_err(|e| e.to_string())?;
        let c = correspond(&rig.model, &demo, &Options::default());
        let Ok((policy, _)) = fit(&rig.model, &c.t, &c.q, &cfg) else { continue };
        let sm = policy.sub_movements.last().unwrap();
        let p = &sm.pstf;
        let n = p.cuts.len();
        let mut line = format!("{name}: range {:.3}", p.cuts[0].abs());
        for r in n.saturating_sub(4)..n - 1 {
            let x = p.cuts[r];
            let v = p.velocity(x);
            let before = if r > 0 { p.k[r - 1] * v } else { f64::NAN };
            let after = p.accel_slope(x + 1e-9 * x.abs()) * v;
            line += &format!(" | P{r} {:.3} v {:.2} a {:.2} j {:.0}->{:.0}", x, v, p.accel(x), before, after);
        }
        // The demonstration's phase over its last sub-movement: its largest |qddd'| (finite differences).
        let xs: Vec<f64> =
            (sm.frames.0..=sm.frames.1).map(|l| sm.transform.to_phase(&psm::robot::Vec7::from(c.q[l]))[0]).collect();
        let h = c.t[1] - c.t[0];
        let d = |v: &[f64]| v.windows(3).map(|w| (w[2] - w[0]) / (2.0 * h)).collect::<Vec<f64>>();
        let j = d(&d(&d(&xs)));
        let jmax = j.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // The largest phase jerk over the last segment, on 200 points up to the goal region.
        let (a, b) = (p.cuts[n - 2], -policy.gains.goal_region * p.cuts[0].abs());
        let jl = (0..=200)
            .map(|i| a + (b - a) * i as f64 / 200.0)
            .fold(0.0f64, |m, x| m.max((p.accel_slope(x) * p.velocity(x)).abs()));
        line += &format!(" | last-segment jerk max {jl:.0}");
        line += &format!(
            " | demo jerk max {jmax:.0}, last-segment {:.3}s",
            p.time_between(p.cuts[n - 2], -0.01 * p.cuts[0].abs())
        );
        println!("{line}");
    }
    Ok(())
}
