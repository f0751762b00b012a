//! One MCAP file per closed-loop run, for Foxglove (docs/results.md, "Seeing a run in Foxglove";
//! layout `docs/foxglove-layout.json`), written through Foxglove's SDK (crate `foxglove`, its
//! network features off): Foxglove's messages typed and protobuf-encoded with their descriptors in
//! the file, ours as JSON with a JSON schema; zstd-compressed chunks. Channels:
//!
//! | topic | schema (encoding) | what | rate |
//! |---|---|---|---|
//! | `/robot_description` | `std_msgs/String` (JSON, field `data`) | `models/yumi/yumi.urdf` with MuJoCo's capsules as visuals ([`robot_description`]): the 3D panel's URDF layer draws the YuMi from it | once |
//! | `/tf` | `foxglove.FrameTransforms` (protobuf) | every body of the YuMi in its parent (both arms, grippers, payloads), from MuJoCo's body poses | 200 Hz |
//! | `/scene/robot` | `foxglove.SceneUpdate` (protobuf) | one entity per body with its MJCF geoms (capsules as cylinder + spheres, the payload's box), locked to its frame | once |
//! | `/scene/human` | `foxglove.SceneUpdate` (protobuf) | the demonstration's shoulder, elbow, wrist (and finger) markers mapped onto the robot (`correspondence::overlay`), in `world` | each demonstration frame |
//! | `/scene/paths` | `foxglove.SceneUpdate` (protobuf) | the demonstrated end-effector path (our FK of the correspondence Q) and the executed one (MuJoCo's payload body), in `world` | once |
//! | `/joint_states`, `/reference`, `/torque` | `psm.JointVector` (JSON) | executed q [rad], the policy's reference [rad], applied tau [N m] | 200 Hz |
//! | `/metrics` | `psm.Metrics` (JSON) | the run's figures | once, at the end |
//!
//! Written in memory, read back, then through a temporary file and a rename
//! ([`crate::io::write_atomic_with`]).
use std::io::{Cursor, Seek, Write};
use std::path::Path;

use foxglove::messages::{FrameTransforms, SceneEntity, SceneUpdate, SpherePrimitive};
use foxglove::{Channel, PartialMetadata};
use nalgebra::Vector3;

use super::robot_description;
use super::scene_messages::{self as messages, nanos};
use crate::closed_loop::{Metrics, Record};
use crate::correspondence::overlay::HumanArm;
use crate::experiments::error::ExperimentError;
use crate::mujoco::scene::{Body, BodyPose, Geom};
use crate::mujoco::sim::Sim;
use crate::robot::model::YUMI_URDF;
use crate::robot::{Arm, Data, Model};

const VECTOR_SCHEMA: &str = r#"{"type":"object","properties":{"t":{"type":"number","description":"time [s]"},"values":{"type":"array","items":{"type":"number"},"description":"one per joint, kinematic order joint_1, 2, 7, 3, 4, 5, 6"}}}"#;
/// The JSON schema of `/robot_description`: ROS's `std_msgs/String` (the URDF text in `data`).
const DESCRIPTION_SCHEMA: &str =
    r#"{"type":"object","properties":{"data":{"type":"string","description":"the URDF"}},"required":["data"]}"#;

/// Control steps per logged frame (1 kHz steps, 200 Hz log).
pub const LOG_EVERY: usize = 5;
/// MuJoCo's world body, the frame of the human's markers and the paths.
pub const WORLD: &str = "world";

/// Colour of the human's markers and segments.
const HUMAN: [f64; 4] = [0.85, 0.33, 0.1, 1.0];
/// Colour of the demonstrated end-effector path.
const DEMONSTRATED: [f64; 4] = [0.1, 0.1, 0.1, 1.0];
/// Colour of the executed end-effector path.
const EXECUTED: [f64; 4] = [0.12, 0.47, 0.71, 1.0];

/// What a run's log shows besides its record: the demonstration on the robot.
pub struct Demonstrated<'a> {
    /// Time stamps of the demonstration's frames [s] (its first frame is the run's t = 0).
    pub t: &'a [f64],
    /// The human's markers on the robot, one per frame.
    pub human: &'a [HumanArm],
    /// The end effector (payload frame) along the correspondence Q [m], one per frame
    /// ([`end_effector_path`]).
    pub end_effector: &'a [Vector3<f64>],
}

/// The payload frame's world position [m] along the joint angles `q`, by our FK.
pub fn end_effector_path(model: &Model, q: &[[f64; 7]]) -> Vec<Vector3<f64>> {
    let mut data = Data::new(model);
    q.iter().map_while(|q| crate::robot::fk::payload_position(model, &mut data, q).ok()).collect()
}

/// The YuMi as MuJoCo has it, for a log's frames and scene: its bodies, geoms, and every body's
/// pose at each logged step of a run.
pub struct RobotScene {
    /// The bodies (MuJoCo's order).
    pub bodies: Vec<Body>,
    /// The geoms a viewer draws.
    pub geoms: Vec<Geom>,
    /// Every body's world pose at each logged step (steps 0, [`LOG_EVERY`], ...).
    pub poses: Vec<Vec<BodyPose>>,
}

impl RobotScene {
    /// The poses of every body at the logged steps of `rec` (the moving `arm` at its executed
    /// q, the other at its recorded q), by MuJoCo's kinematics on `sim`.
    /// An error names the step whose state MuJoCo could not take.
    pub fn of_run(sim: &mut Sim, arm: Arm, rec: &Record) -> Result<RobotScene, ExperimentError> {
        let mut poses = Vec::with_capacity(rec.t.len() / LOG_EVERY + 1);
        for k in (0..rec.t.len()).step_by(LOG_EVERY) {
            poses.push(
                sim.body_poses(&[(arm, &rec.q[k]), (arm.other(), &rec.other_q[k])])
                    .map_err(|e| ExperimentError::run(format!("step {k} of the run"), e.to_string()))?,
            );
        }
        Ok(RobotScene { bodies: sim.bodies(), geoms: sim.geoms(), poses })
    }

    /// The index of body `name`.
    pub fn body(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }
}

/// Writes the log of `rec` (and `metrics`) to `path`, atomically. The log is written in memory
/// first and read back (every logged message in the file, [`write_log`]) before it is renamed
/// into place: the SDK's log calls return nothing, so a lost message shows only here.
pub fn write(
    path: &Path,
    rec: &Record,
    metrics: &Metrics,
    scene: &RobotScene,
    model: &Model,
    demo: &Demonstrated,
) -> Result<(), ExperimentError> {
    let fail = |message: String| ExperimentError::Log { path: path.to_path_buf(), message };
    let (bytes, logged) =
        write_log(Cursor::new(Vec::new()), rec, metrics, scene, model, demo).map_err(|e| fail(e.to_string()))?;
    let bytes = bytes.into_inner();
    let summary = mcap::Summary::read(&bytes).map_err(|e| fail(format!("reading the log back: {e}")))?;
    let in_file = summary.and_then(|s| s.stats).map_or(0, |s| s.message_count);
    if in_file != logged {
        return Err(fail(format!("{logged} messages logged, {in_file} in the file")));
    }
    crate::io::write_atomic_with(path, |w| w.write_all(&bytes)).map_err(|e| fail(e.to_string()))
}

/// The messages of a log, in time order, to `w`, through Foxglove's SDK (one context and one
/// MCAP sink per log, zstd chunks): the writer back and the number of messages logged.
pub fn write_log<W: Write + Seek + Send + 'static>(
    w: W,
    rec: &Record,
    metrics: &Metrics,
    scene: &RobotScene,
    model: &Model,
    demo: &Demonstrated,
) -> Result<(W, u64), foxglove::FoxgloveError> {
    let ctx = foxglove::Context::new();
    let options = mcap::WriteOptions::new().compression(Some(mcap::Compression::Zstd)).profile("");
    let sink = foxglove::McapWriter::with_options(options).context(&ctx).create(w)?;
    let json = |topic: &str, name: &str, schema: &[u8]| {
        ctx.channel_builder(topic)
            .message_encoding("json")
            .schema(foxglove::Schema::new(name, "jsonschema", schema.to_vec()))
            .build_raw()
    };
    let description = json("/robot_description", "std_msgs/String", DESCRIPTION_SCHEMA.as_bytes())?;
    let tf: Channel<FrameTransforms> = ctx.channel_builder("/tf").build();
    let [robot, human, paths]: [Channel<SceneUpdate>; 3] =
        ["/scene/robot", "/scene/human", "/scene/paths"].map(|t| ctx.channel_builder(t).build());
    let vectors = ["/joint_states", "/reference", "/torque"]
        .map(|t| json(t, "psm.JointVector", VECTOR_SCHEMA.as_bytes()))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let metrics_ch = json("/metrics", "psm.Metrics", br#"{"type":"object"}"#)?;
    let mut logged = 0u64;
    let mut raw = |ch: &foxglove::RawChannel, t: f64, msg: &serde_json::Value| {
        ch.log_with_meta(&serde_json::to_vec(msg).expect("serialisable"), PartialMetadata::with_log_time(nanos(t)));
        logged += 1;
    };
    let urdf = std::fs::read_to_string(YUMI_URDF)?;
    let urdf = robot_description::with_capsule_visuals(&urdf, &scene.bodies, &scene.geoms)
        .map_err(|e| std::io::Error::other(format!("{YUMI_URDF}: {e}")))?;
    raw(&description, 0.0, &serde_json::json!({ "data": urdf }));
    robot.log_with_time(&robot_scene(scene), nanos(0.0));
    paths.log_with_time(&path_scene(scene, model, demo), nanos(0.0));
    let mut typed = 2u64;
    let names: Vec<String> = scene.bodies.iter().map(|b| b.name.clone()).collect();
    let parents: Vec<Option<usize>> = scene.bodies.iter().map(|b| b.parent).collect();
    let mut next_demo = 0;
    for (i, k) in (0..rec.t.len()).step_by(LOG_EVERY).enumerate() {
        let t = rec.t[k];
        // The demonstration's frames up to this instant (on the run's clock).
        while next_demo < demo.human.len() && demo.t[next_demo] - demo.t[0] <= t + 1e-9 {
            let td = demo.t[next_demo] - demo.t[0];
            human.log_with_time(&human_scene(td, &demo.human[next_demo]), nanos(td));
            next_demo += 1;
            typed += 1;
        }
        tf.log_with_time(&messages::body_transforms(t, &names, &parents, &scene.poses[i]), nanos(t));
        typed += 1;
        for (ch, values) in vectors.iter().zip([&rec.q[k], &rec.q_ref[k], &rec.tau[k]]) {
            raw(ch, t, &serde_json::json!({ "t": t, "values": values }));
        }
    }
    let end = rec.t[rec.t.len() - 1];
    raw(&metrics_ch, end, &serde_json::to_value(metrics).expect("serialisable"));
    let w = sink.close()?;
    Ok((w, logged + typed))
}

/// One entity per body with geoms, in the body's frame and locked to it.
pub fn robot_scene(scene: &RobotScene) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = Vec::new();
    for (b, body) in scene.bodies.iter().enumerate() {
        let geoms: Vec<&Geom> = scene.geoms.iter().filter(|g| g.body == b).collect();
        if geoms.is_empty() {
            continue;
        }
        let mut e = messages::entity(
            0.0,
            &body.name,
            &format!("robot/{}", body.name),
            true,
            &[("body", &body.name), ("source", "MJCF geoms")],
        );
        for g in geoms {
            messages::add_geom(&mut e, g);
        }
        entities.push(e);
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

/// The demonstrated end-effector path (our FK of the correspondence Q at the payload frame) and
/// the executed one (MuJoCo's payload body at the logged steps), as lines in `world`.
pub fn path_scene(scene: &RobotScene, model: &Model, demo: &Demonstrated) -> SceneUpdate {
    let payload = model.payload_frame().expect("the YuMi has a payload frame");
    let body = scene.body(&model.frames[payload].name).expect("the MJCF has the payload body");
    let executed: Vec<Vector3<f64>> = scene.poses.iter().map(|p| Vector3::from(p[body].pos)).collect();
    let line = |id: &str, what: &str, points: &[Vector3<f64>], colour| {
        let mut e = messages::entity(0.0, WORLD, id, false, &[("path", what)]);
        e.lines.push(messages::line_strip(points, 0.004, colour));
        e
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![
            line(
                "paths/demonstrated",
                "demonstrated end effector (FK of the correspondence Q, payload frame)",
                demo.end_effector,
                DEMONSTRATED,
            ),
            line("paths/executed", "executed end effector (MuJoCo, payload body)", &executed, EXECUTED),
        ],
    }
}

/// The human's arm at one frame: a sphere at each marker and a line through them, in `world`.
pub fn human_scene(t: f64, arm: &HumanArm) -> SceneUpdate {
    let mut e = messages::entity(
        t,
        WORLD,
        "human/arm",
        false,
        &[("markers", if arm.finger.is_some() { "shoulder, elbow, wrist, finger" } else { "shoulder, elbow, wrist" })],
    );
    let points = arm.points();
    for p in &points {
        e.spheres.push(SpherePrimitive {
            pose: Some(messages::pose(messages::vector([p.x, p.y, p.z]), messages::identity())),
            size: Some(messages::vector([0.03; 3])),
            color: Some(messages::color(HUMAN)),
        });
    }
    e.lines.push(messages::line_strip(&points, 0.012, HUMAN));
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}
