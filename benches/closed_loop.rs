//! A whole closed-loop run in MuJoCo (PSM and DMP on the real scaption repetition m10 s01 e01 at
//! 1 kg, the motion then 3 s of settling at 1 kHz) against its physical limit measured in the
//! same run: a bare loop of as many `mj_step`s on the same rig, the run's recorded torques on
//! both arms replayed as the controls (the same motion, nothing of ours). The run's simulated time and
//! step count, from the run's own record, are written to
//! `target/criterion/closed_loop/simulated.json`, the ratios of interleaved triples (PSM run, DMP
//! run, bare loop) to `interleaved.json` beside it, for `cargo run --release --bin benchmarks`;
//! criterion times the three apart as well.
//! Figures: results/benchmarks.md.
mod common;

use std::time::Instant;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::closed_loop::{run, DmpPolicy, PsmPolicy, Rig, RunOptions};
use psm::phase_space::policy::rollout::demo_start;

/// Interleaved (PSM run, DMP run, bare loop) triples timed for the ratios.
const TRIPLES: usize = 15;

fn bench(c: &mut Criterion) {
    let common::ScaptionCase { demo: d, payload, t, q: cq, psm, dmp } = common::scaption_case(1.0);
    let opts = RunOptions::default();
    let mut rig = Rig::yumi(d.arm, payload).unwrap();
    let (q0, qd0) = psm.start_state();
    let psm_policy = || PsmPolicy { controller: psm.controller(), duration: d.duration() };
    // The run measured below, once: its record gives the simulated time and the controls.
    let rec = run(&mut rig, &mut psm_policy(), &q0, &qd0, &opts);
    let steps = rec.t.len() - 1;
    let simulated = rec.t[steps];
    eprintln!("simulated time per closed-loop run: {simulated:.3} s ({steps} steps)");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/criterion/closed_loop");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("simulated.json"), format!("{{\"simulated_s\": {simulated}, \"steps\": {steps}}}\n"))
        .unwrap();

    let (dq0, dqd0) = demo_start(&t, &cq);
    let reference = dmp.reproduce(0.001, dmp.tau + opts.settle_s + 0.01);
    let psm_run = |rig: &mut Rig| run(rig, &mut psm_policy(), &q0, &qd0, &opts).t.len();
    let dmp_run = |rig: &mut Rig| {
        let mut pol = DmpPolicy { reference: reference.clone(), dt: 0.001, gains: (100.0, 20.0), tau: dmp.tau };
        run(rig, &mut pol, &dq0, &dqd0, &opts).t.len()
    };
    let bare = |rig: &mut Rig| common::replay(rig, &rec, q0.as_slice(), qd0.as_slice());
    // The ratios from interleaved triples (PSM run, DMP run, bare loop), each triple on the same
    // state of the machine, as in benches/plant.rs.
    let timed = |f: &dyn Fn(&mut Rig) -> f64, rig: &mut Rig| {
        let t = Instant::now();
        black_box(f(rig));
        t.elapsed().as_secs_f64()
    };
    let (mut psm_ratios, mut dmp_ratios) = (Vec::new(), Vec::new());
    for _ in 0..TRIPLES {
        let p = timed(&|r| psm_run(r) as f64, &mut rig);
        let d = timed(&|r| dmp_run(r) as f64, &mut rig);
        let b = timed(&bare, &mut rig);
        psm_ratios.push(p / b);
        dmp_ratios.push(d / b);
    }
    let json = serde_json::json!({ "triples": TRIPLES, "psm_ratios": psm_ratios, "dmp_ratios": dmp_ratios });
    std::fs::write(dir.join("interleaved.json"), format!("{json}\n")).unwrap();

    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    g.bench_function("psm_run", |b| b.iter(|| black_box(psm_run(&mut rig))));
    g.bench_function("dmp_run", |b| b.iter(|| black_box(dmp_run(&mut rig))));
    g.bench_function("bare_mj_step_loop", |b| b.iter(|| black_box(bare(&mut rig))));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(4)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
