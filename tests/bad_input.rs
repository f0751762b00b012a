//! Bad input gives a typed error naming the file, joint, link or argument, never a panic.
use std::path::Path;

use psm::error::{InputError, ModelError};
use psm::mujoco::sim::Sim;
use psm::robot::model::{Arm, ChainSpec, Model, Payload};
use psm::robot::rnea::{rnea, Terms};
use psm::Data;

fn yumi_urdf() -> String {
    std::fs::read_to_string(psm::robot::model::YUMI_URDF).unwrap()
}

#[test]
fn missing_urdf_names_the_file() {
    let e = Model::from_urdf_file("/nonexistent/robot.urdf", &Arm::Right.chain()).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");
}

#[test]
fn malformed_urdf_names_the_file() {
    let e = Model::from_urdf_str("<robot name='x'><link name='a'>", Path::new("broken.urdf"), &Arm::Right.chain())
        .unwrap_err();
    assert!(matches!(e, ModelError::UrdfParse { .. }), "{e:?}");
    assert!(e.to_string().contains("broken.urdf"), "{e}");
}

#[test]
fn missing_link_is_named() {
    let spec = ChainSpec { base_link: "yumi_body".into(), tip_link: "yumi_link_9_r".into(), payload_link: None };
    let e = Model::from_urdf_str(&yumi_urdf(), Path::new("yumi.urdf"), &spec).unwrap_err();
    assert!(e.to_string().contains("yumi_link_9_r"), "{e}");
}

#[test]
fn unsupported_joint_type_is_named() {
    let urdf = yumi_urdf().replacen(
        r#"name="yumi_joint_3_r" type="revolute""#,
        r#"name="yumi_joint_3_r" type="prismatic""#,
        1,
    );
    let e = Model::from_urdf_str(&urdf, Path::new("yumi.urdf"), &Arm::Right.chain()).unwrap_err();
    assert!(e.to_string().contains("yumi_joint_3_r"), "{e}");
}

#[test]
fn unphysical_inertia_is_named() {
    let urdf = yumi_urdf().replacen(r#"<mass value="2.25414"/>"#, r#"<mass value="-2.25414"/>"#, 1);
    let e = Model::from_urdf_str(&urdf, Path::new("yumi.urdf"), &Arm::Right.chain()).unwrap_err();
    assert!(e.to_string().contains("yumi_link_2_r") && e.to_string().contains("negative"), "{e}");
    let urdf = yumi_urdf().replacen(r#"ixx="0.010969""#, r#"ixx="0.5""#, 1);
    let e = Model::from_urdf_str(&urdf, Path::new("yumi.urdf"), &Arm::Right.chain()).unwrap_err();
    assert!(e.to_string().contains("yumi_link_2_r") && e.to_string().contains("not physical"), "{e}");
}

#[test]
fn nan_and_wrong_size_states_are_named() {
    let model = Model::yumi(Arm::Right).unwrap();
    let mut data = Data::new(&model);
    let mut q = [0.1; 7];
    q[3] = f64::NAN;
    let e = rnea(&model, &mut data, &q, &[0.0; 7], &[0.0; 7], Terms::FULL).unwrap_err();
    assert!(matches!(e, InputError::NonFinite { name: "q", index: 3, .. }), "{e:?}");
    let e = rnea(&model, &mut data, &[0.0; 7], &[0.0; 6], &[0.0; 7], Terms::FULL).unwrap_err();
    assert_eq!(e, InputError::LengthMismatch { name: "qd", expected: 7, got: 6 });
    let e = psm::robot::crba::mass_matrix(&model, &mut data, &[0.0; 8]).unwrap_err();
    assert!(e.to_string().contains("`q` has 8 entries, expected 7"), "{e}");
    let e = psm::robot::fk::forward_kinematics(&model, &mut data, &[f64::INFINITY; 7]).unwrap_err();
    assert!(matches!(e, InputError::NonFinite { name: "q", index: 0, .. }));
}

#[test]
fn bad_payload_is_refused_by_both_models() {
    let model = Model::yumi(Arm::Left).unwrap();
    let e = model.with_payload(Payload::new(-1.0)).unwrap_err();
    assert!(e.to_string().contains("payload.mass"), "{e}");
    let e = model.with_payload(Payload { mass: 1.0, radius: 0.0 }).unwrap_err();
    assert!(e.to_string().contains("payload.radius"), "{e}");
    let mut sim = Sim::yumi().unwrap();
    assert!(sim.set_payload(Arm::Left, Payload::new(f64::NAN)).is_err());
}

#[test]
fn missing_or_malformed_mjcf_is_named() {
    let e = Sim::load("/nonexistent/yumi.xml", &[Arm::Right]).err().unwrap();
    assert!(e.to_string().contains("/nonexistent/yumi.xml"), "{e}");
    let e = Sim::from_mjcf_str("<mujoco><worldbody><body></mujoco>", "broken.xml", &[Arm::Right]).err().unwrap();
    assert!(matches!(e, ModelError::MujocoLoad { .. }) && e.to_string().contains("broken.xml"), "{e}");
}

#[test]
fn mjcf_lacking_a_joint_names_it() {
    let xml =
        std::fs::read_to_string(psm::robot::model::YUMI_MJCF).unwrap().replace("\"yumi_joint_5_l\"", "\"renamed\"");
    let e = Sim::from_mjcf_str(&xml, "yumi.xml", &[Arm::Right, Arm::Left]).err().unwrap();
    assert!(matches!(e, ModelError::MjcfMissing { kind: "joint", .. }), "{e:?}");
    assert!(e.to_string().contains("yumi_joint_5_l"), "{e}");
}
