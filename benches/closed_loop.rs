//! A whole closed-loop run in MuJoCo (PSM and DMP on
//! the real scaption repetition m10 s01 e01 at 1 kg: 4.61 s of motion + 3 s settling at 1 kHz),
//! whose real-time factor is simulated time over wall time. Figures: results/benchmarks.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::closed_loop::{run, DmpPolicy, PsmPolicy, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::dmp::{Dmp, DmpConfig};
use psm::robot::model::{Model, Payload};
use psm::phase_space::{fit::algorithm2::fit, config::PsmConfig, policy::rollout::demo_start};
use psm::demo::uiprmd::{read, ReadOptions};

fn bench(c: &mut Criterion) {
    let p = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let d = read(&p, &ReadOptions::default()).unwrap();
    let payload = Payload::new(1.0);
    let model = Model::yumi(d.arm).unwrap().with_payload(payload).unwrap();
    let cc = correspond(&model, &d, &Options::default());
    let q: Vec<Vec<f64>> = cc.q.iter().map(|r| r.to_vec()).collect();
    let (psm, _) = fit(&model, &cc.t, &cc.q, &PsmConfig::scaption().with_payload(1.0)).unwrap();
    let opts = RunOptions::default();
    let dmp = Dmp::fit(&cc.t, &q, DmpConfig::default());
    let simulated = d.duration() + opts.settle_s;
    eprintln!("simulated time per closed-loop run: {simulated:.2} s ({} steps)", (simulated / 0.001).round());

    let mut g = c.benchmark_group("closed_loop");
    g.sample_size(10);
    g.bench_function("closed loop in MuJoCo: PSM, whole run (7.6 s simulated)", |b| {
        b.iter(|| {
            let (q0, qd0) = psm.start_state();
            let mut pol = PsmPolicy { controller: psm.controller(), duration: d.duration() };
            black_box(run(&mut psm::closed_loop::Rig::yumi(d.arm, payload).unwrap(), &mut pol, &q0, &qd0, &opts).t.len())
        })
    });
    g.bench_function("closed loop in MuJoCo: DMP, whole run (7.6 s simulated)", |b| {
        let (q0, qd0) = demo_start(&cc.t, &cc.q);
        let reference = dmp.reproduce(0.001, dmp.tau + opts.settle_s + 0.01);
        b.iter(|| {
            let mut pol = DmpPolicy { reference: reference.clone(), dt: 0.001, gains: (100.0, 20.0), tau: dmp.tau };
            black_box(run(&mut psm::closed_loop::Rig::yumi(d.arm, payload).unwrap(), &mut pol, &q0, &qd0, &opts).t.len())
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(4)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
