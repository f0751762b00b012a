//! The static torque certificate (`phase_space::fit::certificate`) against its oracles: MuJoCo's
//! inverse dynamics at rest (the gravity torque of a held pose), and a brute-force search over the
//! acceleration along the path (the minimax at a turning point).
mod common;

use psm::correspondence::{correspond, Options};
use psm::mujoco::sim::Sim;
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::{fit, FitError};
use psm::phase_space::fit::certificate::{certify, minimax_accel, FixedPose};
use psm::phase_space::fit::sub_demo::SubDemo;
use psm::phase_space::policy::phase::split;
use psm::robot::model::{Model, Payload};
use psm::Data;
use rand::{Rng, SeedableRng};

use psm::phase_space::policy::phase::RADIANS;

/// A limit just below the start pose's gravity torque (MuJoCo's, at rest) is reported before any
/// QP as statically infeasible, naming the start's frame, the joint and that torque; 2% above the
/// worst fixed pose the certificate passes.
#[test]
fn held_start_needs_mujocos_gravity_torque() {
    let demo = common::recording("m10_s01_e01_positions.txt.gz");
    let payload = Payload::new(1.0);
    let model = Model::yumi(demo.arm).unwrap().with_payload(payload).unwrap();
    let c = correspond(&model, &demo, &Options::default());
    let base = PsmConfig::scaption().with_payload(1.0);
    let subs: Vec<SubDemo> = split(&c.q, base.reversal_fraction, &RADIANS)
        .iter()
        .map(|&r| SubDemo::new(&c.t, &c.q, r, &base, &RADIANS))
        .collect();
    let start = subs[0].frames.0;
    let mut sim = Sim::yumi().unwrap();
    sim.set_payload(demo.arm, payload).unwrap();
    let g = sim.inverse(demo.arm, &c.q[start], &[0.0; 7], &[0.0; 7]).unwrap();
    let (j, gmax) = (0..7).map(|j| (j, g[j].abs())).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let margin = base.constraints.torque_margin;
    let cfg = base.clone().with_torque_limit(Some(0.99 * gmax / (1.0 - margin)));
    match fit(&model, &c.t, &c.q, &cfg).unwrap_err() {
        FitError::StaticallyInfeasible(cert) => {
            assert!(cert.infeasible() && cert.ratio > 1.0, "{cert}");
            // On this recording at 1 kg the start is the fixed pose that needs the most (12.4 N m
            // at joint 2; the turning point, passed with the acceleration along the path, less).
            assert_eq!(cert.pose, FixedPose::Start, "{cert}");
            assert_eq!(cert.frame, start);
            assert_eq!(cert.joint, model.joints[j].name);
            assert!((cert.needed_nm - gmax).abs() < 1e-6 * gmax, "{} vs MuJoCo {gmax}", cert.needed_nm);
            let text = cert.to_string();
            assert!(
                text.contains(&format!("frame {}", cert.frame)) && text.contains(&cert.joint) && text.contains("N m"),
                "{text}"
            );
        }
        other => panic!("expected the certificate, got {other}"),
    }
    // Above every fixed pose's need, the certificate passes and names the nearest one.
    let mut data = Data::new(&model);
    let worst = certify(&model, &mut data, &subs, &cfg).unwrap();
    let loose = base.with_torque_limit(Some(1.02 * worst.needed_nm / (1.0 - margin)));
    let pass = certify(&model, &mut data, &subs, &loose).unwrap();
    assert!(!pass.infeasible() && pass.ratio > 0.9, "{pass}");
}

/// The acceleration the turning-point certificate picks minimises max_j |b_j + a m_j| / l_j: no
/// point of a fine grid around it does better (random lines, fixed seed).
#[test]
fn minimax_acceleration_is_the_minimum() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
    for _ in 0..200 {
        let b: Vec<f64> = (0..7).map(|_| rng.gen_range(-20.0..20.0)).collect();
        let m: Vec<f64> = (0..7).map(|_| rng.gen_range(-5.0..5.0)).collect();
        let lim: [f64; 7] = std::array::from_fn(|_| rng.gen_range(1.0..30.0));
        let worst = |a: f64| (0..7).map(|j| (b[j] + a * m[j]).abs() / lim[j]).fold(0.0, f64::max);
        let a = minimax_accel(&b, &m, &lim);
        let best = worst(a);
        for k in -20_000..=20_000 {
            let x = a + k as f64 * 1e-3;
            assert!(worst(x) >= best - 1e-12, "a = {a}: {best} but {} at {x}", worst(x));
        }
    }
}
