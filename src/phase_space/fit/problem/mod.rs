//! The basis objectives C1-C4 (Table II) and the constraints (eqs. 13-23) as rows of the two
//! least-squares subproblems of Algorithm 2: one in the PSTF parameters (k, c) with the splines
//! fixed, one in the spline coefficients A with (k, c) fixed.
//!
//! Torque (eq. 11, read as `tau = M(q) V qdd_hat + g(q)` at `q = V q_hat + Q_m`), plus, with
//! `PsmConfig::coriolis` (default), the Coriolis and centrifugal torques the paper leaves out:
//! along the learned motion at a sample of phase x, `q_hat = [x, f(x)]`,
//! `qdd_hat_1 = k x + c` (eq. 3), `qdd_hat_i = f_i'' 2 E_1(x) + f_i' qdd_hat_1` (eq. 7, with
//! `qd'_1^2 = 2 E_1`), and `qd = V [1, f'(x)] qd'_1` (eq. 6), so
//! `C(q, qd) qd = 2 E_1(x) c(q, u)` with `c(q, u) = C(q, u) u` at the unit-phase-speed direction
//! `u = V [1, f'(x)]` (quadratic in the velocity). Every term is linear in (k, c) for fixed
//! splines, exactly, Coriolis included. For fixed (k, c) it is linear in A once M, g and c(q, u)
//! are evaluated at the current iterate (the paper's assumption for M and g; c to first order in
//! the slopes f', exact derivative of a quadratic); with
//! `gravity_gradient` the change of g along the path is kept to first order,
//! `g(q) ~ g(q0) + dg/dq (q - q0)`, so the spline problem can move the path to lower gravity torque.
//! The last problem of Algorithm 2 is a PSTF problem, so a torque limit holds exactly at the
//! constraint points for the full rigid-body model, not only for eq. 11.
//! Torque change (eq. 12): tau at consecutive samples.
use super::qp::{Family, Lsq, Row};
use super::sub_demo::SubDemo;
use super::torque_rows::{
    add_entry_bound_rows, add_torque_limit_rows, add_torque_terms, combine, pstf_torque_rows, spline_row,
    spline_torque_rows, unit_direction, TorqueCut,
};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::path::path_state;
use crate::phase_space::policy::pstf::{basis_on, energy_form, Pstf};
use crate::phase_space::policy::spline::{local_basis, Splines};
use crate::robot::{Data, Model};

mod smoothing;
mod speed;

use smoothing::{add_jerk_smoothing, add_timing_smoothing};
use speed::{add_speed_ceiling, add_speed_floor};
pub use speed::{speed_ceiling_points, speed_floor_points};

/// Points where the limits are imposed, so that they hold between samples too: every sample and
/// `per_interval - 1` evenly spaced points inside each interval between samples. Joint limits
/// (eq. 13) use [`JOINT_POINTS`], torque limits (eq. 14), which vary faster along the path,
/// [`TORQUE_POINTS`].
pub fn constraint_points(sub: &SubDemo, per_interval: usize) -> Vec<f64> {
    let x = sub.x();
    let mut p = Vec::with_capacity(per_interval * x.len());
    for w in x.windows(2) {
        p.extend((0..per_interval).map(|k| w[0] + (w[1] - w[0]) * k as f64 / per_interval as f64));
    }
    p.push(x[x.len() - 1]);
    p
}

/// Constraint points per sample interval for joint limits.
pub const JOINT_POINTS: usize = 2;
/// Constraint points per sample interval for torque limits: as dense as the verification grid
/// (rows are added lazily, so density costs only evaluations; sparser points let the limit be
/// exceeded between them: docs/psm.md, section 6).
pub const TORQUE_POINTS: usize = 10;

/// Points where eq. 23 is imposed when a PSTF problem is not told otherwise
/// ([`PstfRows::energy`]): every sample and 7 points inside each segment. The learner imposes it
/// lazily instead, at the points of this grid and of the verification grid (10 per sample
/// interval) where E_1 comes near the bound.
pub fn energy_grid(sub: &SubDemo) -> Vec<f64> {
    let mut g = sub.x();
    for w in sub.cuts.windows(2) {
        g.extend((1..8).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 8.0));
    }
    g
}

/// What a PSTF problem is built with besides the sub-movement, the splines and the config.
#[derive(Debug, Clone, Copy, Default)]
pub struct PstfRows<'a> {
    /// The torque-limit rows imposed (the learner adds them as the torque comes near the limit).
    pub torque: &'a [TorqueCut],
    /// Points where eq. 23 is imposed; `None`: every point of [`energy_grid`].
    pub energy: Option<&'a [f64]>,
    /// The speed-floor rows imposed, (Q'_l1, energy) (the learner adds them where the solution
    /// falls below); `None`: every one of [`speed_floor_points`].
    pub floor: Option<&'a [(f64, f64)]>,
    /// The speed-ceiling rows imposed, (Q'_l1, energy), as `floor` is; `None`: every one of
    /// [`speed_ceiling_points`].
    pub ceiling: Option<&'a [(f64, f64)]>,
    /// The PSTF whose phase speed linearises the smoothing term (the learner: the
    /// demonstration's timing, the PSTF of C1 alone); without it there is none.
    pub timing: Option<&'a Pstf>,
}

/// The PSTF subproblem: C^p = w^p_1 C1 + w^p_2 C2 + w^p_3 C3 (eq. 24) in (k, c), splines fixed,
/// with eqs. 14, 22, 23 (eq. 23 at `rows.energy`, else at [`energy_grid`]; eq. 14 at
/// `rows.torque`) and our continuity, departure, speed-floor and speed-ceiling rows.
pub fn pstf_problem(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    sp: &Splines,
    cfg: &PsmConfig,
    rows: PstfRows<'_>,
) -> Lsq {
    let PstfRows { torque: torque_rows_for, energy, floor, ceiling, timing } = rows;
    let nk = Pstf::nvars(sub.cuts.len());
    let mut lsq = Lsq::new(nk);
    // Feasibility tolerance 1e-10 (Clarabel's default 1e-8): eq. 22's E_1 = epsilon (1e-5) is
    // then met to ~1e-9 rather than ~1e-7. The problem is small (3 unknowns a cut point), so the
    // tighter tolerance costs a few iterations; the spline problem keeps the default
    // (docs/psm.md, section 7).
    lsq.feasibility_tol = 1e-10;
    let x = sub.x();
    let w = cfg.weights.wp;
    // C1: 2 E_1(Q'_l) - Qd'_l1^2.
    for (l, &xl) in x.iter().enumerate() {
        let (coef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, xl);
        let row: Row = coef.iter().map(|&(i, a)| (i, 2.0 * a)).collect();
        lsq.add_square(&row, sub.qpd[l][0].powi(2) - 2.0 * e0, w[0]);
    }
    if let (Some(hz), Some(timing), true) = (cfg.smoothing_hz, timing, w[0] > 0.0) {
        add_timing_smoothing(&mut lsq, sub, sp, timing, w[0], hz);
    }
    if w[1] > 0.0 || w[2] > 0.0 {
        let rows = pstf_torque_rows(model, data, sub, sp, cfg.coriolis, &x);
        add_torque_terms(&mut lsq, &rows, w[1], w[2]);
    }
    if let (Some(lim), false) = (cfg.constraints.fit_torque_limits(&model.effort()), torque_rows_for.is_empty()) {
        let pts = constraint_points(sub, TORQUE_POINTS);
        add_torque_limit_rows(&mut lsq, &lim, torque_rows_for, &pts, |at| {
            pstf_torque_rows(model, data, sub, sp, cfg.coriolis, at)
        });
    }
    if !sub.entry_bounds.is_empty() {
        let rows_at = |at: &[f64]| pstf_torque_rows(model, data, sub, sp, cfg.coriolis, at);
        add_entry_bound_rows(&mut lsq, &sub.entry_bounds, rows_at, |x| energy_form(&sub.cuts, sub.shapes(), sub.e0, x));
    }
    add_pstf_boundary_rows(&mut lsq, sub, cfg);
    if cfg.constraints.departure {
        add_departure_step_row(&mut lsq, model, data, sub, sp);
    }
    if cfg.constraints.arrival && cfg.arrival_torque_change.is_some() {
        add_arrival_step_row(&mut lsq, model, data, sub, sp, cfg.coriolis);
    }
    add_speed_floor(&mut lsq, sub, cfg, floor);
    add_positive_energy(&mut lsq, sub, cfg, energy);
    add_speed_ceiling(&mut lsq, sub, cfg, ceiling);
    lsq
}

/// The PSTF problem's boundary and continuity rows, each as `cfg.constraints` asks: qdd'_1
/// continuous at interior cut points, the departure and the arrival, eq. 22's final energy.
fn add_pstf_boundary_rows(lsq: &mut Lsq, sub: &SubDemo, cfg: &PsmConfig) {
    if cfg.constraints.accel_continuity {
        // qdd'_1 = k x + c continuous at each interior cut point P_r (E_1 then C2 in x).
        for r in 1..sub.cuts.len() - 1 {
            let p = sub.cuts[r];
            let (left, _) = basis_on(&sub.cuts, sub.shapes(), r - 1, p);
            let (right, _) = basis_on(&sub.cuts, sub.shapes(), r, p);
            lsq.add_eq(
                vec![(2 * (r - 1), left[0]), (2 * (r - 1) + 1, left[1]), (2 * r, -right[0]), (2 * r + 1, -right[1])],
                0.0,
                Family::AccelContinuity,
            );
        }
    }
    if cfg.constraints.departure {
        // qdd'_1(P'_1) = k_0 P'_1 + c_0 (c_0 on a minimum-jerk first segment) >= 0: the motion
        // leaves its start towards its goal.
        let (b, _) = basis_on(&sub.cuts, sub.shapes(), 0, sub.cuts[0]);
        lsq.add_le(vec![(0, -b[0]), (1, -b[1])], 0.0, Family::Departure);
    }
    if cfg.constraints.arrival {
        // qdd'_1(goal) = c_L = 0 (k's basis, x or phi, is 0 at the goal): the motion arrives with
        // no acceleration left, so the goal's PD law takes over without a step (set only for
        // the last sub-movement).
        let r = sub.cuts.len() - 2;
        let (b, _) = basis_on(&sub.cuts, sub.shapes(), r, sub.cuts[r + 1]);
        lsq.add_eq(vec![(2 * r, b[0]), (2 * r + 1, b[1])], 0.0, Family::Arrival);
    }
    if cfg.constraints.final_energy {
        let (coef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, sub.cuts[sub.cuts.len() - 1]);
        lsq.add_eq(coef, cfg.epsilon - e0, Family::FinalEnergy);
    }
}

/// The departure's torque step bounded (`SubDemo::departure_step_nm`): leaving its start near
/// rest, the command steps to `qdd = V [1, f'(P'_1)] qdd'_1(P'_1)` (the velocity terms vanish at
/// rest), so each joint's torque steps by `(M(q_0) u)_j qdd'_1(P'_1)`, `u = V [1, f'(P'_1)]`:
/// one row `k_0 P'_1 + c_0 <= step / max_j |(M u)_j|`, in the departure's family.
fn add_departure_step_row(lsq: &mut Lsq, model: &Model, data: &mut Data, sub: &SubDemo, sp: &Splines) {
    let Some(step) = sub.departure_step_nm else { return };
    let p0 = sub.cuts[0];
    // The pose and slopes at P'_1 are the splines' alone (the PSTF, unknown here, only times them).
    let (hat, slopes, _) = path_state(&Pstf::flat(sub.cuts.clone(), sub.shapes(), sub.e0), sp, p0);
    let q0 = sub.transform.from_phase(&hat);
    let u = unit_direction(&sub.transform.v, &slopes);
    let Ok(m) = crate::robot::crba::mass_matrix(model, data, q0.as_slice()) else { return };
    let mu = m * nalgebra::DVector::from_column_slice(u.as_slice());
    let worst = mu.iter().fold(0.0f64, |w, v| w.max(v.abs()));
    if worst > 0.0 {
        let (b, _) = basis_on(&sub.cuts, sub.shapes(), 0, p0);
        lsq.add_le(vec![(0, b[0]), (1, b[1])], step / worst, Family::Departure);
    }
}

/// The arrival's stop bounded (`SubDemo::arrival_step_nm`): one row `E_1(P_L) <= cap`, the
/// largest energy at the last cut point whose minimum-jerk stop along the current splines changes
/// no joint's torque by more than the step within 20 ms (`fit::arrival`), its own family.
fn add_arrival_step_row(lsq: &mut Lsq, model: &Model, data: &mut Data, sub: &SubDemo, sp: &Splines, coriolis: bool) {
    let Some(step) = sub.arrival_step_nm else { return };
    let Some(cap) = crate::phase_space::fit::arrival::energy_cap(model, data, sub, sp, coriolis, step) else { return };
    let p_l = sub.cuts[sub.cuts.len() - 2];
    let (coef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, p_l);
    lsq.add_le(coef, cap - e0, Family::ArrivalStep);
}

/// Eq. 23's positive energy as `cfg.constraints` asks (at `energy`'s points, or the grid's).
fn add_positive_energy(lsq: &mut Lsq, sub: &SubDemo, cfg: &PsmConfig, energy: Option<&[f64]>) {
    if cfg.constraints.positive_energy {
        let grid;
        let points = match energy {
            Some(p) => p,
            None => {
                grid = energy_grid(sub);
                &grid
            }
        };
        for &xg in points {
            let (coef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, xg);
            if xg > sub.cuts[0] {
                lsq.add_le(
                    coef.iter().map(|&(i, a)| (i, -a)).collect(),
                    e0 - 0.5 * cfg.epsilon,
                    Family::PositiveEnergy,
                );
            }
        }
    }
}

/// What the spline problem is built with besides the sub-movement, the PSTF and the config: which
/// (constraint point, joint) pairs get rows for the joint-limit and torque-limit constraints
/// (indices into [`constraint_points`] with [`JOINT_POINTS`] and [`TORQUE_POINTS`]), and the
/// timing the smoothing term is taken along.
#[derive(Debug, Clone, Default)]
pub struct Active {
    /// (point, joint) with joint-limit rows.
    pub joint: Vec<(usize, usize)>,
    /// The torque-limit rows.
    pub torque: Vec<TorqueCut>,
    /// The torque limit of each joint those rows impose [N m] (no torque rows when `None`).
    pub torque_limits: Option<[f64; 7]>,
    /// The PSTF whose motion the smoothing term follows (the learner: the demonstration's timing,
    /// `PstfRows::timing` too); `None`: the problem's own (k, c).
    pub timing: Option<Pstf>,
}

/// The spline subproblem: C^s = w^s_2 C2 + w^s_3 C3 + w^s_4 C4 (eq. 25) in A, (k, c) fixed, M and
/// g at the current splines `sp0`, with eqs. 13 (at the `active.joint` samples), 14 (at
/// `active.torque`), 15-17, 18-21.
pub fn spline_problem(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    pstf: &Pstf,
    sp0: &Splines,
    cfg: &PsmConfig,
    active: &Active,
) -> Lsq {
    let base = spline_imitation_terms(sub, sp0, cfg, active.timing.as_ref().unwrap_or(pstf));
    spline_problem_from(base, model, data, &Iterate { sub, pstf, sp: sp0, cfg }, active)
}

/// A sub-movement at an iterate of Algorithm 2: its demonstration, the PSTF and splines, and the
/// configuration it is fitted under (what the spline problem is built at and a result is
/// checked on).
#[derive(Debug, Clone, Copy)]
pub struct Iterate<'a> {
    /// The sub-movement's demonstration.
    pub sub: &'a SubDemo,
    /// The PSTF (k, c).
    pub pstf: &'a Pstf,
    /// The splines.
    pub sp: &'a Splines,
    /// The configuration.
    pub cfg: &'a PsmConfig,
}

/// The terms of the spline problem that do not depend on the iterate: C4 and its minimum-jerk
/// smoothing along `timing` (the timing [`Active::timing`] fixes, else the PSTF). Algorithm 2
/// builds them once per timing and starts every spline problem from a copy
/// ([`spline_problem_from`]).
pub fn spline_imitation_terms(sub: &SubDemo, sp0: &Splines, cfg: &PsmConfig, timing: &Pstf) -> Lsq {
    let mut lsq = Lsq::new(sp0.nvars());
    let w4 = cfg.weights.ws[2];
    if w4 > 0.0 {
        // C4: f_i(Q'_l) - Q'_li.
        for (l, &xl) in sub.x().iter().enumerate() {
            for i in 0..6 {
                lsq.add_square(&spline_row(sp0, i, xl, 0), sub.qp[l][i + 1], w4);
            }
        }
        if let Some(hz) = cfg.smoothing_hz {
            add_jerk_smoothing(&mut lsq, sub, timing, sp0, w4, hz);
        }
    }
    lsq
}

/// The spline problem at `it` (its splines: the current `sp0`) on top of `base`, its
/// [`spline_imitation_terms`] for the same sub-movement, splines layout and config.
pub fn spline_problem_from(base: Lsq, model: &Model, data: &mut Data, it: &Iterate, active: &Active) -> Lsq {
    let Iterate { sub, pstf, sp: sp0, cfg } = *it;
    let mut lsq = base;
    let x = sub.x();
    let w = cfg.weights.ws;
    if w[0] > 0.0 || w[1] > 0.0 {
        let rows = spline_torque_rows(model, data, sub, pstf, sp0, cfg, &x);
        add_torque_terms(&mut lsq, &rows, w[0], w[1]);
    }
    if let (Some(lim), false) = (active.torque_limits, active.torque.is_empty()) {
        let pts = constraint_points(sub, TORQUE_POINTS);
        add_torque_limit_rows(&mut lsq, &lim, &active.torque, &pts, |at| {
            spline_torque_rows(model, data, sub, pstf, sp0, cfg, at)
        });
    }
    if cfg.roughness > 0.0 {
        add_bending_energy(&mut lsq, sub, sp0, cfg.roughness);
    }
    if cfg.constraints.joint_limits {
        add_joint_limit_rows(&mut lsq, model, sub, sp0, &active.joint);
    }
    if cfg.constraints.continuity {
        add_continuity_rows(&mut lsq, sub, sp0);
    }
    if cfg.constraints.boundary {
        add_boundary_rows(&mut lsq, sub, sp0);
    }
    lsq
}

/// Bending energy sum_i integral f_i''^2 dx: the pieces have about as many samples as
/// coefficients, and where qd'_1 is small the torque terms hardly see the shape, so the data
/// alone leave directions free; this term fixes them (docs/psm.md, "Spline regularisation").
/// In the local basis, over a segment of length h:
/// integral (f'')^2 dx = sum_{d,e} a_d a_e d(d-1) e(e-1) / ((d + e - 3) h^3).
/// Its weight is relative: `roughness` times the data's largest curvature over the Gram
/// matrix's, so the regulariser stays small beside the data whatever their units (torques in
/// N^2 m^2 or angles in rad^2).
fn add_bending_energy(lsq: &mut Lsq, sub: &SubDemo, sp0: &Splines, roughness: f64) {
    let p = sp0.degree;
    let grams: Vec<Vec<f64>> = (0..sub.cuts.len() - 1)
        .map(|r| {
            let h = sub.cuts[r + 1] - sub.cuts[r];
            (0..=p)
                .flat_map(|d| {
                    (0..=p).map(move |e| {
                        if d < 2 || e < 2 {
                            0.0
                        } else {
                            (d * (d - 1) * e * (e - 1)) as f64 / ((d + e - 3) as f64 * h.powi(3))
                        }
                    })
                })
                .collect()
        })
        .collect();
    let gmax = grams.iter().flat_map(|g| (0..=p).map(move |d| g[d * (p + 1) + d])).fold(0.0f64, f64::max);
    let weight = roughness * lsq.scale().max(1e-12) / gmax.max(1e-300);
    for (r, g) in grams.iter().enumerate() {
        for i in 0..6 {
            let idx: Vec<usize> = (0..=p).map(|d| sp0.index(r, i, d)).collect();
            lsq.add_quadratic(&idx, g, weight);
        }
    }
}

/// Eq. 13 at the (constraint point, joint) pairs `pairs`: lower <= q_j <= upper, q = V [x, f(x)] + Q_m.
fn add_joint_limit_rows(lsq: &mut Lsq, model: &Model, sub: &SubDemo, sp0: &Splines, pairs: &[(usize, usize)]) {
    let v = &sub.transform.v;
    let pts = constraint_points(sub, JOINT_POINTS);
    for &(p, j) in pairs {
        let xl = pts[p];
        let f: Vec<Row> = (0..6).map(|i| spline_row(sp0, i, xl, 0)).collect();
        let row = combine(&(0..6).map(|i| (v[(j, i + 1)], &f[i])).collect::<Vec<_>>());
        let c = v[(j, 0)] * xl + sub.transform.goal[j];
        let joint = &model.joints[j];
        lsq.add_le(row.clone(), joint.upper - c, Family::JointLimits);
        lsq.add_le(row.iter().map(|&(i, a)| (i, -a)).collect(), c - joint.lower, Family::JointLimits);
    }
}

/// Eqs. 15-17: value, f' and f'' equal at the interior cut points. Each derivative row is scaled
/// by h^deriv (h the mean of the two segment lengths): the same constraint, with coefficients of
/// order 1 for the solver.
fn add_continuity_rows(lsq: &mut Lsq, sub: &SubDemo, sp0: &Splines) {
    for r in 1..sub.cuts.len() - 1 {
        let (h0, h1) = (sub.cuts[r] - sub.cuts[r - 1], sub.cuts[r + 1] - sub.cuts[r]);
        let hm = 0.5 * (h0 + h1);
        for deriv in 0..3 {
            let scale = hm.powi(deriv as i32);
            let (b0, b1) = (local_basis(sp0.degree, h0, 1.0, deriv), local_basis(sp0.degree, h1, 0.0, deriv));
            for i in 0..6 {
                let mut row: Row = b0.iter().enumerate().map(|(d, v)| (sp0.index(r - 1, i, d), v * scale)).collect();
                row.extend(b1.iter().enumerate().map(|(d, v)| (sp0.index(r, i, d), -v * scale)));
                lsq.add_eq(row, 0.0, Family::Continuity);
            }
        }
    }
}

/// Eqs. 18-21: the path starts and ends at the demonstration's first and last pose, along its
/// directions there (direction rows scaled by their segment's length, as the continuity rows).
fn add_boundary_rows(lsq: &mut Lsq, sub: &SubDemo, sp0: &Splines) {
    let (x0, x1) = (sub.cuts[0], sub.cuts[sub.cuts.len() - 1]);
    let nc = sub.cuts.len();
    let (h0, h1) = (sub.cuts[1] - sub.cuts[0], sub.cuts[nc - 1] - sub.cuts[nc - 2]);
    let scaled = |row: Row, s: f64| -> Row { row.into_iter().map(|(j, v)| (j, v * s)).collect() };
    let m = sub.qp.len() - 1;
    for i in 0..6 {
        lsq.add_eq(spline_row(sp0, i, x0, 0), sub.qp[0][i + 1], Family::Boundary);
        lsq.add_eq(scaled(spline_row(sp0, i, x0, 1), h0), sub.dir_start[i] * h0, Family::Boundary);
        lsq.add_eq(spline_row(sp0, i, x1, 0), sub.qp[m][i + 1], Family::Boundary);
        lsq.add_eq(scaled(spline_row(sp0, i, x1, 1), h1), sub.dir_end[i] * h1, Family::Boundary);
    }
}
