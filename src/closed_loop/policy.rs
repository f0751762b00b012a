//! What the closed loop runs: a [`Policy`] turns the measured state into desired joint
//! accelerations. The PSM (eq. 9 on the measured state) and the DMP (its reference tracked with
//! the PSM's own feedback gains) implement it.
use crate::dmp::Trajectory;
use crate::phase_space::policy::controller::Controller;
use crate::robot::Vec7;

/// Something that turns the measured state into desired joint accelerations.
pub trait Policy {
    /// Desired accelerations [rad/s^2] and the reference the policy pulls towards [rad], at time
    /// t [s] and measured state (q, qd).
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7);
    /// Nominal duration [s]: the run goes on until this and the policy's end, then settles.
    fn nominal_end(&self) -> f64;
}

/// The PSM as a policy.
pub struct PsmPolicy<'a> {
    /// The running controller.
    pub controller: Controller<'a>,
    /// The demonstration's duration [s].
    pub duration: f64,
}

impl Policy for PsmPolicy<'_> {
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let a = self.controller.command(t, q, qd);
        (a, self.controller.reference(q))
    }
    fn nominal_end(&self) -> f64 {
        self.duration
    }
}

/// The DMP as a policy: its reference, tracked with gains (p, d).
#[derive(Debug, Clone)]
pub struct DmpPolicy {
    /// The reference (sampled at `dt`).
    pub reference: Trajectory,
    /// Sample step of the reference [s].
    pub dt: f64,
    /// Stiffness [1/s^2] and damping [1/s] of the tracking (the PSM's p and d).
    pub gains: (f64, f64),
    /// tau [s].
    pub tau: f64,
}

impl Policy for DmpPolicy {
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let k = ((t / self.dt).round() as usize).min(self.reference.len() - 1);
        let y = Vec7::from_column_slice(self.reference.y(k));
        let yd = Vec7::from_column_slice(self.reference.yd(k));
        let ydd = Vec7::from_column_slice(self.reference.ydd(k));
        (ydd + (yd - qd) * self.gains.1 + (y - q) * self.gains.0, y)
    }
    fn nominal_end(&self) -> f64 {
        self.tau
    }
}
