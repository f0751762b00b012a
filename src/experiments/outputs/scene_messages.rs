//! The YuMi, the human and the paths as Foxglove's well-known messages, built from the types of
//! Foxglove's SDK (crate `foxglove`, [`foxglove::messages`]): `FrameTransforms` (the frames a 3D
//! panel places things in) and `SceneUpdate` (entities of cubes, spheres, cylinders and lines in
//! a frame). The SDK encodes them as protobuf and writes their schemas (protobuf descriptors)
//! into the MCAP file itself; `tests/foxglove.rs` decodes every message back through the SDK.
//!
//! Units as Foxglove's: metres, unit quaternions (x, y, z, w), colours in [0, 1].
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, KeyValuePair, LinePrimitive, Point3,
    Pose, Quaternion, SceneEntity, SpherePrimitive, Timestamp, Vector3,
};
use nalgebra::{Quaternion as NQuaternion, UnitQuaternion, Vector3 as NVector3};

use crate::mujoco::scene::{BodyPose, Geom, Shape};

/// Nanoseconds of `t` [s] since the run's start (negative times clamp to 0): a log time.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// The time stamp of `t` [s] since the run's start.
pub fn timestamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A Foxglove vector from (x, y, z) [m].
pub fn vector(v: [f64; 3]) -> Vector3 {
    Vector3 { x: v[0], y: v[1], z: v[2] }
}

/// A Foxglove point from `p` [m].
pub fn point(p: &NVector3<f64>) -> Point3 {
    Point3 { x: p.x, y: p.y, z: p.z }
}

/// A Foxglove quaternion from MuJoCo's (w, x, y, z).
pub fn quaternion_wxyz(q: [f64; 4]) -> Quaternion {
    Quaternion { x: q[1], y: q[2], z: q[3], w: q[0] }
}

/// The identity rotation.
pub fn identity() -> Quaternion {
    Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
}

/// A pose at `position` [m] with orientation `orientation`.
pub fn pose(position: Vector3, orientation: Quaternion) -> Pose {
    Pose { position: Some(position), orientation: Some(orientation) }
}

/// A colour from (red, green, blue, alpha) in [0, 1].
pub fn color(c: [f64; 4]) -> Color {
    Color { r: c[0], g: c[1], b: c[2], a: c[3] }
}

/// An entity with no primitives yet: at `t` [s], in `frame_id`, named `id`, locked to its frame
/// or not, with `metadata`; it stays until replaced (lifetime zero).
pub fn entity(t: f64, frame_id: &str, id: &str, frame_locked: bool, metadata: &[(&str, &str)]) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: frame_id.into(),
        id: id.into(),
        frame_locked,
        metadata: metadata.iter().map(|(k, v)| KeyValuePair { key: (*k).into(), value: (*v).into() }).collect(),
        ..Default::default()
    }
}

/// A line strip through `points` [m], `thickness` [m] wide, in one colour.
pub fn line_strip(points: &[NVector3<f64>], thickness: f64, c: [f64; 4]) -> LinePrimitive {
    LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(pose(vector([0.0; 3]), identity())),
        thickness,
        scale_invariant: false,
        points: points.iter().map(point).collect(),
        color: Some(color(c)),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// A unit quaternion from MuJoCo's (w, x, y, z).
fn unit_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(NQuaternion::new(q[0], q[1], q[2], q[3]))
}

/// The transform of each body other than the world in its parent's frame at `t` [s], from the
/// world poses `poses` of all bodies (MuJoCo's order, the world first) and their parents and
/// names: `translation = R_p^T (x_c - x_p)`, `rotation = q_p^-1 q_c`.
pub fn body_transforms(t: f64, names: &[String], parents: &[Option<usize>], poses: &[BodyPose]) -> FrameTransforms {
    let transforms = (0..poses.len())
        .filter_map(|b| {
            let p = parents[b]?;
            let (qp, qc) = (unit_wxyz(poses[p].quat), unit_wxyz(poses[b].quat));
            let d = NVector3::from(poses[b].pos) - NVector3::from(poses[p].pos);
            let rel = qp.inverse() * qc;
            let tr = qp.inverse_transform_vector(&d);
            Some(FrameTransform {
                timestamp: Some(timestamp(t)),
                parent_frame_id: names[p].clone(),
                child_frame_id: names[b].clone(),
                translation: Some(vector([tr.x, tr.y, tr.z])),
                rotation: Some(Quaternion { x: rel.i, y: rel.j, z: rel.k, w: rel.w }),
            })
        })
        .collect();
    FrameTransforms { transforms }
}

/// The primitives that draw `geom` in its body's frame, added to `entity`: a box, a sphere, a
/// cylinder, or a capsule as a cylinder and a sphere at each end.
pub fn add_geom(entity: &mut SceneEntity, geom: &Geom) {
    let orientation = quaternion_wxyz(geom.quat);
    let at = pose(vector(geom.pos), orientation);
    let c = color(geom.rgba.map(f64::from));
    let ball =
        |pose: Pose, r: f64| SpherePrimitive { pose: Some(pose), size: Some(vector([2.0 * r; 3])), color: Some(c) };
    let rod = |r: f64, half: f64| CylinderPrimitive {
        pose: Some(at),
        size: Some(vector([2.0 * r, 2.0 * r, 2.0 * half])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(c),
    };
    match geom.shape {
        Shape::Box { half } => entity.cubes.push(CubePrimitive {
            pose: Some(at),
            size: Some(vector(half.map(|h| 2.0 * h))),
            color: Some(c),
        }),
        Shape::Sphere { radius } => entity.spheres.push(ball(at, radius)),
        Shape::Cylinder { radius, half_length } => entity.cylinders.push(rod(radius, half_length)),
        Shape::Capsule { radius, half_length } => {
            entity.cylinders.push(rod(radius, half_length));
            let q = unit_wxyz(geom.quat);
            for sign in [-1.0, 1.0] {
                let end = NVector3::from(geom.pos) + q * NVector3::new(0.0, 0.0, sign * half_length);
                entity.spheres.push(ball(pose(vector([end.x, end.y, end.z]), orientation), radius));
            }
        }
    }
}
