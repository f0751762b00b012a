//! The checks of a fit's result (every constraint at the samples and on a dense grid) and its
//! objective terms C1-C4.
use super::problem::{energy_grid, speed_ceiling_points, speed_floor_points, Iterate};
use super::qp::Family;
use super::report::{ObjectiveTerms, Verification};
use super::sub_demo::SubDemo;
use super::torque_rows::model_torque;
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::path::path_point;
use crate::phase_space::policy::pstf::Pstf;
use crate::phase_space::policy::spline::Splines;
use crate::robot::{Data, Model, Vec7};

/// The checks of the result (every constraint at the samples and, with `dense_grid`, on a dense
/// grid of 10 points per sample interval; without it the dense fields stay at -infinity: an
/// alternation's record needs the samples only, `worst_of`) and its objective terms C1..C4, the
/// model torque at the samples evaluated once for both.
pub fn verify_and_terms(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    pstf: &Pstf,
    sp: &Splines,
    cfg: &PsmConfig,
    dense_grid: bool,
) -> (Verification, ObjectiveTerms) {
    let tau = sample_torques(model, data, sub, pstf, sp, cfg.coriolis);
    let candidate = Iterate { sub, pstf, sp, cfg };
    (verify_with(model, data, &candidate, dense_grid, &tau), terms_with(sub, pstf, sp, &tau))
}

/// The model torque at every sample (`model_torque`).
fn sample_torques(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    pstf: &Pstf,
    sp: &Splines,
    coriolis: bool,
) -> Vec<Vec7> {
    sub.x().iter().map(|&xl| model_torque(model, data, &sub.transform, pstf, sp, xl, coriolis)).collect()
}

/// C1..C4 at (pstf, sp), with `tau` the model torque at the samples.
fn terms_with(sub: &SubDemo, pstf: &Pstf, sp: &Splines, tau: &[Vec7]) -> ObjectiveTerms {
    let x = sub.x();
    ObjectiveTerms {
        c1: x.iter().enumerate().map(|(l, &xl)| (2.0 * pstf.energy(xl) - sub.qpd[l][0].powi(2)).powi(2)).sum(),
        c2: tau.iter().map(|t| t.norm_squared()).sum(),
        c3: tau.windows(2).map(|w| (w[1] - w[0]).norm_squared()).sum(),
        c4: x
            .iter()
            .enumerate()
            .map(|(l, &xl)| (0..6).map(|i| (sp.eval(i, xl)[0] - sub.qp[l][i + 1]).powi(2)).sum::<f64>())
            .sum(),
    }
}

/// The checks of [`verify_and_terms`] with `at_samples` the model torque at the samples.
fn verify_with(model: &Model, data: &mut Data, c: &Iterate, dense_grid: bool, at_samples: &[Vec7]) -> Verification {
    let mut v = Verification {
        joint_limit_samples: f64::NEG_INFINITY,
        joint_limit_dense: f64::NEG_INFINITY,
        torque_limit_samples: f64::NEG_INFINITY,
        torque_limit_dense: f64::NEG_INFINITY,
        min_energy: f64::INFINITY,
        ..Default::default()
    };
    limits_on_grids(&mut v, model, data, c, dense_grid, at_samples);
    continuity_and_boundaries(&mut v, c);
    v
}

/// Joint and torque limits at the samples (`at_samples`: their torques) and, with `dense_grid`,
/// ten points a sample interval; the least energy there and on the energy grid.
fn limits_on_grids(
    v: &mut Verification,
    model: &Model,
    data: &mut Data,
    c: &Iterate,
    dense_grid: bool,
    at_samples: &[Vec7],
) {
    let Iterate { sub, pstf, sp, cfg } = *c;
    let x = sub.x();
    let mut dense = Vec::new();
    if dense_grid {
        for w in x.windows(2) {
            dense.extend((0..10).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 10.0));
        }
        dense.push(x[x.len() - 1]);
    }
    let lim = cfg.constraints.fit_torque_limits(&model.effort()).unwrap_or([f64::INFINITY; 7]);
    for (grid, samples) in [(&x, true), (&dense, false)] {
        for (l, &xl) in grid.iter().enumerate() {
            let (qhat, _) = path_point(pstf, sp, xl);
            let q = sub.transform.from_phase(&qhat);
            let excess = model
                .joints
                .iter()
                .enumerate()
                .map(|(j, jt)| (q[j] - jt.upper).max(jt.lower - q[j]))
                .fold(f64::NEG_INFINITY, f64::max);
            let torques = if samples {
                at_samples[l]
            } else {
                model_torque(model, data, &sub.transform, pstf, sp, xl, cfg.coriolis)
            };
            let tau = torques.amax();
            let over = torques.iter().zip(&lim).map(|(t, l)| t.abs() - l).fold(f64::NEG_INFINITY, f64::max);
            let e = pstf.energy(xl);
            if samples {
                v.joint_limit_samples = v.joint_limit_samples.max(excess);
                v.torque_limit_samples = v.torque_limit_samples.max(over);
                v.peak_torque = v.peak_torque.max(tau);
            } else {
                v.joint_limit_dense = v.joint_limit_dense.max(excess);
                v.torque_limit_dense = v.torque_limit_dense.max(over);
            }
            v.min_energy = v.min_energy.min(e);
        }
    }
    for &xg in &energy_grid(sub) {
        v.min_energy = v.min_energy.min(pstf.energy(xg));
    }
}

/// Continuity of the splines and of qdd'_1 at the interior cut points, the speed floor, the
/// departure and arrival, the boundary values and directions, eq. 22's final energy.
fn continuity_and_boundaries(v: &mut Verification, c: &Iterate) {
    let Iterate { sub, pstf, sp, cfg } = *c;
    for r in 1..sub.cuts.len() - 1 {
        let p = sub.cuts[r];
        for i in 0..6 {
            let (a, b) = (sp.eval_on(r - 1, i, p), sp.eval_on(r, i, p));
            for d in 0..3 {
                // Relative to the size of the value (derivatives can be large on short segments).
                v.continuity = v.continuity.max((a[d] - b[d]).abs() / a[d].abs().max(1.0));
            }
        }
    }
    if cfg.constraints.accel_continuity {
        for r in 1..sub.cuts.len() - 1 {
            let p = sub.cuts[r];
            let (a, b) = (pstf.accel_on(r - 1, p), pstf.accel_on(r, p));
            v.accel_continuity = v.accel_continuity.max((a - b).abs() / a.abs().max(1.0));
        }
    }
    if let Some(fraction) = cfg.constraints.speed_floor {
        for (xl, floor) in speed_floor_points(sub, fraction, cfg.epsilon) {
            v.speed_floor = v.speed_floor.max(floor - pstf.energy(xl));
        }
    }
    if let Some(factor) = cfg.constraints.speed_ceiling {
        for (xl, ceiling) in speed_ceiling_points(sub, factor, cfg.epsilon) {
            v.speed_ceiling = v.speed_ceiling.max(pstf.energy(xl) - ceiling);
        }
    }
    if cfg.constraints.departure {
        v.departure = (-pstf.accel(sub.cuts[0])).max(0.0);
    }
    if cfg.constraints.arrival {
        v.arrival = pstf.accel(sub.cuts[sub.cuts.len() - 1]).abs();
    }
    let m = sub.qp.len() - 1;
    let (x0, x1) = (sub.cuts[0], sub.cuts[sub.cuts.len() - 1]);
    for i in 0..6 {
        let (a, b) = (sp.eval(i, x0), sp.eval(i, x1));
        for e in [a[0] - sub.qp[0][i + 1], a[1] - sub.dir_start[i], b[0] - sub.qp[m][i + 1], b[1] - sub.dir_end[i]] {
            v.boundary = v.boundary.max(e.abs());
        }
    }
    v.final_energy = (pstf.energy(x1) - cfg.epsilon).abs();
}

/// The worst violation in a verification and its family (samples only).
pub(super) fn worst_of(v: &Verification, cfg: &PsmConfig) -> (f64, Option<Family>) {
    let mut c = vec![
        (v.joint_limit_samples, Family::JointLimits),
        (v.continuity, Family::Continuity),
        (v.accel_continuity, Family::AccelContinuity),
        (v.departure, Family::Departure),
        (v.arrival, Family::Arrival),
        (v.speed_floor, Family::SpeedFloor),
        (v.speed_ceiling, Family::SpeedCeiling),
        (v.boundary, Family::Boundary),
        (v.final_energy, Family::FinalEnergy),
        (-v.min_energy, Family::PositiveEnergy),
    ];
    if cfg.constraints.limits_torque() {
        c.push((v.torque_limit_samples, Family::TorqueLimits));
    }
    let (w, f) =
        c.into_iter().fold((f64::NEG_INFINITY, None), |acc, (e, f)| if e > acc.0 { (e, Some(f)) } else { acc });
    if w <= 0.0 {
        (0.0, None)
    } else {
        (w, f)
    }
}
