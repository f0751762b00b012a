//! The smoothing terms of the two subproblems (`PsmConfig::smoothing_hz`): the jerk of the path
//! (C4's minimum-jerk smoothing) and of the timing (C1's), as squares over a midpoint quadrature
//! along a fixed timing.

use crate::phase_space::fit::qp::{Lsq, Row};
use crate::phase_space::fit::sub_demo::SubDemo;
use crate::phase_space::policy::pstf::{basis, Pstf};
use crate::phase_space::policy::spline::Splines;

/// Quadrature points per sample interval of the smoothing term (midpoint rule).
const SMOOTHING_POINTS: usize = 4;

/// A quadrature point of the smoothing terms: phase x [rad], phase speed v [rad/s], weight dx [rad].
struct QuadPoint {
    x: f64,
    v: f64,
    dx: f64,
}

/// The smoothing terms' quadrature along the motion `timing` gives: (x, v = qd'_1 > 0, dx) at
/// [`SMOOTHING_POINTS`] midpoints per sample interval, and the frame rate f_s [1/s] (none for a
/// sub-movement without duration).
fn smoothing_quadrature(sub: &SubDemo, timing: &Pstf) -> Option<(f64, Vec<QuadPoint>)> {
    let x = sub.x();
    let duration = sub.t[sub.t.len() - 1] - sub.t[0];
    if duration <= 0.0 {
        return None;
    }
    let rate = (x.len() - 1) as f64 / duration;
    let mut points = Vec::with_capacity(SMOOTHING_POINTS * x.len());
    for pair in x.windows(2) {
        let dx = (pair[1] - pair[0]) / SMOOTHING_POINTS as f64;
        for k in 0..SMOOTHING_POINTS {
            let xp = pair[0] + (k as f64 + 0.5) * dx;
            let v = timing.velocity(xp);
            if v > 0.0 {
                points.push(QuadPoint { x: xp, v, dx });
            }
        }
    }
    Some((rate, points))
}

/// Minimum-jerk smoothing of C4: `w4 (f_s / omega_c^6) integral sum_i (d^3 q_hat_i / dt^3)^2 dt`
/// along the motion the PSTF (k, c) gives, linear in A. With v = qd'_1 = sqrt(2 E_1(x)),
/// a = qdd'_1 = k x + c and da/dt = k v:
/// `d^3 f_i / dt^3 = f_i''' v^3 + 3 f_i'' v a + f_i' k v`, and `dt = dx / v`. C4 sums over
/// samples at the frame rate f_s, about `f_s integral (f - Q')^2 dt`, so the pair is a
/// smoothing spline in time with gain `1 / (1 + (omega / omega_c)^6)`.
pub(super) fn add_jerk_smoothing(lsq: &mut Lsq, sub: &SubDemo, pstf: &Pstf, sp0: &Splines, w4: f64, hz: f64) {
    let Some((rate, points)) = smoothing_quadrature(sub, pstf) else { return };
    let weight = w4 * rate / (2.0 * std::f64::consts::PI * hz).powi(6);
    for QuadPoint { x: xp, v, dx } in points {
        let a = pstf.accel(xp);
        let da = pstf.accel_slope(xp) * v;
        let (r, b1) = sp0.basis(xp, 1);
        let (_, b2) = sp0.basis(xp, 2);
        let (_, b3) = sp0.basis(xp, 3);
        // The jerk row divided by sqrt(v): its square weighted by dx is jerk^2 dt.
        let s = v.sqrt();
        for i in 0..6 {
            let row: Row = (0..=sp0.degree)
                .map(|d| (sp0.index(r, i, d), (b3[d] * v * v * v + 3.0 * b2[d] * v * a + b1[d] * da) / s))
                .collect();
            lsq.add_square(&row, 0.0, weight * dx);
        }
    }
}

/// Minimum-jerk smoothing of C1, the PSTF problem's part of `smoothing_hz`: the joint jerk along
/// the motion, `d^3 q_hat_1 / dt^3 = k v` and
/// `d^3 f_i / dt^3 = f_i''' v^3 + 3 f_i'' v (k x + c) + f_i' k v` (splines fixed), is linear in
/// (k, c) once the phase speed v is taken from `timing` (the demonstration's). C1 fits
/// `2 E_1 - Qd'^2 ~ 2 v dv`, locally `4 v^2 f_s integral dv^2 dt`, so the weight
/// `w1 4 v^2 f_s / omega_c^4` at each point makes it a smoothing of the phase speed in time with
/// gain `1 / (1 + (omega / omega_c)^4)`, the speed's part of the spline problem's filter, as
/// strong where the motion is slow as where it is fast (a mean v^2 instead let the smoothing
/// stretch slow starts into long dwells: docs/psm.md, section 5).
pub(super) fn add_timing_smoothing(lsq: &mut Lsq, sub: &SubDemo, sp: &Splines, timing: &Pstf, w1: f64, hz: f64) {
    let Some((rate, points)) = smoothing_quadrature(sub, timing) else { return };
    let weight = w1 * 4.0 * rate / (2.0 * std::f64::consts::PI * hz).powi(4);
    for QuadPoint { x: xp, v, dx } in points {
        // qdd'_1 = k bk + c bc and its slope k dk + c dc (policy::pstf::basis).
        let (r, [bk, bc], [dk, dc]) = basis(&sub.cuts, sub.shapes(), xp);
        // The local C1-to-speed factor 4 v^2 and dt = dx / v: rows scaled by v / sqrt(v).
        let s = v.sqrt() / v;
        lsq.add_square(&vec![(2 * r, dk * v / s), (2 * r + 1, dc * v / s)], 0.0, weight * dx);
        let (rs, b3) = sp.basis(xp, 3);
        for i in 0..6 {
            let [_, d1, d2] = sp.eval(i, xp);
            let d3: f64 = b3.iter().enumerate().map(|(d, b)| b * sp.coef[sp.index(rs, i, d)]).sum();
            let row: Row = vec![
                (2 * r, (3.0 * d2 * v * bk + d1 * v * dk) / s),
                (2 * r + 1, (3.0 * d2 * v * bc + d1 * v * dc) / s),
            ];
            lsq.add_square(&row, -d3 * v * v * v / s, weight * dx);
        }
    }
}
