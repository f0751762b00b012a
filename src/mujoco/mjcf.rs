//! The MuJoCo model (MJCF) written from the URDF, so that the URDF is the one source of truth
//! for names, order, axes, origins, limits, masses, centres of mass and inertias.
//! `cargo run --release --bin gen-mjcf` writes `models/yumi/yumi.xml`; a test checks the
//! committed file is what the generator writes, and another checks what MuJoCo compiles
//! from it against our [`crate::robot::model::Model`].
//!
//! What the URDF does not hold is set here and documented in `models/yumi/README.md`:
//! - a torque motor (gear 1) on every movable joint, control and force range +-`effort`;
//! - timestep, integrator, rotor armature; for a plant the controller does not know, viscous
//!   damping beyond the URDF's and Coulomb friction (`frictionloss`), none in the committed model;
//! - the URDF's visual boxes, spheres and cylinders as visual-only geoms (group 1, no contact);
//! - collision capsules along each link (link origin to each child joint origin). Each arm (each
//!   movable tree below the fixed base) collides with the base and with other arms, never with
//!   itself; links whose joint sits on the base do not collide with the base.
use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::robot::spatial::Pose;
use crate::robot::urdf::urdf_inertia;

/// What the MJCF needs beyond the URDF.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfOptions {
    /// Integration timestep [s].
    pub timestep: f64,
    /// MuJoCo integrator name (`Euler`, `RK4`, `implicit`, `implicitfast`).
    pub integrator: String,
    /// Rotor armature on every joint [kg m^2].
    pub armature: f64,
    /// Viscous damping added to the URDF's on every joint [N m s/rad]: a plant the controller's
    /// model (the URDF's) does not know; 0 for the committed model.
    pub extra_damping: f64,
    /// Coulomb friction (MuJoCo's `frictionloss`) on every joint [N m]; 0 (not written) for the
    /// committed model.
    pub frictionloss: f64,
    /// Radius of the collision capsules [m].
    pub capsule_radius: f64,
    /// A keyframe `home`: joint name -> angle [rad]; joints not named are at 0.
    pub home: Vec<(String, f64)>,
}

impl Default for MjcfOptions {
    fn default() -> Self {
        MjcfOptions {
            timestep: 0.001,
            integrator: "Euler".into(),
            armature: 0.0,
            extra_damping: 0.0,
            frictionloss: 0.0,
            capsule_radius: 0.035,
            home: yumi_home(),
        }
    }
}

/// The YuMi's home pose, used for the keyframe: ABB's (0, -130, 30, 0, 40, 0, -135) degrees in
/// ABB joint order 1..7, i.e. elbows out and back, grippers low beside the body, no contact.
/// [rad], kinematic order joint_1, 2, 7, 3, 4, 5, 6.
pub const YUMI_HOME_RIGHT: [f64; 7] = [0.0, -130.0 * DEG, -135.0 * DEG, 30.0 * DEG, 0.0, 40.0 * DEG, 0.0];

/// One degree [rad].
const DEG: f64 = std::f64::consts::PI / 180.0;

/// The home pose of both arms as (joint name, angle) pairs; the left arm mirrors the right
/// (joint_1, joint_7, joint_4 and joint_6 change sign).
pub fn yumi_home() -> Vec<(String, f64)> {
    let mut v = Vec::new();
    for (arm, sign) in [("r", [1.0; 7]), ("l", [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])] {
        for (k, (num, q)) in [1, 2, 7, 3, 4, 5, 6].iter().zip(YUMI_HOME_RIGHT).enumerate() {
            v.push((format!("yumi_joint_{num}_{arm}"), sign[k] * q));
        }
    }
    v
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

fn v3(v: &Vector3<f64>) -> String {
    format!("{:?} {:?} {:?}", v.x, v.y, v.z)
}

/// MJCF text for the robot in the URDF at `path`.
pub fn mjcf_from_urdf_file(path: &Path, opts: &MjcfOptions) -> Result<String, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io { path: path.into(), source })?;
    let robot = crate::robot::urdf::parse_urdf(&text, path)?;
    mjcf_from_urdf(&robot, path, opts)
}

/// MJCF text for `robot` (read from `path`, named in errors).
pub fn mjcf_from_urdf(robot: &urdf_rs::Robot, path: &Path, opts: &MjcfOptions) -> Result<String, ModelError> {
    let children: HashMap<&str, Vec<&urdf_rs::Joint>> = robot.joints.iter().fold(HashMap::new(), |mut m, j| {
        m.entry(j.parent.link.as_str()).or_default().push(j);
        m
    });
    let is_child: std::collections::HashSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&urdf_rs::Link> = robot.links.iter().filter(|l| !is_child.contains(l.name.as_str())).collect();
    if roots.len() != 1 {
        return Err(ModelError::BadChain {
            path: path.into(),
            message: format!("expected one root link, found {}", roots.len()),
        });
    }
    let root = roots[0];
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();

    let mut w = Writer {
        out: String::new(),
        opts,
        path,
        links: &links,
        children: &children,
        trees: 0,
        excludes: Vec::new(),
        motors: Vec::new(),
    };
    let o = &mut w.out;
    writeln!(
        o,
        "<!-- Generated from {} by `cargo run --release --bin gen-mjcf`; do not edit.",
        path.file_name().and_then(|s| s.to_str()).unwrap_or("the URDF")
    )
    .unwrap();
    writeln!(o, "     The URDF is the source of truth; models/yumi/README.md gives every number's provenance. -->")
        .unwrap();
    writeln!(o, "<mujoco model=\"{}\">", esc(&robot.name)).unwrap();
    writeln!(o, "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\"/>").unwrap();
    writeln!(
        o,
        "  <option timestep=\"{:?}\" integrator=\"{}\" gravity=\"0 0 -9.81\"/>",
        opts.timestep,
        esc(&opts.integrator)
    )
    .unwrap();
    writeln!(o, "  <visual><global offwidth=\"1280\" offheight=\"960\"/></visual>").unwrap();
    writeln!(o, "  <default><geom rgba=\"0.75 0.75 0.8 1\"/></default>").unwrap();
    writeln!(o, "  <worldbody>").unwrap();
    writeln!(o, "    <light pos=\"0 0 3\" dir=\"0 0 -1\"/>").unwrap();
    writeln!(o, "    <geom name=\"floor\" type=\"plane\" size=\"2 2 0.05\" rgba=\"0.3 0.35 0.4 1\" contype=\"0\" conaffinity=\"0\"/>").unwrap();
    // The root link is the world when it has no mass; otherwise it becomes a fixed body.
    let root_is_world = root.inertial.mass.value == 0.0;
    if root_is_world {
        w.children_of(&root.name, 2, None)?;
    } else {
        w.body(&root.name, &Pose::identity(), None, 2, None)?;
    }
    w.out.push_str("  </worldbody>\n");
    if !w.excludes.is_empty() {
        w.out.push_str("  <contact>\n");
        for (a, b) in w.excludes.clone() {
            writeln!(w.out, "    <exclude body1=\"{}\" body2=\"{}\"/>", esc(&a), esc(&b)).unwrap();
        }
        w.out.push_str("  </contact>\n");
    }
    w.out.push_str("  <actuator>\n");
    for (joint, effort) in w.motors.clone() {
        writeln!(w.out, "    <motor name=\"{0}_motor\" joint=\"{0}\" gear=\"1\" ctrlrange=\"{1:?} {2:?}\" forcerange=\"{1:?} {2:?}\"/>", esc(&joint), -effort, effort).unwrap();
    }
    w.out.push_str("  </actuator>\n");
    // Keyframe in MuJoCo's joint order (the order bodies were written).
    let home: HashMap<&str, f64> = opts.home.iter().map(|(n, q)| (n.as_str(), *q)).collect();
    let qpos: Vec<String> =
        w.motors.iter().map(|(j, _)| format!("{:?}", home.get(j.as_str()).copied().unwrap_or(0.0))).collect();
    writeln!(w.out, "  <keyframe><key name=\"home\" qpos=\"{}\"/></keyframe>", qpos.join(" ")).unwrap();
    w.out.push_str("</mujoco>\n");
    Ok(w.out)
}

struct Writer<'a> {
    out: String,
    opts: &'a MjcfOptions,
    path: &'a Path,
    links: &'a HashMap<&'a str, &'a urdf_rs::Link>,
    children: &'a HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    trees: u32,
    excludes: Vec<(String, String)>,
    motors: Vec<(String, f64)>,
}

/// Collision bit of the fixed base; movable trees take bits 1, 2, ... (up to 30 trees).
const BASE_BIT: u32 = 1;

impl Writer<'_> {
    fn children_of(&mut self, link: &str, depth: usize, tree: Option<u32>) -> Result<(), ModelError> {
        for j in self.children.get(link).cloned().unwrap_or_default() {
            let pose = Pose::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0);
            let movable = !matches!(j.joint_type, urdf_rs::JointType::Fixed);
            let tree_here = match (tree, movable) {
                (Some(t), _) => Some(t),
                (None, true) => {
                    self.trees += 1;
                    if self.trees > 30 {
                        return Err(ModelError::BadChain {
                            path: self.path.into(),
                            message: "more than 30 movable trees".into(),
                        });
                    }
                    // A link whose joint sits on the base would always touch it.
                    self.excludes.push((link.to_string(), j.child.link.clone()));
                    Some(self.trees)
                }
                (None, false) => None,
            };
            self.body(&j.child.link, &pose, Some(j), depth, tree_here)?;
        }
        Ok(())
    }

    fn body(
        &mut self,
        name: &str,
        pose: &Pose,
        joint: Option<&urdf_rs::Joint>,
        depth: usize,
        tree: Option<u32>,
    ) -> Result<(), ModelError> {
        let pad = " ".repeat(2 * depth);
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(pose.rot));
        let qv = q.quaternion();
        writeln!(
            self.out,
            "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{:?} {:?} {:?} {:?}\">",
            esc(name),
            v3(&pose.pos),
            qv.w,
            qv.i,
            qv.j,
            qv.k
        )
        .unwrap();
        if let Some(j) = joint {
            self.joint(j, &pad)?;
        }
        let link = self.links[name];
        self.inertial(link, &pad)?;
        self.capsules(name, &pad, tree);
        self.visuals(name, link, &pad)?;
        self.children_of(name, depth + 1, tree)?;
        writeln!(self.out, "{pad}</body>").unwrap();
        Ok(())
    }

    /// The `<joint>` of a body's URDF joint `j` (none for a fixed one); its motor is recorded.
    fn joint(&mut self, j: &urdf_rs::Joint, pad: &str) -> Result<(), ModelError> {
        match j.joint_type {
            urdf_rs::JointType::Fixed => {}
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                let a = Vector3::from(j.axis.xyz.0).normalize();
                let range = if matches!(j.joint_type, urdf_rs::JointType::Revolute) {
                    format!(" range=\"{:?} {:?}\"", j.limit.lower, j.limit.upper)
                } else {
                    String::new()
                };
                let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0) + self.opts.extra_damping;
                let friction = if self.opts.frictionloss > 0.0 {
                    format!(" frictionloss=\"{:?}\"", self.opts.frictionloss)
                } else {
                    String::new()
                };
                writeln!(
                    self.out,
                    "{pad}  <joint name=\"{}\" type=\"hinge\" axis=\"{}\"{range} damping=\"{:?}\" armature=\"{:?}\"{friction}/>",
                    esc(&j.name),
                    v3(&a),
                    damping,
                    self.opts.armature
                )
                .unwrap();
                self.motors.push((j.name.clone(), j.limit.effort));
            }
            ref other => {
                return Err(ModelError::BadChain {
                    path: self.path.into(),
                    message: format!(
                        "joint `{}` is {:?}; only revolute, continuous and fixed joints are supported",
                        j.name, other
                    ),
                });
            }
        }
        Ok(())
    }

    /// The `<inertial>` of `link` (none for a massless one).
    fn inertial(&mut self, link: &urdf_rs::Link, pad: &str) -> Result<(), ModelError> {
        let inertia = urdf_inertia(link, self.path)?;
        if inertia.mass > 0.0 {
            let i = inertia.rot;
            writeln!(
                self.out,
                "{pad}  <inertial pos=\"{}\" mass=\"{:?}\" fullinertia=\"{:?} {:?} {:?} {:?} {:?} {:?}\"/>",
                v3(&inertia.com),
                inertia.mass,
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)]
            )
            .unwrap();
        }
        Ok(())
    }

    /// Collision capsules of body `name`, from the link's origin to each child joint's origin,
    /// colliding with every kinematic tree but its own (`tree`; none: the base).
    fn capsules(&mut self, name: &str, pad: &str, tree: Option<u32>) {
        let bit = match tree {
            Some(t) => 1u32 << t,
            None => BASE_BIT,
        };
        let affinity = 0x7fff_ffff & !bit;
        for (k, cj) in self.children.get(name).cloned().unwrap_or_default().iter().enumerate() {
            let to = Vector3::from(cj.origin.xyz.0);
            if to.norm() > 0.01 {
                writeln!(self.out, "{pad}  <geom name=\"{}_capsule{k}\" type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{:?}\" contype=\"{bit}\" conaffinity=\"{affinity}\"/>", esc(name), v3(&to), self.opts.capsule_radius).unwrap();
            }
        }
    }

    /// Visual geoms of `link` (boxes, spheres, cylinders): drawn only (group 1), no contact, no
    /// mass (inertiafromgeom is off).
    fn visuals(&mut self, name: &str, link: &urdf_rs::Link, pad: &str) -> Result<(), ModelError> {
        for (k, vis) in link.visual.iter().enumerate() {
            let size = match &vis.geometry {
                urdf_rs::Geometry::Box { size } => {
                    format!("type=\"box\" size=\"{:?} {:?} {:?}\"", size[0] / 2.0, size[1] / 2.0, size[2] / 2.0)
                }
                urdf_rs::Geometry::Sphere { radius } => format!("type=\"sphere\" size=\"{radius:?}\""),
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    format!("type=\"cylinder\" size=\"{radius:?} {:?}\"", length / 2.0)
                }
                other => {
                    return Err(ModelError::BadChain {
                        path: self.path.into(),
                        message: format!(
                            "link `{name}`: visual geometry {other:?} is not supported (box, sphere, cylinder)"
                        ),
                    })
                }
            };
            let at = Pose::from_xyz_rpy(vis.origin.xyz.0, vis.origin.rpy.0);
            let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(at.rot));
            let qv = q.quaternion();
            let rgba = vis.material.as_ref().and_then(|m| m.color.as_ref()).map_or(String::new(), |c| {
                format!(" rgba=\"{:?} {:?} {:?} {:?}\"", c.rgba[0], c.rgba[1], c.rgba[2], c.rgba[3])
            });
            writeln!(self.out, "{pad}  <geom name=\"{}_visual{k}\" {size} pos=\"{}\" quat=\"{:?} {:?} {:?} {:?}\"{rgba} group=\"1\" contype=\"0\" conaffinity=\"0\"/>", esc(name), v3(&at.pos), qv.w, qv.i, qv.j, qv.k).unwrap();
        }
        Ok(())
    }
}
