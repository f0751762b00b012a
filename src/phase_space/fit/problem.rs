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
use nalgebra::SMatrix;
use serde::{Deserialize, Serialize};

use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::path::path_point;
use crate::phase_space::policy::phase::{cut_points, Transform};
use crate::robot::{Mat7, Vec7};
use crate::phase_space::policy::pstf::{energy_form, Pstf};
use super::qp::{Family, Lsq, Row};
use crate::phase_space::policy::spline::{local_basis, Splines};
use crate::robot::crba::mass_matrix;
use crate::robot::data::Data;
use crate::demo::filter::gradient;
use crate::robot::model::Model;
use crate::robot::rnea::{coriolis, gravity};

/// One monotone sub-movement of a demonstration, in its transformed coordinates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SubDemo {
    /// Frames of the demonstration it spans (inclusive): from its lowest q'_1 (a leading
    /// backward drift is dropped) to its goal.
    pub frames: (usize, usize),
    /// Time stamps of the kept samples [s], from the sub-movement's start.
    pub t: Vec<f64>,
    /// V and Q_m.
    pub transform: Transform,
    /// Q' per kept sample (q'_1 strictly increasing).
    pub qp: Vec<Vec7>,
    /// dQ'/dt per sample.
    pub qpd: Vec<Vec7>,
    /// Frames dropped because q'_1 did not advance (noise reversals, holds, overshoot).
    pub reversals: usize,
    /// Largest fall of q'_1 below its running maximum [rad].
    pub reversal_depth: f64,
    /// Cut points P'_{r1}.
    pub cuts: Vec<f64>,
    /// E_1 at the start: max(1/2 Qd'_{11}^2, epsilon) [rad^2/s^2].
    pub e0: f64,
    /// Path directions df_i/dq'_1 at the start and the end (eqs. 19, 21), `n - 1` each.
    pub dir_start: Vec<f64>,
    /// See `dir_start`.
    pub dir_end: Vec<f64>,
}

impl SubDemo {
    /// The sub-movement of frames `a..=b` of (t, q) under `cfg`.
    ///
    /// Rule for noise (docs/psm.md, "Monotone phase"): the PSM needs q'_1 to increase. A sample is
    /// kept only if its q'_1 exceeds the last kept one by more than 1e-4 of the phase range and lies
    /// before the goal; the frame of lowest q'_1 (the start) and the last frame (the goal) are
    /// always kept, frames before the start dropped. Dropped samples
    /// (small reversals, holds, overshoot past the goal) carry no phase information; they are
    /// counted in `reversals`. Velocities come from all frames before dropping.
    pub fn new(t: &[f64], q: &[[f64; 7]], (a, b): (usize, usize), cfg: &PsmConfig) -> SubDemo {
        let q = &q[a..=b];
        let t_all: Vec<f64> = t[a..=b].iter().map(|v| v - t[a]).collect();
        let transform = Transform::fit(q, cfg.basis);
        let raw: Vec<Vec7> = q.iter().map(|r| transform.to_phase(&Vec7::from(*r))).collect();
        let n = raw.len();
        let mut qpd_all = vec![Vec7::zeros(); n];
        for c in 0..7 {
            let d = gradient(&raw.iter().map(|p| p[c]).collect::<Vec<_>>(), &t_all);
            for (l, v) in d.into_iter().enumerate() {
                qpd_all[l][c] = v;
            }
        }
        // Start at the lowest q'_1 (the last frame attaining it): a piece that begins with a
        // small backward drift (below `reversal_fraction`, so not a sub-movement of its own)
        // starts at its true turning point, at rest, not at frame a moving backwards; from frame a
        // the PSTF would have to jump from the backward speed's energy to the demonstrated one
        // within a fraction of a millimetre of phase (49 N m of model torque on m10 s10 e02).
        let s0 = (0..n - 1).rev().min_by(|&i, &j| raw[i][0].total_cmp(&raw[j][0])).unwrap_or(0);
        let range = (raw[n - 1][0] - raw[s0][0]).abs().max(1e-12);
        let step = 1e-4 * range;
        let mut keep = vec![s0];
        let mut depth = 0.0f64;
        let mut best = raw[s0][0];
        for l in s0 + 1..n - 1 {
            let x = raw[l][0];
            depth = depth.max(best - x);
            best = best.max(x);
            if x > raw[*keep.last().unwrap()][0] + step && x < raw[n - 1][0] - step {
                keep.push(l);
            }
        }
        keep.push(n - 1);
        let reversals = n - keep.len();
        let qp: Vec<Vec7> = keep.iter().map(|&l| raw[l]).collect();
        let qpd: Vec<Vec7> = keep.iter().map(|&l| qpd_all[l]).collect();
        let t: Vec<f64> = keep.iter().map(|&l| t_all[l] - t_all[s0]).collect();
        let m = qp.len();
        let x: Vec<f64> = qp.iter().map(|p| p[0]).collect();
        let cuts = cut_points(&x, cfg.cut_points);
        let e0 = (0.5 * qpd[0][0] * qpd[0][0]).max(cfg.epsilon);
        // Path direction at each end: the chord over the first (last) 2% of the phase range, as
        // Qd'_i / Qd'_1 is 0/0 at rest.
        let range = x[m - 1] - x[0];
        let k0 = (1..m).find(|&l| x[l] - x[0] >= 0.02 * range).unwrap_or(m - 1);
        let k1 = (0..m - 1).rev().find(|&l| x[m - 1] - x[l] >= 0.02 * range).unwrap_or(0);
        let dir_start = (1..7).map(|i| (qp[k0][i] - qp[0][i]) / (x[k0] - x[0])).collect();
        let dir_end = (1..7).map(|i| (qp[m - 1][i] - qp[k1][i]) / (x[m - 1] - x[k1])).collect();
        SubDemo { frames: (a + s0, b), t, transform, qp, qpd, reversals, reversal_depth: depth, cuts, e0, dir_start, dir_end }
    }

    /// q'_1 of each sample.
    pub fn x(&self) -> Vec<f64> {
        self.qp.iter().map(|p| p[0]).collect()
    }
}

/// The robot's torque model at one point of the path: M V, g, dg/dq V, and the velocity-product
/// torques `c(q, u) = C(q, u) u` at unit phase speed (zero when Coriolis is off).
struct Dyn {
    mv: Mat7,
    g: Vec7,
    gv: Mat7,
    cu: Vec7,
}

/// The joint velocity per unit phase speed at the path point with slopes `df` = f_i'(x):
/// `u = V [1, f'(x)]` (eq. 6 divided by qd'_1).
fn unit_direction(v: &Mat7, df: &[f64; 6]) -> Vec7 {
    let mut d = Vec7::zeros();
    d[0] = 1.0;
    for i in 0..6 {
        d[i + 1] = df[i];
    }
    v * d
}

/// M V, g, (dg/dq V when `with_gradient`) and, when `u` is given, c(q, u), at pose q.
fn dynamics_at(model: &Model, data: &mut Data, v: &Mat7, q: &Vec7, with_gradient: bool, u: Option<&Vec7>) -> Dyn {
    let qs: [f64; 7] = (*q).into();
    let cu = match u {
        Some(u) => Vec7::from_column_slice(coriolis(model, data, &qs, u.as_slice()).expect("sized")),
        None => Vec7::zeros(),
    };
    let full = mass_matrix(model, data, &qs).expect("sized");
    let m = SMatrix::<f64, 7, 7>::from_fn(|r, c| full[(r, c)]);
    let g = Vec7::from_column_slice(gravity(model, data, &qs).expect("sized"));
    let mut gq = Mat7::zeros();
    if with_gradient {
        let h = 1e-6;
        for j in 0..7 {
            let mut a = qs;
            a[j] += h;
            let ga = Vec7::from_column_slice(gravity(model, data, &a).expect("sized"));
            a[j] -= 2.0 * h;
            let gb = Vec7::from_column_slice(gravity(model, data, &a).expect("sized"));
            gq.set_column(j, &((ga - gb) / (2.0 * h)));
        }
    }
    Dyn { mv: m * v, g, gv: gq * v, cu }
}

/// Joint torques along the learned motion at phase x: the model torque a fit uses (eq. 11, plus
/// Coriolis and centrifugal terms when `coriolis`).
pub fn model_torque(model: &Model, data: &mut Data, tr: &Transform, pstf: &Pstf, sp: &Splines, x: f64, coriolis: bool) -> Vec7 {
    let (qhat, qddhat) = path_point(pstf, sp, x);
    let q = tr.from_phase(&qhat);
    let u = coriolis.then(|| unit_direction(&tr.v, &std::array::from_fn(|i| sp.eval(i, x)[1])));
    let d = dynamics_at(model, data, &tr.v, &q, false, u.as_ref());
    d.mv * qddhat + d.g + d.cu * (2.0 * pstf.energy(x))
}

fn combine(terms: &[(f64, &Row)]) -> Row {
    let mut out: Row = Vec::new();
    for (w, row) in terms {
        if *w == 0.0 {
            continue;
        }
        for &(i, v) in *row {
            match out.iter_mut().find(|(j, _)| *j == i) {
                Some(e) => e.1 += w * v,
                None => out.push((i, w * v)),
            }
        }
    }
    out
}

/// The torque rows (tau_j = row_j . vars + const_j) of each sample.
type TorqueRows = Vec<[(Row, f64); 7]>;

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
/// (rows are added lazily, so density costs only evaluations; at 4 the pour preset on m10 s01 e01
/// at 1 kg went 0.31 N m over 16 N m between the points).
pub const TORQUE_POINTS: usize = 10;

/// Points where eq. 23 is always imposed: every sample and 7 points inside each segment. The
/// learner adds points of the verification grid (10 per sample interval) where E_1 dips below.
pub fn energy_grid(sub: &SubDemo) -> Vec<f64> {
    let mut g = sub.x();
    for w in sub.cuts.windows(2) {
        g.extend((1..8).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 8.0));
    }
    g
}

/// The PSTF subproblem: C^p = w^p_1 C1 + w^p_2 C2 + w^p_3 C3 (eq. 24) in (k, c), splines fixed,
/// with eqs. 14, 22, 23 (eq. 23 at [`energy_grid`] and `energy_points`). `torque_rows_for` lists the (constraint point, joint) pairs whose
/// torque-limit rows are imposed (the learner adds them as they come near the limit).
pub fn pstf_problem(model: &Model, data: &mut Data, sub: &SubDemo, sp: &Splines, cfg: &PsmConfig, torque_rows_for: &[(usize, usize)], energy_points: &[f64]) -> Lsq {
    let nk = Pstf::nvars(sub.cuts.len());
    let mut lsq = Lsq::new(nk);
    let x = sub.x();
    let w = cfg.weights.wp;
    // C1: 2 E_1(Q'_l) - Qd'_l1^2.
    for (l, &xl) in x.iter().enumerate() {
        let (coef, e0) = energy_form(&sub.cuts, sub.e0, xl);
        let row: Row = coef.iter().map(|&(i, a)| (i, 2.0 * a)).collect();
        lsq.add_square(&row, sub.qpd[l][0].powi(2) - 2.0 * e0, w[0]);
    }
    if w[1] > 0.0 || w[2] > 0.0 {
        let rows = pstf_torque_rows(model, data, sub, sp, cfg.coriolis, &x);
        add_torque_terms(&mut lsq, &rows, w[1], w[2]);
    }
    if let (Some(lim), false) = (cfg.constraints.fit_torque_limit(), torque_rows_for.is_empty()) {
        let pts = constraint_points(sub, TORQUE_POINTS);
        let (which, at) = distinct_points(torque_rows_for, &pts);
        let rows = pstf_torque_rows(model, data, sub, sp, cfg.coriolis, &at);
        for &(p, j) in torque_rows_for {
            let (row, c) = &rows[which[&p]][j];
            lsq.add_le(row.clone(), lim - c, Family::TorqueLimits);
            lsq.add_le(row.iter().map(|&(i, v)| (i, -v)).collect(), lim + c, Family::TorqueLimits);
        }
    }
    if cfg.constraints.final_energy {
        let (coef, e0) = energy_form(&sub.cuts, sub.e0, sub.cuts[sub.cuts.len() - 1]);
        lsq.add_eq(coef, cfg.epsilon - e0, Family::FinalEnergy);
    }
    if cfg.constraints.positive_energy {
        for xg in energy_grid(sub).into_iter().chain(energy_points.iter().copied()) {
            let (coef, e0) = energy_form(&sub.cuts, sub.e0, xg);
            if xg > sub.cuts[0] {
                lsq.add_le(coef.iter().map(|&(i, a)| (i, -a)).collect(), e0 - 0.5 * cfg.epsilon, Family::PositiveEnergy);
            }
        }
    }
    lsq
}

fn add_torque_terms(lsq: &mut Lsq, rows: &TorqueRows, w2: f64, w3: f64) {
    for (l, r) in rows.iter().enumerate() {
        for j in 0..7 {
            lsq.add_square(&r[j].0, -r[j].1, w2);
            if l + 1 < rows.len() {
                let next = &rows[l + 1][j];
                let diff = combine(&[(1.0, &next.0), (-1.0, &r[j].0)]);
                lsq.add_square(&diff, -(next.1 - r[j].1), w3);
            }
        }
    }
}

/// The distinct constraint points named by `pairs` (point index, joint): a map from point index
/// to its position in the returned list of phases.
fn distinct_points(pairs: &[(usize, usize)], pts: &[f64]) -> (std::collections::HashMap<usize, usize>, Vec<f64>) {
    let mut which = std::collections::HashMap::new();
    let mut at = Vec::new();
    for &(p, _) in pairs {
        which.entry(p).or_insert_with(|| {
            at.push(pts[p]);
            at.len() - 1
        });
    }
    (which, at)
}

/// Torque rows of the PSTF problem at the phases `xs`: tau_j = row_j . (k, c) + const_j, exact for
/// the fixed splines `sp` (Coriolis enters through E_1, which is linear in (k, c)).
fn pstf_torque_rows(model: &Model, data: &mut Data, sub: &SubDemo, sp: &Splines, with_coriolis: bool, xs: &[f64]) -> TorqueRows {
    xs.iter()
        .map(|&xl| {
            let r = crate::phase_space::policy::phase::segment(&sub.cuts, xl);
            let (ecoef, e0) = energy_form(&sub.cuts, sub.e0, xl);
            let a1: Row = vec![(2 * r, xl), (2 * r + 1, 1.0)];
            // qdd_hat rows and constants.
            let mut qdd: Vec<(Row, f64)> = vec![(a1.clone(), 0.0)];
            let mut qhat = Vec7::zeros();
            let mut slope = [0.0; 6];
            qhat[0] = xl;
            for i in 0..6 {
                let [f, df, ddf] = sp.eval(i, xl);
                qhat[i + 1] = f;
                slope[i] = df;
                qdd.push((combine(&[(2.0 * ddf, &ecoef), (df, &a1)]), 2.0 * ddf * e0));
            }
            let q = sub.transform.from_phase(&qhat);
            let u = with_coriolis.then(|| unit_direction(&sub.transform.v, &slope));
            let d = dynamics_at(model, data, &sub.transform.v, &q, false, u.as_ref());
            std::array::from_fn(|j| {
                let mut terms: Vec<(f64, &Row)> = (0..7).map(|i| (d.mv[(j, i)], &qdd[i].0)).collect();
                // C(q, qd) qd = 2 E_1 c(q, u): on the energy row.
                terms.push((2.0 * d.cu[j], &ecoef));
                let c: f64 = (0..7).map(|i| d.mv[(j, i)] * qdd[i].1).sum::<f64>() + d.g[j] + 2.0 * d.cu[j] * e0;
                (combine(&terms), c)
            })
        })
        .collect()
}

/// Rows of f_i^(deriv)(x) on the coefficients.
fn spline_row(sp: &Splines, i: usize, x: f64, deriv: usize) -> Row {
    let (r, b) = sp.basis(x, deriv);
    b.iter().enumerate().map(|(d, v)| (sp.index(r, i, d), *v)).collect()
}

/// Which (constraint point, joint) pairs get rows for the joint-limit and torque-limit
/// constraints of the spline problem (indices into [`constraint_points`] with [`JOINT_POINTS`]
/// and [`TORQUE_POINTS`]).
#[derive(Debug, Clone, Default)]
pub struct Active {
    /// (point, joint) with joint-limit rows.
    pub joint: Vec<(usize, usize)>,
    /// (point, joint) with torque-limit rows.
    pub torque: Vec<(usize, usize)>,
}

/// The spline subproblem: C^s = w^s_2 C2 + w^s_3 C3 + w^s_4 C4 (eq. 25) in A, (k, c) fixed, M and
/// g at the current splines `sp0`, with eqs. 13 (at the `active.joint` samples), 14 (at
/// `active.torque`), 15-17, 18-21.
pub fn spline_problem(model: &Model, data: &mut Data, sub: &SubDemo, pstf: &Pstf, sp0: &Splines, cfg: &PsmConfig, active: &Active) -> Lsq {
    let n = sp0.nvars();
    let mut lsq = Lsq::new(n);
    let x = sub.x();
    let w = cfg.weights.ws;
    let v = &sub.transform.v;
    // C4: f_i(Q'_l) - Q'_li.
    if w[2] > 0.0 {
        for (l, &xl) in x.iter().enumerate() {
            for i in 0..6 {
                lsq.add_square(&spline_row(sp0, i, xl, 0), sub.qp[l][i + 1], w[2]);
            }
        }
    }
    if w[0] > 0.0 || w[1] > 0.0 {
        let rows = spline_torque_rows(model, data, sub, pstf, sp0, cfg, &x);
        add_torque_terms(&mut lsq, &rows, w[0], w[1]);
    }
    if let (Some(lim), false) = (cfg.constraints.fit_torque_limit(), active.torque.is_empty()) {
        let pts = constraint_points(sub, TORQUE_POINTS);
        let (which, at) = distinct_points(&active.torque, &pts);
        let rows = spline_torque_rows(model, data, sub, pstf, sp0, cfg, &at);
        for &(p, j) in &active.torque {
            let (row, c) = &rows[which[&p]][j];
            lsq.add_le(row.clone(), lim - c, Family::TorqueLimits);
            lsq.add_le(row.iter().map(|&(i, v)| (i, -v)).collect(), lim + c, Family::TorqueLimits);
        }
    }
    // Bending energy sum_i integral f_i''^2 dx: the pieces have about as many samples as
    // coefficients, and where qd'_1 is small the torque terms hardly see the shape, so the data
    // alone leave directions free; this term fixes them (docs/psm.md, "Spline regularisation").
    // In the local basis, over a segment of length h:
    // integral (f'')^2 dx = sum_{d,e} a_d a_e d(d-1) e(e-1) / ((d + e - 3) h^3).
    // Its weight is relative: `roughness` times the data's largest curvature over the Gram
    // matrix's, so the regulariser stays small beside the data whatever their units (torques in
    // N^2 m^2 or angles in rad^2).
    if cfg.roughness > 0.0 {
        let p = sp0.degree;
        let grams: Vec<Vec<f64>> = (0..sub.cuts.len() - 1)
            .map(|r| {
                let h = sub.cuts[r + 1] - sub.cuts[r];
                (0..=p).flat_map(|d| (0..=p).map(move |e| if d < 2 || e < 2 { 0.0 } else { (d * (d - 1) * e * (e - 1)) as f64 / ((d + e - 3) as f64 * h.powi(3)) })).collect()
            })
            .collect();
        let gmax = grams.iter().flat_map(|g| (0..=p).map(move |d| g[d * (p + 1) + d])).fold(0.0f64, f64::max);
        let weight = cfg.roughness * lsq.scale().max(1e-12) / gmax.max(1e-300);
        for (r, g) in grams.iter().enumerate() {
            for i in 0..6 {
                let idx: Vec<usize> = (0..=p).map(|d| sp0.index(r, i, d)).collect();
                lsq.add_quadratic(&idx, g, weight);
            }
        }
    }
    if cfg.constraints.joint_limits {
        let pts = constraint_points(sub, JOINT_POINTS);
        for &(p, j) in &active.joint {
            let xl = pts[p];
            let f: Vec<Row> = (0..6).map(|i| spline_row(sp0, i, xl, 0)).collect();
            {
                let row = combine(&(0..6).map(|i| (v[(j, i + 1)], &f[i])).collect::<Vec<_>>());
                let c = v[(j, 0)] * xl + sub.transform.goal[j];
                let joint = &model.joints[j];
                lsq.add_le(row.clone(), joint.upper - c, Family::JointLimits);
                lsq.add_le(row.iter().map(|&(i, a)| (i, -a)).collect(), c - joint.lower, Family::JointLimits);
            }
        }
    }
    if cfg.constraints.continuity {
        for r in 1..sub.cuts.len() - 1 {
            let (h0, h1) = (sub.cuts[r] - sub.cuts[r - 1], sub.cuts[r + 1] - sub.cuts[r]);
            // Each derivative row is scaled by h^deriv (h the mean of the two segment lengths): the
            // same constraint, with coefficients of order 1 for the solver.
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
    if cfg.constraints.boundary {
        let (x0, x1) = (sub.cuts[0], sub.cuts[sub.cuts.len() - 1]);
        let nc = sub.cuts.len();
        // Direction rows scaled by their segment's length, as the continuity rows.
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
    lsq
}

/// Torque rows of the spline problem at the phases `xs`: tau_j = row_j . A + const_j, M and g
/// at the current splines `sp0` (g to first order with `gravity_gradient`), and the Coriolis and
/// centrifugal torques `2 E_1 c(q, u)` there to first order in the slopes f'.
fn spline_torque_rows(model: &Model, data: &mut Data, sub: &SubDemo, pstf: &Pstf, sp0: &Splines, cfg: &PsmConfig, xs: &[f64]) -> TorqueRows {
    let grad = cfg.gravity_gradient;
    let v = &sub.transform.v;
    xs.iter()
        .map(|&xl| {
            let e = pstf.energy(xl);
            let a1 = pstf.accel(xl);
            let (qhat0, _) = path_point(pstf, sp0, xl);
            let slope0: [f64; 6] = std::array::from_fn(|i| sp0.eval(i, xl)[1]);
            let u = cfg.coriolis.then(|| unit_direction(v, &slope0));
            let q0 = sub.transform.from_phase(&qhat0);
            let d = dynamics_at(model, data, v, &q0, grad, u.as_ref());
            // c(q, u) is quadratic in u = V [1, f']: its derivative along V e_{i+1} is exact by a
            // central difference, so `c ~ c(u0) + sum_i dc_i (f'_i - f'_i0)` (first order in the
            // slopes; the spline problem otherwise cannot see that a steeper path costs Coriolis).
            let qs: [f64; 7] = q0.into();
            let dc: Vec<Vec7> = match &u {
                Some(u0) => (0..6)
                    .map(|i| {
                        let col = v.column(i + 1).into_owned();
                        let a = Vec7::from_column_slice(coriolis(model, data, &qs, (u0 + col).as_slice()).expect("sized"));
                        let b = Vec7::from_column_slice(coriolis(model, data, &qs, (u0 - col).as_slice()).expect("sized"));
                        (a - b) / 2.0
                    })
                    .collect(),
                None => vec![Vec7::zeros(); 6],
            };
            let df: Vec<Row> = (0..6).map(|i| spline_row(sp0, i, xl, 1)).collect();
            let f: Vec<Row> = (0..6).map(|i| spline_row(sp0, i, xl, 0)).collect();
            let qdd: Vec<Row> = (0..6).map(|i| combine(&[(2.0 * e, &spline_row(sp0, i, xl, 2)), (a1, &df[i])])).collect();
            std::array::from_fn(|j| {
                let mut terms: Vec<(f64, &Row)> = (0..6).map(|i| (d.mv[(j, i + 1)], &qdd[i])).collect();
                let mut c = d.mv[(j, 0)] * a1 + d.g[j] + 2.0 * e * d.cu[j];
                if u.is_some() {
                    terms.extend((0..6).map(|i| (2.0 * e * dc[i][j], &df[i])));
                    c -= (0..6).map(|i| 2.0 * e * dc[i][j] * slope0[i]).sum::<f64>();
                }
                if grad {
                    terms.extend((0..6).map(|i| (d.gv[(j, i + 1)], &f[i])));
                    c -= (0..6).map(|i| d.gv[(j, i + 1)] * qhat0[i + 1]).sum::<f64>();
                }
                (combine(&terms), c)
            })
        })
        .collect()
}

/// Joint angles along the learned path at phase x.
pub fn path_q(tr: &Transform, pstf: &Pstf, sp: &Splines, x: f64) -> Vec7 {
    tr.from_phase(&path_point(pstf, sp, x).0)
}
