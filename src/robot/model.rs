//! The immutable robot model: one serial chain (a YuMi arm) read from a URDF, with the
//! payload held at its end effector. Built once; algorithms read it and write into
//! [`crate::robot::data::Data`] (docs/conventions.md, item 1).
//!
//! Frames follow the URDF: each revolute joint's frame is its child link's frame, placed by
//! the joint `origin` in the parent link frame, turning about `axis` (the child's z for the
//! YuMi). Links joined by fixed joints (gripper, payload) are folded into the movable link
//! they hang from, as MuJoCo does for dynamics, and kept as named [`Frame`]s.
use std::path::PathBuf;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::robot::spatial::{Inertia, Pose};

/// Where the shipped YuMi URDF is.
pub const YUMI_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/yumi/yumi.urdf");
/// Where the shipped YuMi MJCF (generated from [`YUMI_URDF`]) is.
pub const YUMI_MJCF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/models/yumi/yumi.xml");

/// Standard gravity [m/s^2] along -z of the world frame, as in MuJoCo's default.
pub const GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// One of the YuMi's two arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Arm {
    /// The robot's right arm (`*_r`).
    Right,
    /// The robot's left arm (`*_l`).
    Left,
}

impl Arm {
    /// Both arms, right first.
    pub const BOTH: [Arm; 2] = [Arm::Right, Arm::Left];

    /// The other arm.
    pub fn other(self) -> Arm {
        match self {
            Arm::Right => Arm::Left,
            Arm::Left => Arm::Right,
        }
    }

    /// `r` or `l`, the suffix of the URDF names.
    pub fn suffix(self) -> &'static str {
        match self {
            Arm::Right => "r",
            Arm::Left => "l",
        }
    }

    /// The chain of this arm in the shipped URDF.
    pub fn chain(self) -> ChainSpec {
        let s = self.suffix();
        ChainSpec {
            base_link: "yumi_body".into(),
            tip_link: format!("yumi_link_7_{s}"),
            payload_link: Some(format!("payload_{s}")),
        }
    }

    /// The joint names in kinematic order (joint_1, 2, 7, 3, 4, 5, 6).
    pub fn joint_names(self) -> [String; 7] {
        let s = self.suffix();
        [1, 2, 7, 3, 4, 5, 6].map(|k| format!("yumi_joint_{k}_{s}"))
    }
}

impl std::fmt::Display for Arm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Arm::Right => "right",
            Arm::Left => "left",
        })
    }
}

/// Which chain of a URDF to model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainSpec {
    /// The fixed link the chain starts from (welded to the world through fixed joints only).
    pub base_link: String,
    /// The last movable link.
    pub tip_link: String,
    /// The link, fixed below the tip, whose inertia is the payload (set at run time).
    pub payload_link: Option<String>,
}

/// A load held at the end effector: a solid sphere centred at the payload frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    /// Mass [kg], >= 0.
    pub mass: f64,
    /// Radius of the solid sphere that gives its inertia [m], > 0.
    pub radius: f64,
}

impl Payload {
    /// Default radius of the payload sphere [m] (a 1 kg sphere of this size has the density of
    /// steel; the inertia it adds is small beside the arm's, as for a compact held object).
    pub const DEFAULT_RADIUS: f64 = 0.03;

    /// A payload of `mass` [kg] with the default radius.
    pub fn new(mass: f64) -> Self {
        Payload { mass, radius: Self::DEFAULT_RADIUS }
    }

    /// No payload.
    pub fn none() -> Self {
        Self::new(0.0)
    }

    /// The heaviest payload the model can mean [kg]: held at the arm's reach (about 0.5 m from
    /// joint 2), 10 kg needs 49 N m of static torque at joint 2, more than its 47 N m motor, so
    /// no motion with more could be executed (the YuMi's rated payload is 0.5 kg).
    pub const MAX_MASS: f64 = 10.0;

    /// Rejects negative, non-finite or heavier than [`Payload::MAX_MASS`] mass, non-positive radius.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(self.mass.is_finite() && (0.0..=Self::MAX_MASS).contains(&self.mass)) {
            return Err(InputError::OutOfRange {
                name: "payload.mass",
                value: self.mass,
                message: format!(
                    "must be a mass from 0 to {} kg (no YuMi motor could hold more at reach)",
                    Self::MAX_MASS
                ),
            });
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(InputError::OutOfRange {
                name: "payload.radius",
                value: self.radius,
                message: "must be a finite radius > 0 m".into(),
            });
        }
        Ok(())
    }

    /// Its inertia in the payload frame.
    pub fn inertia(&self) -> Inertia {
        Inertia::solid_sphere(self.mass, self.radius, Vector3::zeros())
    }
}

/// One revolute joint of the chain, with the limits the URDF gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// URDF name of the child link (this joint's frame).
    pub link: String,
    /// Lower position limit [rad].
    pub lower: f64,
    /// Upper position limit [rad].
    pub upper: f64,
    /// Torque limit [N m] (URDF `effort`).
    pub effort: f64,
    /// Speed limit [rad/s] (URDF `velocity`).
    pub velocity: f64,
    /// Viscous damping [N m s/rad] (URDF `dynamics damping`).
    pub damping: f64,
}

/// A frame rigidly attached to a movable link (a link joined by fixed joints, e.g. the gripper).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// URDF link name.
    pub name: String,
    /// Index of the movable link it hangs from.
    pub parent: usize,
    /// Its pose in that link's frame.
    pub placement: Pose,
}

/// A serial chain as a robot description gives it (`robot::urdf` reads one), before the model
/// adds its payload.
pub(crate) struct Chain {
    pub(crate) source: PathBuf,
    pub(crate) joints: Vec<Joint>,
    pub(crate) base_pose: Pose,
    pub(crate) base_link: String,
    pub(crate) placement: Vec<Pose>,
    pub(crate) axis: Vec<Vector3<f64>>,
    pub(crate) link_inertia: Vec<Inertia>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) payload_frame: Option<usize>,
}

/// The robot model of one serial chain. Sizes: `nv` joints, in kinematic order.
#[derive(Debug, Clone)]
pub struct Model {
    /// Where it was read from.
    pub source: PathBuf,
    /// Joints in kinematic order (`nv`).
    pub joints: Vec<Joint>,
    /// Parent of each link (`nv`); `None` is the fixed base.
    pub parent: Vec<Option<usize>>,
    /// Pose of the base link in the world (the URDF root link) frame.
    pub base_pose: Pose,
    /// URDF name of the base link.
    pub base_link: String,
    /// Pose of each joint frame at q = 0 in its parent's frame (`nv`).
    pub placement: Vec<Pose>,
    /// Unit joint axis in the joint's own frame (`nv`).
    pub axis: Vec<Vector3<f64>>,
    /// Inertia of each link with its fixed attachments, payload excluded, in link frame (`nv`).
    pub link_inertia: Vec<Inertia>,
    /// Frames fixed to links (gripper base, payload, ...).
    pub frames: Vec<Frame>,
    /// Rotor inertia added to the diagonal of M [kg m^2] (`nv`); 0 unless set.
    pub armature: Vec<f64>,
    /// Gravity in world coordinates [m/s^2].
    pub gravity: Vector3<f64>,
    payload_frame: Option<usize>,
    payload: Payload,
    /// Inertia of each link including the payload (what the algorithms use) (`nv`).
    body_inertia: Vec<Inertia>,
}

impl Model {
    /// The model of a chain read from a URDF (`robot::urdf`), holding no payload.
    pub(crate) fn from_chain(c: Chain) -> Model {
        let nv = c.joints.len();
        let mut model = Model {
            source: c.source,
            joints: c.joints,
            parent: (0..nv).map(|i| i.checked_sub(1)).collect(),
            base_pose: c.base_pose,
            base_link: c.base_link,
            placement: c.placement,
            axis: c.axis,
            body_inertia: c.link_inertia.clone(),
            link_inertia: c.link_inertia,
            frames: c.frames,
            armature: vec![0.0; nv],
            gravity: Vector3::from(GRAVITY),
            payload_frame: c.payload_frame,
            payload: Payload::none(),
        };
        model.set_payload(Payload::none()).expect("zero payload is valid");
        model
    }

    /// Number of joints (degrees of freedom).
    pub fn nv(&self) -> usize {
        self.joints.len()
    }

    /// The payload now held.
    pub fn payload(&self) -> Payload {
        self.payload
    }

    /// The same model holding `payload` instead.
    pub fn with_payload(&self, payload: Payload) -> Result<Model, InputError> {
        let mut m = self.clone();
        m.set_payload(payload)?;
        Ok(m)
    }

    /// Changes the payload (mass and sphere radius).
    pub fn set_payload(&mut self, payload: Payload) -> Result<(), InputError> {
        payload.validate()?;
        if self.payload_frame.is_none() && payload.mass > 0.0 {
            return Err(InputError::UnknownName {
                kind: "frame",
                name: "payload (the chain has no payload link)".into(),
            });
        }
        self.payload = payload;
        self.body_inertia = self.link_inertia.clone();
        if let Some(f) = self.payload_frame {
            let frame = &self.frames[f];
            let p = payload.inertia().to_parent(&frame.placement);
            self.body_inertia[frame.parent] = self.body_inertia[frame.parent].combine(&p);
        }
        Ok(())
    }

    /// Sets the rotor inertia of every joint [kg m^2] (`nv` entries, each >= 0).
    pub fn set_armature(&mut self, armature: &[f64]) -> Result<(), InputError> {
        crate::error::check_vector("armature", armature, self.nv())?;
        if let Some(&a) = armature.iter().find(|a| **a < 0.0) {
            return Err(InputError::OutOfRange { name: "armature", value: a, message: "must be >= 0".into() });
        }
        self.armature = armature.to_vec();
        Ok(())
    }

    /// Inertia of link `i` with its attachments and the payload, in its frame.
    pub fn body_inertia(&self, i: usize) -> &Inertia {
        &self.body_inertia[i]
    }

    /// Index of the payload frame, if the chain has one.
    pub fn payload_frame(&self) -> Option<usize> {
        self.payload_frame
    }

    /// Torque limits [N m] (`nv`).
    pub fn effort(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.effort).collect()
    }
}
