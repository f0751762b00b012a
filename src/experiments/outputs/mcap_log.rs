//! One MCAP file per closed-loop run, for Foxglove (docs/results.md, "Seeing a run in Foxglove";
//! layout `docs/foxglove-layout.json`). JSON messages, zstd-compressed chunks. Channels:
//!
//! | topic | schema | what | rate |
//! |---|---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | every body of the YuMi in its parent (both arms, grippers, payloads), from MuJoCo's body poses | 200 Hz |
//! | `/scene/robot` | `foxglove.SceneUpdate` | one entity per body with its MJCF geoms (capsules as cylinder + spheres, the payload's box), locked to its frame | once |
//! | `/scene/human` | `foxglove.SceneUpdate` | the demonstration's shoulder, elbow, wrist (and finger) markers mapped onto the robot (`correspondence::overlay`), in `world` | each demonstration frame |
//! | `/scene/paths` | `foxglove.SceneUpdate` | the demonstrated end-effector path (our FK of the correspondence Q) and the executed one (MuJoCo's payload body), in `world` | once |
//! | `/joint_states`, `/reference`, `/torque` | `psm.JointVector` | executed q [rad], the policy's reference [rad], applied tau [N m] | 200 Hz |
//! | `/metrics` | `psm.Metrics` | the run's figures | once, at the end |
//!
//! Written through a temporary file and a rename ([`crate::io::write_atomic_with`]).
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

use nalgebra::Vector3;

use super::foxglove::{self, Color, LinePrimitive, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Time};
use crate::closed_loop::{Metrics, Record};
use crate::correspondence::overlay::HumanArm;
use crate::experiments::error::ExperimentError;
use crate::mujoco::scene::{Body, BodyPose, Geom};
use crate::mujoco::sim::Sim;
use crate::robot::{Arm, Data, Model};

const VECTOR_SCHEMA: &str = r#"{"type":"object","properties":{"t":{"type":"number","description":"time [s]"},"values":{"type":"array","items":{"type":"number"},"description":"one per joint, kinematic order joint_1, 2, 7, 3, 4, 5, 6"}}}"#;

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

/// Writes the log of `rec` (and `metrics`) to `path`, atomically.
pub fn write(
    path: &Path,
    rec: &Record,
    metrics: &Metrics,
    scene: &RobotScene,
    model: &Model,
    demo: &Demonstrated,
) -> Result<(), ExperimentError> {
    crate::io::write_atomic_with(path, |w| {
        write_log(w, rec, metrics, scene, model, demo).map_err(std::io::Error::other)
    })
    .map_err(|e| ExperimentError::Log { path: path.to_path_buf(), message: e.to_string() })
}

/// The messages of a log, in time order, to `w`.
pub fn write_log<W: Write + Seek>(
    w: W,
    rec: &Record,
    metrics: &Metrics,
    scene: &RobotScene,
    model: &Model,
    demo: &Demonstrated,
) -> Result<(), mcap::McapError> {
    let mut w = mcap::WriteOptions::new().compression(Some(mcap::Compression::Zstd)).profile("").create(w)?;
    let vec_schema = w.add_schema("psm.JointVector", "jsonschema", VECTOR_SCHEMA.as_bytes())?;
    let metrics_schema = w.add_schema("psm.Metrics", "jsonschema", br#"{"type":"object"}"#)?;
    let tf_schema =
        w.add_schema(foxglove::FRAME_TRANSFORMS, "jsonschema", foxglove::FRAME_TRANSFORMS_SCHEMA.as_bytes())?;
    let scene_schema = w.add_schema(foxglove::SCENE_UPDATE, "jsonschema", foxglove::SCENE_UPDATE_SCHEMA.as_bytes())?;
    let meta = BTreeMap::new();
    let mut channel = |schema: u16, topic: &str| w.add_channel(schema, topic, "json", &meta);
    let tf = channel(tf_schema, "/tf")?;
    let robot = channel(scene_schema, "/scene/robot")?;
    let human = channel(scene_schema, "/scene/human")?;
    let paths = channel(scene_schema, "/scene/paths")?;
    let vectors: Vec<u16> =
        ["/joint_states", "/reference", "/torque"].iter().map(|t| channel(vec_schema, t)).collect::<Result<_, _>>()?;
    let metrics_ch = channel(metrics_schema, "/metrics")?;
    let mut seq = 0u32;
    let mut put = |w: &mut mcap::Writer<W>, ch: u16, t: f64, msg: &dyn erased::Json| -> Result<(), mcap::McapError> {
        let ns = Time::nanos(t);
        w.write_to_known_channel(
            &mcap::records::MessageHeader { channel_id: ch, sequence: seq, log_time: ns, publish_time: ns },
            &msg.to_json(),
        )?;
        seq += 1;
        Ok(())
    };
    put(&mut w, robot, 0.0, &robot_scene(scene))?;
    put(&mut w, paths, 0.0, &path_scene(scene, model, demo))?;
    let names: Vec<String> = scene.bodies.iter().map(|b| b.name.clone()).collect();
    let parents: Vec<Option<usize>> = scene.bodies.iter().map(|b| b.parent).collect();
    let mut next_demo = 0;
    for (i, k) in (0..rec.t.len()).step_by(LOG_EVERY).enumerate() {
        let t = rec.t[k];
        // The demonstration's frames up to this instant (on the run's clock).
        while next_demo < demo.human.len() && demo.t[next_demo] - demo.t[0] <= t + 1e-9 {
            let td = demo.t[next_demo] - demo.t[0];
            put(&mut w, human, td, &human_scene(td, &demo.human[next_demo]))?;
            next_demo += 1;
        }
        put(&mut w, tf, t, &foxglove::body_transforms(Time::from_seconds(t), &names, &parents, &scene.poses[i]))?;
        for (ch, values) in vectors.iter().zip([&rec.q[k], &rec.q_ref[k], &rec.tau[k]]) {
            put(&mut w, *ch, t, &serde_json::json!({ "t": t, "values": values }))?;
        }
    }
    let end = rec.t[rec.t.len() - 1];
    put(&mut w, metrics_ch, end, &serde_json::to_value(metrics).expect("serialisable"))?;
    w.finish()?;
    Ok(())
}

/// Messages as JSON bytes, whatever their type.
mod erased {
    /// A message that serialises to JSON.
    pub trait Json {
        /// Its JSON encoding.
        fn to_json(&self) -> Vec<u8>;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> Vec<u8> {
            serde_json::to_vec(self).expect("serialisable")
        }
    }
}

/// One entity per body with geoms, in the body's frame and locked to it.
pub fn robot_scene(scene: &RobotScene) -> SceneUpdate {
    let mut entities: Vec<SceneEntity> = Vec::new();
    for (b, body) in scene.bodies.iter().enumerate() {
        let geoms: Vec<&Geom> = scene.geoms.iter().filter(|g| g.body == b).collect();
        if geoms.is_empty() {
            continue;
        }
        let mut e = SceneEntity::new(
            Time::ZERO,
            &body.name,
            &format!("robot/{}", body.name),
            true,
            &[("body", &body.name), ("source", "MJCF geoms")],
        );
        for g in geoms {
            foxglove::add_geom(&mut e, g);
        }
        entities.push(e);
    }
    SceneUpdate { deletions: Vec::new(), entities }
}

/// The demonstrated end-effector path (our FK of the correspondence Q at the payload frame) and
/// the executed one (MuJoCo's payload body at the logged steps), as lines in `world`.
pub fn path_scene(scene: &RobotScene, model: &Model, demo: &Demonstrated) -> SceneUpdate {
    let payload = model.payload_frame().expect("the YuMi has a payload frame");
    let demonstrated: Vec<foxglove::Vector3> = demo.end_effector.iter().map(|p| p.into()).collect();
    let body = scene.body(&model.frames[payload].name).expect("the MJCF has the payload body");
    let executed: Vec<foxglove::Vector3> = scene.poses.iter().map(|p| p[body].pos.into()).collect();
    let line = |id: &str, what: &str, points, colour| {
        let mut e = SceneEntity::new(Time::ZERO, WORLD, id, false, &[("path", what)]);
        e.lines.push(LinePrimitive::strip(points, 0.004, Color::rgba(colour)));
        e
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![
            line(
                "paths/demonstrated",
                "demonstrated end effector (FK of the correspondence Q, payload frame)",
                demonstrated,
                DEMONSTRATED,
            ),
            line("paths/executed", "executed end effector (MuJoCo, payload body)", executed, EXECUTED),
        ],
    }
}

/// The human's arm at one frame: a sphere at each marker and a line through them, in `world`.
pub fn human_scene(t: f64, arm: &HumanArm) -> SceneUpdate {
    let mut e = SceneEntity::new(
        Time::from_seconds(t),
        WORLD,
        "human/arm",
        false,
        &[("markers", if arm.finger.is_some() { "shoulder, elbow, wrist, finger" } else { "shoulder, elbow, wrist" })],
    );
    let points = arm.points();
    let colour = Color::rgba(HUMAN);
    for p in &points {
        e.spheres.push(SpherePrimitive {
            pose: Pose { position: p.into(), orientation: Quaternion::IDENTITY },
            size: (&Vector3::repeat(0.03)).into(),
            color: colour,
        });
    }
    e.lines.push(LinePrimitive::strip(points.iter().map(|p| p.into()).collect(), 0.012, colour));
    SceneUpdate { deletions: Vec::new(), entities: vec![e] }
}
