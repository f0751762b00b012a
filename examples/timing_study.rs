//! Where the PSM's timing departs from the demonstration's (docs/psm.md, "Timing"): for every
//! tuning recording (data/ui-prmd/README.md), the imitation preset's fit, and per sub-movement the
//! demonstrated time against the learned portrait's (`integral dx / sqrt(2 E_1(x))`) over the
//! first segment, the middle segments and the last, and the pauses; the totals against the
//! demonstration's duration.
//!
//! `cargo run --release --example timing_study [-- --set KEY=VALUE ... --detail NAME --hand --derive KIND]`
//! (`--detail`: every segment of the recordings whose name contains NAME; `--hand`: the hand
//! mapping; `--derive`: one derived kind of each recording, data/ui-prmd/README.md).
use psm::correspondence::{correspond, Mapping, Options};
use psm::demo::corpus::{part_of, vicon_files, Part};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::Model;

fn main() -> Result<(), String> {
    let mut cfg = PsmConfig::scaption();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let detail = args.windows(2).find(|w| w[0] == "--detail").map(|w| w[1].clone());
    let kind = match args.windows(2).find(|w| w[0] == "--derive") {
        Some(w) => Some(psm::demo::derive::parse_list(&[w[1].clone()]).map_err(|e| e.to_string())?[0]),
        None => None,
    };
    for w in args.windows(2).filter(|w| w[0] == "--set") {
        let (k, v) = w[1].split_once('=').ok_or("--set KEY=VALUE")?;
        cfg = psm::sweep::grid::apply(&cfg, k, &serde_json::from_str(v).map_err(|e| e.to_string())?)
            .map_err(|e| e.to_string())?;
    }
    // The tuning part; with `--detail NAME`, the recordings whose name contains NAME, of either part.
    let files: Vec<_> = vicon_files(None)
        .map_err(|e| e.to_string())?
        .into_iter()
        .filter(|f| match &detail {
            Some(d) => f.to_string_lossy().contains(d.as_str()),
            None => part_of(&f.to_string_lossy()) == Part::Tuning,
        })
        .collect();
    println!(
        "recording,sub,demo_first_s,psm_first_s,demo_middle_s,psm_middle_s,demo_last_s,psm_last_s,pause_s,dropped_s"
    );
    let (mut ratios, mut parts) = (Vec::new(), [0.0f64; 6]);
    for file in &files {
        let demo = psm::demo::derive::derived_recording(file, &Default::default(), kind).map_err(|e| e.to_string())?;
        let model = Model::yumi(demo.arm).map_err(|e| e.to_string())?;
        let mapping = if args.iter().any(|a| a == "--hand") { Mapping::Hand } else { Mapping::Paper };
        let c = correspond(&model, &demo, &Options { mapping, ..Options::default() });
        let (policy, report) = fit(&model, &c.t, &c.q, &cfg).map_err(|e| e.to_string())?;
        if let (Some(e), true) = (&report.entry, detail.is_some()) {
            println!(
                "#   entry: T_e {:.3} s, lag {:.3} s, torque change {:.2} N m (demonstration's {:.2})",
                e.seconds, e.lag_s, e.torque_change_nm, e.demo_torque_change_nm
            );
        }
        let mut total = 0.0;
        for (k, s) in policy.sub_movements.iter().enumerate() {
            let cuts = &s.pstf.cuts;
            let (p1, p2, pl) = (cuts[0], cuts[1], cuts[cuts.len() - 2]);
            let end = -policy.gains.goal_region * p1.abs();
            // The demonstrated time at which the phase first reaches x (the sub-movement's frames).
            let (a, b) = s.frames;
            let xs: Vec<f64> = (a..=b).map(|l| s.transform.to_phase(&psm::robot::Vec7::from(c.q[l]))[0]).collect();
            let t_at = |x: f64| -> f64 { xs.iter().position(|&v| v >= x).map_or(c.t[b], |i| c.t[a + i]) - c.t[a] };
            let t_end = c.t[b] - c.t[a];
            let demo_t = [t_at(p2) - t_at(p1), t_at(pl) - t_at(p2), t_at(end) - t_at(pl)];
            let psm_t = [s.pstf.time_between(p1, p2), s.pstf.time_between(p2, pl), s.pstf.time_between(pl, end)];
            let span = t_end - t_at(end);
            if detail.as_ref().is_some_and(|d| file.to_string_lossy().contains(d.as_str())) {
                for j in 0..cuts.len() - 1 {
                    let b = if j + 2 == cuts.len() { end } else { cuts[j + 1] };
                    println!(
                        "#   segment {j}: q'_1 {:.3}..{:.3}: demonstration {:.3} s, portrait {:.3} s, E_1(P_j) {:.4}",
                        cuts[j],
                        b,
                        t_at(b) - t_at(cuts[j]),
                        s.pstf.time_between(cuts[j], b),
                        s.pstf.energy(cuts[j])
                    );
                }
            }
            for i in 0..3 {
                parts[2 * i] += demo_t[i];
                parts[2 * i + 1] += psm_t[i];
            }
            total += psm_t.iter().sum::<f64>() + s.pause_s;
            let name = file.file_name().unwrap().to_string_lossy();
            println!(
                "{name},{k},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{span:.3}",
                demo_t[0], psm_t[0], demo_t[1], psm_t[1], demo_t[2], psm_t[2], s.pause_s
            );
        }
        ratios.push(total / demo.duration());
        println!(
            "# {}: portrait {total:.3} s of {:.3} s ({:.3})",
            file.file_name().unwrap().to_string_lossy(),
            demo.duration(),
            total / demo.duration()
        );
    }
    ratios.sort_by(f64::total_cmp);
    println!(
        "# portrait time / demonstration: least {:.3}, median {:.3}, most {:.3}",
        ratios[0],
        ratios[ratios.len() / 2],
        ratios[ratios.len() - 1]
    );
    println!("# summed over every sub-movement [s]: first segment demo {:.2} psm {:.2}; middle demo {:.2} psm {:.2}; last demo {:.2} psm {:.2}", parts[0], parts[1], parts[2], parts[3], parts[4], parts[5]);
    Ok(())
}
