//! Algorithm 2: alternate the PSTF problem (k, c) and the spline problem (A), with the trust
//! step theta on A, for a fixed number of alternations or until the change is below a tolerance.
//! Every subproblem is a sparse QP on Clarabel ([`super::qp`]); M and g are re-evaluated at the
//! current iterate. Each alternation is recorded (objective terms, worst constraint violation,
//! solver statuses, iterations, time). An infeasible subproblem is an error naming the constraint
//! family responsible, never a silent fallback.
//!
//! Decisions (docs/psm.md): A starts from the imitation fit (C4 only, with continuity and
//! boundary constraints) instead of zeros, since a theta-blend with zero splines breaks the
//! boundary equalities; a last PSTF solve follows the loop so that the torque limit, exact in that
//! problem, holds for the splines returned. Joint- and torque-limit rows are added where the
//! current solution comes near a limit and the problem re-solved (a cutting-plane loop), so that
//! the QPs stay small; the result is checked against every sample and a dense grid.
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::controller::{Psm, SubMovement, POLICY_VERSION};
use crate::phase_space::policy::phase::split;
use super::problem::{constraint_points, energy_grid, JOINT_POINTS, TORQUE_POINTS, model_torque, pstf_problem, spline_problem, Active, SubDemo};
use crate::phase_space::policy::pstf::Pstf;
use super::qp::{Family, Lsq, SolveStatus, Solution};
use crate::phase_space::policy::path::path_point;
use crate::phase_space::policy::spline::Splines;
use crate::robot::data::Data;
use crate::robot::model::Model;

/// Why a fit failed.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// A subproblem has no solution: the families named make it so.
    #[error("sub-movement {sub_movement}, alternation {alternation}: the {subproblem} problem is infeasible because of {} (relax or switch off that constraint, e.g. a higher torque limit)", families.iter().map(|f| f.describe()).collect::<Vec<_>>().join(" and "))]
    Infeasible {
        /// Sub-movement (0-based).
        sub_movement: usize,
        /// Alternation (0 = the initial spline fit).
        alternation: usize,
        /// `PSTF (k, c)` or `spline (A)`.
        subproblem: &'static str,
        /// The families whose removal alone makes it feasible.
        families: Vec<Family>,
    },
    /// The solver broke down (no usable iterate).
    #[error("sub-movement {sub_movement}: the {subproblem} problem ended with status {status}")]
    Solver {
        /// Sub-movement.
        sub_movement: usize,
        /// Which problem.
        subproblem: &'static str,
        /// How the solve ended.
        status: SolveStatus,
    },
    /// The demonstration cannot be learned (too short, a sub-movement that does not move).
    #[error("{0}")]
    BadDemonstration(String),
    /// The configuration is invalid or does not match the model (payload).
    #[error("{0}")]
    BadConfig(String),
}

/// How a fit that returned a policy went: the worst solver outcome met on the way, for the user
/// to see (the fit is usable in every case).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FitStatus {
    /// Every subproblem solved to the tolerances.
    Solved,
    /// An intermediate PSTF problem could not meet the torque limit with the current path and
    /// was solved without it (`status`; `with_limits`: how the problem with it ended); the last
    /// PSTF problem met the limit.
    LimitsRelaxed {
        /// The solve without the torque-limit rows.
        status: SolveStatus,
        /// The solve with them.
        with_limits: SolveStatus,
    },
    /// A subproblem stopped at Clarabel's iteration cap; its iterate was used.
    IterationCap,
    /// A subproblem ended otherwise short of `Solved` (e.g. `AlmostSolved`) with a usable iterate.
    Inaccurate {
        /// How it ended.
        status: SolveStatus,
    },
}

impl FitStatus {
    /// The status one solve contributes.
    pub fn of(solution: &Solution) -> Self {
        match (solution.relaxed_from, solution.status) {
            (Some(with_limits), status) => Self::LimitsRelaxed { status, with_limits },
            (None, SolveStatus::Solved) => Self::Solved,
            (None, SolveStatus::MaxIterations) => Self::IterationCap,
            (None, status) => Self::Inaccurate { status },
        }
    }

    /// Every subproblem solved to the tolerances.
    pub fn is_solved(self) -> bool {
        self == Self::Solved
    }

    /// The first status in `statuses` that is not `Solved`, else `Solved`.
    pub fn worst(statuses: impl IntoIterator<Item = Self>) -> Self {
        statuses.into_iter().find(|s| !s.is_solved()).unwrap_or(Self::Solved)
    }
}

impl std::fmt::Display for FitStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Solved => write!(f, "Solved"),
            Self::LimitsRelaxed { status, with_limits } => write!(f, "{status} (torque limits relaxed: {with_limits})"),
            Self::IterationCap => write!(f, "{}", SolveStatus::MaxIterations),
            Self::Inaccurate { status } => write!(f, "{status}"),
        }
    }
}

/// The basis objective values at a solution.
#[derive(Debug, Clone, Copy, Serialize, Default)]
pub struct ObjectiveTerms {
    /// C1: energy difference [rad^4/s^4].
    pub c1: f64,
    /// C2: squared torque, model of eq. 11 [N^2 m^2], summed over samples.
    pub c2: f64,
    /// C3: squared torque change [N^2 m^2].
    pub c3: f64,
    /// C4: squared spline error [rad^2].
    pub c4: f64,
}

/// One alternation.
#[derive(Debug, Clone, Serialize)]
pub struct Alternation {
    /// 1-based.
    pub index: usize,
    /// Objective terms after it.
    pub terms: ObjectiveTerms,
    /// Worst violation of any constraint at the samples after it, and its family.
    pub worst_violation: f64,
    /// See `worst_violation`.
    pub violation_family: Option<Family>,
    /// The PSTF solve.
    pub pstf: Solution,
    /// The spline solve.
    pub spline: Solution,
    /// Relative change of (k, c) and A.
    pub change: f64,
    /// Wall time [s].
    pub seconds: f64,
}

/// What the fit verified of its result, at the samples and on a dense grid (10 points between
/// consecutive samples).
#[derive(Debug, Clone, Serialize, Default)]
pub struct Verification {
    /// Largest joint-limit excess at the samples [rad] (<= 0 when held).
    pub joint_limit_samples: f64,
    /// The same on the dense grid.
    pub joint_limit_dense: f64,
    /// Largest |tau_j| - limit at the samples [N m] (the learner's torque model; the limit the fit
    /// imposes, `Constraints::fit_torque_limit`), if a limit is set.
    pub torque_limit_samples: f64,
    /// The same on the dense grid.
    pub torque_limit_dense: f64,
    /// Largest |tau_j| at the samples [N m].
    pub peak_torque: f64,
    /// Largest jump of f, f', f'' at the cut points.
    pub continuity: f64,
    /// Largest error of eqs. 18-21.
    pub boundary: f64,
    /// |E_1(goal) - epsilon|.
    pub final_energy: f64,
    /// Smallest E_1 at the samples and on the dense grid.
    pub min_energy: f64,
}

impl Verification {
    /// The worst residual of the hard constraints at the samples: joint-limit excess, continuity,
    /// boundary and final-energy errors, and 1 if E_1 is not positive somewhere.
    pub fn worst_residual(&self) -> f64 {
        let energy = if self.min_energy > 0.0 { 0.0 } else { 1.0 };
        self.joint_limit_samples.max(0.0).max(self.continuity).max(self.boundary).max(self.final_energy).max(energy)
    }
}

/// The report of one sub-movement's fit.
#[derive(Debug, Clone, Serialize)]
pub struct SubReport {
    /// Frames of the demonstration (inclusive).
    pub frames: (usize, usize),
    /// Noise reversals of q'_1 flattened, and the deepest [rad].
    pub reversals: usize,
    /// See `reversals`.
    pub reversal_depth: f64,
    /// Cut points used.
    pub cut_points: usize,
    /// The initial (imitation) spline solve.
    pub initial_spline: Solution,
    /// Each alternation.
    pub alternations: Vec<Alternation>,
    /// The last PSTF solve.
    pub final_pstf: Solution,
    /// Objective terms of the result.
    pub terms: ObjectiveTerms,
    /// Checks of the result.
    pub verification: Verification,
    /// `Solved`, or the worst status met (e.g. the iteration cap), for the user to see.
    pub status: FitStatus,
}

/// The report of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// The configuration used.
    pub config: PsmConfig,
    /// One per sub-movement.
    pub sub_movements: Vec<SubReport>,
    /// Wall time of the whole fit [s].
    pub seconds: f64,
    /// Of which building the QPs (dynamics, rows) [s].
    pub assembly_s: f64,
    /// Of which in Clarabel [s].
    pub solve_s: f64,
}

impl FitReport {
    /// The overall status: `Solved` if every sub-movement is, else the first other one.
    pub fn status(&self) -> FitStatus {
        FitStatus::worst(self.sub_movements.iter().map(|s| s.status))
    }
}

struct Timer {
    assembly: f64,
    solve: f64,
}

/// Learns a PSM from one demonstration: time stamps `t` [s] and joint angles `q` [rad] per
/// frame (the correspondence Q, transposed), for the arm of `model` (with its payload).
pub fn fit(model: &Model, t: &[f64], q: &[[f64; 7]], cfg: &PsmConfig) -> Result<(Psm, FitReport), FitError> {
    cfg.validate().map_err(|e| FitError::BadConfig(e.to_string()))?;
    if t.len() != q.len() || q.len() < 8 {
        return Err(FitError::BadDemonstration(format!("{} frames for {} time stamps; a fit needs matching lengths and at least 8 frames", q.len(), t.len())));
    }
    if model.payload().mass != cfg.payload_kg {
        return Err(FitError::BadConfig(format!("the model holds {} kg but the config says payload_kg = {}", model.payload().mass, cfg.payload_kg)));
    }
    let start = Instant::now();
    let mut timer = Timer { assembly: 0.0, solve: 0.0 };
    let mut data = Data::new(model);
    let ranges = split(q, cfg.reversal_fraction);
    let mut subs = Vec::new();
    let mut reports = Vec::new();
    for (k, &range) in ranges.iter().enumerate() {
        let frames = range.1 - range.0 + 1;
        if frames < 8 {
            return Err(FitError::BadDemonstration(format!("sub-movement {k} (frames {}..={}) has {frames} frames; a sub-movement needs at least 8", range.0, range.1)));
        }
        // A short sub-movement gets fewer cut points: at least 4 frames a segment (docs/psm.md).
        let mut sub_cfg = cfg.clone();
        sub_cfg.cut_points = cfg.cut_points.min((frames / 4).max(2));
        let sub = SubDemo::new(t, q, range, &sub_cfg);
        if sub.cuts.len() < 2 {
            return Err(FitError::BadDemonstration(format!("sub-movement {k} (frames {}..={}) does not move along q'_1", range.0, range.1)));
        }
        let (sm, rep) = fit_sub(model, &mut data, &sub, &sub_cfg, k, &mut timer)?;
        subs.push(sm);
        reports.push(rep);
    }
    let report = FitReport { config: cfg.clone(), sub_movements: reports, seconds: start.elapsed().as_secs_f64(), assembly_s: timer.assembly, solve_s: timer.solve };
    Ok((Psm { format: "psm-policy".into(), version: POLICY_VERSION, arm: None, gains: cfg.gains, sub_movements: subs }, report))
}

/// Margin below a limit at which its rows are added [fraction of the limit / rad].
const TORQUE_MARGIN: f64 = 0.98;
const JOINT_MARGIN_RAD: f64 = 0.005;
/// Rounds of the cutting-plane loop.
const CUT_ROUNDS: usize = 8;

fn check(outcome: &Solution, lsq: &Lsq, cfg: &PsmConfig, k: usize, alternation: usize, subproblem: &'static str) -> Result<(), FitError> {
    if outcome.ok {
        return Ok(());
    }
    if outcome.status.is_infeasible() {
        return Err(FitError::Infeasible { sub_movement: k, alternation, subproblem, families: lsq.diagnose(cfg.ridge) });
    }
    if outcome.x.iter().any(|v| !v.is_finite()) || outcome.status.is_failure() {
        return Err(FitError::Solver { sub_movement: k, subproblem, status: outcome.status });
    }
    Ok(()) // e.g. MaxIterations: a usable iterate, reported in the status
}

/// The PSTF problem. `final_solve`: the torque limit must hold. Otherwise (an intermediate
/// alternation) a problem infeasible only because of the torque limits is solved without them,
/// and the outcome's status says so: with the path of the current splines no timing may meet the
/// limit, and it is the spline problem's part to move the path.
fn solve_pstf(model: &Model, data: &mut Data, sub: &SubDemo, sp: &Splines, cfg: &PsmConfig, final_solve: bool, k: usize, alt: usize, timer: &mut Timer, rows: &mut Vec<(usize, usize)>) -> Result<(Pstf, Solution), FitError> {
    let mut energy_points: Vec<f64> = Vec::new();
    let energy_points = &mut energy_points;
    for _ in 0..CUT_ROUNDS {
        let t0 = Instant::now();
        let lsq = pstf_problem(model, data, sub, sp, cfg, rows, energy_points);
        timer.assembly += t0.elapsed().as_secs_f64();
        let mut out = lsq.solve(cfg.ridge);
        timer.solve += out.solve_s;
        if !final_solve && out.status.is_infeasible() && !rows.is_empty() {
            let relaxed = lsq.solve_without(cfg.ridge, &[Family::TorqueLimits]);
            timer.solve += relaxed.solve_s;
            if relaxed.ok {
                out = Solution { relaxed_from: Some(out.status), ..relaxed };
                return Ok((Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x), out));
            }
        }
        check(&out, &lsq, cfg, k, alt, "PSTF (k, c)")?;
        let pstf = Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x);
        // Eq. 23 between the points imposed: add the verification-grid points where E_1 dips.
        if cfg.constraints.positive_energy {
            let dips: Vec<f64> = constraint_points(sub, 10).into_iter().filter(|&x| x > sub.cuts[0] && pstf.energy(x) < 0.5 * cfg.epsilon * (1.0 - 1e-6) && !energy_points.contains(&x)).collect();
            if !dips.is_empty() {
                energy_points.extend(dips);
                continue;
            }
        }
        let Some(lim) = cfg.constraints.fit_torque_limit() else { return Ok((pstf, out)) };
        let t0 = Instant::now();
        let mut near = Vec::new();
        for (l, &x) in constraint_points(sub, TORQUE_POINTS).iter().enumerate() {
            let tau = model_torque(model, data, &sub.transform, &pstf, sp, x, cfg.coriolis);
            near.extend((0..7).filter(|&j| tau[j].abs() > TORQUE_MARGIN * lim && !rows.contains(&(l, j))).map(|j| (l, j)));
        }
        timer.assembly += t0.elapsed().as_secs_f64();
        if near.is_empty() {
            return Ok((pstf, out));
        }
        rows.extend(near);
    }
    let all: Vec<(usize, usize)> = (0..constraint_points(sub, TORQUE_POINTS).len()).flat_map(|l| (0..7).map(move |j| (l, j))).collect();
    let lsq = pstf_problem(model, data, sub, sp, cfg, &all, &constraint_points(sub, 10));
    let out = lsq.solve(cfg.ridge);
    check(&out, &lsq, cfg, k, alt, "PSTF (k, c)")?;
    Ok((Pstf::from_params(sub.cuts.clone(), sub.e0, &out.x), out))
}

fn solve_splines(model: &Model, data: &mut Data, sub: &SubDemo, pstf: &Pstf, sp0: &Splines, cfg: &PsmConfig, k: usize, alt: usize, timer: &mut Timer, active: &mut Active) -> Result<(Splines, Solution), FitError> {
    let (xj, xt) = (constraint_points(sub, JOINT_POINTS), constraint_points(sub, TORQUE_POINTS));
    let pairs = |n: usize| -> Vec<(usize, usize)> { (0..n).flat_map(|l| (0..7).map(move |j| (l, j))).collect() };
    for round in 0..=CUT_ROUNDS {
        if round == CUT_ROUNDS {
            active.joint = pairs(xj.len());
            active.torque = if cfg.constraints.torque_limit.is_some() { pairs(xt.len()) } else { vec![] };
        }
        let t0 = Instant::now();
        let lsq = spline_problem(model, data, sub, pstf, sp0, cfg, active);
        timer.assembly += t0.elapsed().as_secs_f64();
        let out = lsq.solve(cfg.ridge);
        timer.solve += out.solve_s;
        check(&out, &lsq, cfg, k, alt, "spline (A)")?;
        let sp = Splines { coef: out.x.clone(), ..sp0.clone() };
        let t0 = Instant::now();
        let mut added = false;
        for (l, &xl) in xj.iter().enumerate() {
            if cfg.constraints.joint_limits {
                let (qhat, _) = path_point(pstf, &sp, xl);
                let q = sub.transform.from_phase(&qhat);
                for (j, jt) in model.joints.iter().enumerate() {
                    if (q[j] > jt.upper - JOINT_MARGIN_RAD || q[j] < jt.lower + JOINT_MARGIN_RAD) && !active.joint.contains(&(l, j)) {
                        active.joint.push((l, j));
                        added = true;
                    }
                }
            }
        }
        if let Some(lim) = cfg.constraints.fit_torque_limit() {
            for (l, &xl) in xt.iter().enumerate() {
                let tau = model_torque(model, data, &sub.transform, pstf, &sp, xl, cfg.coriolis);
                for j in 0..7 {
                    if tau[j].abs() > TORQUE_MARGIN * lim && !active.torque.contains(&(l, j)) {
                        active.torque.push((l, j));
                        added = true;
                    }
                }
            }
        }
        timer.assembly += t0.elapsed().as_secs_f64();
        if !added || round == CUT_ROUNDS {
            return Ok((sp, out));
        }
    }
    unreachable!("the last round returns")
}

/// C1..C4 at (pstf, sp).
pub fn terms(model: &Model, data: &mut Data, sub: &SubDemo, pstf: &Pstf, sp: &Splines, coriolis: bool) -> ObjectiveTerms {
    let x = sub.x();
    let tau: Vec<_> = x.iter().map(|&xl| model_torque(model, data, &sub.transform, pstf, sp, xl, coriolis)).collect();
    ObjectiveTerms {
        c1: x.iter().enumerate().map(|(l, &xl)| (2.0 * pstf.energy(xl) - sub.qpd[l][0].powi(2)).powi(2)).sum(),
        c2: tau.iter().map(|t| t.norm_squared()).sum(),
        c3: tau.windows(2).map(|w| (w[1] - w[0]).norm_squared()).sum(),
        c4: x.iter().enumerate().map(|(l, &xl)| (0..6).map(|i| (sp.eval(i, xl)[0] - sub.qp[l][i + 1]).powi(2)).sum::<f64>()).sum(),
    }
}

/// Checks every constraint of the result at the samples and on a dense grid.
pub fn verify(model: &Model, data: &mut Data, sub: &SubDemo, pstf: &Pstf, sp: &Splines, cfg: &PsmConfig) -> Verification {
    let x = sub.x();
    let mut dense = Vec::new();
    for w in x.windows(2) {
        dense.extend((0..10).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 10.0));
    }
    dense.push(x[x.len() - 1]);
    let mut v = Verification { joint_limit_samples: f64::NEG_INFINITY, joint_limit_dense: f64::NEG_INFINITY, torque_limit_samples: f64::NEG_INFINITY, torque_limit_dense: f64::NEG_INFINITY, min_energy: f64::INFINITY, ..Default::default() };
    let lim = cfg.constraints.fit_torque_limit().unwrap_or(f64::INFINITY);
    for (grid, samples) in [(&x, true), (&dense, false)] {
        for &xl in grid.iter() {
            let (qhat, _) = path_point(pstf, sp, xl);
            let q = sub.transform.from_phase(&qhat);
            let excess = model.joints.iter().enumerate().map(|(j, jt)| (q[j] - jt.upper).max(jt.lower - q[j])).fold(f64::NEG_INFINITY, f64::max);
            let tau = model_torque(model, data, &sub.transform, pstf, sp, xl, cfg.coriolis).amax();
            let e = pstf.energy(xl);
            if samples {
                v.joint_limit_samples = v.joint_limit_samples.max(excess);
                v.torque_limit_samples = v.torque_limit_samples.max(tau - lim);
                v.peak_torque = v.peak_torque.max(tau);
            } else {
                v.joint_limit_dense = v.joint_limit_dense.max(excess);
                v.torque_limit_dense = v.torque_limit_dense.max(tau - lim);
            }
            v.min_energy = v.min_energy.min(e);
        }
    }
    for &xg in &energy_grid(sub) {
        v.min_energy = v.min_energy.min(pstf.energy(xg));
    }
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
    let m = sub.qp.len() - 1;
    let (x0, x1) = (sub.cuts[0], sub.cuts[sub.cuts.len() - 1]);
    for i in 0..6 {
        let (a, b) = (sp.eval(i, x0), sp.eval(i, x1));
        for e in [a[0] - sub.qp[0][i + 1], a[1] - sub.dir_start[i], b[0] - sub.qp[m][i + 1], b[1] - sub.dir_end[i]] {
            v.boundary = v.boundary.max(e.abs());
        }
    }
    v.final_energy = (pstf.energy(x1) - cfg.epsilon).abs();
    v
}

fn fit_sub(model: &Model, data: &mut Data, sub: &SubDemo, cfg: &PsmConfig, k: usize, timer: &mut Timer) -> Result<(SubMovement, SubReport), FitError> {
    let zero = Splines::zeros(sub.cuts.clone(), cfg.degree, 6);
    // The imitation spline (C4 only) to start from.
    let mut imitate = cfg.clone();
    imitate.weights.ws = [0.0, 0.0, 1.0];
    imitate.constraints.torque_limit = None;
    let flat = Pstf::from_params(sub.cuts.clone(), sub.e0, &vec![0.0; Pstf::nvars(sub.cuts.len())]);
    // The rows of the cutting-plane loops carry over from one alternation to the next.
    let mut active = Active::default();
    let mut pstf_rows = Vec::new();
    let (mut sp, initial) = solve_splines(model, data, sub, &flat, &zero, &imitate, k, 0, timer, &mut active)?;
    let mut alternations = Vec::new();
    let mut statuses = vec![FitStatus::of(&initial)];
    let mut last_kc: Option<Vec<f64>> = None;
    // With a torque limit, an intermediate PSTF problem the current path cannot meet is solved
    // without the limit, and the spline problem moves the path; when the paper's alternations
    // end with the limit not yet met, up to twice as many more are run (measured: the pour
    // preset on m10 s01 e01 at 1 kg and 16 N m, with Coriolis, needs 15 in all), then the last
    // PSTF problem decides.
    let most = if cfg.constraints.torque_limit.is_some() { 3 * cfg.alternations } else { cfg.alternations };
    let mut relaxed_ever = false;
    let mut finished = None;
    for a in 1..=most {
        let t0 = Instant::now();
        let (pstf, out_p) = solve_pstf(model, data, sub, &sp, cfg, false, k, a, timer, &mut pstf_rows)?;
        relaxed_ever |= out_p.relaxed_from.is_some();
        let (sp_new, out_s) = solve_splines(model, data, sub, &pstf, &sp, cfg, k, a, timer, &mut active)?;
        let kc = pstf.params();
        let old = sp.coef.clone();
        for (c, n) in sp.coef.iter_mut().zip(&sp_new.coef) {
            *c = (1.0 - cfg.theta) * *c + cfg.theta * n;
        }
        let rel = |a: &[f64], b: &[f64]| {
            let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
            d / b.iter().map(|y| y * y).sum::<f64>().sqrt().max(1e-12)
        };
        let change = rel(&sp.coef, &old).max(last_kc.as_ref().map_or(1.0, |p| rel(&kc, p)));
        last_kc = Some(kc);
        let ver = verify(model, data, sub, &pstf, &sp, cfg);
        let (worst, fam) = worst_of(&ver, cfg);
        statuses.push(FitStatus::of(&out_p));
        statuses.push(FitStatus::of(&out_s));
        alternations.push(Alternation { index: a, terms: terms(model, data, sub, &pstf, &sp, cfg.coriolis), worst_violation: worst, violation_family: fam, pstf: out_p, spline: out_s, change, seconds: t0.elapsed().as_secs_f64() });
        if change < cfg.tolerance || a >= cfg.alternations {
            // The last PSTF problem, with the limit; if the limit is not met yet and alternations
            // remain, go on.
            match solve_pstf(model, data, sub, &sp, cfg, true, k, a + 1, timer, &mut pstf_rows) {
                Ok(done) => {
                    finished = Some(done);
                    break;
                }
                Err(FitError::Infeasible { ref families, .. }) if relaxed_ever && a < most && families.contains(&Family::TorqueLimits) && change >= cfg.tolerance => {}
                Err(e) => return Err(e),
            }
        }
    }
    // From alternation `cfg.alternations` on, every alternation tries the last PSTF problem and
    // either keeps it or returns its error at `most` (>= cfg.alternations >= 1).
    let (pstf, final_pstf) = finished.expect("the last alternation solves the last PSTF problem or returns");
    statuses.push(FitStatus::of(&final_pstf));
    let verification = verify(model, data, sub, &pstf, &sp, cfg);
    let status = FitStatus::worst(statuses);
    let report = SubReport {
        frames: sub.frames,
        reversals: sub.reversals,
        reversal_depth: sub.reversal_depth,
        cut_points: sub.cuts.len(),
        initial_spline: initial,
        alternations,
        final_pstf,
        terms: terms(model, data, sub, &pstf, &sp, cfg.coriolis),
        verification,
        status,
    };
    Ok((SubMovement { frames: sub.frames, duration_s: t_of(sub), transform: sub.transform.clone(), pstf, splines: sp }, report))
}

fn t_of(sub: &SubDemo) -> f64 {
    sub.t[sub.t.len() - 1]
}

/// The worst violation in a verification and its family (samples only).
fn worst_of(v: &Verification, cfg: &PsmConfig) -> (f64, Option<Family>) {
    let mut c = vec![(v.joint_limit_samples, Family::JointLimits), (v.continuity, Family::Continuity), (v.boundary, Family::Boundary), (v.final_energy, Family::FinalEnergy), (-v.min_energy, Family::PositiveEnergy)];
    if cfg.constraints.torque_limit.is_some() {
        c.push((v.torque_limit_samples, Family::TorqueLimits));
    }
    let (w, f) = c.into_iter().fold((f64::NEG_INFINITY, None), |acc, (e, f)| if e > acc.0 { (e, Some(f)) } else { acc });
    if w <= 0.0 { (0.0, None) } else { (w, f) }
}
