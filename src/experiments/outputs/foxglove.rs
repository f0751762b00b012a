//! Foxglove's well-known message schemas, as their JSON encoding: `foxglove.FrameTransforms`
//! (the frames a 3D panel places things in) and `foxglove.SceneUpdate` (entities of cubes,
//! spheres, cylinders and lines in a frame). The schemas themselves are vendored in
//! `schemas/foxglove/` from Foxglove's npm package (its README says which version) and embedded
//! here for the MCAP channels ([`FRAME_TRANSFORMS_SCHEMA`], [`SCENE_UPDATE_SCHEMA`]);
//! `tests/foxglove.rs` validates every message against them.
//!
//! Units as Foxglove's: metres, unit quaternions (x, y, z, w), colours in [0, 1].
use nalgebra::{Quaternion as NQuaternion, UnitQuaternion, Vector3 as NVector3};
use serde::Serialize;

use crate::mujoco::scene::{BodyPose, Geom, Shape};

/// Name of the schema `foxglove.FrameTransforms`.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Name of the schema `foxglove.SceneUpdate`.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// The JSON schema of `foxglove.FrameTransforms`, as Foxglove publishes it.
pub const FRAME_TRANSFORMS_SCHEMA: &str = include_str!("../../../schemas/foxglove/FrameTransforms.json");
/// The JSON schema of `foxglove.SceneUpdate`, as Foxglove publishes it.
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("../../../schemas/foxglove/SceneUpdate.json");

/// A time stamp: seconds and nanoseconds since the run's start (`time` in the schemas).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Time {
    /// Whole seconds [s].
    pub sec: u32,
    /// Nanoseconds [ns], 0..1e9.
    pub nsec: u32,
}

impl Time {
    /// The time `t` [s] (>= 0) rounded to the nanosecond.
    pub fn from_seconds(t: f64) -> Time {
        let ns = Self::nanos(t);
        Time { sec: (ns / 1_000_000_000) as u32, nsec: (ns % 1_000_000_000) as u32 }
    }

    /// `t` [s] (>= 0) in nanoseconds, as MCAP's log times.
    pub fn nanos(t: f64) -> u64 {
        (t.max(0.0) * 1e9).round() as u64
    }

    /// Zero (a lifetime of zero: the entity stays until replaced).
    pub const ZERO: Time = Time { sec: 0, nsec: 0 };
}

/// A vector or point [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from(v: [f64; 3]) -> Self {
        Vector3 { x: v[0], y: v[1], z: v[2] }
    }
}

impl From<&NVector3<f64>> for Vector3 {
    fn from(v: &NVector3<f64>) -> Self {
        Vector3 { x: v.x, y: v.y, z: v.z }
    }
}

/// A unit quaternion, Foxglove's order (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// From MuJoCo's order (w, x, y, z).
    pub fn from_wxyz(q: [f64; 4]) -> Self {
        Quaternion { x: q[1], y: q[2], z: q[3], w: q[0] }
    }

    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
}

/// A pose: position [m] and orientation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    /// Position [m].
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The identity.
    pub const IDENTITY: Pose = Pose { position: Vector3 { x: 0.0, y: 0.0, z: 0.0 }, orientation: Quaternion::IDENTITY };
}

/// A colour, components in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha (1: opaque).
    pub a: f64,
}

impl Color {
    /// From (r, g, b, a).
    pub fn rgba(c: [f64; 4]) -> Color {
        Color { r: c[0], g: c[1], b: c[2], a: c[3] }
    }
}

/// `foxglove.FrameTransform`: the pose of `child_frame_id` in `parent_frame_id`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransform {
    /// When.
    pub timestamp: Time,
    /// The parent frame's name.
    pub parent_frame_id: String,
    /// The child frame's name.
    pub child_frame_id: String,
    /// The child's origin in the parent frame [m].
    pub translation: Vector3,
    /// The child's orientation in the parent frame.
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameTransforms {
    /// The transforms.
    pub transforms: Vec<FrameTransform>,
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.CubePrimitive`: a box centred at `pose`, edge lengths `size` [m].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CubePrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Edge lengths [m].
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.SpherePrimitive`: an ellipsoid centred at `pose`, diameters `size` [m].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpherePrimitive {
    /// Centre.
    pub pose: Pose,
    /// Diameters along x, y, z [m].
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: along the pose's z axis, `size` = (diameter, diameter, length).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CylinderPrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Diameters along x, y and the length along z [m].
    pub size: Vector3,
    /// Scale of the bottom face (1: a cylinder).
    pub bottom_scale: f64,
    /// Scale of the top face.
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive` as a line strip (type 0) through `points`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    /// 0: LINE_STRIP, 1: LINE_LOOP, 2: LINE_LIST.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin of the points.
    pub pose: Pose,
    /// Width [m] (or pixels if `scale_invariant`).
    pub thickness: f64,
    /// Width in pixels rather than metres.
    pub scale_invariant: bool,
    /// The points [m].
    pub points: Vec<Vector3>,
    /// Colour of the whole line.
    pub color: Color,
    /// Per-point colours (none).
    pub colors: Vec<Color>,
    /// Indices into `points` (none: all in order).
    pub indices: Vec<u32>,
}

impl LinePrimitive {
    /// A line strip through `points` [m], `thickness` [m] wide.
    pub fn strip(points: Vec<Vector3>, thickness: f64, color: Color) -> Self {
        LinePrimitive {
            kind: 0,
            pose: Pose::IDENTITY,
            thickness,
            scale_invariant: false,
            points,
            color,
            colors: Vec::new(),
            indices: Vec::new(),
        }
    }
}

/// `foxglove.SceneEntity`: primitives in one frame. The kinds this project draws are filled;
/// arrows, triangles, texts and models stay empty (as the schema still requires them).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    /// When.
    pub timestamp: Time,
    /// The frame the primitives are in.
    pub frame_id: String,
    /// Identifier (an entity with the same id replaces this one).
    pub id: String,
    /// How long it stays (zero: until replaced).
    pub lifetime: Time,
    /// Follow `frame_id` as it moves (true) or stay where it was drawn.
    pub frame_locked: bool,
    /// What it is.
    pub metadata: Vec<KeyValuePair>,
    /// Empty.
    pub arrows: Vec<serde_json::Value>,
    /// Boxes.
    pub cubes: Vec<CubePrimitive>,
    /// Spheres.
    pub spheres: Vec<SpherePrimitive>,
    /// Cylinders.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Empty.
    pub triangles: Vec<serde_json::Value>,
    /// Empty.
    pub texts: Vec<serde_json::Value>,
    /// Empty.
    pub models: Vec<serde_json::Value>,
}

impl SceneEntity {
    /// An empty entity `id` in `frame_id` at `timestamp`, staying until replaced.
    pub fn new(timestamp: Time, frame_id: &str, id: &str, frame_locked: bool, metadata: &[(&str, &str)]) -> Self {
        SceneEntity {
            timestamp,
            frame_id: frame_id.into(),
            id: id.into(),
            lifetime: Time::ZERO,
            frame_locked,
            metadata: metadata.iter().map(|(k, v)| KeyValuePair { key: (*k).into(), value: (*v).into() }).collect(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `foxglove.SceneUpdate`: entities added or replaced (no deletions here).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneUpdate {
    /// Empty.
    pub deletions: Vec<serde_json::Value>,
    /// The entities.
    pub entities: Vec<SceneEntity>,
}

/// A unit quaternion from MuJoCo's (w, x, y, z).
fn unit_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(NQuaternion::new(q[0], q[1], q[2], q[3]))
}

/// The transform of each body other than the world in its parent's frame, from the world poses
/// `poses` of all bodies (MuJoCo's order, the world first) and their parents and names:
/// `translation = R_p^T (x_c - x_p)`, `rotation = q_p^-1 q_c`.
pub fn body_transforms(
    timestamp: Time,
    names: &[String],
    parents: &[Option<usize>],
    poses: &[BodyPose],
) -> FrameTransforms {
    let transforms = (0..poses.len())
        .filter_map(|b| {
            let p = parents[b]?;
            let (qp, qc) = (unit_wxyz(poses[p].quat), unit_wxyz(poses[b].quat));
            let d = NVector3::from(poses[b].pos) - NVector3::from(poses[p].pos);
            let rel = qp.inverse() * qc;
            let t = qp.inverse_transform_vector(&d);
            Some(FrameTransform {
                timestamp,
                parent_frame_id: names[p].clone(),
                child_frame_id: names[b].clone(),
                translation: (&t).into(),
                rotation: Quaternion { x: rel.i, y: rel.j, z: rel.k, w: rel.w },
            })
        })
        .collect();
    FrameTransforms { transforms }
}

/// The primitives that draw `geom` in its body's frame, added to `entity`: a box, a sphere, a
/// cylinder, or a capsule as a cylinder and a sphere at each end.
pub fn add_geom(entity: &mut SceneEntity, geom: &Geom) {
    let pose = Pose { position: geom.pos.into(), orientation: Quaternion::from_wxyz(geom.quat) };
    let color = Color::rgba(geom.rgba.map(f64::from));
    let ball =
        |pose: Pose, r: f64| SpherePrimitive { pose, size: Vector3 { x: 2.0 * r, y: 2.0 * r, z: 2.0 * r }, color };
    let rod = |r: f64, half: f64| CylinderPrimitive {
        pose,
        size: Vector3 { x: 2.0 * r, y: 2.0 * r, z: 2.0 * half },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    };
    match geom.shape {
        Shape::Box { half } => entity.cubes.push(CubePrimitive {
            pose,
            size: Vector3 { x: 2.0 * half[0], y: 2.0 * half[1], z: 2.0 * half[2] },
            color,
        }),
        Shape::Sphere { radius } => entity.spheres.push(ball(pose, radius)),
        Shape::Cylinder { radius, half_length } => entity.cylinders.push(rod(radius, half_length)),
        Shape::Capsule { radius, half_length } => {
            entity.cylinders.push(rod(radius, half_length));
            let q = unit_wxyz(geom.quat);
            for sign in [-1.0, 1.0] {
                let end = NVector3::from(geom.pos) + q * NVector3::new(0.0, 0.0, sign * half_length);
                entity.spheres.push(ball(Pose { position: (&end).into(), orientation: pose.orientation }, radius));
            }
        }
    }
}
