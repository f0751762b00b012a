//! The Monte Carlo of a plant at MuJoCo's speed: one case (the real scaption repetition m10 s01
//! e01 at 1 kg), PSM fitted and DMP learned once on the controller's model, then run on
//! [`DRAWS`] draws of the `yumi` plant as `validate --plant` runs them (each draw its own rigs,
//! built from the draw; PSM and DMP each closed-loop on its own), against its physical limit in
//! the same run: as many bare `mj_step` loops on the same drawn rigs, each run's recorded torques
//! on both arms replayed as the controls (the same motions, nothing of ours). The ratio is taken from
//! interleaved pairs and written to `target/criterion/plant/interleaved.json` for `cargo run
//! --release --bin benchmarks`; criterion times both apart as well. Figures: results/benchmarks.md.
use std::time::Instant;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::closed_loop::{run, DmpPolicy, Plant, PsmPolicy, Rig, RunOptions};
use psm::phase_space::policy::rollout::demo_start;

mod common;

/// Draws per iteration.
const DRAWS: usize = 8;
/// The plant's seed (`validate`'s default).
const SEED: u64 = 0;
/// Interleaved (draws, bare loops) pairs timed for the ratio.
const PAIRS: usize = 9;

fn bench(c: &mut Criterion) {
    // Once per case: the fit and the DMP, on the controller's model.
    let common::ScaptionCase { demo: d, payload, t, q: cq, psm, dmp } = common::scaption_case(1.0);
    let opts = RunOptions::default();
    let reference = dmp.reproduce(0.001, dmp.tau + opts.settle_s + 0.01);
    let dmp_policy = || DmpPolicy { reference: reference.clone(), dt: 0.001, gains: (100.0, 20.0), tau: dmp.tau };
    let psm_policy = || PsmPolicy { controller: psm.controller(), duration: d.duration() };
    let (q0, qd0) = psm.start_state();
    let (dq0, dqd0) = demo_start(&t, &cq);
    let plant = Plant::yumi();
    let draws: Vec<_> = (0..DRAWS).map(|k| plant.draw(SEED, k)).collect();
    let rig = |k: usize| Rig::drawn(d.arm, payload, None, &draws[k]).unwrap();
    // Each draw: a rig per controller and its run, as the plant study does.
    let draw_runs = || {
        (0..DRAWS)
            .map(|k| {
                let psm_rec = run(&mut rig(k), &mut psm_policy(), &q0, &qd0, &opts);
                let dmp_rec = run(&mut rig(k), &mut dmp_policy(), &dq0, &dqd0, &opts);
                (psm_rec, dmp_rec)
            })
            .collect::<Vec<_>>()
    };
    // The baseline's controls: the runs' own torques on both arms, on rigs of the same draws.
    let recorded = draw_runs();
    let steps: usize = recorded.iter().map(|(a, b)| a.t.len() + b.t.len() - 2).sum();
    eprintln!("plant/draws: {DRAWS} draws, {steps} steps in all");
    let mut rigs: Vec<Rig> = (0..DRAWS).map(rig).collect();
    let mut bare = || {
        for (rig, (psm_rec, dmp_rec)) in rigs.iter_mut().zip(&recorded) {
            black_box(common::replay(rig, psm_rec, q0.as_slice(), qd0.as_slice()));
            black_box(common::replay(rig, dmp_rec, dq0.as_slice(), dqd0.as_slice()));
        }
    };

    // The ratio from interleaved pairs (the draws, then the bare loops, PAIRS times): each pair
    // sees the same state of the machine, so a slow spell of a shared machine does not fall on
    // one side only, as it can between criterion's two measurements below.
    let ratios: Vec<f64> = (0..PAIRS)
        .map(|_| {
            let t = Instant::now();
            black_box(draw_runs().len());
            let draws_s = t.elapsed().as_secs_f64();
            let t = Instant::now();
            bare();
            draws_s / t.elapsed().as_secs_f64()
        })
        .collect();
    let mut sorted = ratios.clone();
    sorted.sort_by(f64::total_cmp);
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion/plant");
    std::fs::create_dir_all(&dir).unwrap();
    let json = serde_json::json!({ "pairs": PAIRS, "draws": DRAWS, "steps": steps, "median_ratio": sorted[PAIRS / 2], "ratios": ratios });
    std::fs::write(dir.join("interleaved.json"), format!("{json}\n")).unwrap();
    eprintln!("plant/draws against its bare loops, {PAIRS} interleaved pairs: median ratio {:.3}", sorted[PAIRS / 2]);

    let mut g = c.benchmark_group("plant");
    g.sample_size(10);
    g.bench_function("draws", |b| b.iter(|| black_box(draw_runs().len())));
    g.bench_function("bare_mj_step_loops", |b| b.iter(&mut bare));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(8));
    targets = bench
}
criterion_main!(benches);
