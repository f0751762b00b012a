//! Frames per second of both correspondence solvers on a real scaption repetition
//! (UI-PRMD m10 s01 e01, 162 frames at 100 Hz), one core: the whole repetition (the first
//! frame from x0 = 0, then warm starts), and the warm-started frames alone (each frame from the
//! previous frame's answer, the steady state of a long recording). Figures: docs/correspondence.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use psm::correspondence::{correspond, solve_fast, solve_paper, targets, Options, Solver};
use psm::demo::recording::{read, ReadOptions};
use psm::robot::model::Model;
use psm::Data;

fn bench(c: &mut Criterion) {
    let path = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let demo = read(&path, &ReadOptions::default()).unwrap();
    let model = Model::yumi(demo.arm).unwrap();
    let m = demo.len() as u64;
    let fast = Options::default();
    let paper = Options { solver: Solver::Paper, ..Default::default() };
    // The answers to warm start from.
    let q_fast = correspond(&model, &demo, &fast).q;
    let q_paper = correspond(&model, &demo, &paper).q;
    let tg = targets(&model, &demo);

    let mut g = c.benchmark_group("correspondence");
    g.throughput(Throughput::Elements(m));
    g.bench_function("fast: whole repetition", |b| {
        b.iter(|| black_box(correspond(&model, black_box(&demo), &fast).q.len()))
    });
    g.throughput(Throughput::Elements(m - 1));
    let mut data = Data::new(&model);
    g.bench_function("fast: warm-started frames", |b| {
        b.iter(|| {
            let mut it = 0;
            for l in 1..tg.len() {
                let mut q = q_fast[l - 1];
                it += solve_fast(&model, &mut data, &tg[l], &mut q, &fast).0;
            }
            black_box(it)
        })
    });
    g.sample_size(10);
    g.bench_function("paper: warm-started frames", |b| {
        b.iter(|| {
            let mut it = 0;
            for l in 1..tg.len() {
                let mut q = q_paper[l - 1];
                it += solve_paper(&model, &mut data, &tg[l], &mut q, &paper).0;
            }
            black_box(it)
        })
    });
    g.throughput(Throughput::Elements(m));
    g.bench_function("paper: whole repetition", |b| {
        b.iter(|| black_box(correspond(&model, black_box(&demo), &paper).q.len()))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(3)).sample_size(30);
    targets = bench
}
criterion_main!(benches);
