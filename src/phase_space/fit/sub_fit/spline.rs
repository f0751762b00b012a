//! The spline problem (A) of a sub-movement: its cutting-plane loop over the joint- and
//! torque-limit rows, the iterate-free imitation terms kept between alternations.
use std::time::Instant;

use super::{ImitationKey, SubFit, CUT_ROUNDS};
use crate::phase_space::config::PsmConfig;
use crate::phase_space::fit::problem::{
    constraint_points, spline_imitation_terms, spline_problem_from, Active, Iterate, JOINT_POINTS, TORQUE_POINTS,
};
use crate::phase_space::fit::qp::{Solution, SolveStatus, DEFAULT_MAX_ITER};
use crate::phase_space::fit::report::FitError;
use crate::phase_space::fit::torque_rows::every_torque_cut;
use crate::phase_space::policy::path::path_point;
use crate::phase_space::policy::pstf::Pstf;
use crate::phase_space::policy::spline::Splines;

/// Margin inside a joint limit at which its rows are added [rad].
const JOINT_MARGIN_RAD: f64 = 0.005;
/// Interior-point iterations a cutting-plane round of the spline problem may take before the
/// problem with every row decides. A round's problem converges in 10-40 iterations; one that
/// needs more is at the edge of feasibility (a few rows short of infeasible), where the full
/// problem settles the question faster (docs/psm.md, section 7).
const ROUND_MAX_ITER: u32 = 60;

impl SubFit<'_> {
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
    pub(super) fn solve_splines(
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
            let it = Iterate { sub, pstf, sp: sp0, cfg };
            let lsq = spline_problem_from(base, self.model, self.data, &it, active);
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
}
