//! The closed loop in MuJoCo at 1 kHz: every step reads q and qd from MuJoCo, the policy gives
//! the desired joint accelerations (PSM: eq. 9 on the measured state; DMP: its reference tracked
//! with the PSM's own feedback gains), and one computed-torque law turns them into motor torques
//! with our inverse dynamics: full RNEA (Coriolis included) or, as an option, the paper's eq. 11.
//! The motors clamp at their limits and every clamp is counted. The same law for PSM and DMP, so
//! the comparison is fair. The other arm is held at its home pose (gravity compensation and PD).
//!
//! Files: [`policy`] (what runs), [`torque`] (the law), [`metrics`] (a run's figures, its path
//! error through [`polyline`]); here the
//! rig and the loop. Uses `robot`, `mujoco`, `phase_space::policy`, `dmp`.
use serde::Serialize;

pub mod achievable;
pub mod interface;
pub mod metric_cells;
pub mod metrics;
pub mod plant;
pub mod policy;
pub mod polyline;
pub mod rig;
pub mod torque;

pub use metrics::{metrics, Metrics, GOAL_TOL_RAD};
pub use plant::{Draw, Plant};
pub use policy::{DmpPolicy, PhaseStoppingDmp, Policy, PsmPolicy};
pub use rig::Rig;
pub use torque::{computed_torque, hold_torque, TorqueStep};

use crate::robot::rnea::gravity;
use crate::robot::{Data, Vec7};
use interface::{Interface, Sensor};

/// A push: an external force on the arm's payload body for a short time (MuJoCo xfrc_applied).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Push {
    /// Start [s].
    pub at_s: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// Force in world coordinates [N].
    pub force: [f64; 3],
}

impl Push {
    /// True while pushing at time `t` [s].
    pub fn on(&self, t: f64) -> bool {
        t >= self.at_s && t < self.at_s + self.duration_s
    }
}

/// A hold: the arm held still for a while and released, a temporal perturbation (a hand that
/// stops the robot). From `at_s` on, a stiff joint-space spring-damper to the pose at `at_s`
/// (MuJoCo's joint springs and damping on the moving arm's joints, `Sim::hold_joints`:
/// -K (q - q_held) - D qd, the damping implicit in MuJoCo's Euler step); removed after
/// `duration_s`. Each joint's K is its motor's effort over `give_rad`, so a motor pushing at
/// full effort moves its held joint by `give_rad`; D damps it critically on the joint's own
/// inertia (the diagonal of the mass matrix at the held pose). The motors keep acting: what the
/// controller commands while held is measured.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Hold {
    /// Start [s].
    pub at_s: f64,
    /// Duration [s].
    pub duration_s: f64,
    /// How far a motor at full effort moves its held joint [rad].
    pub give_rad: f64,
}

impl Hold {
    /// The give of [`Hold::stiff`] [rad].
    pub const GIVE_RAD: f64 = 0.01;

    /// A stiff hold from `at_s` [s] for `duration_s` [s].
    pub fn stiff(at_s: f64, duration_s: f64) -> Hold {
        Hold { at_s, duration_s, give_rad: Self::GIVE_RAD }
    }

    /// True while held at time `t` [s].
    pub fn on(&self, t: f64) -> bool {
        t >= self.at_s && t < self.at_s + self.duration_s
    }
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Full inverse dynamics (true) or the paper's eq. 11 without Coriolis.
    pub coriolis: bool,
    /// Run on this long after the policy's nominal end [s] (a DMP learned from a repetition that
    /// ends in motion overshoots its goal and needs seconds to settle).
    pub settle_s: f64,
    /// A push, if any.
    pub push: Option<Push>,
    /// A hold, if any.
    pub hold: Option<Hold>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { coriolis: true, settle_s: 3.0, push: None, hold: None }
    }
}

/// What a run recorded, at every step.
#[derive(Debug, Clone, Default)]
pub struct Record {
    /// Time [s].
    pub t: Vec<f64>,
    /// The policy's reference [rad].
    pub q_ref: Vec<[f64; 7]>,
    /// Executed joint angles [rad] (MuJoCo).
    pub q: Vec<[f64; 7]>,
    /// Applied torques after the motor clamp [N m].
    pub tau: Vec<[f64; 7]>,
    /// Desired accelerations [rad/s^2].
    pub qdd_des: Vec<[f64; 7]>,
    /// ||tau_full - tau_eq11|| / ||tau_full|| at each step.
    pub coriolis_share: Vec<f64>,
    /// ||tau_full|| at each step [N m] (the full inverse dynamics of the command, before the
    /// clamp): with `coriolis_share`, the Coriolis torque's size ([`metrics::coriolis_rms_share`]).
    pub full_torque_norm: Vec<f64>,
    /// Motor clamps at each step (joints clamped).
    pub clamps: Vec<u8>,
    /// The held (other) arm's joint angles [rad] (MuJoCo), so that every body's pose can be
    /// replayed (`mujoco::scene`).
    pub other_q: Vec<[f64; 7]>,
    /// The torques on the held arm's motors [N m] (its hold), so that a run's controls on both
    /// arms can be replayed (the benches' bare `mj_step` loops).
    pub other_tau: Vec<[f64; 7]>,
    /// Set when the run diverged and ended early.
    pub diverged: Option<Divergence>,
    /// When the policy left its start [s] ([`Policy::start_s`]).
    pub start_s: f64,
}

/// When and why a run ended early: its state or its policy's command was no longer finite.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Divergence {
    /// The control step's time [s].
    pub t_s: f64,
    /// What was not finite.
    pub reason: String,
}

/// What one control step measured and commanded.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// The joint angles [rad] (MuJoCo's, true: what the encoders read may differ).
    pub q: Vec7,
    /// The policy's reference [rad], of the command on the motors.
    pub q_ref: Vec7,
    /// Desired accelerations [rad/s^2], of the command on the motors.
    pub qdd: Vec7,
    /// The computed-torque step on the motors (applied torques after the clamp, full and eq. 11
    /// torques).
    pub torque: TorqueStep,
    /// The held arm's measured joint angles [rad].
    pub other_q: [f64; 7],
    /// The torques on the held arm's motors [N m].
    pub other_tau: [f64; 7],
}

/// A run in progress on a rig: the workspaces, the held arm's state, the sensor and the
/// commands on their way to the motors, made once so that a control step allocates nothing
/// (`tests/no_allocation.rs`).
pub struct Loop {
    data: Data,
    effort: Vec<f64>,
    home: [f64; 7],
    g_home: [f64; 7],
    payload_body: usize,
    interface: Interface,
    sensor: Sensor,
    /// MuJoCo steps taken since the start.
    steps: usize,
    /// The commands computed and not yet applied, oldest at `next` (the delay line: as many as
    /// the interface's delay).
    pending: [Option<Command>; interface::MAX_DELAY_PERIODS],
    next: usize,
    /// The command on the motors (held between control instants).
    applied: Option<Command>,
    /// True from the hold's first step on.
    held: bool,
}

/// What the controller computed at a control instant.
#[derive(Debug, Clone, Copy)]
struct Command {
    q_ref: Vec7,
    qdd: Vec7,
    torque: TorqueStep,
}

impl Loop {
    /// Resets MuJoCo to its home keyframe, puts the rig's arm at (q0, qd0) and prepares the hold
    /// of the other arm at home.
    pub fn start(rig: &mut Rig, q0: &Vec7, qd0: &Vec7) -> Loop {
        let (arm, other) = (rig.arm, rig.arm.other());
        let sim = &mut rig.sim;
        sim.release_joints();
        sim.data.reset_keyframe(0).expect("home keyframe");
        sim.set_arm_state(arm, q0.as_slice(), qd0.as_slice()).expect("sized");
        let home = sim.arm_q(other);
        let mut other_data = Data::new(&rig.other_model);
        let g_home: [f64; 7] =
            gravity(&rig.other_model, &mut other_data, &home).expect("finite").try_into().expect("7 joints");
        let payload_body = sim.arm(arm).payload_body.expect("payload body");
        Loop {
            data: Data::new(&rig.model),
            effort: rig.model.effort(),
            home,
            g_home,
            payload_body,
            interface: rig.interface,
            sensor: Sensor::new(&rig.interface, qd0),
            steps: 0,
            pending: [None; interface::MAX_DELAY_PERIODS],
            next: 0,
            applied: None,
            held: false,
        }
    }

    /// One MuJoCo step at time `t` [s]. At a control instant (every step on the ideal interface,
    /// every period otherwise) the controller reads the state (exactly, or through the
    /// encoders), asks the policy and computes the torques (clamped at the motors); the torque
    /// that reaches the motors is the one computed `delay` periods before (the first one until
    /// then: the robot at rest before the start computed the same), held until the next
    /// instant. The other arm is held every step on its true state; the push is applied if it is
    /// on. MuJoCo is not stepped (the caller does, `rig.sim.data.step()`). An error, and no torque
    /// applied, when the state read or the policy's command is not finite: the run diverged.
    pub fn step(
        &mut self,
        rig: &mut Rig,
        policy: &mut dyn Policy,
        t: f64,
        opts: &RunOptions,
    ) -> Result<Sample, Divergence> {
        let (arm, other) = (rig.arm, rig.arm.other());
        let sim = &mut rig.sim;
        let q_true = Vec7::from(sim.arm_q(arm));
        if self.steps.is_multiple_of(self.interface.period_steps) {
            let (q, qd) = self.sensor.read(&q_true, &Vec7::from(sim.arm_qd(arm)));
            let (qdd, q_ref) = policy.command(t, &q, &qd);
            let torque = computed_torque(&rig.model, &mut self.data, &q, &qd, &qdd, opts.coriolis, &self.effort)
                .map_err(|e| Divergence { t_s: t, reason: e.to_string() })?;
            let applied = self.delayed(Command { q_ref, qdd, torque });
            sim.set_arm_ctrl(arm, applied.torque.tau.as_slice()).expect("sized");
            self.applied = Some(applied);
        }
        self.steps += 1;
        let applied = self.applied.expect("set at step 0, a control instant");
        let other_q = sim.arm_q(other);
        let hold = hold_torque(&self.g_home, &other_q, &sim.arm_qd(other), &self.home);
        sim.set_arm_ctrl(other, &hold).expect("sized");
        let force = opts.push.filter(|p| p.on(t)).map_or([0.0; 3], |p| p.force);
        sim.data.xfrc_applied_mut()[self.payload_body] = [force[0], force[1], force[2], 0.0, 0.0, 0.0];
        self.hold(rig, opts, t, &q_true);
        Ok(Sample {
            q: q_true,
            q_ref: applied.q_ref,
            qdd: applied.qdd,
            torque: applied.torque,
            other_q,
            other_tau: hold,
        })
    }

    /// The hold's springs on the arm's joints from its first step (made then) to its release.
    fn hold(&mut self, rig: &mut Rig, opts: &RunOptions, t: f64, q: &Vec7) {
        let Some(h) = opts.hold else { return };
        match (h.on(t), self.held) {
            (true, false) => {
                let m = crate::robot::crba::mass_matrix(&rig.model, &mut self.data, q.as_slice()).expect("finite");
                let k = Vec7::from_fn(|i, _| self.effort[i] / h.give_rad);
                let d = Vec7::from_fn(|i, _| 2.0 * (k[i] * m[(i, i)]).sqrt());
                rig.sim.hold_joints(rig.arm, q.as_slice(), k.as_slice(), d.as_slice()).expect("sized, non-negative");
                self.held = true;
            }
            (false, true) => rig.sim.release_joints(),
            _ => {}
        }
    }

    /// The command that reaches the motors now, `cmd` having just been computed: `cmd` itself
    /// without delay, else the oldest in the delay line (which `cmd` joins).
    fn delayed(&mut self, cmd: Command) -> Command {
        let d = self.interface.delay_periods;
        if d == 0 {
            return cmd;
        }
        if self.applied.is_none() {
            self.pending[..d].fill(Some(cmd));
        }
        let out = self.pending[self.next].replace(cmd).expect("the line is filled at the first instant");
        self.next = (self.next + 1) % d;
        out
    }
}

impl Record {
    /// An empty record with room for `n` steps (a run's length is known at its start, so its
    /// vectors are not regrown and copied as it goes).
    fn with_capacity(n: usize, start_s: f64) -> Record {
        Record {
            t: Vec::with_capacity(n),
            q_ref: Vec::with_capacity(n),
            q: Vec::with_capacity(n),
            tau: Vec::with_capacity(n),
            qdd_des: Vec::with_capacity(n),
            coriolis_share: Vec::with_capacity(n),
            full_torque_norm: Vec::with_capacity(n),
            clamps: Vec::with_capacity(n),
            other_q: Vec::with_capacity(n),
            other_tau: Vec::with_capacity(n),
            diverged: None,
            start_s,
        }
    }

    fn push(&mut self, t: f64, s: &Sample) {
        self.t.push(t);
        self.q.push(s.q.into());
        self.q_ref.push(s.q_ref.into());
        self.tau.push(s.torque.tau.into());
        self.qdd_des.push(s.qdd.into());
        self.coriolis_share.push((s.torque.full - s.torque.no_coriolis).norm() / s.torque.full.norm().max(1e-12));
        self.full_torque_norm.push(s.torque.full.norm());
        self.clamps.push(s.torque.clamps);
        self.other_q.push(s.other_q);
        self.other_tau.push(s.other_tau);
    }
}

/// Runs `policy` on the rig's arm from (q0, qd0), the other arm held at home, until the policy's
/// nominal end plus `opts.settle_s`: MuJoCo is reset to its home keyframe first, so every run on
/// a rig starts alike. A run that diverges (`Loop::step`'s error) ends there: the record holds the
/// steps before it and [`Record::diverged`] says when and why.
pub fn run(rig: &mut Rig, policy: &mut dyn Policy, q0: &Vec7, qd0: &Vec7, opts: &RunOptions) -> Record {
    let mut lp = Loop::start(rig, q0, qd0);
    let dt = rig.sim.model().opt().timestep;
    let steps = ((policy.nominal_end() + opts.settle_s) / dt).round() as usize;
    let mut rec = Record::with_capacity(steps + 1, policy.start_s());
    for k in 0..=steps {
        let t = k as f64 * dt;
        let sample = match lp.step(rig, policy, t, opts) {
            Ok(sample) => sample,
            Err(d) => {
                rec.diverged = Some(d);
                break;
            }
        };
        rec.push(t, &sample);
        if k < steps {
            rig.sim.data.step();
        }
    }
    rec
}
