//! What a 3D viewer draws of the MuJoCo YuMi, read from the compiled MJCF: every body (name,
//! parent), the geoms fixed to each (collision capsules, the payload's visual box), and every
//! body's world pose for a state of both arms (MuJoCo's forward kinematics, `mj_kinematics`).
//! The MCAP log turns these into Foxglove's frames and scene entities
//! (`experiments::scene_messages`) and the capsules into the URDF's visuals
//! (`experiments::robot_description`).
use mujoco_rs::wrappers::mj_model::{MjtGeomBase, MjtObjBase};

use super::sim::Sim;
use crate::error::InputError;
use crate::robot::Arm;

/// A body of the MuJoCo model.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Its MJCF name (the URDF link's; `world` for MuJoCo's world body).
    pub name: String,
    /// Index of its parent body (`None` for the world body, index 0).
    pub parent: Option<usize>,
}

/// A geom's shape, sizes in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A capsule along the geom frame's z axis.
    Capsule {
        /// Radius [m].
        radius: f64,
        /// Half length of the cylinder between the two half spheres [m].
        half_length: f64,
    },
    /// A cylinder along the geom frame's z axis.
    Cylinder {
        /// Radius [m].
        radius: f64,
        /// Half length [m].
        half_length: f64,
    },
    /// A box.
    Box {
        /// Half sizes along x, y, z [m].
        half: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius [m].
        radius: f64,
    },
}

/// A geom fixed to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    /// Its MJCF name.
    pub name: String,
    /// Index of the body it is fixed to.
    pub body: usize,
    /// Its shape.
    pub shape: Shape,
    /// Position in the body's frame [m].
    pub pos: [f64; 3],
    /// Orientation in the body's frame, unit quaternion (w, x, y, z) as MuJoCo stores it.
    pub quat: [f64; 4],
    /// Colour (red, green, blue, alpha in [0, 1]).
    pub rgba: [f32; 4],
}

/// A body's pose in MuJoCo's world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose {
    /// Position [m].
    pub pos: [f64; 3],
    /// Orientation, unit quaternion (w, x, y, z).
    pub quat: [f64; 4],
}

impl Sim {
    /// Every body of the model, in MuJoCo's order (the world first, each parent before its
    /// children).
    pub fn bodies(&self) -> Vec<Body> {
        let m = self.model();
        (0..m.ffi().nbody as usize)
            .map(|b| Body {
                name: m.id_to_name(MjtObjBase::mjOBJ_BODY, b).map_or_else(|| format!("body{b}"), str::to_string),
                parent: (b > 0).then(|| m.body_parentid()[b] as usize),
            })
            .collect()
    }

    /// The geoms fixed to bodies other than the world (the floor plane is the viewer's own
    /// grid), with the shapes a viewer draws; other shapes (meshes, height fields) are left out.
    pub fn geoms(&self) -> Vec<Geom> {
        let m = self.model();
        (0..m.ffi().ngeom as usize)
            .filter_map(|g| {
                let body = m.geom_bodyid()[g] as usize;
                let s = m.geom_size()[g];
                let shape = match m.geom_type()[g] {
                    MjtGeomBase::mjGEOM_CAPSULE => Shape::Capsule { radius: s[0], half_length: s[1] },
                    MjtGeomBase::mjGEOM_CYLINDER => Shape::Cylinder { radius: s[0], half_length: s[1] },
                    MjtGeomBase::mjGEOM_BOX => Shape::Box { half: s },
                    MjtGeomBase::mjGEOM_SPHERE => Shape::Sphere { radius: s[0] },
                    _ => return None,
                };
                (body > 0).then(|| Geom {
                    name: m.id_to_name(MjtObjBase::mjOBJ_GEOM, g).map_or_else(|| format!("geom{g}"), str::to_string),
                    body,
                    shape,
                    pos: m.geom_pos()[g],
                    quat: m.geom_quat()[g],
                    rgba: m.geom_rgba()[g],
                })
            })
            .collect()
    }

    /// Every body's world pose (in [`Sim::bodies`]' order) with each of `arms` at its joint
    /// angles [rad] (7, kinematic order) and every other joint where MuJoCo's state has it:
    /// qpos written, then `mj_kinematics`. Velocities and the simulation's time are not touched.
    pub fn body_poses(&mut self, arms: &[(Arm, &[f64; 7])]) -> Result<Vec<BodyPose>, InputError> {
        for (arm, q) in arms {
            self.set_arm_q(*arm, &q[..])?;
        }
        self.data.kinematics();
        Ok(self.data.xpos().iter().zip(self.data.xquat()).map(|(p, q)| BodyPose { pos: *p, quat: *q }).collect())
    }
}
