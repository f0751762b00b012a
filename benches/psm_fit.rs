//! Algorithm 2, whole fits on one core: a real scaption repetition (UI-PRMD m10 s01 e01, 162
//! frames, imitation preset) and synthetic milk pouring (721 frames, pour preset), plus the
//! pour preset on the real repetition, and the verdict on the repetition at 1 kg under the paper's
//! 16 N m (infeasible, decided by the spline problem with its constraint families named). The fit report's assembly/solve split and QP sizes are
//! printed once beside the timings. Figures: docs/psm.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::correspondence::{correspond, Options};
use psm::demo::recording::{read, ReadOptions};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::model::{Arm, Model};

fn bench(c: &mut Criterion) {
    let path = psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION);
    let demo = read(&path, &ReadOptions::default()).unwrap();
    let model = Model::yumi(demo.arm).unwrap();
    let real = correspond(&model, &demo, &Options::default());
    let pour_demo =
        HumanArm::default().demonstrate(Motion::Pour, Arm::Right).unwrap().low_passed(&Default::default()).unwrap();
    let right = Model::yumi(Arm::Right).unwrap();
    let pour = correspond(&right, &pour_demo, &Options::default());
    let cases = [
        ("scaption repetition, scaption preset", &model, &real, PsmConfig::scaption()),
        ("scaption repetition, pour preset", &model, &real, PsmConfig::pour()),
        ("synthetic pouring, pour preset", &right, &pour, PsmConfig::pour()),
    ];
    for (name, m, q, cfg) in &cases {
        let (_, r) = fit(m, &q.t, &q.q, cfg).unwrap();
        let sizes: Vec<_> = r
            .sub_movements
            .iter()
            .map(|s| (s.alternations.len(), s.alternations.last().map(|a| (a.pstf.size, a.spline.size))))
            .collect();
        eprintln!("{name}: {:.1} ms, assembly {:.0}%, Clarabel {:.0}%, (alternations, (PSTF QP, spline QP) sizes (vars, eq, ineq)) per sub-movement: {sizes:?}", r.seconds * 1e3, 100.0 * r.assembly_s / r.seconds, 100.0 * r.solve_s / r.seconds);
    }
    let mut g = c.benchmark_group("psm_fit");
    g.sample_size(10);
    for (name, m, q, cfg) in &cases {
        g.bench_function(*name, |b| b.iter(|| black_box(fit(m, &q.t, &q.q, cfg).unwrap().0.sub_movements.len())));
    }
    // The paper's 16 N m at 1 kg: not statically infeasible, so Algorithm 2 decides (docs/results.md).
    let loaded = Model::yumi(demo.arm).unwrap().with_payload(psm::robot::model::Payload::new(1.0)).unwrap();
    let loaded_q = correspond(&loaded, &demo, &Options::default());
    let limited = PsmConfig::scaption().with_flags(Some(1.0), Some(16.0)).unwrap();
    assert!(fit(&loaded, &loaded_q.t, &loaded_q.q, &limited).is_err(), "the 16 N m fit at 1 kg is expected infeasible");
    g.bench_function("scaption repetition at 1 kg under 16 N m, infeasible verdict", |b| {
        b.iter(|| black_box(fit(&loaded, &loaded_q.t, &loaded_q.q, &limited).is_err()))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
