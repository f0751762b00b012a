//! The entry from rest planned in the fit (`PsmConfig::entry_torque_rows`): where the motors'
//! efforts, not the entry's torque-change bound, set how long the entry takes (`entry`), the first
//! sub-movement is fitted again with eq. 14 on the entry's torque as well as the portrait's.
//!
//! On the entry the phase speed is sigma v(x), v = sqrt(2 E_1), and its acceleration sigma' v +
//! sigma^2 qdd'_1 (the controller's ramp), so with eq. 11's parts at x (`tau = qdd'_1 M u + 2 E_1
//! (M w + c) + g`) the entry's torque is
//!
//! `tau_e = sigma^2 tau(x) + (1 - sigma^2) g(q) + sigma' v M u`,
//!
//! the portrait's torque scaled, the held torque's share, and what the ramp adds. Along the entry
//! of the current fit at its shortest length within the torque-change bound, at the phase x of a
//! step, with sigma, g and the ramp's term r_j = sigma' v M u there, `|tau_e_j| <= lim_j` is a row
//! of the PSTF problem (`sub_demo::EntryBound`, family `EntryTorque`): tau(x) is linear in (k, c),
//! and r_j scales with v, taken to first order in E_1 about the current fit's E_0 (`v / v_0 ~ 1/2 +
//! E_1 / (2 E_0)`, the tangent of sqrt), so the refit can slow the portrait where the ramp would
//! overrun a limit, and the entry need not be longer. The rows follow the entry of the fit before
//! (sigma as a function of x moves with the portrait), so the refit is repeated up to [`REFITS`]
//! times, each adding the rows of its entry; the fit kept is the one that reaches the first
//! sub-movement's goal soonest, entry included (the fit without the rows where none does better).
use super::entry::{self, on_path, Entry};
use super::sub_demo::{EntryBound, SubDemo};
use super::torque_rows::model_torque;
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::controller::{Psm, SubMovement};
use crate::robot::rnea::gravity;
use crate::robot::{Data, Model, Vec7};

/// Most refits of the first sub-movement with the entry's rows.
pub const REFITS: usize = 3;
/// Rows are added where the entry's torque comes within this fraction of a limit.
const NEAR: f64 = 0.95;
/// Steps of the entry's run (1 ms) between two of its rows.
const ROW_EVERY: usize = 5;
/// Below this sigma^2 the entry's torque is the held torque's, whatever the portrait's: no row.
const LEAST_SIGMA2: f64 = 0.01;

/// The rows of the entry of `psm` with T_e = `entry_s` [s] against the fit's limits `lim` [N m]:
/// where its torque (the controller's command on its path, by our RNEA) comes within [`NEAR`] of
/// a limit, every [`ROW_EVERY`] steps, with the portrait's own model torque at the same phase
/// (`coriolis` as the fit's).
pub fn bounds(
    model: &Model,
    data: &mut Data,
    psm: &Psm,
    entry_s: f64,
    lim: &[f64; 7],
    coriolis: bool,
) -> Vec<EntryBound> {
    let policy = Psm { entry_s, ..psm.clone() };
    let s = &policy.sub_movements[0];
    let mut steps = Vec::new();
    let n = (entry_s / entry::STEP_S).ceil() as usize;
    on_path(model, data, &policy, n, |k, t, q, tau| {
        let near = (0..7).any(|j| tau[j].abs() > NEAR * lim[j]);
        if near && k % ROW_EVERY == 0 {
            steps.push((t, *q, *tau));
        }
    });
    let mut out = Vec::new();
    for (t, q, tau_e) in steps {
        let x = s.transform.to_phase(&q)[0].max(s.pstf.cuts[0]);
        let sigma2 = policy.entry_ramp.at(t / entry_s).0.powi(2);
        let energy = s.pstf.energy(x);
        if sigma2 < LEAST_SIGMA2 || energy <= 0.0 {
            continue;
        }
        let tau_p = model_torque(model, data, &s.transform, &s.pstf, &s.splines, x, coriolis);
        let Ok(g) = gravity(model, data, q.as_slice()).map(Vec7::from_column_slice) else { continue };
        for j in (0..7).filter(|&j| tau_e[j].abs() > NEAR * lim[j]) {
            let held_nm = (1.0 - sigma2) * g[j];
            let ramp_nm = tau_e[j] - sigma2 * tau_p[j] - held_nm;
            let upper = tau_e[j] > 0.0;
            out.push(EntryBound { x, joint: j, upper, sigma2, held_nm, ramp_nm, energy, limit: lim[j] });
        }
    }
    out
}

/// How long `psm` takes, entering with `entry`, to reach its first sub-movement's goal [s]: the
/// entry's lag behind the portrait plus the portrait's own time.
fn reach_s(psm: &Psm, entry: &Entry) -> f64 {
    let p = &psm.sub_movements[0].pstf;
    entry.lag_s + p.time_between(p.cuts[0], p.cuts[p.cuts.len() - 1])
}

/// With `cfg.entry_torque_rows` and the fit's limits, where the limits lengthen the entry of
/// `psm` (`entry`, learned from `sub`, the first sub-movement): `refit`s of that sub-movement
/// with the entry's rows ([`bounds`]), the one that reaches its goal soonest if it does so sooner
/// than `psm`: the new first sub-movement (its pause as `psm`'s), what `refit` gave with it, and
/// its entry. `demo_change` as `entry::entry`'s. `refit` returns `None` where the fit fails or
/// drops a row the first fit kept (the caller's rule, `algorithm2::fit`).
#[allow(clippy::too_many_arguments)]
pub fn plan<R>(
    model: &Model,
    data: &mut Data,
    psm: &Psm,
    entry: &Entry,
    sub: &SubDemo,
    cfg: &PsmConfig,
    demo_change: f64,
    mut refit: impl FnMut(&SubDemo) -> Option<(SubMovement, R)>,
) -> Option<(SubMovement, R, Entry)> {
    let lim = cfg.constraints.fit_torque_limits(&model.effort()).filter(|_| cfg.entry_torque_rows)?;
    let (mut current, mut current_entry) = (psm.clone(), entry.clone());
    let mut sub = sub.clone();
    let mut best: Option<(SubMovement, R, Entry)> = None;
    let mut best_reach = reach_s(psm, entry);
    for refits in 1..=REFITS {
        // Where no entry tried went over the limits, the search without them is the same one.
        if !current_entry.limited {
            break;
        }
        let free = entry::within(model, data, &current, cfg, demo_change, &[f64::INFINITY; 7]);
        if free.seconds >= current_entry.seconds {
            break;
        }
        let rows = bounds(model, data, &current, free.seconds, &lim, cfg.coriolis);
        if rows.is_empty() {
            break;
        }
        sub.entry_bounds.extend(rows);
        let Some((sm, r)) = refit(&sub) else { break };
        current.sub_movements[0] = SubMovement { pause_s: psm.sub_movements[0].pause_s, ..sm };
        current_entry = Entry { refits, ..entry::entry(model, data, &current, cfg, demo_change) };
        let reach = reach_s(&current, &current_entry);
        if reach < best_reach {
            best_reach = reach;
            best = Some((current.sub_movements[0].clone(), r, current_entry.clone()));
        }
    }
    best
}
