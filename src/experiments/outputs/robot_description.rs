//! The URDF a log carries for Foxglove's 3D panel (topic `/robot_description`): the YuMi of
//! `models/yumi/yumi.urdf` (its links, joints and payload boxes, as they are) with a `<visual>`
//! for each of MuJoCo's collision capsules, which the URDF does not draw: a cylinder and a sphere
//! at each end, in the capsule's link. The panel places each link at the `/tf` frame of the same
//! name, so the robot it draws moves as MuJoCo's bodies did.
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use urdf_rs::{Color, Geometry, Material, Pose, Vec3, Vec4, Visual};

use crate::mujoco::scene::{Body, Geom, Shape};

/// Colour of the drawn capsules (red, green, blue, alpha in [0, 1]).
const LINK_COLOUR: [f64; 4] = [0.75, 0.75, 0.8, 1.0];

/// The URDF `text` with a visual for every capsule among `geoms` (of `bodies`, MuJoCo's order),
/// in the link named as the capsule's body. An error names the body no URDF link is named after,
/// or what urdf-rs could not read or write.
pub fn with_capsule_visuals(text: &str, bodies: &[Body], geoms: &[Geom]) -> Result<String, String> {
    let mut robot = urdf_rs::read_from_string(text).map_err(|e| format!("reading the URDF: {e}"))?;
    for geom in geoms {
        let Shape::Capsule { radius, half_length } = geom.shape else { continue };
        let body = &bodies[geom.body].name;
        let link = robot
            .links
            .iter_mut()
            .find(|l| &l.name == body)
            .ok_or_else(|| format!("MuJoCo body {body} (geom {}) is no link of the URDF", geom.name))?;
        let rot =
            UnitQuaternion::from_quaternion(Quaternion::new(geom.quat[0], geom.quat[1], geom.quat[2], geom.quat[3]));
        let (roll, pitch, yaw) = rot.euler_angles();
        let centre = Vector3::from(geom.pos);
        let visual = |name: String, at: Vector3<f64>, geometry: Geometry| Visual {
            name: Some(name),
            origin: Pose { xyz: Vec3([at.x, at.y, at.z]), rpy: Vec3([roll, pitch, yaw]) },
            geometry,
            material: Some(Material {
                name: "capsule".into(),
                color: Some(Color { rgba: Vec4(LINK_COLOUR) }),
                texture: None,
            }),
        };
        link.visual.push(visual(
            format!("{}_rod", geom.name),
            centre,
            Geometry::Cylinder { radius, length: 2.0 * half_length },
        ));
        for (end, sign) in [("a", -1.0), ("b", 1.0)] {
            let at = centre + rot * Vector3::new(0.0, 0.0, sign * half_length);
            link.visual.push(visual(format!("{}_end_{end}", geom.name), at, Geometry::Sphere { radius }));
        }
    }
    urdf_rs::write_to_string(&robot).map_err(|e| format!("writing the URDF: {e}"))
}
