//! The MCAP logs for Foxglove, judged by Foxglove's SDK decoding every message back (its protobuf
//! descriptors in the file, the schema names and encodings Foxglove expects), by MuJoCo's body
//! poses and our FK, by the `mcap` crate reading them back, and by the URDF they carry (urdf-rs
//! reads it, its links are the /tf frames); a writer killed midway leaves no file under the log's
//! name. One real case (the scaption repetition at 0 kg,
//! PSM and DMP closed-loop in MuJoCo) is run once and its files shared by the tests.
mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use foxglove::messages::{FrameTransforms, SceneUpdate};
use foxglove::{Decode, Encode};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use psm::closed_loop::RunOptions;
use psm::experiments::{report, Case, RunSummary};
use psm::mujoco::sim::Sim;
use psm::robot::fk::{forward_kinematics, frame_pose};
use psm::robot::model::{Arm, Model};
use psm::Data;
use serde_json::Value;

/// The shared case (run once per test binary): its output folder and its rows.
fn shared_case() -> &'static (PathBuf, Vec<RunSummary>) {
    static CASE: OnceLock<(PathBuf, Vec<RunSummary>)> = OnceLock::new();
    CASE.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("foxglove-case");
        let _ = std::fs::remove_dir_all(&dir);
        let demo = common::scaption();
        let case = Case::new("scaption", demo, 0.0, None).unwrap();
        let rows = psm::experiments::output::run_and_write(&case, &RunOptions::default(), &dir).unwrap();
        assert!(
            rows.iter().all(|r| r.metrics.is_some()),
            "both runs ran: {:?}",
            rows.iter().map(|r| r.fit.to_string()).collect::<Vec<_>>()
        );
        (dir, rows)
    })
}

/// The shared case's output folder.
fn case_dir() -> &'static Path {
    &shared_case().0
}

/// A logged message, decoded: Foxglove's through the SDK's types, ours as JSON.
enum Msg {
    Tf(FrameTransforms),
    Scene(SceneUpdate),
    Json(Value),
}

impl Msg {
    fn tf(&self) -> &FrameTransforms {
        match self {
            Msg::Tf(m) => m,
            _ => panic!("not a FrameTransforms"),
        }
    }
    fn scene(&self) -> &SceneUpdate {
        match self {
            Msg::Scene(m) => m,
            _ => panic!("not a SceneUpdate"),
        }
    }
    fn json(&self) -> &Value {
        match self {
            Msg::Json(m) => m,
            _ => panic!("not JSON"),
        }
    }
}

/// Every message of `path`: (topic, schema name, log time [ns], message), each decoded by the
/// schema its channel names (protobuf through the SDK, or JSON).
fn messages(path: &Path) -> Vec<(String, String, u64, Msg)> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let schema = m.channel.schema.as_ref().map_or(String::new(), |s| s.name.clone());
            let what = format!("{} {} at {} ns", path.display(), m.channel.topic, m.log_time);
            let msg = match (schema.as_str(), m.channel.message_encoding.as_str()) {
                ("foxglove.FrameTransforms", "protobuf") => {
                    Msg::Tf(FrameTransforms::decode(&m.data[..]).unwrap_or_else(|e| panic!("{what}: {e}")))
                }
                ("foxglove.SceneUpdate", "protobuf") => {
                    Msg::Scene(SceneUpdate::decode(&m.data[..]).unwrap_or_else(|e| panic!("{what}: {e}")))
                }
                (_, "json") => Msg::Json(serde_json::from_slice(&m.data).unwrap_or_else(|e| panic!("{what}: {e}"))),
                (s, e) => panic!("{what}: schema {s} in encoding {e}"),
            };
            (m.channel.topic.clone(), schema, m.log_time, msg)
        })
        .collect()
}

fn logs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(case_dir().join("mcap"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    v.sort();
    v
}

/// The messages (by full name, as `package.Message`) a protobuf schema's descriptor set declares,
/// with their fields' names.
fn declared(schema: &[u8]) -> BTreeMap<String, BTreeSet<String>> {
    let set = <prost_types::FileDescriptorSet as prost::Message>::decode(schema).expect("a FileDescriptorSet");
    set.file
        .iter()
        .flat_map(|f| {
            f.message_type.iter().map(move |m| {
                (
                    format!("{}.{}", f.package(), m.name()),
                    m.field.iter().map(|x| x.name().to_string()).collect::<BTreeSet<_>>(),
                )
            })
        })
        .collect()
}

#[test]
fn every_message_passes_foxglove_schemas_and_tf_names_every_body() {
    let logs = logs();
    assert_eq!(logs.len(), 2, "one log per run: {logs:?}");
    let sim = Sim::yumi().unwrap();
    let bodies: BTreeSet<String> = sim.bodies().into_iter().skip(1).map(|b| b.name).collect();
    for required in ["yumi_link_1_r", "yumi_link_7_l", "gripper_r_base", "gripper_l_base", "payload_r", "payload_l"] {
        assert!(bodies.contains(required), "MuJoCo has body {required}");
    }
    for path in &logs {
        let bytes = std::fs::read(path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary section");
        let channels: BTreeMap<String, (String, String)> = summary
            .channels
            .values()
            .map(|c| {
                let schema = c.schema.as_ref().map_or(String::new(), |s| s.name.clone());
                (c.topic.clone(), (schema, c.message_encoding.clone()))
            })
            .collect();
        let pb = |name: &str| (name.to_string(), "protobuf".to_string());
        assert_eq!(channels["/tf"], pb("foxglove.FrameTransforms"));
        for topic in ["/scene/robot", "/scene/human", "/scene/paths"] {
            assert_eq!(channels[topic], pb("foxglove.SceneUpdate"), "{topic}");
        }
        for topic in ["/joint_states", "/reference", "/torque", "/metrics", "/robot_description"] {
            assert_eq!(channels[topic].1, "json", "{}: {topic}", path.display());
        }
        // The schemas in the file are the SDK's descriptors, and they declare the messages (and
        // the fields) Foxglove's 3D panel reads; our JSON channels carry a JSON schema.
        let mut json_schemas = BTreeMap::new();
        for s in summary.schemas.values() {
            let sdk = match s.name.as_str() {
                "foxglove.FrameTransforms" => FrameTransforms::get_schema(),
                "foxglove.SceneUpdate" => SceneUpdate::get_schema(),
                _ => {
                    assert_eq!(s.encoding, "jsonschema", "{}", s.name);
                    json_schemas.insert(s.name.clone(), serde_json::from_slice::<Value>(&s.data).unwrap());
                    continue;
                }
            }
            .unwrap();
            assert_eq!((s.encoding.as_str(), &s.data[..]), (sdk.encoding.as_str(), &sdk.data[..]), "{}", s.name);
            let messages = declared(&s.data);
            let fields = messages.get(&s.name).unwrap_or_else(|| panic!("{} declares no {}", s.name, s.name));
            let wanted: &[&str] = match s.name.as_str() {
                "foxglove.FrameTransforms" => &["transforms"],
                _ => &["deletions", "entities"],
            };
            assert!(wanted.iter().all(|f| fields.contains(*f)), "{}: fields {fields:?}", s.name);
            if s.name == "foxglove.FrameTransforms" {
                let transform = &messages["foxglove.FrameTransform"];
                for f in ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"] {
                    assert!(transform.contains(f), "FrameTransform has {f}: {transform:?}");
                }
            }
        }
        let validators: BTreeMap<String, jsonschema::Validator> =
            json_schemas.iter().map(|(n, s)| (n.clone(), jsonschema::validator_for(s).unwrap())).collect();
        let mut counts: BTreeMap<String, usize> = BTreeMap::new();
        let (mut markers, mut lines, mut robot_entities) = (0, Vec::new(), BTreeSet::new());
        for (topic, schema, _, msg) in messages(path) {
            *counts.entry(topic.clone()).or_default() += 1;
            if let Some(v) = validators.get(&schema) {
                let errors: Vec<String> =
                    v.iter_errors(msg.json()).map(|e| format!("{} at {}", e, e.instance_path())).collect();
                assert!(errors.is_empty(), "{} {topic}: {errors:?}", path.display());
            }
            match topic.as_str() {
                "/tf" => {
                    let named: BTreeSet<String> =
                        msg.tf().transforms.iter().map(|t| t.child_frame_id.clone()).collect();
                    assert_eq!(named, bodies, "/tf names every body but the world");
                }
                "/scene/human" => markers += msg.scene().entities[0].spheres.len(),
                "/scene/paths" => {
                    lines.extend(msg.scene().entities.iter().map(|e| (e.id.clone(), e.lines[0].points.len())))
                }
                "/scene/robot" => robot_entities.extend(msg.scene().entities.iter().map(|e| e.frame_id.clone())),
                _ => {}
            }
        }
        // 200 Hz over the run (4.6 s here), the demonstration's 162 frames of 3 markers each.
        assert!(counts["/tf"] > 900, "{counts:?}");
        assert_eq!(counts["/tf"], counts["/joint_states"]);
        assert_eq!(counts["/robot_description"], 1);
        let demo = common::scaption();
        let per_frame = if demo.hand.is_some() { 4 } else { 3 };
        assert_eq!(
            markers,
            per_frame * demo.len(),
            "shoulder, elbow, wrist (and finger) at every frame of the demonstration"
        );
        assert_eq!(lines.len(), 2);
        assert!(lines.iter().any(|(id, n)| id == "paths/demonstrated" && *n == 162), "{lines:?}");
        assert!(lines.iter().any(|(id, n)| id == "paths/executed" && *n == counts["/tf"]), "{lines:?}");
        for body in ["yumi_link_2_r", "gripper_l_base", "payload_r", "payload_l"] {
            assert!(robot_entities.contains(body), "/scene/robot draws {body}: {robot_entities:?}");
        }
    }
}

/// The URDF on `/robot_description` is models/yumi/yumi.urdf (the same links and joints, read by
/// urdf-rs) with a cylinder and two spheres for each of MuJoCo's capsules in the capsule's link,
/// and its links are the frames /tf names (the world and every body), so the 3D panel's URDF
/// layer draws the robot where MuJoCo had it.
#[test]
fn the_log_carries_the_yumi_urdf_on_the_tf_frames() {
    let path = &logs()[0];
    let msgs = messages(path);
    let text = msgs.iter().find(|m| m.0 == "/robot_description").expect("a /robot_description message").3.json()
        ["data"]
        .as_str()
        .unwrap()
        .to_string();
    let logged = urdf_rs::read_from_string(&text).expect("urdf-rs reads the logged URDF");
    let file = urdf_rs::read_file(psm::robot::model::YUMI_URDF).unwrap();
    let links = |r: &urdf_rs::Robot| r.links.iter().map(|l| l.name.clone()).collect::<BTreeSet<_>>();
    let joints = |r: &urdf_rs::Robot| {
        r.joints.iter().map(|j| (j.name.clone(), j.parent.link.clone(), j.child.link.clone())).collect::<Vec<_>>()
    };
    assert_eq!(links(&logged), links(&file));
    assert_eq!(joints(&logged), joints(&file));
    let tf = msgs.iter().find(|m| m.0 == "/tf").unwrap().3.tf();
    let mut frames: BTreeSet<String> = tf.transforms.iter().map(|t| t.child_frame_id.clone()).collect();
    frames.extend(tf.transforms.iter().map(|t| t.parent_frame_id.clone()));
    assert_eq!(links(&logged), frames, "the URDF's links are the /tf frames");
    // Each /tf parent is the URDF joint's parent of that link.
    let parent: BTreeMap<String, String> =
        file.joints.iter().map(|j| (j.child.link.clone(), j.parent.link.clone())).collect();
    for t in &tf.transforms {
        assert_eq!(parent[&t.child_frame_id], t.parent_frame_id, "{}", t.child_frame_id);
    }
    let sim = Sim::yumi().unwrap();
    let bodies = sim.bodies();
    for link in &logged.links {
        let capsules = sim
            .geoms()
            .iter()
            .filter(|g| {
                bodies[g.body].name == link.name && matches!(g.shape, psm::mujoco::scene::Shape::Capsule { .. })
            })
            .count();
        let count = |f: fn(&urdf_rs::Geometry) -> bool| link.visual.iter().filter(|v| f(&v.geometry)).count();
        assert_eq!(count(|g| matches!(g, urdf_rs::Geometry::Cylinder { .. })), capsules, "{}", link.name);
        assert_eq!(count(|g| matches!(g, urdf_rs::Geometry::Sphere { .. })), 2 * capsules, "{}", link.name);
    }
    let drawn = |r: &urdf_rs::Robot| r.links.iter().map(|l| l.visual.len()).sum::<usize>();
    assert!(drawn(&logged) >= 3 * 16, "every arm link is drawn");
    // The control: the file alone draws only the two payload boxes, which the check above fails.
    assert_eq!(drawn(&file), 2);
}

/// Composes the /tf chain of every body to the world.
fn world_poses(msg: &FrameTransforms) -> BTreeMap<String, (Vector3<f64>, UnitQuaternion<f64>)> {
    let mut rel: BTreeMap<String, (String, Vector3<f64>, UnitQuaternion<f64>)> = BTreeMap::new();
    for t in &msg.transforms {
        let (v, r) = (t.translation.unwrap(), t.rotation.unwrap());
        rel.insert(
            t.child_frame_id.clone(),
            (
                t.parent_frame_id.clone(),
                Vector3::new(v.x, v.y, v.z),
                UnitQuaternion::new_unchecked(Quaternion::new(r.w, r.x, r.y, r.z)),
            ),
        );
    }
    rel.keys()
        .map(|name| {
            let (mut pos, mut rot, mut at) = (Vector3::zeros(), UnitQuaternion::identity(), name.clone());
            while let Some((parent, t, q)) = rel.get(&at) {
                pos = t + q * pos;
                rot = q * rot;
                at = parent.clone();
            }
            assert_eq!(at, "world");
            (name.clone(), (pos, rot))
        })
        .collect()
}

#[test]
fn transforms_equal_mujoco_body_poses_and_our_fk() {
    let path = logs().into_iter().find(|p| p.to_string_lossy().ends_with("-psm.mcap")).expect("the PSM's log");
    let msgs = messages(&path);
    let q_at: BTreeMap<u64, Vec<f64>> = msgs
        .iter()
        .filter(|m| m.0 == "/joint_states")
        .map(|m| (m.2, m.3.json()["values"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()))
        .collect();
    let model = Model::yumi(Arm::Right).unwrap();
    let mut data = Data::new(&model);
    let mut sim = Sim::yumi().unwrap();
    let names: Vec<String> = sim.bodies().into_iter().map(|b| b.name).collect();
    let tfs: Vec<&(String, String, u64, Msg)> = msgs.iter().filter(|m| m.0 == "/tf").collect();
    let (mut checked, mut worst) = (0, 0.0f64);
    for m in tfs.iter().step_by(97) {
        let world = world_poses(m.3.tf());
        let q: [f64; 7] = q_at[&m.2].clone().try_into().unwrap();
        forward_kinematics(&model, &mut data, &q).unwrap();
        let ours: Vec<(String, Vector3<f64>, nalgebra::Matrix3<f64>)> = model
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.link.clone(), data.link_pose[i].pos, data.link_pose[i].rot))
            .chain(model.frames.iter().enumerate().map(|(f, fr)| {
                let p = frame_pose(&model, &data, f);
                (fr.name.clone(), p.pos, p.rot)
            }))
            .collect();
        for (name, pos, rot) in &ours {
            let (p, r) = world[name];
            worst = worst.max((p - pos).norm()).max((r.to_rotation_matrix().matrix() - rot).abs().max());
            checked += 1;
        }
        // Every body against MuJoCo's own poses, the moving arm at the logged q and the held arm
        // at the angles its links' logged poses give.
        let left_q: [f64; 7] = joint_angles_from(&world, Arm::Left);
        let poses = sim.body_poses(&[(Arm::Right, &q), (Arm::Left, &left_q)]).unwrap();
        for (b, name) in names.iter().enumerate().skip(1) {
            let (p, r) = world[name];
            let mq = poses[b].quat;
            let mr = UnitQuaternion::new_unchecked(Quaternion::new(mq[0], mq[1], mq[2], mq[3]));
            worst = worst.max((p - Vector3::from(poses[b].pos)).norm()).max(r.angle_to(&mr));
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} poses compared");
    assert!(worst < 1e-9, "largest difference of a composed /tf pose from our FK or MuJoCo: {worst:e}");
}

/// The held arm's joint angles, read back from the link poses the /tf chain gives (each joint
/// turns its link about its z axis relative to the link's zero pose in its parent): the angle of
/// the rotation between the zero pose and the logged one.
fn joint_angles_from(world: &BTreeMap<String, (Vector3<f64>, UnitQuaternion<f64>)>, arm: Arm) -> [f64; 7] {
    let model = Model::yumi(arm).unwrap();
    std::array::from_fn(|i| {
        let parent_rot = match model.parent[i] {
            Some(p) => world[&model.joints[p].link].1,
            None => UnitQuaternion::from_matrix(&model.base_pose.rot),
        };
        let zero = parent_rot * UnitQuaternion::from_matrix(&model.placement[i].rot);
        let turn = zero.inverse() * world[&model.joints[i].link].1;
        let axis = model.axis[i];
        let (s, c) = (turn.imag().dot(&axis), turn.w);
        2.0 * s.atan2(c)
    })
}

#[test]
fn the_case_strip_is_drawn_and_in_the_report() {
    let dir = case_dir();
    let svg = std::fs::read_to_string(dir.join("plots").join("scaption-0kg-strip.svg")).expect("the case's strip");
    assert!(svg.starts_with("<svg") || svg.contains("<svg"), "an SVG");
    for label in ["human (mapped)", "PSM", "DMP", "t = 0.00 s"] {
        assert!(svg.contains(label), "the strip shows {label}");
    }
    // report.md shows it.
    let text = report(&shared_case().1, "m10_s01_e01");
    assert!(
        text.contains("![scaption-0kg: the human and the robot](plots/scaption-0kg-strip.svg)"),
        "report.md links the strip"
    );
}

/// A writer killed midway leaves no file under the log's name: a child process (this test
/// binary, running `killed_writer_child`) writes a log through a sink that stalls after its
/// first [`STALL_AFTER`] bytes; it is killed once its temporary file holds them.
#[test]
fn a_killed_writer_leaves_no_mcap_under_its_name() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("killed-writer");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("run.mcap");
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "killed_writer_child", "--ignored", "--nocapture"])
        .env("PSM_KILLED_WRITER_TARGET", &target)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    let tmp = loop {
        let found = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).find(|p| {
            p.file_name().unwrap().to_string_lossy().starts_with(".run.mcap.tmp")
                && std::fs::metadata(p).map(|m| m.len() > STALL_AFTER as u64).unwrap_or(false)
        });
        if let Some(p) = found {
            break p;
        }
        assert!(child.try_wait().unwrap().is_none(), "the child ended before it was killed");
        assert!(start.elapsed().as_secs() < 60, "the child wrote nothing in 60 s");
        std::thread::sleep(std::time::Duration::from_millis(10));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!target.exists(), "a killed writer left {}", target.display());
    // What it left is an MCAP that was begun and not finished (no closing magic).
    let partial = std::fs::read(&tmp).unwrap();
    let magic = b"\x89MCAP0\r\n";
    assert!(
        partial.starts_with(magic) && !partial.ends_with(magic),
        "the temporary file is an unfinished MCAP ({} bytes)",
        partial.len()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bytes the child writes before its sink stalls (the header and a first chunk are more).
const STALL_AFTER: usize = 100;

/// The child of [`a_killed_writer_leaves_no_mcap_under_its_name`]: writes a real log (a run's
/// record at the YuMi's home pose) through a sink that stalls for a minute once it has written
/// more than [`STALL_AFTER`] bytes.
#[test]
#[ignore = "the child process of a_killed_writer_leaves_no_mcap_under_its_name, which runs it"]
fn killed_writer_child() {
    let target = PathBuf::from(
        std::env::var("PSM_KILLED_WRITER_TARGET").expect("run by a_killed_writer_leaves_no_mcap_under_its_name"),
    );
    struct Stalling<W>(W, usize);
    impl<W: std::io::Write> std::io::Write for Stalling<W> {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            let n = self.0.write(b)?;
            self.0.flush()?;
            self.1 += n;
            if self.1 > STALL_AFTER {
                std::thread::sleep(std::time::Duration::from_secs(60));
            }
            Ok(n)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.0.flush()
        }
    }
    impl<W: std::io::Seek> std::io::Seek for Stalling<W> {
        fn seek(&mut self, p: std::io::SeekFrom) -> std::io::Result<u64> {
            self.0.seek(p)
        }
    }
    let n = 2000;
    let home = psm::mujoco::mjcf::YUMI_HOME_RIGHT;
    let rec = common::record(vec![home; n], 1e-3, |_| [0.0; 7]);
    let model = Model::yumi(Arm::Right).unwrap();
    let metrics =
        psm::closed_loop::metrics(&rec, &model, &[0.0, 1.0], &[home, home], &psm::robot::Vec7::from(home), None);
    let mut sim = Sim::yumi().unwrap();
    let scene = psm::experiments::mcap_log::RobotScene::of_run(&mut sim, Arm::Right, &rec).unwrap();
    let end_effector = psm::experiments::mcap_log::end_effector_path(&model, &[home, home]);
    let demo = psm::experiments::mcap_log::Demonstrated { t: &[0.0, 1.0], human: &[], end_effector: &end_effector };
    psm::io::write_atomic_with(&target, |f| {
        // The SDK's sink owns its writer: a second handle on the temporary file.
        let file = f.get_ref().try_clone()?;
        psm::experiments::mcap_log::write_log(Stalling(file, 0), &rec, &metrics, &scene, &model, &demo)
            .map(|_| ())
            .map_err(std::io::Error::other)
    })
    .unwrap();
}

/// docs/foxglove-layout.json opens what the logs hold: every topic its panels name is a channel
/// of the logs, the frame the 3D panel follows is one of theirs, and every panel the layout
/// places is configured.
#[test]
fn the_layout_names_only_what_the_logs_hold() {
    let layout: Value = serde_json::from_str(
        &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/foxglove-layout.json")).unwrap(),
    )
    .unwrap();
    let path = &logs()[0];
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: BTreeSet<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    let mut named = BTreeSet::new();
    for (id, cfg) in layout["configById"].as_object().unwrap() {
        if id.starts_with("3D!") {
            named.extend(cfg["topics"].as_object().unwrap().keys().cloned());
            assert_eq!(cfg["followTf"], "world");
            // The robot is drawn from the URDF the logs carry.
            let urdf: Vec<&Value> =
                cfg["layers"].as_object().unwrap().values().filter(|l| l["layerId"] == "foxglove.Urdf").collect();
            assert_eq!(urdf.len(), 1, "one URDF layer");
            assert_eq!((urdf[0]["sourceType"].as_str(), urdf[0]["visible"].as_bool()), (Some("topic"), Some(true)));
            named.insert(urdf[0]["topic"].as_str().unwrap().to_string());
        } else if id.starts_with("Plot!") {
            named.extend(
                cfg["paths"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| p["value"].as_str().unwrap().split('.').next().unwrap().to_string()),
            );
        } else if id.starts_with("RawMessages!") {
            named.insert(cfg["topicPath"].as_str().unwrap().to_string());
        }
    }
    assert!(named.len() >= 7, "{named:?}");
    for t in &named {
        assert!(topics.contains(t), "the layout names {t}, which the logs do not have ({topics:?})");
    }
    fn panels(node: &Value, out: &mut Vec<String>) {
        match node {
            Value::String(s) => out.push(s.clone()),
            Value::Object(o) => {
                panels(&o["first"], out);
                panels(&o["second"], out);
            }
            other => panic!("not a layout node: {other}"),
        }
    }
    let mut placed = Vec::new();
    panels(&layout["layout"], &mut placed);
    for p in &placed {
        assert!(layout["configById"].get(p).is_some(), "panel {p} is placed but not configured");
    }
}
