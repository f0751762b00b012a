//! Our RNEA, CRBA and FK per call against MuJoCo's mj_inverse, mj_forward and mj_step on the
//! same robot, all from one deterministic warm state. MuJoCo runs twice: on the shipped YuMi
//! (14 dof, both arms) and on a one-arm MJCF generated from the same URDF (7 dof, like ours),
//! so the ratio is like for like. Results and machine: docs/dynamics-agreement.md.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use psm::mujoco::checks::random_state;
use psm::mujoco::mjcf::{mjcf_from_urdf, MjcfOptions};
use psm::mujoco::sim::Sim;
use psm::robot::crba::mass_matrix;
use psm::robot::fk::forward_kinematics;
use psm::robot::model::{Arm, Model, Payload, YUMI_URDF};
use psm::robot::rnea::{gravity, rnea, Terms};
use psm::robot::urdf::parse_urdf;
use psm::Data;
use rand::SeedableRng;

/// The YuMi URDF without its left arm: one 7-dof chain, as our model has.
fn one_arm_sim() -> Sim {
    let text = std::fs::read_to_string(YUMI_URDF).unwrap();
    let mut robot = parse_urdf(&text, YUMI_URDF.as_ref()).unwrap();
    robot.links.retain(|l| !l.name.ends_with("_l"));
    robot.joints.retain(|j| !j.child.link.ends_with("_l"));
    let mut opts = MjcfOptions::default();
    opts.home.clear();
    let xml = mjcf_from_urdf(&robot, "one-arm.urdf".as_ref(), &opts).unwrap();
    Sim::from_mjcf_str(&xml, "one-arm.xml", &[Arm::Right]).unwrap()
}

fn bench(c: &mut Criterion) {
    let arm = Arm::Right;
    let model = Model::yumi(arm).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let mut data = Data::new(&model);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let (q, qd, qdd) = random_state(&model, &mut rng);

    let mut g = c.benchmark_group("dynamics");
    g.bench_function("ours: RNEA full (7 dof)", |b| {
        b.iter(|| black_box(rnea(&model, &mut data, black_box(&q), &qd, &qdd, Terms::FULL).unwrap()[0]))
    });
    g.bench_function("ours: RNEA eq. 11, no Coriolis (7 dof)", |b| {
        b.iter(|| black_box(rnea(&model, &mut data, black_box(&q), &qd, &qdd, Terms::NO_VELOCITY).unwrap()[0]))
    });
    g.bench_function("ours: gravity g(q) (7 dof)", |b| {
        b.iter(|| black_box(gravity(&model, &mut data, black_box(&q)).unwrap()[0]))
    });
    g.bench_function("ours: CRBA M(q) (7 dof)", |b| {
        b.iter(|| black_box(mass_matrix(&model, &mut data, black_box(&q)).unwrap()[(0, 0)]))
    });
    g.bench_function("ours: FK (7 dof)", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(&q)).unwrap();
            black_box(data.link_pose[6].pos.x)
        })
    });

    for (label, mut sim) in [("YuMi 14 dof", Sim::yumi().unwrap()), ("one arm 7 dof", one_arm_sim())] {
        sim.set_payload(arm, Payload::new(1.0)).unwrap();
        sim.set_arm_state(arm, &q, &qd).unwrap();
        sim.data.forward();
        let dofs = sim.arm(arm).dof.clone();
        for (k, &d) in dofs.iter().enumerate() {
            sim.data.qacc_mut()[d] = qdd[k];
        }
        g.bench_function(format!("MuJoCo: mj_inverse ({label})"), |b| {
            b.iter(|| {
                sim.data.inverse();
                black_box(sim.data.qfrc_inverse()[0])
            })
        });
        g.bench_function(format!("MuJoCo: mj_forward ({label})"), |b| {
            b.iter(|| {
                sim.data.forward();
                black_box(sim.data.qacc()[0])
            })
        });
        let state = (sim.arm_q(arm), sim.arm_qd(arm));
        g.bench_function(format!("MuJoCo: mj_step ({label})"), |b| {
            b.iter(|| {
                sim.data.step();
                black_box(sim.data.qpos()[0])
            })
        });
        sim.set_arm_state(arm, &state.0, &state.1).unwrap();
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1)).measurement_time(std::time::Duration::from_secs(3)).sample_size(50);
    targets = bench
}
criterion_main!(benches);
