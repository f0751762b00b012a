//! How fast the last sub-movement may enter its minimum-jerk arrival (docs/psm.md, section 3,
//! "Arrival: no faster than the demonstration"): the largest energy E_1(P_L) at the last cut
//! point whose stop changes no joint's torque by more than a given step within 20 ms.
//!
//! On the minimum-jerk last segment (`qdd'_1 = k_L (x / P_L)^(1/3)`, the arrival row `c_L = 0`,
//! eq. 22's epsilon neglected) the motion is fixed by the energy s = E_1(P_L) alone:
//! `E_1(x) = s r^4`, `qdd'_1 = 4 s r / (3 P_L)` with `r = (x / P_L)^(1/3)`, and the time from P_L
//! `t = 3 |P_L| (1 - r) / sqrt(2 s)`. Along the path (the splines) every inertial, Coriolis and
//! centrifugal term is then s times its value at s = 1, so the torque is `g(x) + s h(x)`, exactly,
//! and only the time scales as `1 / sqrt(s)`: the stop's largest 20 ms change is computed once per
//! spline iterate on a grid of the segment and bisected in s.
use super::entry::RATE_SPAN_S;
use super::sub_demo::SubDemo;
use super::torque_rows::unit_direction;
use crate::phase_space::policy::path::path_state_with;
use crate::phase_space::policy::phase::Transform;
use crate::phase_space::policy::spline::Splines;
use crate::robot::rnea::{gravity, rnea, Terms};
use crate::robot::{Data, Model, Vec7};

/// Grid points of the last segment, uniform in time.
const GRID: usize = 64;

/// The minimum-jerk stop along a path from its last cut point P_L to the goal: on a grid of
/// [`GRID`] + 1 points uniform in time, the phase, g and h (the torque is `g + s h` [N m]), and
/// the time from P_L at s = 1 [s].
#[derive(Debug, Clone)]
pub struct Stop {
    /// q'_1 at each grid point [rad], from P_L to 0.
    pub x: Vec<f64>,
    g: Vec<Vec7>,
    h: Vec<Vec7>,
    t1: Vec<f64>,
}

impl Stop {
    /// Along the splines `sp` of the transform `tr` from `p_l` (< 0) to the goal, with the
    /// Coriolis and centrifugal terms when `coriolis` (the fit's torque model); `None` for
    /// `p_l >= 0`.
    pub fn along(
        model: &Model,
        data: &mut Data,
        tr: &Transform,
        sp: &Splines,
        p_l: f64,
        coriolis: bool,
    ) -> Option<Stop> {
        if p_l >= 0.0 || !p_l.is_finite() {
            return None;
        }
        let terms = if coriolis { Terms::FULL } else { Terms::NO_VELOCITY };
        let (mut xs, mut g, mut h, mut t1) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for k in 0..=GRID {
            let r = 1.0 - k as f64 / GRID as f64;
            let x = p_l * r.powi(3);
            // s = 1: E_1 = r^4, qdd'_1 = 4 r / (3 P_L).
            let (e, a1) = (r.powi(4), 4.0 * r / (3.0 * p_l));
            let (hat, slopes, acc) = path_state_with(sp, x, e, a1);
            let q = tr.from_phase(&hat);
            let qd = unit_direction(&tr.v, &slopes) * (2.0 * e).sqrt();
            let qdd = tr.v * acc;
            let grav = Vec7::from_column_slice(gravity(model, data, q.as_slice()).ok()?);
            let full =
                Vec7::from_column_slice(rnea(model, data, q.as_slice(), qd.as_slice(), qdd.as_slice(), terms).ok()?);
            xs.push(x);
            g.push(grav);
            h.push(full - grav);
            t1.push(3.0 * p_l.abs() * (1.0 - r) / std::f64::consts::SQRT_2);
        }
        Some(Stop { x: xs, g, h, t1 })
    }

    /// The joint torques [N m] at grid point `k` of the stop entered with E_1(P_L) = `s`.
    pub fn torque(&self, k: usize, s: f64) -> Vec7 {
        self.g[k] + self.h[k] * s
    }

    /// The time from P_L to grid point `k` [s] of the stop entered with E_1(P_L) = `s`.
    pub fn time(&self, k: usize, s: f64) -> f64 {
        self.t1[k] / s.sqrt()
    }

    /// The largest change of a joint's torque within [`RATE_SPAN_S`] over the stop entered with
    /// E_1(P_L) = s [N m] (held at the goal's torque after it).
    pub fn largest_change(&self, s: f64) -> f64 {
        let scale = 1.0 / s.sqrt();
        let tau = |k: usize| self.torque(k, s);
        let end = self.t1.len() - 1;
        let mut worst = 0.0f64;
        let mut j = 0;
        for k in 0..=end {
            let t = self.t1[k] * scale + RATE_SPAN_S;
            while j < end && self.t1[j + 1] * scale < t {
                j += 1;
            }
            let later = if j >= end {
                tau(end)
            } else {
                let (a, b) = (self.t1[j] * scale, self.t1[j + 1] * scale);
                let w = ((t - a) / (b - a)).clamp(0.0, 1.0);
                tau(j) * (1.0 - w) + tau(j + 1) * w
            };
            worst = worst.max((later - tau(k)).amax());
        }
        worst
    }
}

/// The largest E_1(P_L) [rad^2/s^2] whose minimum-jerk stop along `sp` changes no joint's torque by
/// more than `step_nm` within 20 ms ([`energy_cap_along`] of the stop from `sub`'s last cut point).
pub fn energy_cap(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    sp: &Splines,
    coriolis: bool,
    step_nm: f64,
) -> Option<f64> {
    let p_l = *sub.cuts.get(sub.cuts.len().checked_sub(2)?)?;
    energy_cap_along(&Stop::along(model, data, &sub.transform, sp, p_l, coriolis)?, step_nm)
}

/// The largest E_1(P_L) [rad^2/s^2] at which `stop` changes no joint's torque by more than
/// `step_nm` within 20 ms, by bisection (the change grows with s: the torque's inertial part as s,
/// its rate as s^(3/2)); `None` when even E_1(P_L) = 5000 (a phase speed of 100 rad/s) does not
/// reach it: nothing to bound.
pub fn energy_cap_along(stop: &Stop, step_nm: f64) -> Option<f64> {
    let mut hi = 1.0;
    while stop.largest_change(hi) <= step_nm {
        hi *= 2.0;
        if hi > 5e3 {
            return None;
        }
    }
    let mut lo = 0.0;
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if stop.largest_change(mid) <= step_nm {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
