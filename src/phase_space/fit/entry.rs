//! The entry: how long the learned policy takes to enter its first portrait from rest
//! ([`Psm::entry_s`], its ramp's shape `config::EntryRamp`).
//!
//! A recording cut from a session starts in motion, so its portrait starts at a phase speed the
//! robot, at rest, does not have. The entry ramps the phase speed up from rest over T_e. T_e
//! starts at [`PsmConfig::entry_min_s`]; the entry is run on the learned path (the controller's
//! command, RK4 at 1 ms) and its torque, by our RNEA with the payload, checked against the fit's
//! torque limits (the motors' efforts and the user's limit, less their margins): while a joint
//! goes over, T_e grows by [`GROWTH`] (at most to [`MAX_ENTRY_S`]), so a fit that could not meet
//! the efforts on a fast start slows its entry instead of failing. T_e grows too while the entry
//! changes a joint's torque over [`RATE_SPAN_S`] by more than [`PsmConfig::entry_torque_change`]
//! times the sharpest change of the demonstration itself, started from rest
//! ([`demo_torque_change`]: its inverse dynamics along the demonstrated timing, on its joint angles
//! low-passed at [`PsmConfig::entry_change_hz`], its step from rest as recorded): the robot leaves
//! rest no more abruptly than the human moved, or than the learned portrait itself changes torque
//! along its own timing beyond the shortest entry's reach ([`PsmConfig::entry_portrait_change`]:
//! the portrait run from its start speed, its changes later than `entry_min_s` into it, up to
//! the phase the entry reaches), whichever is larger: an entry cannot make the motion it hands
//! over to smoother, and lengthening it to try made the arm creep behind the demonstration.
//! Where no entry meets that bound, the one that changes torque least is kept. Within
//! the bounds, T_e is bisected between the last entry over them and the first within: the
//! shortest entry that meets them, as the entry lags the portrait by about T_e / 2.
use serde::{Deserialize, Serialize};

use crate::demo::filter::{uniform_rate, LowPass};
use crate::phase_space::config::{PsmConfig, MAX_ENTRY_S};
use crate::phase_space::policy::controller::Psm;
use crate::phase_space::policy::rollout::rk4_step;
use crate::robot::rnea::{rnea, Terms};
use crate::robot::{Data, Model, Vec7};

/// Factor by which T_e grows while the entry's torque exceeds a limit.
pub const GROWTH: f64 = 1.5;
/// Halvings of the last growth's interval in the search for the shortest T_e within the bounds
/// (the interval ends within 1/16 of it).
const BISECTIONS: usize = 4;
/// Step of the entry's run on the path [s].
pub const STEP_S: f64 = 0.001;
/// The span over which a torque change counts as one step [s] (the closed loop's metrics use the
/// same, `closed_loop::metrics::STEP_SPAN_S`).
pub const RATE_SPAN_S: f64 = 0.02;

/// How the entry was chosen (in the fit's report).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// T_e [s].
    pub seconds: f64,
    /// The portrait's phase speed at the start, v_0 [rad/s].
    pub start_speed: f64,
    /// The largest |tau_j| / limit_j over the entry at T_e (0 without limits).
    pub worst_ratio: f64,
    /// The joint of that ratio (1-based).
    pub worst_joint: usize,
    /// The entry's largest change of one joint's torque over [`RATE_SPAN_S`] at T_e, from the
    /// held torque at rest [N m].
    #[serde(default)]
    pub torque_change_nm: f64,
    /// The demonstration's largest such change along its own timing [N m] ([`demo_torque_change`],
    /// low-passed at `PsmConfig::entry_change_hz`; the bound, times
    /// `PsmConfig::entry_torque_change`).
    #[serde(default)]
    pub demo_torque_change_nm: f64,
    /// The learned portrait's own largest such change on its own timing, later than
    /// `PsmConfig::entry_min_s` into it and up to the phase the entry reaches at T_e [N m] (the
    /// bound where it is the larger; 0 without `PsmConfig::entry_portrait_change`).
    #[serde(default)]
    pub portrait_change_nm: f64,
    /// How far the entry falls behind the learned portrait [s]: the time it takes to reach the
    /// phase it has at T_e, less the portrait's own time from P'_1 to there.
    #[serde(default)]
    pub lag_s: f64,
    /// How many refits of the first sub-movement with the entry's torque rows the kept fit took
    /// (`entry_rows`; 0: the fit without them).
    #[serde(default)]
    pub refits: usize,
    /// Whether an entry the search tried went over the torque limits (false: T_e is the one the
    /// torque-change bound alone gives).
    #[serde(default)]
    pub limited: bool,
}

/// T_e for the fitted `psm` under `cfg` (the arm of `model`, payload included), learned from a
/// demonstration whose own sharpest torque change is `demo_change` [N m] ([`demo_torque_change`]).
pub fn entry(model: &Model, data: &mut Data, psm: &Psm, cfg: &PsmConfig, demo_change: f64) -> Entry {
    let lim = cfg.constraints.fit_torque_limits(&model.effort()).unwrap_or([f64::INFINITY; 7]);
    within(model, data, psm, cfg, demo_change, &lim)
}

/// [`entry`] against the torque limits `lim` [N m] instead of the fit's (`[inf; 7]`: the entry
/// the torque-change bound alone asks for).
pub fn within(model: &Model, data: &mut Data, psm: &Psm, cfg: &PsmConfig, demo_change: f64, lim: &[f64; 7]) -> Entry {
    let s = &psm.sub_movements[0];
    let v0 = s.pstf.velocity(s.pstf.cuts[0]);
    let change_bound = cfg.entry_torque_change.map_or(f64::INFINITY, |f| f * demo_change);
    let mut seconds = cfg.entry_min_s.min(MAX_ENTRY_S);
    // What the learned portrait changes by itself beyond the shortest entry's reach (on its own
    // timing from its start speed, later than `entry_min_s` into it), up to the phase an entry
    // reaches: the entry is not asked to be smoother than the motion it hands over to.
    let own = match (cfg.entry_portrait_change, cfg.entry_torque_change) {
        (true, Some(_)) => portrait_changes(model, data, psm),
        _ => Vec::new(),
    };
    let mut limited = false;
    let mut probe = |seconds: f64| {
        let run = run_entry(model, data, psm, seconds, lim);
        limited |= run.ratio > 1.0;
        run
    };
    let mut run = probe(seconds);
    let allowance = |x_e: f64| {
        own.iter().filter(|(t, x, _)| *t > cfg.entry_min_s && *x <= x_e).fold(0.0f64, |m, (_, _, c)| m.max(*c))
    };
    let over = |run: &EntryRun| run.ratio > 1.0 || run.change > change_bound.max(allowance(run.x_e));
    let entry = |seconds: f64, run: &EntryRun| Entry {
        seconds,
        start_speed: v0,
        worst_ratio: run.ratio,
        worst_joint: run.joint,
        torque_change_nm: run.change,
        demo_torque_change_nm: demo_change,
        portrait_change_nm: allowance(run.x_e),
        lag_s: run.lag,
        refits: 0,
        limited: false,
    };
    // T_e grows by GROWTH while the entry is over a bound. Where no entry up to the cap meets
    // the torque-change bound (the portrait's own change inside the entry exceeds it; the change
    // is not monotone in T_e), the one within the limits that changes torque least is kept.
    let mut least: Option<(f64, EntryRun)> = None;
    let mut shorter = None;
    while over(&run) {
        if run.ratio <= 1.0 && least.as_ref().is_none_or(|(_, l)| run.change < l.change) {
            least = Some((seconds, run.clone()));
        }
        if seconds >= MAX_ENTRY_S || !run.ratio.is_finite() {
            break;
        }
        let longer = (seconds * GROWTH).min(MAX_ENTRY_S);
        let next = probe(longer);
        shorter = Some(seconds);
        (seconds, run) = (longer, next);
    }
    if over(&run) {
        if let Some(l) = least {
            (seconds, run) = l;
        }
    }
    // The shortest entry within the bounds, to [`BISECTIONS`] halvings of the last growth: the
    // entry lags the portrait by about T_e / 2, so a T_e longer than it needs costs timing.
    if let Some(mut failed) = shorter.filter(|_| !over(&run)) {
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (failed + seconds);
            let tried = probe(mid);
            if over(&tried) {
                failed = mid;
            } else {
                (seconds, run) = (mid, tried);
            }
        }
    }
    Entry { limited, ..entry(seconds, &run) }
}

/// The largest change of one joint's torque over [`RATE_SPAN_S`] along the demonstration (t [s],
/// Q [rad]) at its own timing, from rest at its first pose [N m]: our RNEA with the payload on
/// central differences, the held torque at the first pose before them (0 for a demonstration
/// too short to differentiate). With `low_pass` (`PsmConfig::entry_change_hz`) and uniform time
/// stamps (within 1%), every change but the first span's, the step from rest, is taken on the
/// joint angles low-passed (zero phase): inside the recording the second differences of marker
/// noise are not the human's, and the filter, which reflects the recording about its first
/// frame, would smooth away the step a recording cut in motion asks of a robot at rest.
pub fn demo_torque_change(
    model: &Model,
    data: &mut Data,
    t: &[f64],
    q: &[[f64; 7]],
    low_pass: Option<&LowPass>,
) -> f64 {
    let n = t.len();
    if n < 3 {
        return 0.0;
    }
    let frame = (t[n - 1] - t[0]) / (n - 1) as f64;
    let span = ((RATE_SPAN_S / frame).round() as usize).max(1);
    let smooth = low_pass.zip(uniform_rate(t)).and_then(|(f, rate)| f.filtfilt_rows(q, rate).ok());
    let Some(smooth) = smooth else { return largest_change(&demo_torques(model, data, t, q), span) };
    // The step from rest, as recorded: the first span of frames after the held torque.
    let head = (span + 2).min(n);
    let from_rest = largest_change(&demo_torques(model, data, &t[..head], &q[..head]), span);
    from_rest.max(largest_change(&demo_torques(model, data, t, &smooth), span))
}

/// The demonstration's torques: the held torque at rest at its first pose, then our RNEA with
/// the payload at every inner frame on central differences [N m].
fn demo_torques(model: &Model, data: &mut Data, t: &[f64], q: &[[f64; 7]]) -> Vec<[f64; 7]> {
    let n = t.len();
    // Frame 0 is the robot at rest at the first pose (its held torque): a demonstration that
    // starts in motion starts with the step from rest to its first frame's torque, which the
    // robot, at rest, has to make too.
    let mut tau: Vec<[f64; 7]> = Vec::with_capacity(n - 1);
    if let Ok(v) = rnea(model, data, &q[0], &[0.0; 7], &[0.0; 7], Terms::FULL) {
        tau.push(v.try_into().expect("7 joints"));
    }
    for l in 1..n - 1 {
        let (h0, h1) = (t[l] - t[l - 1], t[l + 1] - t[l]);
        let (mut qd, mut qdd) = ([0.0; 7], [0.0; 7]);
        for j in 0..7 {
            let (d0, d1) = ((q[l][j] - q[l - 1][j]) / h0, (q[l + 1][j] - q[l][j]) / h1);
            qd[j] = (d0 * h1 + d1 * h0) / (h0 + h1);
            qdd[j] = 2.0 * (d1 - d0) / (h0 + h1);
        }
        if let Ok(v) = rnea(model, data, &q[l], &qd, &qdd, Terms::FULL) {
            tau.push(v.try_into().expect("7 joints"));
        }
    }
    tau
}

/// The largest |tau_j(k + span) - tau_j(k)| over the torques `tau` [N m].
fn largest_change(tau: &[[f64; 7]], span: usize) -> f64 {
    tau.iter()
        .zip(tau.iter().skip(span))
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x).abs()))
        .fold(0.0, f64::max)
}

/// The entry's largest change of one joint's torque over [`RATE_SPAN_S`] [N m] with T_e =
/// `entry_s` [s], run on the learned path from rest as the fit runs it.
pub fn torque_change(model: &Model, data: &mut Data, psm: &Psm, entry_s: f64) -> f64 {
    run_entry(model, data, psm, entry_s, &[f64::INFINITY; 7]).change
}

/// What the entry of a given T_e does on the path.
#[derive(Clone)]
struct EntryRun {
    /// The largest |tau_j| / lim_j.
    ratio: f64,
    /// Its joint (1-based).
    joint: usize,
    /// The largest change of one joint's torque over [`RATE_SPAN_S`], from the held torque [N m].
    change: f64,
    /// [`Entry::lag_s`].
    lag: f64,
    /// The phase the entry reaches at T_e [rad].
    x_e: f64,
}

/// The learned portrait's own torque changes with no entry, started on it at its start speed:
/// (time [s], phase [rad], the largest change of one joint's torque over [`RATE_SPAN_S`] ending
/// there [N m]), from its first command's torque (the step from rest is the entry's), over the
/// first sub-movement, at most [`MAX_ENTRY_S`].
fn portrait_changes(model: &Model, data: &mut Data, psm: &Psm) -> Vec<(f64, f64, f64)> {
    let policy = Psm { entry_s: 0.0, ..psm.clone() };
    let transform = &policy.sub_movements[0].transform;
    let mut window: Option<Window> = None;
    let mut out = Vec::new();
    on_path(model, data, &policy, (MAX_ENTRY_S / STEP_S).ceil() as usize, |k, t, q, tau| {
        let change = window.get_or_insert_with(|| Window::new(tau)).push(k, tau);
        out.push((t, transform.to_phase(q)[0], change));
    });
    out
}

/// The torque of `psm` with an entry of `entry_s` [s] while it enters its portrait from rest, on
/// its path: against the limits `lim`, and its sharpest change.
fn run_entry(model: &Model, data: &mut Data, psm: &Psm, entry_s: f64, lim: &[f64; 7]) -> EntryRun {
    let policy = Psm { entry_s, ..psm.clone() };
    let s = &policy.sub_movements[0];
    // The held torque at rest at the start, before the first command.
    let held: [f64; 7] = rnea(model, data, policy.start().as_slice(), &[0.0; 7], &[0.0; 7], Terms::FULL)
        .map_or([0.0; 7], |v| v.try_into().expect("7 joints"));
    let mut window = Window::new(&held);
    let mut run = EntryRun { ratio: 0.0, joint: 1, change: 0.0, lag: 0.0, x_e: 0.0 };
    let steps = (entry_s / STEP_S).ceil() as usize;
    let (t, q) = on_path(model, data, &policy, steps, |k, _, _, tau| {
        for (j, (v, l)) in tau.iter().zip(lim).enumerate() {
            if v.abs() / l > run.ratio {
                (run.ratio, run.joint) = (v.abs() / l, j + 1);
            }
        }
        run.change = run.change.max(window.push(k, tau));
    });
    let x_e = s.transform.to_phase(&q)[0].clamp(s.pstf.cuts[0], 0.0);
    run.lag = t - s.pstf.time_between(s.pstf.cuts[0], x_e);
    run.x_e = x_e;
    run
}

/// `policy` (its first pause dropped) run on its learned path from its start state, RK4 at
/// [`STEP_S`], for steps 0..=`steps` while in the first sub-movement (after the hand-over the
/// entry is over): `visit(k, t, q, tau)` with each step's command torque by our RNEA (the
/// command taken without advancing the controller; the step does). Returns the last step's time
/// [s] and pose.
pub(super) fn on_path(
    model: &Model,
    data: &mut Data,
    policy: &Psm,
    steps: usize,
    mut visit: impl FnMut(usize, f64, &Vec7, &[f64; 7]),
) -> (f64, Vec7) {
    let mut policy = policy.clone();
    policy.sub_movements[0].pause_s = 0.0;
    let mut c = policy.controller();
    let (mut q, mut qd) = policy.start_state();
    let mut t = 0.0;
    for k in 0..=steps {
        t = k as f64 * STEP_S;
        let mut next = c.clone();
        let qdd = next.command(t, &q, &qd);
        if next.phase(&q, &qd).sub_movement > 0 {
            break;
        }
        if let Ok(tau) = rnea(model, data, q.as_slice(), qd.as_slice(), qdd.as_slice(), Terms::FULL) {
            visit(k, t, &q, &tau.try_into().expect("7 joints"));
        }
        rk4_step(&mut c, t, &mut q, &mut qd, STEP_S);
    }
    (t, q)
}

/// The torques of the last [`RATE_SPAN_S`] of steps (a ring indexed by the step), for the largest
/// change of one joint's torque over that span.
struct Window(Vec<[f64; 7]>);

impl Window {
    /// A window that holds `before` for every step before the first.
    fn new(before: &[f64; 7]) -> Window {
        Window(vec![*before; (RATE_SPAN_S / STEP_S).round() as usize])
    }

    /// Step k's torque in; the largest |change| of one joint since the span before it [N m].
    fn push(&mut self, k: usize, tau: &[f64; 7]) -> f64 {
        let n = self.0.len();
        let before = &mut self.0[k % n];
        let change = tau.iter().zip(before.iter()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        *before = *tau;
        change
    }
}
