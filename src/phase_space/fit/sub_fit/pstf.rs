//! The PSTF problem (k, c) of a sub-movement: its cutting-plane loop over the torque-limit rows,
//! eq. 23's rows and the speed floor, and the demonstration's own timing (C1 alone).
use std::time::Instant;

use super::{SubFit, CUT_ROUNDS};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::fit::problem::{
    constraint_points, energy_grid, pstf_problem, speed_ceiling_points, speed_floor_points, PstfRows, TORQUE_POINTS,
};
use crate::phase_space::fit::qp::{Family, Solution, DEFAULT_MAX_ITER};
use crate::phase_space::fit::report::FitError;
use crate::phase_space::fit::sub_demo::SubDemo;
use crate::phase_space::fit::torque_rows::{every_torque_cut, TorqueCut};
use crate::phase_space::policy::pstf::Pstf;
use crate::phase_space::policy::spline::Splines;

/// Verification-grid points per sample interval where eq. 23 is checked (besides
/// [`energy_grid`]).
const ENERGY_CHECK_POINTS: usize = 10;
/// Eq. 23's rows are added where E_1 is below this multiple of its bound epsilon / 2 (twice the
/// bound: eq. 22's final energy epsilon).
const ENERGY_MARGIN: f64 = 2.0;

/// The torque limits an intermediate PSTF problem the current path cannot meet is solved without:
/// eq. 14 on the portrait and on the entry.
const TIMING_LIMITS: [Family; 2] = [Family::TorqueLimits, Family::EntryTorque];

/// The rows the PSTF problem's cutting-plane loop has added.
#[derive(Default)]
pub(super) struct PstfPlanes {
    /// Torque-limit rows.
    pub(super) torque: Vec<TorqueCut>,
    /// Phases where eq. 23 is imposed [rad].
    pub(super) energy: Vec<f64>,
}

impl SubFit<'_> {
    /// The timing of the demonstration: the PSTF of C1 alone (w^p = (1, 0, 0), no torque rows),
    /// with its smoothing term taken along `along` and the splines `sp` when given. Where that
    /// problem has no solution, the flat PSTF E_1 = e0 (it only sets the speed the smoothing terms
    /// follow; the fit's own PSTF problems report their outcome).
    pub(super) fn demonstrated_timing(&mut self, sp: &Splines, along: Option<&Pstf>) -> Pstf {
        let sub = self.sub;
        let mut c1 = self.cfg.clone();
        c1.weights.wp = [1.0, 0.0, 0.0];
        // Eq. 23 at [`energy_grid`], imposed lazily as in the fit's PSTF problems (the same
        // solution): rows where E_1 comes within ENERGY_MARGIN of the bound, until it holds.
        let grid: Vec<f64> = if c1.constraints.positive_energy {
            energy_grid(sub).into_iter().filter(|&x| x > sub.cuts[0]).collect()
        } else {
            Vec::new()
        };
        let mut imposed: Vec<f64> = Vec::new();
        // A solve that fails with some of the rows goes to every row (where the loop would end).
        let mut round = 0;
        loop {
            let every_row = round >= CUT_ROUNDS;
            let energy = if every_row { None } else { Some(&imposed[..]) };
            let out = pstf_problem(
                self.model,
                self.data,
                sub,
                sp,
                &c1,
                PstfRows { timing: along, energy, ..PstfRows::default() },
            )
            .solve(c1.ridge);
            if !out.ok {
                if every_row {
                    return Pstf::flat(sub.cuts.clone(), sub.shapes(), sub.e0);
                }
                round = CUT_ROUNDS;
                continue;
            }
            let pstf = Pstf::from_params(sub.cuts.clone(), sub.shapes(), sub.e0, &out.x);
            let (near, dips) = energy_rows_near(&pstf, &grid, &imposed, c1.epsilon);
            if every_row || !dips {
                return pstf;
            }
            imposed.extend(near);
            round += 1;
        }
    }

    /// The PSTF problem. `final_solve`: the torque limit must hold. Otherwise (an intermediate
    /// alternation) a problem infeasible only because of the torque limits is solved without
    /// them (eq. 14's rows and the entry's, [`TIMING_LIMITS`]), and the solution says so
    /// (`relaxed_from`): with the path of the current splines no timing may meet the limit, and
    /// it is the spline problem's part to move the path. The
    /// relaxed problem keeps its other rows, eq. 23's and the speed band's, imposed as below
    /// (returned at its first solve, it broke the band and the alternation jumped every few
    /// rounds, docs/psm.md, section 7).
    ///
    /// Eq. 23 is imposed lazily, as the limits are: the rows of the inactive points would make up
    /// most of the problem and of its interior-point work (a strictly convex problem whose
    /// solution meets the rows left out has the same solution with them). After every solve E_1
    /// is checked at [`energy_grid`] and the verification grid; where it falls below the bound,
    /// rows are added where it is within [`ENERGY_MARGIN`] of it and the problem is solved again.
    /// The rows stay for the next alternations.
    pub(super) fn solve_pstf(
        &mut self,
        sp: &Splines,
        final_solve: bool,
        alt: usize,
        planes: &mut PstfPlanes,
    ) -> Result<(Pstf, Solution), FitError> {
        let (sub, cfg) = (self.sub, self.cfg);
        let energy_checked = energy_check_points(sub, cfg);
        let mut speed = SpeedRows::new(sub, cfg);
        let mut relaxed_from = None;
        for _ in 0..CUT_ROUNDS {
            let t0 = Instant::now();
            let lsq = pstf_problem(
                self.model,
                self.data,
                sub,
                sp,
                cfg,
                PstfRows {
                    torque: &planes.torque,
                    energy: Some(&planes.energy),
                    floor: Some(&speed.floor),
                    ceiling: Some(&speed.ceiling),
                    timing: Some(&self.timing),
                },
            );
            self.timer.assembly += t0.elapsed().as_secs_f64();
            let mut out = if relaxed_from.is_some() {
                lsq.solve_without(cfg.ridge, &TIMING_LIMITS)
            } else {
                lsq.solve_cached(cfg.ridge, DEFAULT_MAX_ITER, &mut self.pstf_qp)
            };
            self.timer.solve += out.solve_s;
            let limited = !planes.torque.is_empty() || !sub.entry_bounds.is_empty();
            if relaxed_from.is_none() && !final_solve && out.status.is_infeasible() && limited {
                let relaxed = lsq.solve_without(cfg.ridge, &TIMING_LIMITS);
                self.timer.solve += relaxed.solve_s;
                if relaxed.ok {
                    relaxed_from = Some(out.status);
                    out = relaxed;
                }
            }
            // As in the spline problem: a breakdown with some of the rows goes to every row.
            if out.status.is_failure() {
                break;
            }
            self.check(&out, &lsq, alt, "PSTF (k, c)")?;
            let pstf = Pstf::from_params(sub.cuts.clone(), sub.shapes(), sub.e0, &out.x);
            // Eq. 23 where it is not imposed: rows where E_1 comes near the bound, and a new solve
            // if it falls below.
            let (near, dips) = energy_rows_near(&pstf, &energy_checked, &planes.energy, cfg.epsilon);
            planes.energy.extend(near);
            if dips {
                continue;
            }
            if speed.add_violated(&pstf) {
                continue;
            }
            if relaxed_from.is_some() {
                return Ok((pstf, Solution { relaxed_from, ..out }));
            }
            let t0 = Instant::now();
            let near = self.torque_pairs_near_limit(
                &pstf,
                sp,
                cfg,
                cfg.constraints.fit_torque_limits(&self.model.effort()),
                &planes.torque,
            );
            self.timer.assembly += t0.elapsed().as_secs_f64();
            if near.is_empty() {
                return Ok((pstf, out));
            }
            planes.torque.extend(near);
        }
        // The loop did not settle: every row at once.
        self.solve_pstf_every_row(sp, alt, &energy_checked)
    }

    /// The PSTF problem with every torque row and the energy rows at `energy_checked`, solved once.
    fn solve_pstf_every_row(
        &mut self,
        sp: &Splines,
        alt: usize,
        energy_checked: &[f64],
    ) -> Result<(Pstf, Solution), FitError> {
        let (sub, cfg) = (self.sub, self.cfg);
        let all = every_torque_cut(constraint_points(sub, TORQUE_POINTS).len());
        let lsq = pstf_problem(
            self.model,
            self.data,
            sub,
            sp,
            cfg,
            PstfRows {
                torque: &all,
                energy: Some(energy_checked),
                floor: None,
                ceiling: None,
                timing: Some(&self.timing),
            },
        );
        let out = lsq.solve(cfg.ridge);
        self.check(&out, &lsq, alt, "PSTF (k, c)")?;
        Ok((Pstf::from_params(sub.cuts.clone(), sub.shapes(), sub.e0, &out.x), out))
    }
}

/// The speed band's rows (floor and ceiling) imposed lazily: all of each, and those imposed so far
/// (most samples keep the band on their own).
struct SpeedRows {
    floor_all: Vec<(f64, f64)>,
    floor: Vec<(f64, f64)>,
    ceiling_all: Vec<(f64, f64)>,
    ceiling: Vec<(f64, f64)>,
}

impl SpeedRows {
    fn new(sub: &SubDemo, cfg: &PsmConfig) -> Self {
        let eps = cfg.epsilon;
        SpeedRows {
            floor_all: cfg.constraints.speed_floor.map_or(Vec::new(), |f| speed_floor_points(sub, f, eps)),
            floor: Vec::new(),
            ceiling_all: cfg.constraints.speed_ceiling.map_or(Vec::new(), |f| speed_ceiling_points(sub, f, eps)),
            ceiling: Vec::new(),
        }
    }

    /// Adds the rows `pstf` breaks (E_1 below the floor or above the ceiling, beyond 1e-6
    /// relative) that are not imposed yet; whether there were any (then the problem is solved
    /// again).
    fn add_violated(&mut self, pstf: &Pstf) -> bool {
        let below = broken(&self.floor_all, &self.floor, |x, e| pstf.energy(x) < e * (1.0 - 1e-6));
        let above = broken(&self.ceiling_all, &self.ceiling, |x, e| pstf.energy(x) > e * (1.0 + 1e-6));
        let any = !below.is_empty() || !above.is_empty();
        self.floor.extend(below);
        self.ceiling.extend(above);
        any
    }
}

/// The rows (Q'_l1, energy) of `all` not in `imposed` that `breaks(Q'_l1, energy)`.
fn broken(all: &[(f64, f64)], imposed: &[(f64, f64)], breaks: impl Fn(f64, f64) -> bool) -> Vec<(f64, f64)> {
    all.iter().filter(|&&(x, e)| breaks(x, e) && !imposed.contains(&(x, e))).copied().collect()
}

/// Eq. 23's lazy rows: the points of `checked` not in `imposed` where E_1 of `pstf` is within
/// [`ENERGY_MARGIN`] of the bound epsilon / 2, and whether it falls below the bound at any of them
/// (then the problem is solved again with their rows).
fn energy_rows_near(pstf: &Pstf, checked: &[f64], imposed: &[f64], epsilon: f64) -> (Vec<f64>, bool) {
    let bound = 0.5 * epsilon;
    let near: Vec<f64> =
        checked.iter().copied().filter(|&x| pstf.energy(x) < ENERGY_MARGIN * bound && !imposed.contains(&x)).collect();
    let dips = near.iter().any(|&x| pstf.energy(x) < bound * (1.0 - 1e-6));
    (near, dips)
}

/// Where eq. 23 (E_1 > 0) is checked after each solve: the energy grid and the constraint points
/// after the first cut, each once (the two grids share samples; no row is added twice). None
/// when the constraint is off.
fn energy_check_points(sub: &SubDemo, cfg: &PsmConfig) -> Vec<f64> {
    if !cfg.constraints.positive_energy {
        return Vec::new();
    }
    let mut points: Vec<f64> = energy_grid(sub)
        .into_iter()
        .chain(constraint_points(sub, ENERGY_CHECK_POINTS))
        .filter(|&x| x > sub.cuts[0])
        .collect();
    points.sort_by(f64::total_cmp);
    points.dedup();
    points
}
