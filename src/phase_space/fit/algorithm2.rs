//! Algorithm 2: alternate the PSTF problem (k, c) and the spline problem (A), with the trust
//! step theta on A, for a fixed number of alternations or until the change is below a tolerance.
//! Every subproblem is a sparse QP on Clarabel ([`super::qp`]); M and g are re-evaluated at the
//! current iterate. Each alternation is recorded (objective terms, worst constraint violation,
//! solver statuses, iterations, time; [`super::report`]). An infeasible subproblem is an error
//! naming the constraint family responsible, never a silent fallback.
//!
//! Decisions (docs/psm.md): A starts from the imitation fit (C4 only, with continuity and
//! boundary constraints) instead of zeros, since a theta-blend with zero splines breaks the
//! boundary equalities; a last PSTF solve follows the loop so that the torque limit, exact in that
//! problem, holds for the splines returned. Joint- and torque-limit rows are added where the
//! current solution comes near a limit and the problem re-solved (a cutting-plane loop), so that
//! the QPs stay small; the result is checked against every sample and a dense grid
//! ([`super::verify`]).
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::certificate::{certify, holdable};
use super::entry;
use super::problem::{
    constraint_points, energy_grid, pstf_problem, speed_floor_points, spline_imitation_terms, spline_problem_from,
    Active, PstfRows, JOINT_POINTS, TORQUE_POINTS,
};
use super::qp::{Family, Lsq, Solution, SolveStatus, SolverCache, DEFAULT_MAX_ITER};
pub use super::report::{Alternation, FitError, FitReport, FitStatus, ObjectiveTerms, SubReport, Verification};
use super::sub_demo::SubDemo;
use super::torque_rows::{every_torque_cut, model_torque, TorqueCut};
use super::verify::{verify_and_terms, worst_of};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::controller::{Psm, SubMovement, POLICY_VERSION};
use crate::phase_space::policy::path::path_point;
use crate::phase_space::policy::phase::split;
use crate::phase_space::policy::pstf::Pstf;
use crate::phase_space::policy::spline::Splines;
use crate::robot::{Data, Model};

/// Fewest frames a demonstration, and each of its sub-movements, needs.
const MIN_FRAMES: usize = 8;
/// Fewest frames per segment between cut points of a short sub-movement.
const MIN_FRAMES_PER_SEGMENT: usize = 4;
/// Margin below a torque limit at which its rows are added [fraction of the limit].
const TORQUE_MARGIN: f64 = 0.98;
/// Margin inside a joint limit at which its rows are added [rad].
const JOINT_MARGIN_RAD: f64 = 0.005;
/// Rounds of the cutting-plane loop.
const CUT_ROUNDS: usize = 8;
/// Interior-point iterations a cutting-plane round of the spline problem may take before the
/// problem with every row decides. A round's problem converges in 10-40 iterations; one that
/// needs more is at the edge of feasibility (a few rows short of infeasible), where the full
/// problem settles the question faster (docs/psm.md, section 7).
const ROUND_MAX_ITER: u32 = 60;
/// Verification-grid points per sample interval where eq. 23 is checked (besides
/// [`energy_grid`]).
const ENERGY_CHECK_POINTS: usize = 10;
/// Eq. 23's rows are added where E_1 is below this multiple of its bound epsilon / 2 (twice the
/// bound: eq. 22's final energy epsilon).
const ENERGY_MARGIN: f64 = 2.0;

/// Wall time of a fit's parts [s] (summed over sub-movements fitted side by side, so it can
/// exceed the fit's own wall time).
#[derive(Default)]
struct Timer {
    assembly: f64,
    solve: f64,
}

/// Learns a PSM from one demonstration: time stamps `t` [s] and joint angles `q` [rad] per
/// frame (the correspondence Q, transposed), for the arm of `model` (with its payload).
pub fn fit(model: &Model, t: &[f64], q: &[[f64; 7]], cfg: &PsmConfig) -> Result<(Psm, FitReport), FitError> {
    cfg.validate().map_err(|e| FitError::BadConfig(e.to_string()))?;
    if t.len() != q.len() || q.len() < MIN_FRAMES {
        return Err(FitError::BadDemonstration(format!(
            "{} frames for {} time stamps; a fit needs matching lengths and at least {MIN_FRAMES} frames",
            q.len(),
            t.len()
        )));
    }
    if model.payload().mass != cfg.payload_kg {
        return Err(FitError::BadConfig(format!(
            "the model holds {} kg but the config says payload_kg = {}",
            model.payload().mass,
            cfg.payload_kg
        )));
    }
    let start = Instant::now();
    let mut timer = Timer::default();
    let mut data = Data::new(model);
    let mut subs = Vec::new();
    let mut reports = Vec::new();
    let (mut demos, mut sub_cfgs) = (Vec::new(), Vec::new());
    let scale = phase_scale(model, &mut data, q, cfg);
    let ranges = split(q, cfg.reversal_fraction, &scale);
    for (k, &range) in ranges.iter().enumerate() {
        let frames = range.1 - range.0 + 1;
        if frames < MIN_FRAMES {
            return Err(FitError::BadDemonstration(format!(
                "sub-movement {k} (frames {}..={}) has {frames} frames; a sub-movement needs at least {MIN_FRAMES}",
                range.0, range.1
            )));
        }
        // A short sub-movement gets fewer cut points (docs/psm.md).
        let mut sub_cfg = cfg.clone();
        sub_cfg.cut_points = cfg.cut_points.min((frames / MIN_FRAMES_PER_SEGMENT).max(2));
        // The arrival row belongs to the final goal only (a turning point is passed, not arrived at).
        sub_cfg.constraints.arrival &= k + 1 == ranges.len();
        let sub = SubDemo::new(t, q, range, &sub_cfg, &scale);
        if sub.cuts.len() < 2 {
            return Err(FitError::BadDemonstration(format!(
                "sub-movement {k} (frames {}..={}) does not move along q'_1",
                range.0, range.1
            )));
        }
        demos.push(sub);
        sub_cfgs.push(sub_cfg);
    }
    // The poses the method fixes, against the limits, before any QP (`certificate`).
    let certificate = certify(model, &mut data, &demos, cfg);
    if let Some(c) = certificate.as_ref().filter(|c| c.infeasible()) {
        return Err(FitError::StaticallyInfeasible(Box::new(c.clone())));
    }
    // The sub-movements are independent problems: fitted side by side (each with its own
    // workspace; the same bits as one after another), reported in order. As one after another,
    // the first failure is the fit's: a sub-movement after a failed one is abandoned.
    let first_failure = AtomicUsize::new(usize::MAX);
    let outcomes: Vec<_> = demos
        .par_iter()
        .zip(&sub_cfgs)
        .enumerate()
        .map(|(k, (sub, sub_cfg))| {
            let mut data = Data::new(model);
            let mut timer = Timer::default();
            // The spline problem imposes the user's limit only (the motors' efforts bind through
            // the PSTF problem's timing); without a user limit, where the PSTF problem then cannot
            // meet the efforts on the demonstrated path, the fit is made again with the efforts in
            // the spline problem too, so that it can move the path (docs/psm.md, section 6). With
            // a user limit the spline problem already moves the path for torque, and an
            // infeasible fit is reported as it is.
            let run_with = |cfg: &PsmConfig, data: &mut Data, timer: &mut Timer| {
                let mut fitter = SubFit {
                    model,
                    data,
                    sub,
                    cfg,
                    index: k,
                    timer,
                    efforts_move_path: false,
                    first_failure: &first_failure,
                    timing: Pstf::flat(sub.cuts.clone(), sub.e0),
                    pstf_qp: SolverCache::default(),
                    spline_qp: SolverCache::default(),
                    imitation_terms: None,
                };
                match fitter.run() {
                    Err(FitError::Infeasible { families, .. })
                        if families.contains(&Family::TorqueLimits)
                            && cfg.constraints.motor_efforts
                            && cfg.constraints.torque_limit.is_none() =>
                    {
                        fitter.efforts_move_path = true;
                        fitter.run()
                    }
                    other => other,
                }
            };
            let mut outcome = run_with(sub_cfg, &mut data, &mut timer);
            // Infeasible because of rows this implementation adds to the paper's problem
            // (departure, arrival, speed floor, acceleration continuity): fitted again without
            // those named, the paper's constraints kept, and the status says so.
            // One named row at a time first (the departure before the arrival), then all of them.
            if let Err(FitError::Infeasible { families, .. }) = &outcome {
                let named: Vec<Family> = ADDED_ROWS.iter().copied().filter(|f| families.contains(f)).collect();
                let tries = named.iter().map(|f| vec![*f]).chain((named.len() > 1).then(|| named.clone()));
                for drop in tries {
                    let Some((relaxed, dropped)) = without_added_rows(sub_cfg, &drop) else { continue };
                    if let Ok(Some((sm, mut rep))) = run_with(&relaxed, &mut data, &mut timer) {
                        rep.status = dropped;
                        outcome = Ok(Some((sm, rep)));
                        break;
                    }
                }
            }
            if outcome.is_err() {
                first_failure.fetch_min(k, Ordering::Relaxed);
            }
            outcome.map(|done| done.map(|d| (d, timer)))
        })
        .collect();
    for (k, (outcome, sub)) in outcomes.into_iter().zip(&demos).enumerate() {
        let ((sm, rep), sub_timer) = match outcome {
            Err(FitError::Infeasible { sub_movement, alternation, subproblem, families, .. }) => {
                return Err(FitError::Infeasible {
                    sub_movement,
                    alternation,
                    subproblem,
                    families,
                    certificate: certificate.map(Box::new),
                })
            }
            other => other?.expect(
                "a sub-movement is abandoned only after an earlier one failed, and that error is returned first",
            ),
        };
        timer.assembly += sub_timer.assembly;
        timer.solve += sub_timer.solve;
        // The frames about the turning point that the fits dropped (q'_1 not advancing): the
        // previous sub-movement's after its last advancing sample, this one's before its start.
        // The demonstration rested (or drifted back) there for this long.
        // No pause where holding the turning pose at rest needs more torque than the fit allows
        // (the motion then passes it, as the paper's PSM does).
        let turn = sub.transform.from_phase(&sub.qp[0]);
        let pause_s = if cfg.pauses && k > 0 && holdable(model, &mut data, &turn, cfg) {
            demos[k - 1].rest_at_goal_s + (t[sub.frames.0] - t[ranges[k].0])
        } else {
            0.0
        };
        subs.push(SubMovement { pause_s, ..sm });
        reports.push(rep);
    }
    let mut psm = Psm {
        format: "psm-policy".into(),
        version: POLICY_VERSION,
        arm: None,
        gains: cfg.gains,
        sub_movements: subs,
        entry_s: 0.0,
    };
    // The policy starts at rest: how long it takes to enter its first portrait (`entry`).
    let entry = entry::entry(model, &mut data, &psm, cfg, t, q);
    psm.entry_s = entry.seconds;
    let report = FitReport {
        config: cfg.clone(),
        certificate,
        entry: Some(entry),
        sub_movements: reports,
        seconds: start.elapsed().as_secs_f64(),
        assembly_s: timer.assembly,
        solve_s: timer.solve,
    };
    Ok((psm, report))
}

/// The fit of one sub-movement: what every subproblem of it shares.
struct SubFit<'a> {
    model: &'a Model,
    data: &'a mut Data,
    sub: &'a SubDemo,
    cfg: &'a PsmConfig,
    /// The sub-movement's index (0-based), for errors.
    index: usize,
    timer: &'a mut Timer,
    /// The motors' efforts are imposed in the spline problem too (not only the user's limit).
    efforts_move_path: bool,
    /// The lowest index of a sub-movement whose fit failed (usize::MAX: none).
    first_failure: &'a AtomicUsize,
    /// The PSTF whose phase speed linearises both smoothing terms: the demonstration's timing,
    /// set by `run` before the alternation and fixed, so that it converges as fast as without
    /// them (the flat E_1 = e0 without smoothing).
    timing: Pstf,
    /// Clarabel's solvers of the last PSTF and spline problems, reused while the rows keep their
    /// pattern (from one alternation to the next).
    pstf_qp: SolverCache,
    spline_qp: SolverCache,
    /// The spline problem's terms that do not depend on the iterate (C4 and its smoothing), for
    /// the C4 weight and the smoothing's timing (k, c) they were built with.
    imitation_terms: Option<(ImitationKey, Lsq)>,
}

/// What the spline problem's iterate-free terms depend on within a sub-movement: the C4 weight
/// and, with smoothing, the (k, c) of the timing it follows.
type ImitationKey = (f64, Option<Vec<f64>>);

/// The rows the cutting-plane loops have added, carried from one alternation to the next.
#[derive(Default)]
struct CuttingPlanes {
    /// Spline problem: (point, joint) pairs with joint- and torque-limit rows.
    spline: Active,
    /// PSTF problem: its torque-limit rows and eq. 23's points.
    pstf: PstfPlanes,
}

/// The rows the PSTF problem's cutting-plane loop has added.
#[derive(Default)]
struct PstfPlanes {
    /// Torque-limit rows.
    torque: Vec<TorqueCut>,
    /// Phases where eq. 23 is imposed [rad].
    energy: Vec<f64>,
}

impl SubFit<'_> {
    /// The torque limits the spline problem under `cfg` imposes.
    fn spline_limits(&self, cfg: &PsmConfig) -> Option<[f64; 7]> {
        if self.efforts_move_path {
            cfg.constraints.fit_torque_limits(&self.model.effort())
        } else {
            cfg.constraints.spline_torque_limits()
        }
    }

    /// An error for a solve that is not usable: infeasible (with the families responsible) or a
    /// breakdown; a usable iterate (e.g. at the iteration cap) passes, its status reported.
    fn check(
        &self,
        outcome: &Solution,
        lsq: &Lsq,
        alternation: usize,
        subproblem: &'static str,
    ) -> Result<(), FitError> {
        if outcome.ok {
            return Ok(());
        }
        if outcome.status.is_infeasible() {
            return Err(FitError::Infeasible {
                sub_movement: self.index,
                alternation,
                subproblem,
                families: lsq.diagnose(self.cfg.ridge, outcome),
                certificate: None,
            });
        }
        if outcome.x.iter().any(|v| !v.is_finite()) || outcome.status.is_failure() {
            return Err(FitError::Solver { sub_movement: self.index, subproblem, status: outcome.status });
        }
        Ok(())
    }

    /// The timing of the demonstration: the PSTF of C1 alone (w^p = (1, 0, 0), no torque rows),
    /// with its smoothing term taken along `along` and the splines `sp` when given. Where that
    /// problem has no solution, the flat PSTF E_1 = e0 (it only sets the speed the smoothing terms
    /// follow; the fit's own PSTF problems report their outcome).
    fn demonstrated_timing(&mut self, sp: &Splines, along: Option<&Pstf>) -> Pstf {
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
                    return Pstf::flat(sub.cuts.clone(), sub.e0);
                }
                round = CUT_ROUNDS;
                continue;
            }
            let pstf = Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x);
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
    /// them, and the solution says so (`relaxed_from`): with the path of the current splines no
    /// timing may meet the limit, and it is the spline problem's part to move the path.
    ///
    /// Eq. 23 is imposed lazily, as the limits are: the rows of the inactive points would make up
    /// most of the problem and of its interior-point work (a strictly convex problem whose
    /// solution meets the rows left out has the same solution with them). After every solve E_1
    /// is checked at [`energy_grid`] and the verification grid; where it falls below the bound,
    /// rows are added where it is within [`ENERGY_MARGIN`] of it and the problem is solved again.
    /// The rows stay for the next alternations.
    fn solve_pstf(
        &mut self,
        sp: &Splines,
        final_solve: bool,
        alt: usize,
        planes: &mut PstfPlanes,
    ) -> Result<(Pstf, Solution), FitError> {
        let (sub, cfg) = (self.sub, self.cfg);
        // The two grids share the samples: each point once, so that no row is added twice.
        let mut energy_checked: Vec<f64> = if cfg.constraints.positive_energy {
            energy_grid(sub)
                .into_iter()
                .chain(constraint_points(sub, ENERGY_CHECK_POINTS))
                .filter(|&x| x > sub.cuts[0])
                .collect()
        } else {
            Vec::new()
        };
        energy_checked.sort_by(f64::total_cmp);
        energy_checked.dedup();
        // Speed-floor rows where the solution falls below (most samples keep it on their own).
        let floor_all = cfg.constraints.speed_floor.map_or(Vec::new(), |f| speed_floor_points(sub, f, cfg.epsilon));
        let mut floor: Vec<(f64, f64)> = Vec::new();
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
                    floor: Some(&floor),
                    timing: Some(&self.timing),
                },
            );
            self.timer.assembly += t0.elapsed().as_secs_f64();
            let out = lsq.solve_cached(cfg.ridge, DEFAULT_MAX_ITER, &mut self.pstf_qp);
            self.timer.solve += out.solve_s;
            if !final_solve && out.status.is_infeasible() && !planes.torque.is_empty() {
                let relaxed = lsq.solve_without(cfg.ridge, &[Family::TorqueLimits]);
                self.timer.solve += relaxed.solve_s;
                if relaxed.ok {
                    let out = Solution { relaxed_from: Some(out.status), ..relaxed };
                    return Ok((Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x), out));
                }
            }
            // As in the spline problem: a breakdown with some of the rows goes to every row.
            if out.status.is_failure() {
                break;
            }
            self.check(&out, &lsq, alt, "PSTF (k, c)")?;
            let pstf = Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x);
            // Eq. 23 where it is not imposed: rows where E_1 comes near the bound, and a new solve
            // if it falls below.
            let (near, dips) = energy_rows_near(&pstf, &energy_checked, &planes.energy, cfg.epsilon);
            planes.energy.extend(near);
            if dips {
                continue;
            }
            let below: Vec<(f64, f64)> = floor_all
                .iter()
                .filter(|&&(x, e)| pstf.energy(x) < e * (1.0 - 1e-6) && !floor.contains(&(x, e)))
                .copied()
                .collect();
            if !below.is_empty() {
                floor.extend(below);
                continue;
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
        let all = every_torque_cut(constraint_points(sub, TORQUE_POINTS).len());
        let lsq = pstf_problem(
            self.model,
            self.data,
            sub,
            sp,
            cfg,
            PstfRows { torque: &all, energy: Some(&energy_checked), floor: None, timing: Some(&self.timing) },
        );
        let out = lsq.solve(cfg.ridge);
        self.check(&out, &lsq, alt, "PSTF (k, c)")?;
        Ok((Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x), out))
    }

    /// The torque-limit rows not in `have` where the model torque of (pstf, sp) comes within
    /// [`TORQUE_MARGIN`] of the limits `lim` (none without limits): the side it approaches.
    fn torque_pairs_near_limit(
        &mut self,
        pstf: &Pstf,
        sp: &Splines,
        cfg: &PsmConfig,
        lim: Option<[f64; 7]>,
        have: &[TorqueCut],
    ) -> Vec<TorqueCut> {
        let Some(lim) = lim else { return Vec::new() };
        let (model, sub) = (self.model, self.sub);
        let have: std::collections::HashSet<TorqueCut> = have.iter().copied().collect();
        // The points are independent: evaluated in parallel (a workspace per task), kept in order.
        let points = constraint_points(sub, TORQUE_POINTS);
        let over: Vec<Vec<TorqueCut>> = points
            .par_iter()
            .enumerate()
            .map_init(
                || Data::new(model),
                |data, (l, &x)| {
                    let tau = model_torque(model, data, &sub.transform, pstf, sp, x, cfg.coriolis);
                    (0..7)
                        .filter(|&j| tau[j].abs() > TORQUE_MARGIN * lim[j])
                        .map(|j| TorqueCut { point: l, joint: j, upper: tau[j] > 0.0 })
                        .filter(|cut| !have.contains(cut))
                        .collect()
                },
            )
            .collect();
        over.into_iter().flatten().collect()
    }

    /// The (joint point, joint) pairs not yet active where the path of (pstf, sp) comes within
    /// [`JOINT_MARGIN_RAD`] of a joint limit.
    fn joint_rows_near_limit(&self, pstf: &Pstf, sp: &Splines, active: &Active) -> Vec<(usize, usize)> {
        if !self.cfg.constraints.joint_limits {
            return Vec::new();
        }
        let mut near = Vec::new();
        for (l, &xl) in constraint_points(self.sub, JOINT_POINTS).iter().enumerate() {
            let q = self.sub.transform.from_phase(&path_point(pstf, sp, xl).0);
            for (j, jt) in self.model.joints.iter().enumerate() {
                if (q[j] > jt.upper - JOINT_MARGIN_RAD || q[j] < jt.lower + JOINT_MARGIN_RAD)
                    && !active.joint.contains(&(l, j))
                {
                    near.push((l, j));
                }
            }
        }
        near
    }

    /// The spline problem under `cfg` (the sub-fit's own, or the imitation one), cutting planes
    /// added until no limit is approached or every row is in; a breakdown with some of the rows
    /// goes straight to every row.
    fn solve_splines(
        &mut self,
        pstf: &Pstf,
        sp0: &Splines,
        cfg: &PsmConfig,
        alt: usize,
        active: &mut Active,
    ) -> Result<(Splines, Solution), FitError> {
        let sub = self.sub;
        let (xj, xt) = (constraint_points(sub, JOINT_POINTS).len(), constraint_points(sub, TORQUE_POINTS).len());
        let pairs = |n: usize| -> Vec<(usize, usize)> { (0..n).flat_map(|l| (0..7).map(move |j| (l, j))).collect() };
        let mut round = 0;
        loop {
            let every_row = round == CUT_ROUNDS;
            if every_row {
                active.joint = pairs(xj);
                active.torque = if active.torque_limits.is_some() { every_torque_cut(xt) } else { vec![] };
            }
            let t0 = Instant::now();
            let timing = active.timing.as_ref().unwrap_or(pstf);
            let key: ImitationKey = (cfg.weights.ws[2], cfg.smoothing_hz.map(|_| timing.params()));
            if self.imitation_terms.as_ref().is_none_or(|(k, _)| *k != key) {
                self.imitation_terms = Some((key, spline_imitation_terms(sub, sp0, cfg, timing)));
            }
            let base = self.imitation_terms.as_ref().expect("set above").1.clone();
            let lsq = spline_problem_from(base, self.model, self.data, sub, pstf, sp0, cfg, active);
            self.timer.assembly += t0.elapsed().as_secs_f64();
            let out = lsq.solve_cached(
                cfg.ridge,
                if every_row { DEFAULT_MAX_ITER } else { ROUND_MAX_ITER },
                &mut self.spline_qp,
            );
            self.timer.solve += out.solve_s;
            // The cutting planes only speed the solve up: where a solve with some of the rows
            // breaks down, the problem with every row (where the loop would end) decides. A round
            // that meets its iteration cap still shows which rows its solution comes near.
            if out.status.is_failure() && !every_row {
                round = CUT_ROUNDS;
                continue;
            }
            self.check(&out, &lsq, alt, "spline (A)")?;
            let sp = Splines { coef: out.x.clone(), ..sp0.clone() };
            let t0 = Instant::now();
            let joint = self.joint_rows_near_limit(pstf, &sp, active);
            let torque = self.torque_pairs_near_limit(pstf, &sp, cfg, active.torque_limits, &active.torque);
            self.timer.assembly += t0.elapsed().as_secs_f64();
            let added = !joint.is_empty() || !torque.is_empty();
            active.joint.extend(joint);
            active.torque.extend(torque);
            if every_row || (!added && out.status != SolveStatus::MaxIterations) {
                return Ok((sp, out));
            }
            // A capped round with no rows to add: the problem with every row and the full
            // iteration cap decides.
            round = if added { round + 1 } else { CUT_ROUNDS };
        }
    }

    /// Algorithm 2 on this sub-movement.
    /// `Ok(None)`: abandoned, because an earlier sub-movement's fit failed (its error is the fit's).
    fn run(&mut self) -> Result<Option<(SubMovement, SubReport)>, FitError> {
        let (sub, cfg) = (self.sub, self.cfg);
        let zero = Splines::zeros(sub.cuts.clone(), cfg.degree, 6);
        // The imitation spline (C4 only) to start from.
        let mut imitate = cfg.clone();
        imitate.weights.ws = [0.0, 0.0, 1.0];
        imitate.constraints.torque_limit = None;
        // The smoothing terms (`smoothing_hz`) of every subproblem are taken along one timing,
        // fixed before the alternation: the PSTF of C1 alone, smoothed once along itself with the
        // imitation spline (the demonstrated energies, no torque terms or limits), and the start
        // spline smoothed along it. The spline problems blend into this start by theta, so a
        // start smoothed at the wrong speed would leave its wiggles in the result; linearised
        // about each previous iterate instead, the alternation did not settle in 10 rounds
        // (docs/psm.md, section 5).
        // Without smoothing the start spline is the imitation fit along the flat PSTF E_1 = e0
        // (the PSTF matters to it only through torque rows, which it has with the efforts alone).
        let mut planes = CuttingPlanes::default();
        planes.spline.torque_limits = self.spline_limits(&imitate);
        self.timing = Pstf::flat(sub.cuts.clone(), sub.e0);
        if cfg.smoothing_hz.is_some() {
            let c1_timing = self.demonstrated_timing(&zero, None);
            planes.spline.timing = Some(c1_timing.clone());
            let (sp1, _) = self.solve_splines(&c1_timing, &zero, &imitate, 0, &mut planes.spline)?;
            self.timing = self.demonstrated_timing(&sp1, Some(&c1_timing));
            planes.spline.timing = Some(self.timing.clone());
        }
        let (mut sp, initial) = self.solve_splines(&self.timing.clone(), &zero, &imitate, 0, &mut planes.spline)?;
        planes.spline.torque_limits = self.spline_limits(cfg);
        let mut alternations = Vec::new();
        let mut statuses = vec![FitStatus::of(&initial)];
        let mut last_kc: Option<Vec<f64>> = None;
        // With a torque limit, an intermediate PSTF problem the current path cannot meet is solved
        // without the limit, and the spline problem moves the path; when the paper's alternations
        // end with the limit not yet met, up to twice as many more are run (docs/psm.md,
        // section 7), then the last PSTF problem decides.
        let most = if cfg.constraints.limits_torque() { 3 * cfg.alternations } else { cfg.alternations };
        let mut relaxed_ever = false;
        let mut finished = None;
        for a in 1..=most {
            if self.first_failure.load(Ordering::Relaxed) < self.index {
                return Ok(None);
            }
            let t0 = Instant::now();
            let (pstf, out_p) = self.solve_pstf(&sp, false, a, &mut planes.pstf)?;
            relaxed_ever |= out_p.relaxed_from.is_some();
            let (sp_new, out_s) = self.solve_splines(&pstf, &sp, cfg, a, &mut planes.spline)?;
            let kc = pstf.params();
            let old = sp.coef.clone();
            for (c, n) in sp.coef.iter_mut().zip(&sp_new.coef) {
                *c = (1.0 - cfg.theta) * *c + cfg.theta * n;
            }
            let change = relative_change(&sp.coef, &old).max(last_kc.as_ref().map_or(1.0, |p| relative_change(&kc, p)));
            last_kc = Some(kc);
            let (ver, terms) = verify_and_terms(self.model, self.data, sub, &pstf, &sp, cfg, false);
            let (worst, fam) = worst_of(&ver, cfg);
            statuses.push(FitStatus::of(&out_p));
            statuses.push(FitStatus::of(&out_s));
            alternations.push(Alternation {
                index: a,
                terms,
                worst_violation: worst,
                violation_family: fam,
                pstf: out_p,
                spline: out_s,
                change,
                seconds: t0.elapsed().as_secs_f64(),
            });
            if change < cfg.tolerance || a >= cfg.alternations {
                // The last PSTF problem, with the limit; if the limit is not met yet and alternations
                // remain, go on.
                match self.solve_pstf(&sp, true, a + 1, &mut planes.pstf) {
                    Ok(done) => {
                        finished = Some(done);
                        break;
                    }
                    Err(FitError::Infeasible { ref families, .. })
                        if relaxed_ever
                            && a < most
                            && families.contains(&Family::TorqueLimits)
                            && change >= cfg.tolerance => {}
                    Err(e) => return Err(e),
                }
            }
        }
        // From alternation `cfg.alternations` on, every alternation tries the last PSTF problem and
        // either keeps it or returns its error at `most` (>= cfg.alternations >= 1).
        let (pstf, final_pstf) = finished.expect("the last alternation solves the last PSTF problem or returns");
        statuses.push(FitStatus::of(&final_pstf));
        let (verification, terms) = verify_and_terms(self.model, self.data, sub, &pstf, &sp, cfg, true);
        let report = SubReport {
            frames: sub.frames,
            reversals: sub.reversals,
            reversal_depth: sub.reversal_depth,
            cut_points: sub.cuts.len(),
            initial_spline: initial,
            alternations,
            final_pstf,
            terms,
            verification,
            status: FitStatus::worst(statuses),
        };
        let duration_s = sub.t[sub.t.len() - 1];
        Ok(Some((
            SubMovement {
                frames: sub.frames,
                duration_s,
                transform: sub.transform.clone(),
                pstf,
                splines: sp,
                pause_s: 0.0,
            },
            report,
        )))
    }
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

/// |a - b| / |b| (b's norm at least 1e-12).
fn relative_change(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    d / b.iter().map(|y| y * y).sum::<f64>().sqrt().max(1e-12)
}

/// The joint coordinates' scale of the phase transform: all ones (radians), or with
/// `inertia_metric` the square roots of the joint-space inertia's diagonal at the demonstration's
/// mean pose [sqrt(kg) m].
pub fn phase_scale(model: &Model, data: &mut Data, q: &[[f64; 7]], cfg: &PsmConfig) -> crate::robot::Vec7 {
    use crate::robot::Vec7;
    if !cfg.inertia_metric {
        return crate::phase_space::policy::phase::RADIANS;
    }
    let mean: [f64; 7] = (q.iter().fold(Vec7::zeros(), |a, r| a + Vec7::from(*r)) / q.len() as f64).into();
    match crate::robot::crba::mass_matrix(model, data, &mean) {
        Ok(m) => Vec7::from_fn(|j, _| m[(j, j)].max(f64::MIN_POSITIVE).sqrt()),
        Err(_) => crate::phase_space::policy::phase::RADIANS,
    }
}

/// The rows this implementation adds to the paper's problem, in the order a fit infeasible with
/// them tries without each.
const ADDED_ROWS: [Family; 4] = [Family::Departure, Family::SpeedFloor, Family::AccelContinuity, Family::Arrival];

/// `cfg` without the rows this implementation adds to the paper's problem that are among
/// `families`, and the status that reports it; none when no added row among them is on.
fn without_added_rows(cfg: &PsmConfig, families: &[Family]) -> Option<(PsmConfig, FitStatus)> {
    let mut relaxed = cfg.clone();
    let c = &mut relaxed.constraints;
    let named = |f: Family| families.contains(&f);
    let departure = named(Family::Departure) && std::mem::take(&mut c.departure);
    let arrival = named(Family::Arrival) && std::mem::take(&mut c.arrival);
    let speed_floor = named(Family::SpeedFloor) && c.speed_floor.take().is_some();
    let accel_continuity = named(Family::AccelContinuity) && std::mem::take(&mut c.accel_continuity);
    (departure || arrival || speed_floor || accel_continuity)
        .then_some((relaxed, FitStatus::AddedRowsDropped { departure, arrival, speed_floor, accel_continuity }))
}
