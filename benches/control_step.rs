//! One control step of the closed loop (the PSM's eq. 9 command on the measured state, then the
//! computed-torque law with our full RNEA and the motor clamp) against one `mj_step` of the
//! YuMi it drives (14 dof, both arms), in the same run. Goal: a control step costs
//! at most 0.25 of an mj_step. Figures: results/benchmarks.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::closed_loop::{computed_torque, Policy, PsmPolicy};
use psm::correspondence::{correspond, Options};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::mujoco::sim::Sim;
use psm::phase_space::{config::PsmConfig, fit::algorithm2::fit};
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::Vec7;
use psm::Data;

fn bench(c: &mut Criterion) {
    let arm = Arm::Right;
    let payload = Payload::new(1.0);
    let d = HumanArm::default().demonstrate(Motion::Scaption, arm).unwrap();
    let model = Model::yumi(arm).unwrap().with_payload(payload).unwrap();
    let cc = correspond(&model, &d, &Options::default());
    let (psm, _) = fit(&model, &cc.t, &cc.q, &PsmConfig::scaption().with_payload(1.0)).unwrap();
    let effort: [f64; 7] = std::array::from_fn(|j| model.joints[j].effort);
    let mut data = Data::new(&model);
    // A state a third of the way along the learned motion, on the path.
    let s = &psm.sub_movements[0];
    let x = s.pstf.cuts[0] * 2.0 / 3.0;
    let (qhat, _) = psm::phase_space::policy::path::path_point(&s.pstf, &s.splines, x);
    let q = s.transform.from_phase(&qhat);
    let (_, qd0) = psm.start_state();
    let qd: Vec7 = qd0 * 2.0;
    let mut policy = PsmPolicy { controller: psm.controller(), duration: d.duration() };

    let mut g = c.benchmark_group("control_step");
    g.bench_function("PSM command (eq. 9)", |b| b.iter(|| black_box(policy.command(0.0, black_box(&q), &qd).0[0])));
    g.bench_function("control step: PSM command + computed torque (full RNEA, clamp)", |b| {
        b.iter(|| {
            let (qdd, _) = policy.command(0.0, black_box(&q), &qd);
            black_box(computed_torque(&model, &mut data, &q, &qd, &qdd, true, &effort).expect("finite state").tau[0])
        })
    });
    let mut sim = Sim::yumi().unwrap();
    sim.set_payload(arm, payload).unwrap();
    sim.data.reset_keyframe(0).unwrap();
    sim.set_arm_state(arm, q.as_slice(), qd.as_slice()).unwrap();
    let snapshot = (sim.arm_q(arm), sim.arm_qd(arm));
    g.bench_function("MuJoCo: mj_step (YuMi 14 dof)", |b| {
        b.iter(|| {
            sim.set_arm_state(arm, &snapshot.0, &snapshot.1).unwrap();
            sim.data.step();
            black_box(sim.data.qpos()[0])
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(3)).sample_size(50);
    targets = bench
}
criterion_main!(benches);
