//! Spatial (6D) algebra in the form the recursive algorithms need, after Featherstone,
//! *Rigid Body Dynamics Algorithms* (2008), ch. 2. Vectors are kept as pairs of 3-vectors
//! (angular first), expressed in a body frame at its origin; no 6x6 matrices are formed.
use nalgebra::{Matrix3, Vector3};

/// A rigid transform: the pose of a child frame in a parent frame.
/// `rot` holds the child's axes in parent coordinates; `pos` the child's origin [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation, child axes in parent coordinates.
    pub rot: Matrix3<f64>,
    /// Child origin in parent coordinates [m].
    pub pos: Vector3<f64>,
}

impl Pose {
    /// The identity.
    pub fn identity() -> Self {
        Pose { rot: Matrix3::identity(), pos: Vector3::zeros() }
    }

    /// From URDF `xyz` [m] and `rpy` [rad] (fixed axes X-Y-Z: R = Rz(y) Ry(p) Rx(r)).
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Pose { rot: rpy_to_matrix(rpy), pos: Vector3::from(xyz) }
    }

    /// `self * other`: the pose of other's child in self's parent.
    #[inline]
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose { rot: self.rot * other.rot, pos: self.pos + self.rot * other.pos }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose {
        let rt = self.rot.transpose();
        Pose { rot: rt, pos: -(rt * self.pos) }
    }

    /// A point given in child coordinates, in parent coordinates.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.pos + self.rot * p
    }

    /// MotionVector vector of the parent frame re-expressed in the child frame (the Plücker
    /// transform cXp applied to a motion vector).
    #[inline]
    pub fn motion_to_child(&self, m: &MotionVector) -> MotionVector {
        let rt = self.rot.transpose();
        MotionVector { ang: rt * m.ang, lin: rt * (m.lin + m.ang.cross(&self.pos)) }
    }

    /// ForceVector vector of the child frame re-expressed in the parent frame (pXc* = cXp^T).
    #[inline]
    pub fn force_to_parent(&self, f: &ForceVector) -> ForceVector {
        let lin = self.rot * f.lin;
        ForceVector { ang: self.rot * f.ang + self.pos.cross(&lin), lin }
    }
}

/// URDF roll-pitch-yaw to a rotation matrix: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` [rad] about the unit vector `axis` (Rodrigues).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// The cross-product matrix: skew(a) b = a x b.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A spatial motion vector (twist or its rate): angular [rad/s] and linear [m/s] part,
/// the linear part being the velocity of the point at the frame origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionVector {
    /// Angular part.
    pub ang: Vector3<f64>,
    /// Linear part, at the frame origin.
    pub lin: Vector3<f64>,
}

impl MotionVector {
    /// Zero.
    pub fn zero() -> Self {
        MotionVector { ang: Vector3::zeros(), lin: Vector3::zeros() }
    }
    /// MotionVector cross product `self x m` (Featherstone eq. 2.31).
    #[inline]
    pub fn cross_motion(&self, m: &MotionVector) -> MotionVector {
        MotionVector { ang: self.ang.cross(&m.ang), lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang) }
    }
    /// ForceVector cross product `self x* f` (Featherstone eq. 2.32).
    #[inline]
    pub fn cross_force(&self, f: &ForceVector) -> ForceVector {
        ForceVector { ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin), lin: self.ang.cross(&f.lin) }
    }
    /// `self + other`.
    #[inline]
    pub fn add(&self, o: &MotionVector) -> MotionVector {
        MotionVector { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}

/// A spatial force: moment [N m] about the frame origin and force [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceVector {
    /// Moment about the frame origin.
    pub ang: Vector3<f64>,
    /// ForceVector.
    pub lin: Vector3<f64>,
}

impl ForceVector {
    /// `self + other`.
    #[inline]
    pub fn add(&self, o: &ForceVector) -> ForceVector {
        ForceVector { ang: self.ang + o.ang, lin: self.lin + o.lin }
    }
}

/// The inertia of a rigid body: mass [kg], centre of mass [m] and rotational inertia about the
/// centre of mass [kg m^2], all in the coordinates of the frame it belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// Mass [kg].
    pub mass: f64,
    /// Centre of mass in frame coordinates [m].
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, frame axes [kg m^2].
    pub rot: Matrix3<f64>,
}

impl Inertia {
    /// No mass.
    pub fn zero() -> Self {
        Inertia { mass: 0.0, com: Vector3::zeros(), rot: Matrix3::zeros() }
    }

    /// A solid sphere of `mass` [kg] and `radius` [m] centred at `com`.
    pub fn solid_sphere(mass: f64, radius: f64, com: Vector3<f64>) -> Self {
        let i = 0.4 * mass * radius * radius;
        Inertia { mass, com, rot: Matrix3::from_diagonal_element(i) }
    }

    /// The same body seen from a parent frame in which this frame has pose `x`.
    pub fn to_parent(&self, x: &Pose) -> Inertia {
        Inertia { mass: self.mass, com: x.transform_point(&self.com), rot: x.rot * self.rot * x.rot.transpose() }
    }

    /// Two bodies rigidly joined, both in the same frame (parallel-axis theorem).
    pub fn combine(&self, o: &Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia { mass: 0.0, com: Vector3::zeros(), rot: self.rot + o.rot };
        }
        let com = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |d: Vector3<f64>, mass: f64| (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * mass;
        let rot = self.rot + shift(self.com - com, self.mass) + o.rot + shift(o.com - com, o.mass);
        Inertia { mass: m, com, rot }
    }

    /// Spatial inertia times a motion: the momentum `I v` (angular about the origin, linear).
    #[inline]
    pub fn apply(&self, v: &MotionVector) -> ForceVector {
        let h = (v.lin + v.ang.cross(&self.com)) * self.mass;
        ForceVector { ang: self.rot * v.ang + self.com.cross(&h), lin: h }
    }
}
