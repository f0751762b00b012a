//! A run's figures against the demonstration: torque (Table III's mean ||tau||^2, peaks,
//! limit violations, motor clamps), tracking by time, time to goal, jerk, Coriolis share.
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::polyline::Polyline;
use super::Record;
use crate::robot::fk::payload_position;
use crate::robot::rnea::gravity;
use crate::robot::{Data, Model, Vec7};

/// Distance to the goal [rad] (norm over the joints) within which a run has reached it.
pub const GOAL_TOL_RAD: f64 = 0.01;
/// Excess over a torque limit [N m] below which a step does not count as a violation (rounding
/// of the clamp and the limit's own decimal).
pub const LIMIT_SLACK_NM: f64 = 1e-9;

/// Sample step of the commanded accelerations for [`Metrics::jerk_rms`] [s].
pub const JERK_GRID_S: f64 = 0.01;

/// The start of a run for [`Metrics::start_peak_nm`] and [`Metrics::start_step_nm`] [s].
pub const START_WINDOW_S: f64 = 0.1;
/// The span over which a torque change counts as one step [s] ([`Metrics::start_step_nm`]).
pub const STEP_SPAN_S: f64 = 0.02;
/// Distance to the goal [rad] within which a run has arrived ([`Metrics::arrival_s`]): coarser
/// than [`GOAL_TOL_RAD`], so that a slow settling at a small error is not the arrival.
pub const ARRIVAL_TOL_RAD: f64 = 0.05;
/// The end of a run for [`Metrics::end_peak_nm`] and [`Metrics::end_step_nm`]: this long before
/// the arrival ... [s]
pub const END_BEFORE_S: f64 = 0.2;
/// ... to this long after it [s].
pub const END_AFTER_S: f64 = 0.1;

/// A run's figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Mean over the demonstration's duration of ||tau||^2 [N^2 m^2] (the unit of the paper's
    /// Table III); the same window for every controller.
    pub mean_sq_torque_norm: f64,
    /// Peak |tau_j| per joint over the run [N m].
    pub peak_abs_torque: [f64; 7],
    /// Steps at which some |tau_j| exceeded the torque limit of the fit.
    pub limit_violations: usize,
    /// Worst excess over that limit [N m], its joint (1-based, kinematic order) and time [s].
    pub worst_violation: Option<(f64, usize, f64)>,
    /// Whether the fit's torque limit held in the physics (null if none was imposed).
    pub limit_held: Option<bool>,
    /// Motor clamps (joint-steps at the actuator limit).
    pub saturations: usize,
    /// Tracking against the demonstration's Q, compared by time: RMS and max [rad].
    pub tracking_rms_rad: f64,
    /// See `tracking_rms_rad`.
    pub tracking_max_rad: f64,
    /// End-effector (payload point) position error against the demonstration, by time, RMS [m].
    pub ee_rms_m: f64,
    /// Time at which q came within [`GOAL_TOL_RAD`] of the goal and stayed [s] (null if never).
    pub time_to_goal_s: Option<f64>,
    /// |q - goal| at the end of the run [rad].
    pub final_error_rad: f64,
    /// Time-free path error: mean over the motion of each executed sample's distance to the
    /// nearest point of the demonstrated joint path (the polyline through Q's frames) [rad].
    pub path_error_mean_rad: f64,
    /// The largest such distance [rad].
    pub path_error_max_rad: f64,
    /// The same for the end effector (payload point) against the demonstrated end-effector
    /// path (the polyline through FK of Q's frames), mean [m].
    pub ee_path_error_mean_m: f64,
    /// RMS over the motion of the commanded jerk [rad/s^3], the norm over the joints of the
    /// finite-difference rate of the commanded accelerations averaged over bins of
    /// [`JERK_GRID_S`] (a fixed grid, so that the figure does not depend on the simulator's step).
    pub jerk_rms: f64,
    /// Mean over the motion of ||tau_full - tau_eq11|| / ||tau_full||.
    pub coriolis_share: f64,
    /// Length of the run [s].
    pub duration_s: f64,
    /// Length of the demonstration [s]: the window of the by-time and mean figures.
    #[serde(default)]
    pub demo_duration_s: f64,
    /// When the demonstration itself came within [`GOAL_TOL_RAD`] of its last frame and stayed
    /// [s] (a recording that holds still at its end has arrived before it ends).
    #[serde(default)]
    pub demo_time_to_goal_s: f64,
    /// The demonstration's achievable time to goal on this arm: its own, plus a start from rest
    /// and a stop at the goal at its largest path acceleration, slowed as far as the motors'
    /// efforts (or `limit`) need ([`super::achievable`]) [s]. The timing bound's reference.
    #[serde(default)]
    pub demo_achievable_s: f64,
    /// The uniform slowdown of the demonstration that the motors need (1: none) [-].
    #[serde(default)]
    pub demo_slowdown: f64,
    /// The lag of a start from rest at the demonstration's largest path acceleration, before
    /// the slowdown (`closed_loop::achievable`) [s].
    #[serde(default)]
    pub demo_start_lag_s: f64,
    /// By-time tracking RMS against the demonstration on its achievable timing: frame l compared
    /// at `demo_slowdown (t_l - t_0 + demo_start_lag_s)` into the run (`tracking_rms_rad` where the
    /// recording starts at rest and needs no slowdown; infinite where no slowdown is enough)
    /// [rad]: the tracking bound's figure.
    #[serde(default)]
    pub tracking_achievable_rms_rad: f64,
    /// Peak |tau_j| over the first [`START_WINDOW_S`] [N m].
    #[serde(default)]
    pub start_peak_nm: f64,
    /// Largest change of one joint's torque over [`STEP_SPAN_S`] within the first
    /// [`START_WINDOW_S`], the robot held at rest at its start pose before t = 0 (torque g(q_0)
    /// then) [N m]: a torque step at the start shows here.
    #[serde(default)]
    pub start_step_nm: f64,
    /// When q came within [`ARRIVAL_TOL_RAD`] of the goal and stayed (null if never) [s].
    #[serde(default)]
    pub arrival_s: Option<f64>,
    /// Peak |tau_j| from [`END_BEFORE_S`] before the arrival to [`END_AFTER_S`] after it (before
    /// the run's end, when it never arrives) [N m].
    #[serde(default)]
    pub end_peak_nm: f64,
    /// Largest change of one joint's torque over [`STEP_SPAN_S`] in that window [N m].
    #[serde(default)]
    pub end_step_nm: f64,
    /// Largest change of one joint's torque over [`STEP_SPAN_S`] over the whole run, the robot at
    /// rest before it [N m]: the sharpest torque change the controller makes anywhere.
    #[serde(default)]
    pub torque_change_nm: f64,
    /// The mean time-free distance to the demonstrated path over the demonstration's window only
    /// (the same window for every controller; [`Metrics::path_error_mean_rad`] runs on to the
    /// controller's own time to goal) [rad].
    #[serde(default)]
    pub window_path_error_mean_rad: f64,
    /// The largest distance to the goal after the run first arrived within [`ARRIVAL_TOL_RAD`]
    /// of it [rad]: how far it overshoots or leaves the goal again (0 if it never arrives).
    #[serde(default)]
    pub overshoot_rad: f64,
    /// How long after the demonstration's window the run reaches its goal ([`GOAL_TOL_RAD`]),
    /// 0 when it is there by the window's end [s] (none: never).
    #[serde(default)]
    pub settle_after_window_s: Option<f64>,
    /// When and why the run ended early (`Record::diverged`); absent for a run that did not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diverged: Option<super::Divergence>,
}

/// The figures of `rec` against the demonstration (t, Q) with goal `goal`, for the arm of
/// `model`; `limit` is the torque limit the fit imposed, if any. "Over the motion" is the
/// demonstration's duration from the start, the same window for every controller.
pub fn metrics(
    rec: &Record,
    model: &Model,
    t_demo: &[f64],
    q_demo: &[[f64; 7]],
    goal: &Vec7,
    limit: Option<f64>,
) -> Metrics {
    let dt = rec.t[1] - rec.t[0];
    let n = rec.t.len();
    let err = |k: usize| (Vec7::from(rec.q[k]) - goal).norm();
    let settled_within = |tol: f64| (0..n).rev().take_while(|&k| err(k) < tol).last().map(|k| rec.t[k]);
    let time_to_goal = settled_within(GOAL_TOL_RAD);
    let arrival = settled_within(ARRIVAL_TOL_RAD);
    let demo_duration_s = t_demo[t_demo.len() - 1] - t_demo[0];
    let motion_end = window_steps(demo_duration_s, dt, n);
    // A run that diverged did not arrive, wherever its last finite state was.
    let reached = time_to_goal.filter(|_| rec.diverged.is_none());
    let sq: Vec<f64> = rec.tau.iter().map(|t| t.iter().map(|v| v * v).sum()).collect();
    let (peak, violations, worst) = torque_peaks(rec, limit);
    let mut ee = EndEffector::new(model);
    let demo_arrival = demo_arrival(q_demo, goal);
    let achievable = super::achievable::achievable(model, t_demo, q_demo, demo_arrival, limit);
    let (tracking_rms_rad, tracking_max_rad, ee_rms_m, tracking_achievable_rms_rad) =
        tracking(rec, t_demo, q_demo, dt, &achievable, &mut ee);
    // The path errors over the motion, or until the goal is reached when that is later.
    let path_end = time_to_goal.map_or(n, |t| ((t / dt).round() as usize + 1).max(motion_end).min(n));
    let ((path_error_mean_rad, path_error_max_rad, ee_path_error_mean_m), window_path_error_mean_rad) =
        path_errors(&rec.q[..path_end], motion_end, q_demo, &mut ee);
    let first_arrival = (0..n).find(|&k| err(k) < ARRIVAL_TOL_RAD);
    let overshoot_rad = first_arrival.map_or(0.0, |a| (a..n).map(err).fold(0.0, f64::max));
    let mut data = Data::new(model);
    let held: [f64; 7] =
        gravity(model, &mut data, &rec.q[0]).expect("the recorded state is finite").try_into().expect("7 joints");
    let step = |s_t: f64| ((s_t / dt).round() as usize).min(n - 1);
    let start =
        window_torque(&rec.tau, &held, step(rec.start_s), step(rec.start_s + START_WINDOW_S), step(STEP_SPAN_S));
    let t_end = arrival.unwrap_or(rec.t[n - 1]);
    let (a, b) = (step((t_end - END_BEFORE_S).max(0.0)), step(t_end + END_AFTER_S));
    let end = window_torque(&rec.tau, &held, a, b, step(STEP_SPAN_S));
    let whole = window_torque(&rec.tau, &held, 0, n - 1, step(STEP_SPAN_S));
    Metrics {
        mean_sq_torque_norm: sq[..motion_end].iter().sum::<f64>() / motion_end as f64,
        peak_abs_torque: peak,
        limit_violations: violations,
        worst_violation: worst,
        limit_held: limit.map(|_| violations == 0),
        saturations: rec.clamps.iter().map(|c| *c as usize).sum(),
        tracking_rms_rad,
        tracking_max_rad,
        ee_rms_m,
        time_to_goal_s: reached,
        final_error_rad: err(n - 1),
        path_error_mean_rad,
        path_error_max_rad,
        ee_path_error_mean_m,
        jerk_rms: jerk_rms(&rec.qdd_des[..motion_end], dt),
        coriolis_share: rec.coriolis_share[..motion_end].iter().sum::<f64>() / motion_end as f64,
        duration_s: rec.t[n - 1],
        demo_duration_s,
        demo_time_to_goal_s: achievable.own_s,
        demo_achievable_s: achievable.seconds,
        demo_slowdown: achievable.slowdown,
        demo_start_lag_s: achievable.start_s,
        tracking_achievable_rms_rad,
        start_peak_nm: start.0,
        start_step_nm: start.1,
        arrival_s: arrival,
        end_peak_nm: end.0,
        end_step_nm: end.1,
        torque_change_nm: whole.1,
        window_path_error_mean_rad,
        overshoot_rad,
        settle_after_window_s: reached.map(|t| (t - demo_duration_s).max(0.0)),
        diverged: rec.diverged.clone(),
    }
}

/// The first frame after which the demonstration Q stays within [`GOAL_TOL_RAD`] of `goal`.
fn demo_arrival(q: &[[f64; 7]], goal: &Vec7) -> usize {
    (0..q.len()).rev().take_while(|&l| (Vec7::from(q[l]) - goal).norm() < GOAL_TOL_RAD).last().unwrap_or(q.len() - 1)
}

/// Over steps `a..=b` of `tau`: the peak |tau_j| and the largest |tau_j(k) - tau_j(k - span)|
/// [N m], the torque before step 0 being `held` (the robot at rest before the run).
fn window_torque(tau: &[[f64; 7]], held: &[f64; 7], a: usize, b: usize, span: usize) -> (f64, f64) {
    let at = |k: isize| if k < 0 { held } else { &tau[k as usize] };
    let (mut peak, mut change) = (0.0f64, 0.0f64);
    for k in a..=b {
        let (now, before) = (at(k as isize), at(k as isize - span.max(1) as isize));
        for j in 0..7 {
            peak = peak.max(now[j].abs());
            change = change.max((now[j] - before[j]).abs());
        }
    }
    (peak, change)
}

/// Peak |tau_j| per joint; steps over `limit` and the worst excess (N m, joint 1-based, time).
fn torque_peaks(rec: &Record, limit: Option<f64>) -> ([f64; 7], usize, Option<(f64, usize, f64)>) {
    let mut peak = [0.0f64; 7];
    let (mut violations, mut worst) = (0usize, None::<(f64, usize, f64)>);
    for (k, tau) in rec.tau.iter().enumerate() {
        for (p, t) in peak.iter_mut().zip(tau) {
            *p = p.max(t.abs());
        }
        if let Some(l) = limit {
            let (j, m) =
                tau.iter().enumerate().map(|(j, v)| (j, v.abs())).fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
            if m > l + LIMIT_SLACK_NM {
                violations += 1;
                if worst.is_none_or(|w| m - l > w.0) {
                    worst = Some((m - l, j + 1, rec.t[k]));
                }
            }
        }
    }
    (peak, violations, worst)
}

/// The end effector's position (the payload point) by our FK.
struct EndEffector<'a> {
    model: &'a Model,
    data: Data,
}

impl<'a> EndEffector<'a> {
    fn new(model: &'a Model) -> Self {
        EndEffector { model, data: Data::new(model) }
    }

    fn at(&mut self, q: &[f64; 7]) -> Vector3<f64> {
        // A record holds finite states only (`closed_loop::run` ends a run that diverges).
        payload_position(self.model, &mut self.data, q).unwrap_or_else(|_| Vector3::repeat(f64::NAN))
    }
}

/// By-time tracking on the demonstration's own timing (joint RMS and max [rad], end-effector RMS
/// [m]) and the joint RMS on its achievable timing [rad] (see
/// [`Metrics::tracking_achievable_rms_rad`]).
fn tracking(
    rec: &Record,
    t_demo: &[f64],
    q_demo: &[[f64; 7]],
    dt: f64,
    achievable: &super::achievable::Achievable,
    ee: &mut EndEffector,
) -> (f64, f64, f64, f64) {
    let own: Vec<f64> = t_demo.iter().map(|t| t - t_demo[0]).collect();
    let (rms, max, ee_rms) = tracking_by_time(rec, &own, q_demo, dt, ee);
    let (c, lag) = (achievable.slowdown, achievable.start_s);
    let on_achievable = if !c.is_finite() {
        f64::INFINITY
    } else if c == 1.0 && lag == 0.0 {
        rms
    } else {
        let timed: Vec<f64> = own.iter().map(|t| c * (t + lag)).collect();
        tracking_by_time(rec, &timed, q_demo, dt, ee).0
    };
    (rms, max, ee_rms, on_achievable)
}

/// Tracking against the demonstration compared by time: joint RMS and max [rad], end-effector
/// RMS [m], with frame l of `q_demo` compared at `at[l]` [s] from the run's start (the run's
/// sample nearest it).
fn tracking_by_time(rec: &Record, at: &[f64], q_demo: &[[f64; 7]], dt: f64, ee: &mut EndEffector) -> (f64, f64, f64) {
    let n = rec.t.len();
    let (mut joint_sq, mut joint_max, mut ee_sq) = (0.0, 0.0f64, 0.0);
    for (l, tl) in at.iter().enumerate() {
        let k = ((tl / dt).round() as usize).min(n - 1);
        for (executed, demonstrated) in rec.q[k].iter().zip(&q_demo[l]) {
            let e = executed - demonstrated;
            joint_sq += e * e;
            joint_max = joint_max.max(e.abs());
        }
        ee_sq += (ee.at(&rec.q[k]) - ee.at(&q_demo[l])).norm_squared();
    }
    ((joint_sq / (7 * at.len()) as f64).sqrt(), joint_max, (ee_sq / at.len() as f64).sqrt())
}

/// Time-free path errors of the executed joint angles `q` against the demonstrated `q_demo`,
/// over all of `q` and over its first `window` steps: mean and max joint-space distance [rad],
/// mean end-effector distance [m]; and the mean joint-space distance over the window [rad].
fn path_errors(q: &[[f64; 7]], window: usize, q_demo: &[[f64; 7]], ee: &mut EndEffector) -> ((f64, f64, f64), f64) {
    let mut joint_path = Polyline::new(q_demo.iter().map(|r| Vec7::from(*r)).collect());
    let mut ee_path = Polyline::new(q_demo.iter().map(|r| ee.at(r)).collect());
    let (mut sum, mut max, mut ee_sum, mut window_sum) = (0.0, 0.0f64, 0.0, 0.0);
    for (k, r) in q.iter().enumerate() {
        let d = joint_path.distance(&Vec7::from(*r));
        sum += d;
        max = max.max(d);
        ee_sum += ee_path.distance(&ee.at(r));
        if k + 1 == window {
            window_sum = sum;
        }
    }
    let n = q.len().max(1) as f64;
    ((sum / n, max, ee_sum / n), window_sum / window.max(1) as f64)
}

/// RMS of the commanded jerk: the accelerations `qdd` (one per step of `dt` [s]) averaged over
/// each [`JERK_GRID_S`] bin, differenced, the norm over the joints. Averaging before decimating
/// (instead of taking every n-th sample) keeps a transient of a few steps, a hand-over's, from
/// being hit at one step rate and missed at another.
fn jerk_rms(qdd: &[[f64; 7]], dt: f64) -> f64 {
    let stride = ((JERK_GRID_S / dt).round() as usize).max(1);
    let h = stride as f64 * dt;
    let samples: Vec<Vec7> = qdd
        .chunks_exact(stride)
        .map(|bin| bin.iter().fold(Vec7::zeros(), |s, a| s + Vec7::from(*a)) / stride as f64)
        .collect();
    if samples.len() < 2 {
        return 0.0;
    }
    let sum: f64 = samples.windows(2).map(|w| ((w[1] - w[0]) / h).norm_squared()).sum();
    (sum / (samples.len() - 1) as f64).sqrt()
}

/// The largest |tau_j| of the run [N m].
pub fn peak(m: &Metrics) -> f64 {
    m.peak_abs_torque.iter().fold(0.0, |a, b| a.max(*b))
}

/// The steps of a record of `n` steps of `dt` [s] that lie in a window of `duration_s` [s] from
/// its start (both ends included): "over the motion" when the window is the demonstration's.
pub fn window_steps(duration_s: f64, dt: f64, n: usize) -> usize {
    ((duration_s / dt).round() as usize + 1).min(n)
}

/// The Coriolis and centrifugal torque's share of the full torque over the first `steps` of `rec`
/// (over the motion: [`window_steps`]), as a ratio of integrals:
/// sqrt(sum ||tau_full - tau_eq11||^2 / sum ||tau_full||^2). Unlike the mean of per-step ratios
/// ([`Metrics::coriolis_share`]), steps near zero torque weigh by their torque, not by their
/// count. 0 without torque.
pub fn coriolis_rms_share(rec: &Record, steps: usize) -> f64 {
    let n = steps.min(rec.full_torque_norm.len());
    let (mut gap, mut full) = (0.0, 0.0);
    for k in 0..n {
        let f = rec.full_torque_norm[k];
        gap += (rec.coriolis_share[k] * f).powi(2);
        full += f * f;
    }
    if full > 0.0 {
        (gap / full).sqrt()
    } else {
        0.0
    }
}
