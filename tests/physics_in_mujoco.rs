//! MuJoCo alone, checked against physics: energy is conserved in free fall up to the
//! integrator's error, which shrinks at the integrator's order; our g(q) holds the arm still;
//! the home pose and small motions about it have no self-collision.
use mujoco_rs::mujoco_c::mjtIntegrator;
use psm::mujoco::checks::{self, tol};
use psm::mujoco::sim::Sim;
use psm::robot::model::{Arm, Payload};

#[test]
fn energy_drift_shrinks_at_the_integrators_order() {
    for arm in Arm::BOTH {
        let rk4 =
            psm::mujoco::physics::energy_drift(arm, Payload::new(1.0), mjtIntegrator::mjINT_RK4, 3, 1.0, 21).unwrap();
        assert!(rk4.order >= tol::ENERGY_ORDER_RK4, "{arm}: RK4 {rk4:?}");
        // Stated figure (docs/dynamics-agreement.md): ~1e-6 of the largest kinetic energy at 1 ms.
        assert!(rk4.drift < 1e-5, "{arm}: RK4 drift {rk4:?}");
        let euler =
            psm::mujoco::physics::energy_drift(arm, Payload::new(1.0), mjtIntegrator::mjINT_EULER, 3, 1.0, 22).unwrap();
        assert!(euler.order >= tol::ENERGY_ORDER_EULER, "{arm}: Euler {euler:?}");
    }
}

#[test]
fn gravity_compensation_from_our_model_holds_the_arm_still() {
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0] {
            let r = psm::mujoco::physics::gravity_compensation_holds(arm, Payload::new(mass), 5, 2.0, 23).unwrap();
            assert!(r.passed, "{}: moved {:e} rad", r.name, r.worst);
        }
    }
    // Sanity of the oracle: without compensation the arm falls.
    let (_, mut sim) = checks::setup(Arm::Right, Payload::none()).unwrap();
    let q0 = psm::mujoco::mjcf::YUMI_HOME_RIGHT;
    sim.set_arm_state(Arm::Right, &q0, &[0.0; 7]).unwrap();
    for _ in 0..500 {
        sim.data.step();
    }
    let moved = sim.arm_q(Arm::Right).iter().zip(&q0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(moved > 1e-2, "an uncompensated arm must fall, moved {moved}");
}

#[test]
fn home_pose_has_no_self_collision() {
    let mut sim = Sim::yumi().unwrap();
    sim.data.reset_keyframe(0).unwrap();
    sim.data.forward();
    assert_eq!(sim.contacts(), 0, "contacts at the home pose");
    // Small joint motions about home stay free of contact too.
    for k in 0..7 {
        for d in [-0.2, 0.2] {
            for arm in Arm::BOTH {
                sim.data.reset_keyframe(0).unwrap();
                let mut q = sim.arm_q(arm);
                q[k] += d;
                sim.set_arm_state(arm, &q, &[0.0; 7]).unwrap();
                sim.data.forward();
                assert_eq!(sim.contacts(), 0, "contact with {arm} joint {k} moved by {d} rad from home");
            }
        }
    }
    // And the check can fire: the two grippers meet in front of the body at q = 0.
    sim.data.reset();
    sim.data.forward();
    assert!(sim.contacts() > 0);
}
