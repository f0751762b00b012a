//! The fit of one sub-movement: Algorithm 2's alternation of the PSTF problem (k, c) and the
//! spline problem (A) on it, from the imitation fit, with the trust step theta on A. [`SubFit`]
//! holds what every subproblem shares; `pstf` solves the PSTF problem and `spline` the spline
//! problem, each with its cutting-plane loop.
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::problem::{constraint_points, Active, TORQUE_POINTS};
use super::qp::{Family, Lsq, Solution, SolverCache};
use super::report::{Alternation, FitError, FitStatus, SubReport};
use super::sub_demo::SubDemo;
use super::torque_rows::{model_torque, TorqueCut};
use super::verify::{verify_and_terms, worst_of};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::policy::controller::SubMovement;
use crate::phase_space::policy::pstf::Pstf;
use crate::phase_space::policy::spline::Splines;
use crate::robot::{Data, Model};

mod pstf;
mod spline;

use pstf::PstfPlanes;

/// Margin below a torque limit at which its rows are added [fraction of the limit].
const TORQUE_MARGIN: f64 = 0.98;
/// Rounds of the cutting-plane loop.
const CUT_ROUNDS: usize = 8;

/// Wall time of a fit's parts [s] (summed over sub-movements fitted side by side, so it can
/// exceed the fit's own wall time).
#[derive(Default)]
pub(super) struct Timer {
    /// Building the problems [s].
    pub(super) assembly: f64,
    /// Clarabel [s].
    pub(super) solve: f64,
}

/// A fitted sub-movement and its report.
pub(super) type Fitted = (SubMovement, SubReport);

/// Fits sub-movement `index` (`sub`) under `cfg`, abandoning it (`Ok(None)`) once an earlier
/// sub-movement's fit has failed (`first_failure`, the lowest failed index).
///
/// The spline problem imposes the user's limit only (the motors' efforts bind through the PSTF
/// problem's timing); without a user limit, where the PSTF problem then cannot meet the efforts
/// on the demonstrated path, the fit is made again with the efforts in the spline problem too, so
/// that it can move the path (docs/psm.md, section 6). With a user limit the spline problem
/// already moves the path for torque, and an infeasible fit is reported as it is.
pub(super) fn fit_sub_movement(
    model: &Model,
    data: &mut Data,
    sub: &SubDemo,
    cfg: &PsmConfig,
    index: usize,
    timer: &mut Timer,
    first_failure: &AtomicUsize,
) -> Result<Option<Fitted>, FitError> {
    let mut fitter = SubFit {
        model,
        data,
        sub,
        cfg,
        index,
        timer,
        efforts_move_path: false,
        first_failure,
        timing: Pstf::flat(sub.cuts.clone(), sub.shapes(), sub.e0),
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
            // The diagnosis (a solve per family) names what the user must relax; a sub-movement
            // after one whose fit has failed is abandoned, its error never reported, so its
            // diagnosis stops as soon as that is known.
            let abandoned = || self.first_failure.load(Ordering::Relaxed) < self.index;
            let families = lsq.diagnose(self.cfg.ridge, outcome, &abandoned);
            return Err(FitError::Infeasible {
                sub_movement: self.index,
                alternation,
                subproblem,
                families,
                certificate: None,
            });
        }
        if outcome.x.iter().any(|v| !v.is_finite()) || outcome.status.is_failure() {
            return Err(FitError::Solver { sub_movement: self.index, subproblem, status: outcome.status });
        }
        Ok(())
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

    /// Algorithm 2 on this sub-movement.
    /// `Ok(None)`: abandoned, because an earlier sub-movement's fit failed (its error is the fit's).
    fn run(&mut self) -> Result<Option<Fitted>, FitError> {
        let cfg = self.cfg;
        let zero = Splines::zeros(self.sub.cuts.clone(), cfg.degree, 6);
        let (mut sp, initial, mut planes) = self.start(&zero)?;
        let sub = self.sub;
        let mut alternations = Vec::new();
        let mut statuses = vec![FitStatus::of(&initial)];
        let mut last_kc: Option<Vec<f64>> = None;
        // With a torque limit, an intermediate PSTF problem the current path cannot meet is solved
        // without the limit, and the spline problem moves the path; when the paper's alternations
        // end with the limit not yet met, up to twice as many more are run, each taking the spline
        // problem's step whole (docs/psm.md, section 7), then the last PSTF problem decides.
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
            // Beyond the paper's alternations, a path no timing can hold within the limit moves
            // whole to the spline problem's, which holds it along the current timing: blended by
            // theta it would only approach the limit (by 1 - theta per alternation) and never meet it.
            let extended = a > cfg.alternations && out_p.relaxed_from.is_some();
            let theta = if extended { 1.0 } else { cfg.theta };
            for (c, n) in sp.coef.iter_mut().zip(&sp_new.coef) {
                *c = (1.0 - theta) * *c + theta * n;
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
        Ok(Some(self.finish(pstf, final_pstf, sp, initial, alternations, statuses)))
    }

    /// The splines Algorithm 2 starts from (the imitation fit) and the rows its cutting planes
    /// added, the spline problem's torque limits set to the fit's own.
    fn start(&mut self, zero: &Splines) -> Result<(Splines, Solution, CuttingPlanes), FitError> {
        let (sub, cfg) = (self.sub, self.cfg);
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
        self.timing = Pstf::flat(sub.cuts.clone(), sub.shapes(), sub.e0);
        if cfg.smoothing_hz.is_some() {
            let c1_timing = self.demonstrated_timing(zero, None);
            planes.spline.timing = Some(c1_timing.clone());
            let (sp1, _) = self.solve_splines(&c1_timing, zero, &imitate, 0, &mut planes.spline)?;
            self.timing = self.demonstrated_timing(&sp1, Some(&c1_timing));
            planes.spline.timing = Some(self.timing.clone());
        }
        let (sp, initial) = self.solve_splines(&self.timing.clone(), zero, &imitate, 0, &mut planes.spline)?;
        planes.spline.torque_limits = self.spline_limits(cfg);
        Ok((sp, initial, planes))
    }

    /// The fitted sub-movement and its report, from the last PSTF problem and the splines.
    fn finish(
        &mut self,
        pstf: Pstf,
        final_pstf: Solution,
        sp: Splines,
        initial: Solution,
        alternations: Vec<Alternation>,
        mut statuses: Vec<FitStatus>,
    ) -> (SubMovement, SubReport) {
        let (sub, cfg) = (self.sub, self.cfg);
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
        (
            SubMovement {
                frames: sub.frames,
                duration_s,
                transform: sub.transform.clone(),
                pstf,
                splines: sp,
                pause_s: 0.0,
            },
            report,
        )
    }
}

/// |a - b| / |b| (b's norm at least 1e-12).
fn relative_change(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    d / b.iter().map(|y| y * y).sum::<f64>().sqrt().max(1e-12)
}
