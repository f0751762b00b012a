//! Sweep throughput: a 4-case payload sweep (real scaption repetition, imitation preset, 0 to
//! 1.5 kg) run whole on 1 and on 2 threads, from an empty output directory each time (a resumed
//! sweep would skip its cases). Goal: >= 1.8x faster on 2 cores than on 1.
//! Figures: results/benchmarks.md.
use criterion::{criterion_group, criterion_main, Criterion};
use psm::demo::recording::{read, ReadOptions};
use psm::phase_space::config::PsmConfig;
use psm::sweep::{demo_sha256, parse_set, run, Spec};

fn bench(c: &mut Criterion) {
    let p = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let d = read(&p, &ReadOptions::default()).unwrap();
    let base = PsmConfig::scaption();
    let axes = vec![parse_set("payload_kg=0:1.5:0.5", &base).unwrap()];
    let spec = Spec {
        motion: "scaption".into(),
        demo_name: "m10_s01_e01".into(),
        demo_sha256: demo_sha256(&d),
        arm: d.arm.to_string(),
        base,
        axes,
        settle_s: 3.0,
        task: None,
    };
    let out = std::env::temp_dir().join(format!("psm-sweep-bench-{}", std::process::id()));
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    for threads in [1, 2] {
        g.bench_function(format!("4-case payload sweep, {threads} thread(s)"), |b| {
            b.iter(|| {
                let _ = std::fs::remove_dir_all(&out);
                run(&spec, &d, &out, threads, (0, 1)).unwrap().ran
            })
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(8));
    targets = bench
}
criterion_main!(benches);
