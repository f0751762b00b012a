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
    /// When the policy leaves its start [s]: 0 unless it first holds its start pose at rest (a
    /// PSM whose demonstration hesitated before it moved, `SubMovement::pause_s`). The start's
    /// figures are measured from here ([`crate::closed_loop::metrics::START_WINDOW_S`]).
    fn start_s(&self) -> f64 {
        0.0
    }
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
    fn start_s(&self) -> f64 {
        self.controller.start_s()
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

/// The DMP with phase stopping (Ijspeert et al. 2013, among its online modulations): its clock slowed by the
/// tracking error, so a held arm stops the movement instead of letting the reference run away.
/// tau is stretched online by (1 + alpha_e ||q - y||^2) in all three equations (canonical and
/// transformation systems alike), which is the learned reference read at a phase time s with
/// ds/dt = 1 / (1 + alpha_e ||q - y(s)||^2); velocity and acceleration are scaled by ds/dt and
/// (ds/dt)^2. Unperturbed (q on y) it is the plain [`DmpPolicy`]. The reference is interpolated
/// linearly between its samples (s is not on the sample grid).
#[derive(Debug, Clone)]
pub struct PhaseStoppingDmp {
    /// The plain DMP (its reference, gains and tau).
    pub dmp: DmpPolicy,
    /// alpha_e [1/rad^2].
    pub alpha_err_per_rad2: f64,
    /// The phase time s [s].
    phase_s: f64,
    /// The time of the last command [s].
    last_t: Option<f64>,
}

impl PhaseStoppingDmp {
    /// alpha_e of [`PhaseStoppingDmp::new`]: a tracking error of 0.05 rad (2.9 deg) halves the
    /// clock's rate, 0.2 rad slows it 17 times.
    pub const ALPHA_ERR_PER_RAD2: f64 = 400.0;

    /// `dmp` with phase stopping at [`Self::ALPHA_ERR_PER_RAD2`], its clock at 0.
    pub fn new(dmp: DmpPolicy) -> Self {
        PhaseStoppingDmp { dmp, alpha_err_per_rad2: Self::ALPHA_ERR_PER_RAD2, phase_s: 0.0, last_t: None }
    }

    /// The phase time s [s] the reference was last read at.
    pub fn phase_s(&self) -> f64 {
        self.phase_s
    }

    /// The reference's (y, yd, ydd) at phase time `s` [s], interpolated.
    fn at(&self, s: f64) -> (Vec7, Vec7, Vec7) {
        let r = &self.dmp.reference;
        let x = (s / self.dmp.dt).clamp(0.0, (r.len() - 1) as f64);
        let (k, w) = (x.floor() as usize, x.fract());
        let k1 = (k + 1).min(r.len() - 1);
        let lerp = |a: &[f64], b: &[f64]| Vec7::from_fn(|i, _| a[i] + w * (b[i] - a[i]));
        (lerp(r.y(k), r.y(k1)), lerp(r.yd(k), r.yd(k1)), lerp(r.ydd(k), r.ydd(k1)))
    }
}

impl Policy for PhaseStoppingDmp {
    fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let dt = t - self.last_t.unwrap_or(t);
        self.last_t = Some(t);
        // The error against where the reference would be now at full rate (against the last
        // step's reference it would count a step of the motion as error).
        let (y, _, _) = self.at(self.phase_s + dt);
        let rate = 1.0 / (1.0 + self.alpha_err_per_rad2 * (q - y).norm_squared());
        self.phase_s += rate * dt;
        let (y, yd, ydd) = self.at(self.phase_s);
        let (p, d) = self.dmp.gains;
        (ydd * (rate * rate) + (yd * rate - qd) * d + (y - q) * p, y)
    }
    fn nominal_end(&self) -> f64 {
        self.dmp.tau
    }
}
