//! The torque along a learned path as rows of the two subproblems: eq. 11 (M V qdd_hat + g),
//! with Coriolis and centrifugal terms by default, linear in (k, c) for fixed splines (exact) and
//! in the spline coefficients A for fixed (k, c) (M, g, c at the current iterate; see
//! [`super::problem`] for the derivation). Also C2/C3 (eq. 12) from those rows and eq. 14's limit rows.
use nalgebra::SMatrix;

use super::qp::{Family, Lsq, Row};
use super::sub_demo::{EntryBound, SubDemo};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::path::{path_point, path_state};
use crate::phase_space::policy::phase::Transform;
use crate::phase_space::policy::pstf::{basis, energy_form, Pstf};
use crate::phase_space::policy::spline::Splines;
use crate::robot::at_pose::{path_torque_parts, terms_at_pose, PathTorqueParts};
use crate::robot::rnea::{coriolis_derivatives_after_fk, rnea, Terms};
use crate::robot::{Data, Mat7, Model, Vec7};

/// The robot's torque model at one point of the path: M V, g, dg/dq V, and the velocity-product
/// torques `c(q, u) = C(q, u) u` at unit phase speed (zero when Coriolis is off).
struct PathDynamics {
    /// M(q) V [kg m^2].
    m_v: Mat7,
    /// g(q) [N m].
    g: Vec7,
    /// dg/dq V [N m / rad] (zero unless asked for).
    dg_v: Mat7,
    /// c(q, u) at unit phase speed [N m s^2 / rad^2] (zero when Coriolis is off).
    coriolis_unit: Vec7,
}

/// The joint velocity per unit phase speed at the path point with slopes `df` = f_i'(x):
/// `u = V [1, f'(x)]` (eq. 6 divided by qd'_1).
pub(super) fn unit_direction(v: &Mat7, df: &[f64; 6]) -> Vec7 {
    let mut d = Vec7::zeros();
    d[0] = 1.0;
    for i in 0..6 {
        d[i + 1] = df[i];
    }
    v * d
}

/// M V, g, (dg/dq V when `with_gradient`) and, when `u` is given, c(q, u), at pose q; with
/// `slopes` too, the derivative of c(q, u) along each V e_{i+1} (i = 0..6), by the bilinear
/// RNEA pass ([`coriolis_derivatives_after_fk`]: c is quadratic in u).
fn dynamics_at(
    model: &Model,
    data: &mut Data,
    v: &Mat7,
    q: &Vec7,
    with_gradient: bool,
    u: Option<&Vec7>,
    slopes: bool,
) -> (PathDynamics, Vec<Vec7>) {
    let qs: [f64; 7] = (*q).into();
    let (mut g, mut c, mut dg) = ([0.0; 7], [0.0; 7], [0.0; 49]);
    let vel: &[f64] = u.map_or(&[], |u| u.as_slice());
    let full = terms_at_pose(model, data, &qs, vel, &mut g, &mut c[..vel.len()], with_gradient.then_some(&mut dg[..]))
        .expect("sized");
    let m = SMatrix::<f64, 7, 7>::from_fn(|r, c| full[(r, c)]);
    let cu = Vec7::from(c);
    let dc = match (u, slopes) {
        (Some(u), true) => {
            // The directions V e_{i+1}: the columns 1..7 of V (column-major storage).
            let mut out = [0.0; 42];
            coriolis_derivatives_after_fk(model, data, u.as_slice(), &v.as_slice()[7..], &mut out);
            out.chunks_exact(7).map(Vec7::from_column_slice).collect()
        }
        _ => vec![Vec7::zeros(); 6],
    };
    // dg/dq in closed form (zero unless asked for).
    let gq = Mat7::from_row_slice(&dg);
    (PathDynamics { m_v: m * v, g: Vec7::from(g), dg_v: gq * v, coriolis_unit: cu }, dc)
}

/// Joint torques along the learned motion at phase x: the model torque a fit uses (eq. 11, plus
/// Coriolis and centrifugal terms when `coriolis`).
///
/// One pass of our RNEA at the motion's state (q, qd = u sqrt(2 E_1), qdd = V qdd_hat), the same
/// torque as the rows' `M V qdd_hat + g + 2 E_1 c(q, u)`; with joint damping (which the rows leave
/// out, and the YuMi has none), or where an iterate's E_1 is negative (no motion has that state),
/// the rows' form itself.
pub fn model_torque(
    model: &Model,
    data: &mut Data,
    tr: &Transform,
    pstf: &Pstf,
    sp: &Splines,
    x: f64,
    coriolis: bool,
) -> Vec7 {
    let (qhat, slopes, qddhat) = path_state(pstf, sp, x);
    let q = tr.from_phase(&qhat);
    let e2 = 2.0 * pstf.energy(x);
    let u = coriolis.then(|| unit_direction(&tr.v, &slopes));
    if e2 < 0.0 || model.joints.iter().any(|j| j.damping != 0.0) {
        let (d, _) = dynamics_at(model, data, &tr.v, &q, false, u.as_ref(), false);
        return d.m_v * qddhat + d.g + d.coriolis_unit * e2;
    }
    let qd = u.map_or(Vec7::zeros(), |u| u * e2.sqrt());
    let qdd = tr.v * qddhat;
    let terms = if coriolis { Terms::FULL } else { Terms::NO_VELOCITY };
    Vec7::from_column_slice(rnea(model, data, q.as_slice(), qd.as_slice(), qdd.as_slice(), terms).expect("sized"))
}

/// sum_k w_k row_k as one row, by variable in ascending order (entries of a variable summed in
/// the order of `terms`; terms of weight 0 left out). The rows of a sample lie on a short range
/// of variables, so they are summed in a dense buffer over that range.
pub(super) fn combine(terms: &[(f64, &Row)]) -> Row {
    let kept = || terms.iter().filter(|(w, _)| *w != 0.0);
    let Some((lo, hi)) = kept()
        .flat_map(|(_, row)| row.iter().map(|e| e.0))
        .fold(None, |r: Option<(usize, usize)>, i| Some(r.map_or((i, i), |(a, b)| (a.min(i), b.max(i)))))
    else {
        return Row::new();
    };
    // The first entry of a variable is taken as it is, the next ones added (so the sum is the
    // same, bit for bit, as adding them one by one in order).
    let mut sum: Vec<Option<f64>> = vec![None; hi - lo + 1];
    for (w, row) in kept() {
        for &(i, v) in row.iter() {
            let s = &mut sum[i - lo];
            *s = Some(s.map_or(w * v, |acc| acc + w * v));
        }
    }
    sum.into_iter().enumerate().filter_map(|(k, s)| s.map(|v| (lo + k, v))).collect()
}

/// The torque rows (tau_j = row_j . vars + const_j) of each sample.
pub(super) type TorqueRows = Vec<[(Row, f64); 7]>;

/// C2 and C3 (eq. 12) from torque rows: w2 sum ||tau||^2 and w3 sum ||tau_{l+1} - tau_l||^2.
pub(super) fn add_torque_terms(lsq: &mut Lsq, rows: &TorqueRows, w2: f64, w3: f64) {
    // C2 sample by sample, then C3 pair by pair: consecutive rows on the same spline segment's
    // coefficients (one block of `Squares`), the pairs across a cut point on two segments' (a
    // block of their own).
    let mut squares = lsq.squares();
    for r in rows {
        for (row, c) in r {
            squares.add(row, -c, w2);
        }
    }
    if w3 != 0.0 {
        for pair in rows.windows(2) {
            for (this, next) in pair[0].iter().zip(&pair[1]) {
                squares.add_combination(&[(1.0, &next.0), (-1.0, &this.0)], -(next.1 - this.1), w3);
            }
        }
    }
}

/// A row of eq. 14 at a constraint point. The learner adds the side the torque approaches; the
/// other is two limits away, and is added only if the torque goes there (the check after every
/// solve covers both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TorqueCut {
    /// Index into `problem::constraint_points` with `problem::TORQUE_POINTS`.
    pub point: usize,
    /// The joint (0-based).
    pub joint: usize,
    /// `true` for tau_j <= limit_j, `false` for -tau_j <= limit_j.
    pub upper: bool,
}

/// Both sides of eq. 14 at every (point, joint) of `points` constraint points.
pub fn every_torque_cut(points: usize) -> Vec<TorqueCut> {
    (0..points)
        .flat_map(|point| (0..7).flat_map(move |joint| [true, false].map(|upper| TorqueCut { point, joint, upper })))
        .collect()
}

/// The distinct constraint points named by `cuts`: a map from point index to its position in the
/// returned list of phases.
fn distinct_points(cuts: &[TorqueCut], pts: &[f64]) -> (std::collections::HashMap<usize, usize>, Vec<f64>) {
    let mut which = std::collections::HashMap::new();
    let mut at = Vec::new();
    for &TorqueCut { point: p, .. } in cuts {
        which.entry(p).or_insert_with(|| {
            at.push(pts[p]);
            at.len() - 1
        });
    }
    (which, at)
}

/// Eq. 14's rows `cuts` (one side each: tau_j <= `limit[j]` or -tau_j <= `limit[j]`), the
/// torque rows given by `rows_at` at the distinct points of `cuts` among `points`.
pub(super) fn add_torque_limit_rows(
    lsq: &mut Lsq,
    limit: &[f64; 7],
    cuts: &[TorqueCut],
    points: &[f64],
    rows_at: impl FnOnce(&[f64]) -> TorqueRows,
) {
    let (which, at) = distinct_points(cuts, points);
    let rows = rows_at(&at);
    for &TorqueCut { point: p, joint: j, upper } in cuts {
        let (row, c) = &rows[which[&p]][j];
        if upper {
            lsq.add_le(row.clone(), limit[j] - c, Family::TorqueLimits);
        } else {
            lsq.add_le(row.iter().map(|&(i, v)| (i, -v)).collect(), limit[j] + c, Family::TorqueLimits);
        }
    }
}

/// Eq. 14 on the entry's torque (`entry_rows`): each bound's row, the portrait's torque rows given
/// by `rows_at` at the bounds' phases, E_1 there by `energy_at` (a linear form in (k, c)).
pub(super) fn add_entry_bound_rows(
    lsq: &mut Lsq,
    bounds: &[EntryBound],
    rows_at: impl FnOnce(&[f64]) -> TorqueRows,
    energy_at: impl Fn(f64) -> (Row, f64),
) {
    let xs: Vec<f64> = bounds.iter().map(|b| b.x).collect();
    let rows = rows_at(&xs);
    for (b, r) in bounds.iter().zip(&rows) {
        let (row, c) = &r[b.joint];
        let (ecoef, e0) = energy_at(b.x);
        let sign = if b.upper { 1.0 } else { -1.0 };
        // sign (sigma2 tau + held + ramp / 2 + ramp E_1 / (2 energy)) <= limit.
        let per_energy = 0.5 * b.ramp_nm / b.energy;
        let lhs = combine(&[(sign * b.sigma2, row), (sign * per_energy, &ecoef)]);
        let constant = b.sigma2 * c + b.held_nm + 0.5 * b.ramp_nm + per_energy * e0;
        lsq.add_le(lhs, b.limit - sign * constant, Family::EntryTorque);
    }
}

/// Torque rows of the PSTF problem at the phases `xs`: tau_j = row_j . (k, c) + const_j, exact for
/// the fixed splines `sp` (Coriolis enters through E_1, which is linear in (k, c)).
pub(super) fn pstf_torque_rows(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    sp: &Splines,
    with_coriolis: bool,
    xs: &[f64],
) -> TorqueRows {
    xs.iter()
        .map(|&xl| {
            let (r, [bk, bc], _) = basis(&sub.cuts, sub.shapes(), xl);
            let (ecoef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, xl);
            let a1: Row = vec![(2 * r, bk), (2 * r + 1, bc)];
            let mut qhat = Vec7::zeros();
            let (mut slope, mut curvature) = ([0.0; 6], [0.0; 6]);
            qhat[0] = xl;
            for i in 0..6 {
                let [f, df, ddf] = sp.eval(i, xl);
                qhat[i + 1] = f;
                slope[i] = df;
                curvature[i] = ddf;
            }
            let q = sub.transform.from_phase(&qhat);
            // qdd = V qdd_hat = u qdd'_1 + 2 E_1 w with u = V [1, f'] and w = V [0, f''], and
            // qd = u qd'_1 with qd'_1^2 = 2 E_1: tau = qdd'_1 M u + 2 E_1 (M w + c(q, u)) + g.
            let u = unit_direction(&sub.transform.v, &slope);
            let w = sub.transform.v * Vec7::from_iterator(std::iter::once(0.0).chain(curvature));
            let (mut mu, mut mwc, mut g) = ([0.0; 7], [0.0; 7], [0.0; 7]);
            path_torque_parts(
                model,
                data,
                q.as_slice(),
                u.as_slice(),
                w.as_slice(),
                with_coriolis,
                PathTorqueParts { mu: &mut mu, mwc: &mut mwc, g: &mut g },
            )
            .expect("sized");
            std::array::from_fn(|j| (combine(&[(mu[j], &a1), (2.0 * mwc[j], &ecoef)]), 2.0 * mwc[j] * e0 + g[j]))
        })
        .collect()
}

/// Torque rows of the spline problem at the phases `xs`: tau_j = row_j . A + const_j, M and g
/// at the current splines `sp0` (g to first order with `gravity_gradient`), and the Coriolis and
/// centrifugal torques `2 E_1 c(q, u)` there to first order in the slopes f'.
pub(super) fn spline_torque_rows(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    pstf: &Pstf,
    sp0: &Splines,
    cfg: &PsmConfig,
    xs: &[f64],
) -> TorqueRows {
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
            // c(q, u) is quadratic in u = V [1, f']: with its exact derivative along each slope,
            // `c ~ c(u0) + sum_i dc_i (f'_i - f'_i0)` (first order in the slopes; the spline
            // problem otherwise cannot see that a steeper path costs Coriolis).
            let (d, dc) = dynamics_at(model, data, v, &q0, grad, u.as_ref(), true);
            // Every row lies on the coefficients of x's segment, f_i's at sp0.index(r, i, d): the
            // weights of f_i, f_i' and f_i'' there are the same for every i.
            let (r, b0) = sp0.basis(xl, 0);
            let (_, b1) = sp0.basis(xl, 1);
            let (_, b2) = sp0.basis(xl, 2);
            let (b0, b1, b2) = (&b0, &b1, &b2);
            std::array::from_fn(|j| {
                // tau_j = sum_i [M V]_{j,i+1} qdd_hat_i (+ 2 E_1 dc_ij f_i') (+ [dg/dq V]_{j,i+1} f_i).
                let mut row: Row = Vec::with_capacity(6 * b0.len());
                for (i, dci) in dc.iter().enumerate() {
                    let (m, cor) = (d.m_v[(j, i + 1)], if u.is_some() { 2.0 * e * dci[j] } else { 0.0 });
                    let dg = if grad { d.dg_v[(j, i + 1)] } else { 0.0 };
                    row.extend(
                        (0..b0.len()).map(|k| {
                            (sp0.index(r, i, k), m * (2.0 * e * b2[k] + a1 * b1[k]) + cor * b1[k] + dg * b0[k])
                        }),
                    );
                }
                let mut c = d.m_v[(j, 0)] * a1 + d.g[j] + 2.0 * e * d.coriolis_unit[j];
                if u.is_some() {
                    c -= (0..6).map(|i| 2.0 * e * dc[i][j] * slope0[i]).sum::<f64>();
                }
                if grad {
                    c -= (0..6).map(|i| d.dg_v[(j, i + 1)] * qhat0[i + 1]).sum::<f64>();
                }
                (row, c)
            })
        })
        .collect()
}

/// Rows of f_i^(deriv)(x) on the coefficients.
pub(super) fn spline_row(sp: &Splines, i: usize, x: f64, deriv: usize) -> Row {
    let (r, b) = sp.basis(x, deriv);
    b.iter().enumerate().map(|(d, v)| (sp.index(r, i, d), *v)).collect()
}
