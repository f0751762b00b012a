//! The URDF adapter: urdf-rs parses the file; this turns one serial chain of it into the parts of
//! a [`Model`](super::model::Model), checking every number for physical sense and naming the
//! file, joint or link in each error.
use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::model::{Arm, Chain, ChainSpec, Frame, Joint, Model, YUMI_URDF};
use crate::error::ModelError;
use crate::robot::spatial::{Inertia, Pose};

/// Parses URDF text, naming `path` in the error.
pub fn parse_urdf(text: &str, path: &Path) -> Result<urdf_rs::Robot, ModelError> {
    urdf_rs::read_from_string(text)
        .map_err(|e| ModelError::UrdfParse { path: path.to_path_buf(), message: e.to_string() })
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    Pose::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

/// The inertia a URDF `<inertial>` gives, in its link's frame; checked for physical sense.
pub fn urdf_inertia(link: &urdf_rs::Link, path: &Path) -> Result<Inertia, ModelError> {
    let i = &link.inertial;
    let o = pose_of(&i.origin);
    let t = &i.inertia;
    let about_com = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
    let bad = |message: String| ModelError::BadValue {
        path: path.to_path_buf(),
        element: format!("link `{}`", link.name),
        message,
    };
    let nums = [i.mass.value, t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz, o.pos.x, o.pos.y, o.pos.z];
    if nums.iter().any(|x| !x.is_finite()) {
        return Err(bad("inertial has a non-finite number".into()));
    }
    if i.mass.value < 0.0 {
        return Err(bad(format!("mass {} kg is negative", i.mass.value)));
    }
    let eig = about_com.symmetric_eigenvalues();
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-12;
    if eig.iter().any(|&e| e < -tol) || a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(bad(format!("inertia (principal moments {a:.3e}, {b:.3e}, {c:.3e} kg m^2) is not physical: each must be >= 0 and at most the sum of the other two")));
    }
    Ok(Inertia { mass: i.mass.value, com: o.pos, rot: o.rot * about_com * o.rot.transpose() })
}

/// The links of a URDF by name and the joint above each, checked: every joint's links exist,
/// no link has two parents, the chain's links are there.
struct Tree<'r> {
    links: HashMap<&'r str, &'r urdf_rs::Link>,
    parent_joint: HashMap<&'r str, &'r urdf_rs::Joint>,
    children: HashMap<&'r str, Vec<&'r urdf_rs::Joint>>,
}

fn tree<'r>(robot: &'r urdf_rs::Robot, path: &Path, spec: &ChainSpec) -> Result<Tree<'r>, ModelError> {
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        for l in [&j.parent.link, &j.child.link] {
            if !links.contains_key(l.as_str()) {
                return Err(ModelError::MissingLink {
                    path: path.into(),
                    link: l.clone(),
                    hint: format!("joint `{}` refers to it", j.name),
                });
            }
        }
        if parent_joint.insert(j.child.link.as_str(), j).is_some() {
            return Err(ModelError::BadChain {
                path: path.into(),
                message: format!("link `{}` has two parent joints", j.child.link),
            });
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    for name in [&spec.base_link, &spec.tip_link].into_iter().chain(spec.payload_link.iter()) {
        if !links.contains_key(name.as_str()) {
            return Err(ModelError::MissingLink {
                path: path.into(),
                link: name.clone(),
                hint: "the chain needs it; check the URDF or the arm".into(),
            });
        }
    }
    Ok(Tree { links, parent_joint, children })
}

/// The joints from base to tip, and the base's pose in the root frame (through fixed joints only).
fn path_to_tip<'r>(
    tree: &Tree<'r>,
    path: &Path,
    spec: &ChainSpec,
) -> Result<(Vec<&'r urdf_rs::Joint>, Pose), ModelError> {
    let mut path_joints: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = spec.tip_link.as_str();
    while link != spec.base_link {
        let j = tree.parent_joint.get(link).ok_or_else(|| ModelError::BadChain {
            path: path.into(),
            message: format!("link `{}` is not below base link `{}`", spec.tip_link, spec.base_link),
        })?;
        path_joints.push(j);
        link = &j.parent.link;
    }
    path_joints.reverse();
    let mut base_pose = Pose::identity();
    let mut link = spec.base_link.as_str();
    while let Some(j) = tree.parent_joint.get(link) {
        if !matches!(j.joint_type, urdf_rs::JointType::Fixed) {
            return Err(ModelError::BadChain {
                path: path.into(),
                message: format!(
                    "base link `{}` must be welded to the root, but joint `{}` moves",
                    spec.base_link, j.name
                ),
            });
        }
        base_pose = pose_of(&j.origin).compose(&base_pose);
        link = &j.parent.link;
    }
    Ok((path_joints, base_pose))
}

/// One movable joint of the chain, checked (axis, limits).
fn movable_joint(j: &urdf_rs::Joint, path: &Path) -> Result<(Joint, Vector3<f64>), ModelError> {
    let a = Vector3::from(j.axis.xyz.0);
    let n = a.norm();
    if !(n.is_finite() && n > 1e-9) {
        return Err(ModelError::BadValue {
            path: path.into(),
            element: format!("joint `{}`", j.name),
            message: "axis has zero length".into(),
        });
    }
    let (lower, upper) = match j.joint_type {
        urdf_rs::JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (j.limit.lower, j.limit.upper),
    };
    // Written so that a NaN anywhere fails.
    let valid = lower <= upper && j.limit.effort >= 0.0 && j.limit.velocity >= 0.0;
    if !valid {
        return Err(ModelError::BadValue {
            path: path.into(),
            element: format!("joint `{}`", j.name),
            message: format!(
                "limits lower {lower}, upper {upper}, effort {}, velocity {} are not valid",
                j.limit.effort, j.limit.velocity
            ),
        });
    }
    let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0);
    Ok((
        Joint {
            name: j.name.clone(),
            link: j.child.link.clone(),
            lower,
            upper,
            effort: j.limit.effort,
            velocity: j.limit.velocity,
            damping,
        },
        a / n,
    ))
}

/// The chain `spec` of a parsed URDF: movable joints with their placements (fixed joints between
/// them composed in), and every fixed-joint descendant of each movable link folded into its
/// inertia and kept as a frame (the payload link's frame recorded, its mass required to be 0).
pub(crate) fn chain(robot: &urdf_rs::Robot, path: &Path, spec: &ChainSpec) -> Result<Chain, ModelError> {
    let tree = tree(robot, path, spec)?;
    let (path_joints, base_pose) = path_to_tip(&tree, path, spec)?;
    let (mut joints, mut placement, mut axis) = (Vec::new(), Vec::new(), Vec::new());
    let mut pending = Pose::identity(); // fixed joints met since the last movable one
    let mut chain_links: Vec<&str> = vec![spec.base_link.as_str()];
    for j in &path_joints {
        match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending = pending.compose(&pose_of(&j.origin));
                continue;
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {}
            ref other => {
                return Err(ModelError::BadChain {
                    path: path.into(),
                    message: format!(
                        "joint `{}` is {:?}; only revolute, continuous and fixed joints are supported",
                        j.name, other
                    ),
                })
            }
        }
        let (joint, a) = movable_joint(j, path)?;
        joints.push(joint);
        placement.push(pending.compose(&pose_of(&j.origin)));
        axis.push(a);
        pending = Pose::identity();
        chain_links.push(j.child.link.as_str());
    }
    if joints.is_empty() {
        return Err(ModelError::BadChain {
            path: path.into(),
            message: format!("no movable joint between `{}` and `{}`", spec.base_link, spec.tip_link),
        });
    }
    let (link_inertia, frames, payload_frame) = fold_fixed(&tree, &chain_links, path, spec)?;
    Ok(Chain {
        source: path.to_path_buf(),
        joints,
        base_pose,
        base_link: spec.base_link.clone(),
        placement,
        axis,
        link_inertia,
        frames,
        payload_frame,
    })
}

/// Each movable link's inertia with its attachments, the fixed frames, and which is the payload's.
type Folded = (Vec<Inertia>, Vec<Frame>, Option<usize>);

/// Folds every fixed-joint descendant of each movable link into it; records them as frames.
/// A fixed link between two movable joints is reached from the movable link before it, so it is
/// folded into that link (and the next joint's placement runs through it).
fn fold_fixed(tree: &Tree, chain_links: &[&str], path: &Path, spec: &ChainSpec) -> Result<Folded, ModelError> {
    let mut link_inertia = Vec::with_capacity(chain_links.len() - 1);
    let mut frames = Vec::new();
    let mut payload_frame = None;
    for (k, &lname) in chain_links.iter().enumerate().skip(1) {
        let mut inertia = urdf_inertia(tree.links[lname], path)?;
        let mut stack: Vec<(&str, Pose)> = vec![(lname, Pose::identity())];
        while let Some((l, pose)) = stack.pop() {
            for j in tree.children.get(l).map(|v| v.as_slice()).unwrap_or(&[]) {
                let child = j.child.link.as_str();
                if !matches!(j.joint_type, urdf_rs::JointType::Fixed) || chain_links.contains(&child) {
                    continue;
                }
                let p = pose.compose(&pose_of(&j.origin));
                if spec.payload_link.as_deref() == Some(child) {
                    payload_frame = Some(frames.len());
                    if tree.links[child].inertial.mass.value != 0.0 {
                        return Err(ModelError::BadValue {
                            path: path.into(),
                            element: format!("link `{child}`"),
                            message: "the payload link must have mass 0 in the URDF; set the payload at run time"
                                .into(),
                        });
                    }
                } else {
                    inertia = inertia.combine(&urdf_inertia(tree.links[child], path)?.to_parent(&p));
                }
                frames.push(Frame { name: child.to_string(), parent: k - 1, placement: p });
                stack.push((child, p));
            }
        }
        link_inertia.push(inertia);
    }
    if let (Some(link), None) = (&spec.payload_link, payload_frame) {
        return Err(ModelError::BadChain {
            path: path.into(),
            message: format!("payload link `{link}` is not fixed below the chain"),
        });
    }
    Ok((link_inertia, frames, payload_frame))
}

/// The model read from a URDF: the parser builds the model, the model never reads a file.
impl Model {
    /// One arm of the shipped YuMi URDF, read once per process and copied after: every rig,
    /// study and plant draw builds its models from it, and parsing the file each time cost more
    /// than building MuJoCo's model (`examples/model_cost.rs`).
    pub fn yumi(arm: Arm) -> Result<Model, ModelError> {
        static READ: [std::sync::OnceLock<Model>; 2] = [std::sync::OnceLock::new(), std::sync::OnceLock::new()];
        let slot = &READ[match arm {
            Arm::Right => 0,
            Arm::Left => 1,
        }];
        if let Some(model) = slot.get() {
            return Ok(model.clone());
        }
        let model = Model::from_urdf_file(YUMI_URDF, &arm.chain())?;
        Ok(slot.get_or_init(|| model).clone())
    }

    /// Reads the chain `spec` of the URDF at `path`.
    pub fn from_urdf_file(path: impl AsRef<Path>, spec: &ChainSpec) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let text =
            std::fs::read_to_string(path).map_err(|source| ModelError::Io { path: path.to_path_buf(), source })?;
        Model::from_urdf_str(&text, path, spec)
    }

    /// Reads the chain `spec` of a URDF held in `text`; `path` names it in errors.
    pub fn from_urdf_str(text: &str, path: &Path, spec: &ChainSpec) -> Result<Model, ModelError> {
        let robot = parse_urdf(text, path)?;
        Ok(Model::from_chain(chain(&robot, path, spec)?))
    }
}
