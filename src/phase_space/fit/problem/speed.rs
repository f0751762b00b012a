//! The speed band of the PSTF problem, our addition to eq. 23 (docs/psm.md, section 3): a floor
//! under the learned phase speed (a fraction of the demonstrated one) and a ceiling over it (a
//! multiple of it), each at the demonstration's samples, linear in (k, c).
use crate::phase_space::config::PsmConfig;
use crate::phase_space::fit::qp::{Family, Lsq};
use crate::phase_space::fit::sub_demo::SubDemo;
use crate::phase_space::policy::pstf::energy_form;

/// The speed floor's rows (`Constraints::speed_floor`) at `points`, or at every one of
/// [`speed_floor_points`]: E_1(Q'_l) >= 1/2 (fraction Qd'_l1)^2 at every sample before the last
/// segment (the first is e0, the last segment brakes to eq. 22's epsilon).
pub(super) fn add_speed_floor(lsq: &mut Lsq, sub: &SubDemo, cfg: &PsmConfig, points: Option<&[(f64, f64)]>) {
    let Some(fraction) = cfg.constraints.speed_floor else { return };
    let all = points.is_none().then(|| speed_floor_points(sub, fraction, cfg.epsilon));
    add_energy_rows(lsq, sub, points.or(all.as_deref()).unwrap_or_default(), -1.0, Family::SpeedFloor);
}

/// The speed ceiling's rows (`Constraints::speed_ceiling`) at `points`, or at every one of
/// [`speed_ceiling_points`].
pub(super) fn add_speed_ceiling(lsq: &mut Lsq, sub: &SubDemo, cfg: &PsmConfig, points: Option<&[(f64, f64)]>) {
    let Some(factor) = cfg.constraints.speed_ceiling else { return };
    let all = points.is_none().then(|| speed_ceiling_points(sub, factor, cfg.epsilon));
    add_energy_rows(lsq, sub, points.or(all.as_deref()).unwrap_or_default(), 1.0, Family::SpeedCeiling);
}

/// One row per (Q'_l1, energy e) of `points`: `sign (E_1(Q'_l1) - e) <= 0` (sign -1: at least e,
/// +1: at most e), in `family`.
fn add_energy_rows(lsq: &mut Lsq, sub: &SubDemo, points: &[(f64, f64)], sign: f64, family: Family) {
    for &(xl, e) in points {
        let (coef, e0) = energy_form(&sub.cuts, sub.shapes(), sub.e0, xl);
        lsq.add_le(coef.iter().map(|&(i, a)| (i, sign * a)).collect(), sign * (e - e0), family);
    }
}

/// The speed ceiling's samples with the energy it allows: (Q'_l1, 1/2 (factor max(Qd'_l1,
/// v_j))^2) for every sample after the first, `v_j` the demonstration's mean phase speed over the
/// sample's segment j, with the time of a gap of dropped frames (a hold) counted as one frame's;
/// at least eq. 22's `epsilon` (which the last sample must reach) and above the speed floor
/// (factor > 1). Not at least the start's e0: a sub-movement that starts fast and slows down
/// inside (decelerating into its turn) is what it bounds.
pub fn speed_ceiling_points(sub: &SubDemo, factor: f64, epsilon: f64) -> Vec<(f64, f64)> {
    let x = sub.x();
    let frame = sub.t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let mut moving = vec![0.0; sub.t.len()];
    for l in 1..sub.t.len() {
        moving[l] = moving[l - 1] + (sub.t[l] - sub.t[l - 1]).min(frame);
    }
    let time_at = |p: f64| {
        let l = x.partition_point(|&v| v < p).min(x.len() - 1);
        moving[l]
    };
    let mean: Vec<f64> =
        sub.cuts.windows(2).map(|w| (w[1] - w[0]) / (time_at(w[1]) - time_at(w[0])).max(frame)).collect();
    let segment = |p: f64| sub.cuts.partition_point(|&c| c <= p).clamp(1, sub.cuts.len() - 1) - 1;
    x.iter()
        .zip(&sub.qpd)
        .skip(1)
        .map(|(&p, v)| (p, (0.5 * (factor * v[0].abs().max(mean[segment(p)])).powi(2)).max(epsilon)))
        .collect()
}

/// The samples where the speed floor (`Constraints::speed_floor`) binds, with the energy it
/// imposes: (Q'_l1, 1/2 (fraction Qd'_l1)^2) for every sample after the first and before the last
/// segment whose floor is above eq. 23's epsilon / 2.
pub fn speed_floor_points(sub: &SubDemo, fraction: f64, epsilon: f64) -> Vec<(f64, f64)> {
    let last = sub.cuts[sub.cuts.len() - 2];
    sub.qp
        .iter()
        .zip(&sub.qpd)
        .skip(1)
        .filter(|(p, _)| p[0] < last)
        .map(|(p, v)| (p[0], 0.5 * (fraction * v[0]).powi(2)))
        .filter(|&(_, e)| e > 0.5 * epsilon)
        .collect()
}
