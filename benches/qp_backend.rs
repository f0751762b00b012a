//! Clarabel's two LDL^T backends on the learner's QPs: the pour preset's
//! spline problem and PSTF problem of the real scaption repetition m10 s01 e01's first
//! sub-movement (zero splines, the flat PSTF; the PSTF problem with eq. 23 at every point of its
//! grid, which the fit imposes lazily), solved with
//! QDLDL (the default) and with faer's sparse LDL^T, a new solver each time as the first
//! alternation builds it. Figures: results/benchmarks.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::correspondence::{correspond, Options};
use psm::demo::recording::{read, ReadOptions};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::problem::{pstf_problem, spline_problem, Active, PstfRows};
use psm::phase_space::fit::qp::Ldl;
use psm::phase_space::fit::sub_demo::SubDemo;
use psm::phase_space::policy::phase::split;
use psm::phase_space::policy::pstf::Pstf;
use psm::phase_space::policy::spline::Splines;
use psm::robot::model::Model;

use psm::phase_space::policy::phase::RADIANS;

fn bench(c: &mut Criterion) {
    let demo = read(&psm::demo::corpus::vicon(psm::demo::corpus::DEFAULT_SCAPTION), &ReadOptions::default()).unwrap();
    let model = Model::yumi(demo.arm).unwrap();
    let q = correspond(&model, &demo, &Options::default());
    let cfg = PsmConfig::pour();
    let sub = SubDemo::new(&q.t, &q.q, split(&q.q, cfg.reversal_fraction, &RADIANS)[0], &cfg, &RADIANS);
    let sp = Splines::zeros(sub.cuts.clone(), cfg.degree, 6);
    let flat = Pstf::flat(sub.cuts.clone(), sub.shapes(), sub.e0);
    let mut data = psm::Data::new(&model);
    let problems = [
        ("spline", spline_problem(&model, &mut data, &sub, &flat, &sp, &cfg, &Active::default())),
        ("pstf", pstf_problem(&model, &mut data, &sub, &sp, &cfg, PstfRows::default())),
    ];
    let mut g = c.benchmark_group("qp_backend");
    for (name, lsq) in &problems {
        for (backend, ldl) in [("qdldl", Ldl::Qdldl), ("faer", Ldl::Faer)] {
            let mut lsq = lsq.clone();
            lsq.ldl = ldl;
            let out = lsq.solve(cfg.ridge);
            assert!(out.ok, "{name} with {backend}: {}", out.status);
            eprintln!("{name} QP (vars, eq, ineq) {:?}, {backend}: {} iterations", out.size, out.iterations);
            g.bench_function(format!("{name}/{backend}"), |b| b.iter(|| black_box(lsq.solve(cfg.ridge).x.len())));
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
