//! The DMP baseline (the benchmark workload): fit (7 joints, 50 basis functions) and rollout (tau +
//! 3 s at 1 ms, the closed loop's reference) on the Q of the real scaption repetition m10 s01 e01,
//! the same Q and grid the movement_primitives anchor is timed on. Figures: results/benchmarks.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::correspondence::{correspond, Options};
use psm::demo::recording::{read, ReadOptions};
use psm::dmp::{Dmp, DmpConfig};
use psm::robot::model::Model;

/// The settling time after tau that the closed loop runs the DMP for [s].
const SETTLE_S: f64 = 3.0;

fn bench(c: &mut Criterion) {
    let d = read(&psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let cc = correspond(&model, &d, &Options::default());
    let q: Vec<Vec<f64>> = cc.q.iter().map(|r| r.to_vec()).collect();
    let dmp = Dmp::fit(&cc.t, &q, DmpConfig::default());
    let steps = ((dmp.tau + SETTLE_S) / 0.001).round() as usize;
    eprintln!(
        "dmp: {} frames, {} joints, rollout {:.3} s at 1 ms ({steps} steps)",
        q.len(),
        q[0].len(),
        dmp.tau + SETTLE_S
    );
    let mut g = c.benchmark_group("dmp");
    g.bench_function("fit", |b| b.iter(|| black_box(Dmp::fit(&cc.t, black_box(&q), DmpConfig::default()).tau)));
    g.bench_function("rollout", |b| b.iter(|| black_box(dmp.reproduce(0.001, black_box(dmp.tau + SETTLE_S)).len())));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
