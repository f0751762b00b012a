//! The eq. 9 controller, the learned policy and its file format.
//!
//! In the transformed coordinates of the current sub-movement, q' = V^T (q - Q_m),
//! qd' = V^T qd (eq. 2):
//!
//! ```text
//! qdd'_1 = k_j q'_1 + c_j + K_e (E_1(q'_1) - qd'_1^2/2) / qd'_1   qd'_1 >= 0   (eq. 3 + portrait pull)
//!        = b                                                   qd'_1 < 0    (eq. 3)
//!        = -qd'_1^2 / (2 (q_ob - q'_1))                        CD = 1       (eq. 3, braking)
//! qdd'_i = f_i'' qd'_1^2 + f_i' qdd'_1 + p (f_i - q'_i) + d (f_i' qd'_1 - qd'_i),  i > 1  (eqs. 7, 9)
//! qdd    = V qdd'
//! ```
//!
//! With K_e = d = 0 this is eq. 9 as printed. Decisions (docs/psm.md, "Controller"): the printed
//! proportional pull alone leaves the error an undamped oscillator (e'' = -p e), so a push never
//! dies out; d adds damping (default 2 sqrt(p), critical). q'_1's PSTF is a function of position,
//! so a velocity push moves the motion to another energy level for good; K_e pulls it back to the
//! learned energy E_1(q'_1) (the energy error then decays as exp(-K_e t), whatever the PSTF's
//! acceleration; a pull on velocity instead turns unstable where the PSTF decelerates hard at low
//! speed). Below 0.05 rad/s the division uses 0.05. When q'_1 enters the goal region (the last `goal_region` fraction of the
//! phase range before 0) the next sub-movement takes over with the same state; after the last, a
//! PD law holds Q_m: the PSM reaches its goal in finite time instead of creeping towards it
//! (E_1(goal) = epsilon > 0, eq. 22, keeps it moving up to there), its command starting from the
//! portrait's ([`Psm::goal_release`]). Where the demonstration rested
//! between two sub-movements (a pour's dwell at its tilt), the same PD law holds the next
//! sub-movement's start for as long, and where it hesitated before it moved, the first start
//! (`SubMovement::pause_s`; not in the paper, whose PSM has no time: docs/psm.md, section 8). The
//! policy starts at rest and enters its first portrait over `Psm::entry_s` ([`EntryRamp`];
//! docs/psm.md, section 8, "Entry").
use serde::{Deserialize, Serialize};

use super::phase::Transform;
use super::pstf::Pstf;
use super::spline::Splines;
use crate::phase_space::config::{EntryRamp, Gains};
use crate::robot::model::Arm;
use crate::robot::Vec7;

/// Below this phase velocity [rad/s] the energy pull divides by it instead of qd'_1.
const PORTRAIT_FLOOR: f64 = 0.05;

/// Relative distance behind P'_1 that still counts as the start (rounding of V^T V q).
const START_ROUNDING: f64 = 1e-9;

/// Version of the policy file format.
pub const POLICY_VERSION: u32 = 1;

/// One learned sub-movement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubMovement {
    /// Frames of the demonstration it was learned from (inclusive).
    pub frames: (usize, usize),
    /// Its duration in the demonstration [s].
    pub duration_s: f64,
    /// V and Q_m.
    pub transform: Transform,
    /// k, c, cut points.
    pub pstf: Pstf,
    /// The splines A.
    pub splines: Splines,
    /// How long the demonstration rested at this sub-movement's start before it left [s] (the
    /// frames the fits dropped, `fit::algorithm2`; the first's: a hesitation at the start, less
    /// the entry's lag): the controller holds the start that long.
    #[serde(default)]
    pub pause_s: f64,
}

/// A learned PSM: the policy, as data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Psm {
    /// Always `psm-policy`.
    pub format: String,
    /// [`POLICY_VERSION`].
    pub version: u32,
    /// The robot arm it drives, when known.
    pub arm: Option<Arm>,
    /// Controller gains.
    pub gains: Gains,
    /// The sub-movements, run in sequence.
    pub sub_movements: Vec<SubMovement>,
    /// The entry T_e [s]: the policy starts at rest at the start of its path and enters the learned
    /// portrait over this long, its phase speed `sigma(t) sqrt(2 E_1)` with `sigma` rising from 0
    /// to 1 ([`Psm::entry_ramp`]), so that the commanded acceleration starts at 0 and rises with
    /// bounded jerk (docs/psm.md, "Entry"). 0 (policies written before it): the policy starts on
    /// its portrait, [`Psm::start_state`].
    #[serde(default)]
    pub entry_s: f64,
    /// The shape of `sigma` over the entry.
    #[serde(default = "EntryRamp::written_before")]
    pub entry_ramp: EntryRamp,
    /// At the last sub-movement's goal the PD law takes over with the portrait's joint
    /// acceleration and lets the difference go linearly over the approach's remaining time
    /// `3 d / v` (d, v: the distance to the goal and the speed along q'_1 at the hand-over; the
    /// minimum-jerk arrival's `x ~ -(T - t)^3` has `d / v = (T - t) / 3`), so its command does not
    /// step (docs/psm.md, section 8, "The release at the goal"). false (policies written before
    /// it): it steps.
    #[serde(default)]
    pub goal_release: bool,
}

/// Why a policy file cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// Not readable or not JSON of the format.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl Psm {
    /// JSON text (f64 written so that it reads back bit for bit).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("serialisable")
    }

    /// Reads a policy, checking format and version; `path` names it in errors.
    pub fn from_json(text: &str, path: &str) -> Result<Psm, PolicyError> {
        let bad = |message: String| PolicyError::Invalid { path: path.into(), message };
        let p: Psm = serde_json::from_str(text).map_err(|e| bad(format!("not a PSM policy: {e}")))?;
        if p.format != "psm-policy" {
            return Err(bad(format!("format is `{}`, expected `psm-policy`", p.format)));
        }
        if p.version != POLICY_VERSION {
            return Err(bad(format!("version {} is not supported (this build reads {POLICY_VERSION})", p.version)));
        }
        if p.sub_movements.is_empty() {
            return Err(bad("no sub-movements".into()));
        }
        Ok(p)
    }

    /// The start state of the demonstration (joint angles [rad]).
    pub fn start(&self) -> Vec7 {
        let s = &self.sub_movements[0];
        let (qhat, _) = crate::phase_space::policy::path::path_point(&s.pstf, &s.splines, s.pstf.cuts[0]);
        s.transform.from_phase(&qhat)
    }

    /// The state the policy is defined to start from: at rest at the start of its path (= the
    /// demonstration's first frame, eqs. 18-19) when it has an entry ([`Psm::entry_s`] > 0);
    /// otherwise (a policy without one) at the learned portrait's phase speed
    /// `sqrt(2 E_1(P'_1))` (= |Qd'_11|, or sqrt(2 epsilon) from rest), carried along the path's
    /// tangent, `qd = V [1, f'(P'_1)] qd'_1` (eq. 6). The fit's torque rows (eq. 14) hold along
    /// this motion; another start velocity is corrected by the d and K_e terms, with large
    /// accelerations at once (docs/results.md, "Start").
    pub fn start_state(&self) -> (Vec7, Vec7) {
        if self.entry_s > 0.0 {
            return (self.start(), Vec7::zeros());
        }
        let s = &self.sub_movements[0];
        let x0 = s.pstf.cuts[0];
        let xd = s.pstf.velocity(x0);
        let mut v = Vec7::zeros();
        v[0] = xd;
        for i in 0..6 {
            v[i + 1] = s.splines.eval(i, x0)[1] * xd;
        }
        (self.start(), s.transform.v * v)
    }

    /// The final goal Q_m [rad].
    pub fn goal(&self) -> Vec7 {
        self.sub_movements[self.sub_movements.len() - 1].transform.goal
    }

    /// A controller running this policy from its first sub-movement.
    pub fn controller(&self) -> Controller<'_> {
        Controller { psm: self, current: 0, obstacle: None, done: false, hold: None, started: None, release: None }
    }
}

/// The running state of a policy: which sub-movement, and the braking flag.
#[derive(Debug, Clone)]
pub struct Controller<'a> {
    psm: &'a Psm,
    current: usize,
    obstacle: Option<f64>,
    done: bool,
    /// A pause at the start of the current sub-movement: its start [rad] held until this time [s].
    hold: Option<(Vec7, f64)>,
    /// The time of the first command [s]: the entry's t = 0.
    started: Option<f64>,
    /// [`Psm::goal_release`]: the goal's PD law took over at this time [s] from a portrait that
    /// commanded this much more joint acceleration [rad/s^2], let go over this long [s].
    release: Option<(f64, Vec7, f64)>,
}

/// The goal's PD law holding `at` [rad]: joint accelerations [rad/s^2] at q [rad], qd [rad/s].
fn goal_pd(g: &Gains, at: &Vec7, q: &Vec7, qd: &Vec7) -> Vec7 {
    (at - q) * g.goal_p - qd * g.goal_d
}

/// Where the controller is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Phase {
    /// Sub-movement index.
    pub sub_movement: usize,
    /// q'_1 [rad].
    pub x: f64,
    /// qd'_1 [rad/s].
    pub xd: f64,
    /// The learned portrait velocity sqrt(2 E_1(q'_1)) [rad/s].
    pub portrait: f64,
    /// True once the last sub-movement has reached its goal.
    pub done: bool,
}

impl Controller<'_> {
    /// CD of eq. 3: brake to stop at q'_1 = `q_ob` in the current sub-movement (None: off).
    pub fn set_obstacle(&mut self, q_ob: Option<f64>) {
        self.obstacle = q_ob;
    }

    /// True once the goal of the last sub-movement has been reached.
    pub fn done(&self) -> bool {
        self.done
    }

    /// How long after its first command the controller leaves its start [s]: the first
    /// sub-movement's pause (a demonstrated hesitation), during which it holds the start pose.
    pub fn start_s(&self) -> f64 {
        self.psm.sub_movements[0].pause_s
    }

    /// Where the state (q, qd) is in the current sub-movement.
    pub fn phase(&self, q: &Vec7, qd: &Vec7) -> Phase {
        let s = &self.psm.sub_movements[self.current];
        let (x, xd) = (s.transform.to_phase(q)[0], s.transform.phase_velocity(qd)[0]);
        Phase { sub_movement: self.current, x, xd, portrait: s.pstf.velocity(x.min(0.0)), done: self.done }
    }

    /// The learned path at the state's phase (joint angles [rad]): what the policy pulls towards.
    pub fn reference(&self, q: &Vec7) -> Vec7 {
        if self.done {
            return self.psm.goal();
        }
        if let Some((at, _)) = self.hold {
            return at;
        }
        let s = &self.psm.sub_movements[self.current];
        let x = s.transform.to_phase(q)[0].clamp(s.pstf.cuts[0], 0.0);
        let (qhat, _) = crate::phase_space::policy::path::path_point(&s.pstf, &s.splines, x);
        s.transform.from_phase(&qhat)
    }

    /// Joint accelerations [rad/s^2] for the state q [rad], qd [rad/s] at time t [s] (the time
    /// only times the pauses). Allocates nothing.
    pub fn command(&mut self, t: f64, q: &Vec7, qd: &Vec7) -> Vec7 {
        let g = self.psm.gains;
        // The first command: a hesitation before the first sub-movement holds the start, and
        // the entry's clock starts after it.
        let started = *self.started.get_or_insert_with(|| {
            let pause = self.psm.sub_movements[0].pause_s;
            if pause > 0.0 {
                self.hold = Some((self.psm.start(), t + pause));
            }
            t + pause
        });
        let t_entry = t - started;
        loop {
            if self.done {
                let pd = goal_pd(&g, &self.psm.goal(), q, qd);
                return match self.release {
                    Some((at, offset, over)) if t < at + over => pd + offset * (1.0 - (t - at) / over),
                    _ => pd,
                };
            }
            // A demonstrated rest between sub-movements: the goal PD holds the next start, then
            // the next sub-movement leaves it from rest, as the demonstration did.
            match self.hold {
                Some((at, until)) if t < until => return goal_pd(&g, &at, q, qd),
                Some(_) => self.hold = None,
                None => {}
            }
            let s = &self.psm.sub_movements[self.current];
            let qp = s.transform.to_phase(q);
            // Between sub-movements the hand-over waits, inside the goal region, until the motion
            // runs backwards along the next sub-movement's phase by less than PORTRAIT_FLOOR (or
            // q'_1 reaches the goal): the next one then starts near rest instead of first braking
            // the velocity this one still has (docs/psm.md, section 8). Only evaluated in the
            // goal region.
            let ready = || match self.psm.sub_movements.get(self.current + 1) {
                Some(next) => qp[0] >= 0.0 || next.transform.phase_velocity(qd)[0] >= -PORTRAIT_FLOOR,
                None => true,
            };
            let qdp = s.transform.phase_velocity(qd);
            if qp[0] >= -g.goal_region * s.pstf.cuts[0].abs() && ready() {
                // At the last goal the PD law starts from the portrait's command (`goal_release`).
                let (d, v) = (-qp[0], qdp[0]);
                if self.psm.goal_release && self.current + 1 == self.psm.sub_movements.len() && d > 0.0 && v > 0.0 {
                    let portrait = self.portrait_command(s, &qp, &qdp, t_entry);
                    let pd = goal_pd(&g, &self.psm.goal(), q, qd);
                    self.release = Some((t, portrait - pd, 3.0 * d / v));
                }
                self.hand_over(t);
                continue;
            }
            return self.portrait_command(s, &qp, &qdp, t_entry);
        }
    }

    /// The portrait's joint accelerations [rad/s^2] at the phase state q', qd' (eqs. 3, 7, 9).
    fn portrait_command(&self, s: &SubMovement, qp: &Vec7, qdp: &Vec7, t_entry: f64) -> Vec7 {
        let g = self.psm.gains;
        let (x, xd) = (qp[0], qdp[0]);
        // A state at the path's start up to rounding is at its start: the splines continue
        // as straight lines behind P'_1 (f'' = 0), and `start_state` put through V^T lands a
        // few ulps either side, which would drop f''(P'_1) qd'^2 from the first command.
        let x = if x < s.pstf.cuts[0] && x > s.pstf.cuts[0] - START_ROUNDING * s.pstf.cuts[0].abs() {
            s.pstf.cuts[0]
        } else {
            x
        };
        let x1 = self.leading_accel(s, x, xd, t_entry);
        let mut a = Vec7::zeros();
        a[0] = x1;
        for i in 0..6 {
            let [f, df, ddf] = s.splines.eval(i, x);
            a[i + 1] = ddf * xd * xd + df * x1 + g.p * (f - qp[i + 1]) + g.d * (df * xd - qdp[i + 1]);
        }
        s.transform.v * a
    }

    /// The sub-movement's leading phase acceleration qdd'_1 [rad/s^2] at x = q'_1, xd = qd'_1:
    /// braking before an obstacle, the entry's scaled portrait, the brake `b` when running
    /// backwards, else the PSTF's acceleration with the energy pull (eq. 9).
    fn leading_accel(&self, s: &SubMovement, x: f64, xd: f64, t_entry: f64) -> f64 {
        let g = self.psm.gains;
        // The entry (first sub-movement, t < T_e): the portrait's energy scaled by sigma^2, fed
        // forward as d(sigma v)/dt = sigma' v + sigma^2 qdd'_1; at rest at t = 0 the command is 0.
        let (sigma, dsigma) = if self.current == 0 && self.psm.entry_s > 0.0 {
            self.psm.entry_ramp.at(t_entry / self.psm.entry_s)
        } else {
            (1.0, 0.0)
        };
        if let Some(q_ob) = self.obstacle.filter(|&o| x < o) {
            -xd * xd.max(0.0) / (2.0 * (q_ob - x))
        } else if sigma < 1.0 {
            let xs = x.max(s.pstf.cuts[0]);
            let e = sigma * sigma * s.pstf.energy(xs) - 0.5 * xd * xd.abs();
            dsigma / self.psm.entry_s * s.pstf.velocity(xs)
                + sigma * sigma * s.pstf.accel(xs)
                + g.portrait * e / xd.abs().max(PORTRAIT_FLOOR)
        } else if xd < 0.0 {
            g.b
        } else {
            // Energy pull: with e = E_1(x) - qd'^2/2, de/dt = -portrait * e whatever qdd'_1.
            // Behind the first cut point (a push, or a demonstration that starts backwards) the
            // PSTF holds its start: E_1 = e0 and qdd'_1 as at P'_1, driving the state forward.
            let xs = x.max(s.pstf.cuts[0]);
            let e = s.pstf.energy(xs) - 0.5 * xd * xd;
            s.pstf.accel(xs) + g.portrait * e / xd.max(PORTRAIT_FLOOR)
        }
    }

    /// At a sub-movement's goal: hand over to the next one (same state; with its demonstrated
    /// pause, holding its start until `t` + the pause), or, after the last, done.
    fn hand_over(&mut self, t: f64) {
        if self.current + 1 < self.psm.sub_movements.len() {
            self.current += 1;
            self.obstacle = None;
            let next = &self.psm.sub_movements[self.current];
            if next.pause_s > 0.0 {
                let (start, _) =
                    crate::phase_space::policy::path::path_point(&next.pstf, &next.splines, next.pstf.cuts[0]);
                self.hold = Some((next.transform.from_phase(&start), t + next.pause_s));
            }
        } else {
            self.done = true;
        }
    }
}
