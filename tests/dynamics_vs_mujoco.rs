//! Our rigid-body model against MuJoCo 3.17, the judge of the dynamics: FK, M(q), g(q),
//! full inverse dynamics with Coriolis, the Coriolis terms alone, the paper's eq. 11
//! approximation, payload changes, armature and damping. 1,000 random states inside the
//! joint limits per case, both arms, payload 0 and 1 kg.
use psm::mujoco::checks::{self, tol};
use psm::mujoco::sim::Sim;
use psm::robot::crba::mass_matrix;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::rnea::{coriolis, gravity, rnea, Terms};
use psm::Data;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const STATES: usize = 1000;
const SEED: u64 = 0x5eed;

fn cases() -> Vec<(Arm, Payload, u64)> {
    let mut v = Vec::new();
    for (k, arm) in Arm::BOTH.into_iter().enumerate() {
        for (l, mass) in [0.0, 1.0].into_iter().enumerate() {
            v.push((arm, Payload::new(mass), SEED + 10 * k as u64 + l as u64));
        }
    }
    v
}

fn assert_pass(r: &checks::CheckResult) {
    assert!(r.samples >= 1);
    assert!(r.passed, "{}: worst {:.3e} > {:.1e} ({})", r.name, r.worst, r.tolerance, r.detail);
}

#[test]
fn fk_vs_mujoco_xpos_xmat() {
    for (arm, p, seed) in cases() {
        assert_pass(&checks::fk_vs_mujoco(arm, p, STATES, seed).unwrap());
    }
}

#[test]
fn crba_vs_mj_full_m() {
    for (arm, p, seed) in cases() {
        assert_pass(&checks::mass_matrix_vs_mujoco(arm, p, STATES, seed).unwrap());
    }
}

#[test]
fn gravity_and_full_rnea_vs_mj_inverse() {
    for (arm, p, seed) in cases() {
        for r in checks::inverse_dynamics_vs_mujoco(arm, p, STATES, seed).unwrap() {
            assert_pass(&r);
        }
    }
}

/// c(q, qd) vs MuJoCo's bias force with and without velocity: qfrc_bias(q, qd) - qfrc_bias(q, 0).
/// Eq. 11 (no velocity terms) vs mj_inverse at qd = 0: M qdd + g.
#[test]
fn coriolis_and_eq11_vs_mujoco() {
    for (arm, p, seed) in cases() {
        let (model, mut sim) = checks::setup(arm, p).unwrap();
        let mut data = Data::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut worst_c, mut worst_11) = (0.0f64, 0.0f64);
        for _ in 0..STATES {
            let (q, qd, qdd) = checks::random_state(&model, &mut rng);
            let c = coriolis(&model, &mut data, &q, &qd).unwrap().to_vec();
            let bias_v = sim.inverse(arm, &q, &qd, &[0.0; 7]).unwrap();
            let bias_0 = sim.inverse(arm, &q, &[0.0; 7], &[0.0; 7]).unwrap();
            let cm: Vec<f64> = bias_v.iter().zip(&bias_0).map(|(a, b)| a - b).collect();
            worst_c = worst_c.max(rel(&c, &cm));
            let t11 = rnea(&model, &mut data, &q, &qd, &qdd, Terms::NO_VELOCITY).unwrap().to_vec();
            let tm = sim.inverse(arm, &q, &[0.0; 7], &qdd).unwrap();
            worst_11 = worst_11.max(rel(&t11, &tm));
        }
        assert!(worst_c <= tol::DYNAMICS_REL, "{arm} {p:?}: c(q, qd) rel error {worst_c:e}");
        assert!(worst_11 <= tol::DYNAMICS_REL, "{arm} {p:?}: eq. 11 rel error {worst_11:e}");
    }
}

/// The three pieces add up: RNEA(FULL) = M qdd + c + g, RNEA(NO_VELOCITY) = M qdd + g.
#[test]
fn rnea_terms_add_up_to_crba_plus_gravity_plus_coriolis() {
    let model = Model::yumi(Arm::Right).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    for _ in 0..STATES {
        let (q, qd, qdd) = checks::random_state(&model, &mut rng);
        let m = mass_matrix(&model, &mut data, &q).unwrap().clone();
        let g = gravity(&model, &mut data, &q).unwrap().to_vec();
        let c = coriolis(&model, &mut data, &q, &qd).unwrap().to_vec();
        let mqdd = &m * nalgebra::DVector::from_column_slice(&qdd);
        let full = rnea(&model, &mut data, &q, &qd, &qdd, Terms::FULL).unwrap().to_vec();
        let eq11 = rnea(&model, &mut data, &q, &qd, &qdd, Terms::NO_VELOCITY).unwrap().to_vec();
        let sum_full: Vec<f64> = (0..7).map(|i| mqdd[i] + c[i] + g[i]).collect();
        let sum_11: Vec<f64> = (0..7).map(|i| mqdd[i] + g[i]).collect();
        assert!(rel(&full, &sum_full) < 1e-12);
        assert!(rel(&eq11, &sum_11) < 1e-12);
    }
}

#[test]
fn payload_change_moves_both_models_identically() {
    for (k, arm) in Arm::BOTH.into_iter().enumerate() {
        for mass in [0.5, 1.0, 2.0] {
            assert_pass(&checks::payload_change_vs_mujoco(arm, mass, STATES / 4, SEED + k as u64).unwrap());
        }
    }
}

/// Armature set at run time in both models, and damping written in the URDF, carried through
/// the generated MJCF: our M and RNEA still equal MuJoCo's.
#[test]
fn armature_and_damping_vs_mujoco() {
    let urdf =
        std::fs::read_to_string(psm::robot::model::YUMI_URDF).unwrap().replace("damping=\"0\"", "damping=\"0.3\"");
    let path = std::path::Path::new("damped.urdf");
    let robot = psm::robot::urdf::parse_urdf(&urdf, path).unwrap();
    let xml = psm::mujoco::mjcf::mjcf_from_urdf(&robot, path, &Default::default()).unwrap();
    let armature = [0.04, 0.04, 0.03, 0.03, 0.02, 0.01, 0.01];
    for arm in Arm::BOTH {
        let mut model =
            Model::from_urdf_str(&urdf, path, &arm.chain()).unwrap().with_payload(Payload::new(1.0)).unwrap();
        model.set_armature(&armature).unwrap();
        assert!(model.joints.iter().all(|j| j.damping == 0.3));
        let mut sim = Sim::from_mjcf_str(&xml, "damped.xml", &[arm]).unwrap();
        sim.set_payload(arm, Payload::new(1.0)).unwrap();
        sim.set_armature(arm, &armature).unwrap();
        sim.data.model_opt_mut().disableflags |= mujoco_rs::mujoco_c::mjtDisableBit::mjDSBL_CONSTRAINT as i32;
        psm::mujoco::agreement::mjcf_agreement(&sim, arm, &model, tol::MJCF_AGREEMENT).unwrap();
        let mut data = Data::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(SEED);
        for _ in 0..STATES / 4 {
            let (q, qd, qdd) = checks::random_state(&model, &mut rng);
            let t = rnea(&model, &mut data, &q, &qd, &qdd, Terms::FULL).unwrap().to_vec();
            let tm = sim.inverse(arm, &q, &qd, &qdd).unwrap();
            assert!(rel(&t, &tm) <= tol::DYNAMICS_REL, "{arm}: rnea with armature+damping rel {:e}", rel(&t, &tm));
            let m = mass_matrix(&model, &mut data, &q).unwrap().clone();
            let mm = sim.mass_matrix(arm, &q).unwrap();
            assert!((&m - &mm).norm() / mm.norm() <= tol::DYNAMICS_REL);
        }
    }
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    d / b.iter().map(|y| y * y).sum::<f64>().sqrt()
}

/// The closed loop's one pass for both torques (`rnea_full_and_eq11`) gives bit for bit what
/// `rnea` gives with each set of terms, armature and damping included, so a speed-up of that pass
/// cannot move a result; and the two outputs are not the same figure (the control: they differ
/// by the Coriolis and damping torques whenever the arm moves).
#[test]
fn the_closed_loops_one_pass_equals_rnea_bit_for_bit() {
    let urdf =
        std::fs::read_to_string(psm::robot::model::YUMI_URDF).unwrap().replace("damping=\"0\"", "damping=\"0.3\"");
    let path = std::path::Path::new("damped.urdf");
    for arm in Arm::BOTH {
        let mut model =
            Model::from_urdf_str(&urdf, path, &arm.chain()).unwrap().with_payload(Payload::new(1.0)).unwrap();
        model.set_armature(&[0.04, 0.04, 0.03, 0.03, 0.02, 0.01, 0.01]).unwrap();
        let mut data = Data::new(&model);
        let mut rng = ChaCha8Rng::seed_from_u64(SEED);
        for _ in 0..STATES / 4 {
            let (q, qd, qdd) = checks::random_state(&model, &mut rng);
            let (mut full, mut eq11) = ([0.0; 7], [0.0; 7]);
            psm::robot::rnea::rnea_full_and_eq11(&model, &mut data, &q, &qd, &qdd, &mut full, &mut eq11).unwrap();
            let want_full = rnea(&model, &mut data, &q, &qd, &qdd, Terms::FULL).unwrap().to_vec();
            let want_eq11 = rnea(&model, &mut data, &q, &qd, &qdd, Terms::NO_VELOCITY).unwrap().to_vec();
            assert_eq!(full.to_vec(), want_full, "{arm}: full torque");
            assert_eq!(eq11.to_vec(), want_eq11, "{arm}: eq. 11 torque");
            assert!(rel(&eq11, &full) > 1e-6, "{arm}: eq. 11 equals the full torque");
        }
    }
}
