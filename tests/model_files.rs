//! The shipped model files: the MJCF is what the generator writes from the URDF, MuJoCo's
//! compiled model agrees with ours on every shared quantity, and the URDF reproduces the
//! reference kinematics of `docs/yumi-model.md` (an independent oracle).
use nalgebra::Vector3;
use psm::mujoco::agreement::mjcf_agreement;
use psm::mujoco::checks::tol;
use psm::mujoco::mjcf::{mjcf_from_urdf_file, MjcfOptions};
use psm::mujoco::sim::Sim;
use psm::robot::fk::forward_kinematics;
use psm::robot::model::{Arm, Model, Payload, YUMI_MJCF, YUMI_URDF};
use psm::Data;

#[test]
fn committed_mjcf_is_what_the_generator_writes() {
    let generated = mjcf_from_urdf_file(YUMI_URDF.as_ref(), &MjcfOptions::default()).unwrap();
    let committed = std::fs::read_to_string(YUMI_MJCF).unwrap();
    assert!(generated == committed, "models/yumi/yumi.xml is stale: run `cargo run --release --bin gen-mjcf`");
}

#[test]
fn compiled_mjcf_vs_urdf_model() {
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0, 2.5] {
            let model = Model::yumi(arm).unwrap().with_payload(Payload::new(mass)).unwrap();
            let mut sim = Sim::yumi().unwrap();
            sim.set_payload(arm, Payload::new(mass)).unwrap();
            // No tolerance inside the check (it would error above one): the worst difference
            // itself is held to the tolerance here.
            let worst = mjcf_agreement(&sim, arm, &model, f64::INFINITY).unwrap();
            assert!(worst <= tol::MJCF_AGREEMENT, "{arm} {mass} kg: worst difference {worst:e}");
        }
    }
}

#[test]
fn agreement_check_catches_a_wrong_payload() {
    let model = Model::yumi(Arm::Right).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let sim = Sim::yumi().unwrap(); // still 0 kg
    let err = mjcf_agreement(&sim, Arm::Right, &model, tol::MJCF_AGREEMENT).unwrap_err().to_string();
    assert!(err.contains("yumi_link_7_r") && err.contains("mass"), "{err}");
}

#[test]
fn motors_and_timestep_as_documented() {
    let sim = Sim::yumi().unwrap();
    assert_eq!(sim.model().opt().timestep, 0.001);
    assert_eq!(sim.model().ffi().nu, 14);
    assert_eq!(sim.model().ffi().nv, 14);
    let model = Model::yumi(Arm::Right).unwrap();
    assert_eq!(model.effort(), vec![45.5, 47.0, 21.0, 17.0, 3.5, 2.5, 1.0]);
    let names: Vec<_> = model.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "yumi_joint_1_r",
            "yumi_joint_2_r",
            "yumi_joint_7_r",
            "yumi_joint_3_r",
            "yumi_joint_4_r",
            "yumi_joint_5_r",
            "yumi_joint_6_r"
        ]
    );
}

/// docs/yumi-model.md, "Checks you can run against your FK at q = 0 (yumi_body frame, right arm)",
/// given there to 5 decimals (hence 1e-5 m and 1e-4 on unit axes).
#[test]
fn reference_kinematics_at_zero() {
    let model = Model::yumi(Arm::Right).unwrap();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &[0.0; 7]).unwrap();
    let body = model.base_pose.inverse();
    let origin = |link: usize| body.transform_point(&data.link_pose[link].pos);
    let axis = |link: usize| body.rot * data.link_pose[link].rot * model.axis[link];
    let close = |a: Vector3<f64>, b: [f64; 3], t: f64, what: &str| {
        assert!((a - Vector3::from(b)).norm() < t, "{what}: {a:?} vs {b:?}");
    };
    close(origin(1), [0.11779, -0.1253, 0.47805], 2e-5, "joint_2 origin");
    close(origin(2), [0.27557, -0.16584, 0.54311], 2e-5, "joint_7 origin");
    close(axis(2), [0.8138, -0.3421, 0.4698], 2e-4, "joint_7 axis");
    close(axis(0), [0.8138, -0.3421, 0.4698], 2e-4, "joint_1 axis");
    close(origin(4), [0.49055, -0.07866, 0.48801], 2e-5, "joint_4 origin");
    close(axis(4), [0.5713, 0.6198, -0.5381], 2e-4, "joint_4 axis");
    close(origin(6), [0.56446, 0.00153, 0.41839], 2e-5, "link_7 origin");
    // The robot is mounted 0.1 m above the world origin.
    assert!((model.base_pose.pos - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-15);
}

/// The left arm mirrors the right about the body's x-z plane, up to the ~0.2 degree asymmetry of
/// its joint_1 rpy that yumi-model.md notes.
#[test]
fn left_arm_mirrors_right_at_home() {
    let r = Model::yumi(Arm::Right).unwrap();
    let l = Model::yumi(Arm::Left).unwrap();
    let (mut dr, mut dl) = (Data::new(&r), Data::new(&l));
    let home = psm::mujoco::mjcf::yumi_home();
    let q = |arm: Arm| -> Vec<f64> {
        arm.joint_names().iter().map(|n| home.iter().find(|(h, _)| h == n).unwrap().1).collect()
    };
    forward_kinematics(&r, &mut dr, &q(Arm::Right)).unwrap();
    forward_kinematics(&l, &mut dl, &q(Arm::Left)).unwrap();
    for k in 0..7 {
        let (pr, pl) = (dr.link_pose[k].pos, dl.link_pose[k].pos);
        assert!((pr - Vector3::new(pl.x, -pl.y, pl.z)).norm() < 5e-3, "link {k}: {pr:?} vs mirrored {pl:?}");
    }
}
