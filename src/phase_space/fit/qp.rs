//! Least squares with linear equality and inequality constraints (MATLAB's `lsqlin`, the
//! paper's "lsqin"), as a QP on Clarabel:
//!
//! ```text
//! min_x  sum_k w_k (a_k . x - t_k)^2 + ridge |x|^2    s.t.  E x = e,  G x <= h
//! ```
//!
//! Rows are sparse. Each constraint row carries the family it belongs to, so that an infeasible
//! problem can be traced to the family responsible (by dropping families one at a time). The
//! solver's outcome is a status, returned with iterations and time (docs/conventions.md, item 4).
use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The constraint families of the paper, by equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    /// Eq. 13.
    JointLimits,
    /// Eq. 14.
    TorqueLimits,
    /// Eqs. 15-17.
    Continuity,
    /// qdd'_1 continuous at the cut points (our addition to eq. 3).
    AccelContinuity,
    /// qdd'_1 >= 0 at the first cut point (our addition).
    Departure,
    /// Eqs. 18-21.
    Boundary,
    /// Eq. 22.
    FinalEnergy,
    /// Eq. 23.
    PositiveEnergy,
    /// The PSTF's speed at least a fraction of the demonstrated one (our addition to eq. 23).
    SpeedFloor,
    /// qdd'_1 = 0 at the final goal (our addition to eq. 22).
    Arrival,
}

impl Family {
    /// What it is, with its equations.
    pub fn describe(self) -> &'static str {
        match self {
            Family::JointLimits => "joint limits (eq. 13)",
            Family::TorqueLimits => "torque limits (eq. 14)",
            Family::Continuity => "continuity at the cut points (eqs. 15-17)",
            Family::AccelContinuity => "continuous phase acceleration k x + c at the cut points (added to eq. 3)",
            Family::Departure => "departure qdd'_1 >= 0 at the start (added to eq. 3)",
            Family::Boundary => "start and end position and direction (eqs. 18-21)",
            Family::FinalEnergy => "final energy E_1 = epsilon (eq. 22)",
            Family::PositiveEnergy => "positive energy E_1 > 0 (eq. 23)",
            Family::SpeedFloor => "speed floor: qd'_1 at least a fraction of the demonstrated speed (added to eq. 23)",
            Family::Arrival => "arrival qdd'_1 = 0 at the final goal (added to eq. 22)",
        }
    }
}

/// How one solve ended: Clarabel's status (its names, as Clarabel prints them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SolveStatus {
    /// Solved to the tolerances.
    Solved,
    /// Solved to the reduced tolerances.
    AlmostSolved,
    /// No point satisfies the constraints.
    PrimalInfeasible,
    /// As `PrimalInfeasible`, to the reduced tolerances.
    AlmostPrimalInfeasible,
    /// The objective is unbounded below on the constraints.
    DualInfeasible,
    /// As `DualInfeasible`, to the reduced tolerances.
    AlmostDualInfeasible,
    /// The iteration cap was met; the iterate is usable but not converged.
    MaxIterations,
    /// The time limit was met.
    MaxTime,
    /// The interior-point method broke down numerically.
    NumericalError,
    /// The method stopped making progress.
    InsufficientProgress,
    /// Clarabel refused the problem's data (sizes, non-finite entries).
    SetupError,
    /// Not solved (Clarabel's initial status).
    Unsolved,
    /// Stopped by a user callback (none is set here).
    CallbackTerminated,
}

impl SolveStatus {
    /// Solved, to the full or the reduced tolerances: the solution is used.
    pub fn is_ok(self) -> bool {
        matches!(self, Self::Solved | Self::AlmostSolved)
    }

    /// Infeasible (primal, to either tolerance): the constraints contradict each other.
    pub fn is_infeasible(self) -> bool {
        matches!(self, Self::PrimalInfeasible | Self::AlmostPrimalInfeasible)
    }

    /// A breakdown that leaves no usable iterate.
    pub fn is_failure(self) -> bool {
        matches!(
            self,
            Self::NumericalError
                | Self::SetupError
                | Self::DualInfeasible
                | Self::AlmostDualInfeasible
                | Self::InsufficientProgress
        )
    }

    fn from_clarabel(status: SolverStatus) -> Self {
        match status {
            SolverStatus::Solved => Self::Solved,
            SolverStatus::AlmostSolved => Self::AlmostSolved,
            SolverStatus::PrimalInfeasible => Self::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => Self::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => Self::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => Self::AlmostDualInfeasible,
            SolverStatus::MaxIterations => Self::MaxIterations,
            SolverStatus::MaxTime => Self::MaxTime,
            SolverStatus::NumericalError => Self::NumericalError,
            SolverStatus::InsufficientProgress => Self::InsufficientProgress,
            SolverStatus::Unsolved => Self::Unsolved,
            SolverStatus::CallbackTerminated => Self::CallbackTerminated,
        }
    }
}

impl std::fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{self:?}")
    }
}

/// A sparse row: (variable index, coefficient).
pub type Row = Vec<(usize, f64)>;

/// A least-squares problem under construction.
#[derive(Debug, Clone, Default)]
pub struct Lsq {
    /// Number of variables.
    pub n: usize,
    /// Hessian 2 sum w a a^T, dense n x n (row-major), upper triangle used.
    hess: Vec<f64>,
    /// Linear term -2 sum w t a.
    lin: Vec<f64>,
    /// Constant sum w t^2 (so the objective value is the weighted sum of squares).
    constant: f64,
    /// Largest diagonal of the Hessian seen, to scale the ridge.
    scale: f64,
    /// Equalities (row, rhs, family).
    pub eq: Vec<(Row, f64, Family)>,
    /// Inequalities row . x <= rhs.
    pub le: Vec<(Row, f64, Family)>,
    /// Clarabel's feasibility tolerance `tol_feas` for this problem (relative, on the scaled
    /// rows); [`DEFAULT_FEASIBILITY_TOL`] unless the problem's builder sets another.
    pub feasibility_tol: f64,
    /// Clarabel's LDL^T backend for the KKT systems.
    pub ldl: Ldl,
}

/// Clarabel's direct LDL^T backends (its `direct_solve_method`). The default is QDLDL: on the
/// learner's problems faer's supernodal LDL^T was no faster (criterion group `qp_backend`,
/// results/benchmarks.md), so it is kept only for that measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ldl {
    /// QDLDL, Clarabel's own (default).
    #[default]
    Qdldl,
    /// faer's sparse LDL^T (Clarabel's `faer-sparse` feature).
    Faer,
}

impl Ldl {
    fn clarabel_name(self) -> &'static str {
        match self {
            Ldl::Qdldl => "qdldl",
            Ldl::Faer => "faer",
        }
    }
}

/// A constraint row counts in a certificate of infeasibility above this fraction of its
/// largest row weight ([`Lsq::diagnose`]).
pub const CERTIFICATE_SHARE: f64 = 1e-6;

/// [`Lsq::diagnose`]'s lazy solves start from the inequalities whose weight in the certificate is
/// above this fraction of the largest: the few rows that carry it (the rest, often thousands with
/// interior-point weights just above [`CERTIFICATE_SHARE`], come in where a solution violates
/// them).
pub const LAZY_START_SHARE: f64 = 1e-3;

/// Rounds of [`Lsq::solve_lazily`] before the problem with every row decides.
pub const LAZY_ROUNDS: usize = 8;

/// A row left out of [`Lsq::solve_lazily`]'s round is added when the round's solution violates it
/// by more than this fraction of the size of its terms (sum |a_j x_j| + |b|).
pub const LAZY_VIOLATION: f64 = 1e-9;

/// Clarabel's iteration cap (`max_iter`) of every solve but [`Lsq::solve_cached`]'s, which the
/// caller sets.
pub const DEFAULT_MAX_ITER: u32 = 200;

/// Clarabel's default feasibility tolerance (`tol_feas`).
pub const DEFAULT_FEASIBILITY_TOL: f64 = 1e-8;

/// The outcome of one solve.
#[derive(Debug, Clone, Serialize)]
pub struct Solution {
    /// How the solve ended.
    pub status: SolveStatus,
    /// `status.is_ok()`: the solution is used.
    pub ok: bool,
    /// Set when this is the solve of the problem without its torque-limit rows, because the
    /// problem with them ended with this status (an intermediate PSTF problem of Algorithm 2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relaxed_from: Option<SolveStatus>,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the solve [s].
    pub solve_s: f64,
    /// The solution.
    #[serde(skip)]
    pub x: Vec<f64>,
    /// For an infeasible status, the weight of each constraint row (equalities, then
    /// inequalities, in the order of the problem's rows; families left out of the solve count 0)
    /// in Clarabel's certificate of infeasibility, |z_k| on the unit-length rows; empty otherwise.
    #[serde(skip)]
    pub certificate: Vec<f64>,
    /// Weighted sum of squares at x (ridge excluded).
    pub objective: f64,
    /// Variables, equality rows, inequality rows.
    pub size: (usize, usize, usize),
}

impl Lsq {
    /// An empty problem in `n` variables.
    pub fn new(n: usize) -> Self {
        Lsq {
            n,
            lin: vec![0.0; n],
            hess: vec![0.0; n * n],
            feasibility_tol: DEFAULT_FEASIBILITY_TOL,
            ..Default::default()
        }
    }

    /// Adds the term w (a . x - t)^2.
    pub fn add_square(&mut self, a: &Row, t: f64, w: f64) {
        if w == 0.0 {
            return;
        }
        let n = self.n;
        for &(i, ai) in a {
            self.lin[i] -= 2.0 * w * t * ai;
            let wi = 2.0 * w * ai;
            for &(j, aj) in a {
                self.hess[i * n + j] += wi * aj;
            }
        }
        self.constant += w * t * t;
        for &(i, _) in a {
            self.scale = self.scale.max(self.hess[i * n + i]);
        }
    }

    /// An accumulator of many terms w (a . x - t)^2 ([`Squares::add`]), the same sum as
    /// [`Lsq::add_square`] row by row (to rounding): consecutive rows on the same range of
    /// variables (the rows of a spline segment's samples share its coefficients) are kept as one
    /// dense matrix R and added as R^T R by one matrix product (nalgebra's gemm).
    pub fn squares(&mut self) -> Squares<'_> {
        Squares { lsq: self, lo: 0, m: 0, rows: Vec::new() }
    }

    /// The largest diagonal entry of the Hessian so far (the problem's scale).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Adds the quadratic w x_I^T G x_I on the variables `idx` (G symmetric, |idx| x |idx|).
    pub fn add_quadratic(&mut self, idx: &[usize], g: &[f64], w: f64) {
        let (n, k) = (self.n, idx.len());
        for (a, &i) in idx.iter().enumerate() {
            for (b, &j) in idx.iter().enumerate() {
                self.hess[i * n + j] += 2.0 * w * g[a * k + b];
            }
        }
    }

    /// Adds a . x = b.
    pub fn add_eq(&mut self, a: Row, b: f64, family: Family) {
        self.eq.push((a, b, family));
    }

    /// Adds a . x <= b.
    pub fn add_le(&mut self, a: Row, b: f64, family: Family) {
        self.le.push((a, b, family));
    }

    /// The weighted sum of squares at x.
    pub fn objective(&self, x: &[f64]) -> f64 {
        // 1/2 x^T H x + lin . x + constant, H stored as its upper triangle.
        let n = self.n;
        let mut quad = 0.0;
        for i in 0..n {
            for j in 0..n {
                quad += 0.5 * self.hess[i * n + j] * x[i] * x[j];
            }
        }
        quad + self.lin.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() + self.constant
    }

    /// The dense normal equations (H + ridge) x = -lin, for tests against a plain solver.
    pub fn normal_equations(&self, ridge: f64) -> (nalgebra::DMatrix<f64>, nalgebra::DVector<f64>) {
        let n = self.n;
        let mut h = nalgebra::DMatrix::from_fn(n, n, |i, j| self.hess[i * n + j]);
        for i in 0..n {
            h[(i, i)] += 2.0 * ridge * self.scale.max(1e-300);
        }
        (h, nalgebra::DVector::from_iterator(self.n, self.lin.iter().map(|v| -v)))
    }

    /// Solves with the families in `skip` left out. `ridge` is relative to the largest
    /// diagonal of the Hessian.
    ///
    /// Preconditioning: the variables are scaled by the inverse square root of the Hessian's
    /// diagonal (x = D y) and every constraint row to unit length before Clarabel sees them (the
    /// spline problems span ten orders of magnitude, beyond Clarabel's own equilibration); the
    /// solution is scaled back.
    pub fn solve_without(&self, ridge: f64, skip: &[Family]) -> Solution {
        self.solve_in(ridge, skip, None, DEFAULT_MAX_ITER, &mut SolverCache::default())
    }

    /// As [`Lsq::solve_without`], the inequalities imposed lazily: first the rows `start` (indices
    /// into `le`), then, round after round, those the last solution violates, until it meets every
    /// row (then it is the solution with every row: the problem is strictly convex) or a round is
    /// infeasible (then so is the problem with every row, a superset). After [`LAZY_ROUNDS`]
    /// rounds, or a breakdown, the problem with every row decides. Much faster than every row
    /// where few of them bind, as in the torque-limit rows of a spline problem.
    pub fn solve_lazily(&self, ridge: f64, skip: &[Family], start: &[usize]) -> Solution {
        let mut keep = vec![false; self.le.len()];
        for &k in start {
            keep[k] = true;
        }
        let mut spent = 0.0;
        let mut iterations = 0;
        for _ in 0..LAZY_ROUNDS {
            let out = self.solve_in(ridge, skip, Some(&keep), DEFAULT_MAX_ITER, &mut SolverCache::default());
            spent += out.solve_s;
            iterations += out.iterations;
            if out.status.is_infeasible() {
                return Solution { solve_s: spent, iterations, ..out };
            }
            if !out.ok {
                break;
            }
            let mut added = false;
            for (k, (row, rhs, family)) in self.le.iter().enumerate() {
                if !keep[k] && !skip.contains(family) {
                    let ax: f64 = row.iter().map(|&(j, v)| v * out.x[j]).sum();
                    let size = row.iter().map(|&(j, v)| (v * out.x[j]).abs()).sum::<f64>() + rhs.abs();
                    if ax - rhs > LAZY_VIOLATION * size.max(f64::MIN_POSITIVE) {
                        keep[k] = true;
                        added = true;
                    }
                }
            }
            if !added {
                return Solution { solve_s: spent, iterations, ..out };
            }
        }
        let out = self.solve_without(ridge, skip);
        Solution { solve_s: spent + out.solve_s, iterations: iterations + out.iterations, ..out }
    }

    /// As [`Lsq::solve`], keeping Clarabel's solver in `cache` for the next problem of the same
    /// sparsity pattern: then only the values are updated, and the fill-reducing ordering and
    /// symbolic factorisation of the KKT system are reused (the same solution as a new solver:
    /// Clarabel starts every solve afresh from its default initial point), and stopping at
    /// `max_iter` interior-point iterations (`MaxIterations`, the iterate kept).
    pub fn solve_cached(&self, ridge: f64, max_iter: u32, cache: &mut SolverCache) -> Solution {
        self.solve_in(ridge, &[], None, max_iter, cache)
    }

    /// The solve with the families in `skip` left out and, with `keep`, only the inequalities it
    /// marks, stopping at `max_iter` iterations.
    fn solve_in(
        &self,
        ridge: f64,
        skip: &[Family],
        keep: Option<&[bool]>,
        max_iter: u32,
        cache: &mut SolverCache,
    ) -> Solution {
        let start = Instant::now();
        let n = self.n;
        let r = 2.0 * ridge * self.scale.max(1e-12);
        let hess = &self.hess;
        let diag: Vec<f64> = (0..n).map(|i| hess[i * n + i] + r).collect();
        let positive: Vec<f64> = diag.iter().copied().filter(|d| *d > 0.0).collect();
        let typical = if positive.is_empty() {
            1.0
        } else {
            positive.iter().map(|d| d.ln()).sum::<f64>() / positive.len() as f64
        }
        .exp();
        // x = D y with D_i = 1/sqrt(H_ii): the scaled Hessian has a unit diagonal (the objective is
        // divided by nothing else; its minimiser does not change under this change of variables).
        let dscale: Vec<f64> =
            diag.iter().map(|&d| if d > 0.0 { 1.0 / d.sqrt() } else { 1.0 / typical.sqrt() }).collect();
        // P: the upper triangle of the scaled Hessian, column by column, its nonzeros.
        let (mut colptr, mut rowval, mut nzval) = (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
        colptr.push(0);
        for j in 0..n {
            for i in 0..=j {
                let v = hess[i * n + j] + if i == j { r } else { 0.0 };
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v * dscale[i] * dscale[j]);
                }
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);
        let lin: Vec<f64> = self.lin.iter().zip(&dscale).map(|(l, d)| l * d).collect();
        let eq: Vec<_> = self.eq.iter().filter(|c| !skip.contains(&c.2)).collect();
        let imposed_le = |k: usize, c: &(Row, f64, Family)| !skip.contains(&c.2) && keep.is_none_or(|keep| keep[k]);
        let le: Vec<_> = self.le.iter().enumerate().filter(|&(k, c)| imposed_le(k, c)).map(|(_, c)| c).collect();
        let mut trip = Vec::new();
        let mut b = Vec::with_capacity(eq.len() + le.len());
        for (k, (row, rhs, _)) in eq.iter().chain(le.iter()).enumerate() {
            let norm = row.iter().map(|&(j, v)| (v * dscale[j]).powi(2)).sum::<f64>().sqrt();
            let norm = if norm > 0.0 { norm } else { 1.0 };
            for &(j, v) in row {
                trip.push((k, j, v * dscale[j] / norm));
            }
            b.push(*rhs / norm);
        }
        let a = csc(eq.len() + le.len(), n, trip.into_iter());
        let size = (n, eq.len(), le.len());
        let pattern = Pattern {
            size,
            tol_feas: self.feasibility_tol,
            max_iter,
            ldl: self.ldl,
            p: (p.colptr.clone(), p.rowval.clone()),
            a: (a.colptr.clone(), a.rowval.clone()),
        };
        let reuse =
            matches!(&cache.solver, Some((kept, solver)) if *kept == pattern && solver.is_data_update_allowed());
        if reuse {
            let (_, solver) = cache.solver.as_mut().expect("matched above");
            let updated = solver
                .update_P(&p.nzval)
                .and_then(|_| solver.update_q(&lin))
                .and_then(|_| solver.update_A(&a.nzval))
                .and_then(|_| solver.update_b(&b));
            if updated.is_err() {
                cache.solver = None;
            }
        }
        if cache.solver.as_ref().is_none_or(|(kept, _)| *kept != pattern) {
            let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
            if !eq.is_empty() {
                cones.push(ZeroConeT(eq.len()));
            }
            if !le.is_empty() {
                cones.push(NonnegativeConeT(le.len()));
            }
            // Clarabel's own Ruiz equilibration is off: on top of the scaling above it made the
            // spline problems fail with NumericalError (docs/psm.md, section 7). Presolve (it
            // drops rows with infinite right-hand sides, which these problems do not have) is off
            // so that the solver can be kept for the next problem.
            let mut sb = DefaultSettingsBuilder::default();
            sb.verbose(false)
                .max_iter(max_iter)
                .equilibrate_enable(false)
                .presolve_enable(false)
                .tol_feas(self.feasibility_tol)
                .direct_solve_method(self.ldl.clarabel_name().to_string());
            let settings = sb.build().expect("valid settings");
            match DefaultSolver::new(&p, &lin, &a, &b, &cones, settings) {
                Ok(s) => cache.solver = Some((pattern, s)),
                Err(_) => {
                    cache.solver = None;
                    return Solution {
                        status: SolveStatus::SetupError,
                        ok: false,
                        relaxed_from: None,
                        iterations: 0,
                        solve_s: 0.0,
                        x: vec![0.0; n],
                        certificate: Vec::new(),
                        objective: f64::NAN,
                        size,
                    };
                }
            }
        }
        let (_, solver) = cache.solver.as_mut().expect("set above");
        solver.solve();
        let status = SolveStatus::from_clarabel(solver.solution.status);
        let x: Vec<f64> = solver.solution.x.iter().zip(&dscale).map(|(y, d)| y * d).collect();
        let certificate = if status.is_infeasible() {
            // Back to every row of the problem, the skipped families at 0.
            let mut z = solver.solution.z.iter();
            let eq = self.eq.iter().map(|c| !skip.contains(&c.2));
            let le = self.le.iter().enumerate().map(|(k, c)| imposed_le(k, c));
            eq.chain(le).map(|imposed| if imposed { z.next().map_or(0.0, |v| v.abs()) } else { 0.0 }).collect()
        } else {
            Vec::new()
        };
        Solution {
            status,
            ok: status.is_ok(),
            relaxed_from: None,
            iterations: solver.solution.iterations,
            solve_s: start.elapsed().as_secs_f64(),
            objective: self.objective(&x),
            x,
            certificate,
            size,
        }
    }

    /// Solves with every family.
    pub fn solve(&self, ridge: f64) -> Solution {
        self.solve_without(ridge, &[])
    }

    /// For an infeasible problem whose solve ended as `infeasible`: the families whose removal
    /// alone makes it feasible; if none alone does, the families of the certificate (or all
    /// present).
    ///
    /// A family without weight in the certificate of infeasibility (Farkas: z with A^T z = 0,
    /// b^T z < 0, z in the dual cone) cannot be one whose removal alone makes the problem
    /// feasible, since z proves the problem without it infeasible too. So the families of the
    /// certificate are tried first (those with a row above [`CERTIFICATE_SHARE`] of its largest
    /// weight), one solve each, in parallel; only if none of them alone does are the others
    /// tried, in case the certificate's small weights were not numerical noise. Each solve
    /// imposes the inequalities lazily ([`Lsq::solve_lazily`]) from the rows that carry the
    /// certificate ([`LAZY_START_SHARE`]): the same answer as every row at once, and a problem
    /// still infeasible shows it on a few hundred of its thousands of torque-limit rows.
    pub fn diagnose(&self, ridge: f64, infeasible: &Solution) -> Vec<Family> {
        let rows: Vec<Family> = self.eq.iter().chain(&self.le).map(|c| c.2).collect();
        let mut present = rows.clone();
        present.sort();
        present.dedup();
        let top = infeasible.certificate.iter().copied().fold(0.0, f64::max);
        let mut in_certificate: Vec<Family> = rows
            .iter()
            .zip(&infeasible.certificate)
            .filter(|&(_, &z)| top > 0.0 && z > CERTIFICATE_SHARE * top)
            .map(|(f, _)| *f)
            .collect();
        in_certificate.sort();
        in_certificate.dedup();
        let rest: Vec<Family> = present.iter().copied().filter(|f| !in_certificate.contains(f)).collect();
        // One solve per family, in parallel (each independent; the order of the families is kept).
        // Each solve with the inequalities imposed lazily, from those of the certificate: a
        // subset that is already infeasible answers at once.
        let support: Vec<usize> = (0..self.le.len())
            .filter(|&k| top > 0.0 && infeasible.certificate[self.eq.len() + k] > LAZY_START_SHARE * top)
            .collect();
        let alone = |families: &[Family]| -> Vec<Family> {
            families.par_iter().copied().filter(|f| self.solve_lazily(ridge, &[*f], &support).ok).collect()
        };
        let first = alone(&in_certificate);
        if !first.is_empty() {
            return first;
        }
        let second = alone(&rest);
        if !second.is_empty() {
            second
        } else if !in_certificate.is_empty() {
            in_certificate
        } else {
            present
        }
    }
}

/// The sparsity pattern and solver settings of a problem as Clarabel sees it.
#[derive(PartialEq)]
struct Pattern {
    size: (usize, usize, usize),
    tol_feas: f64,
    max_iter: u32,
    ldl: Ldl,
    /// P's column pointers and row indices.
    p: (Vec<usize>, Vec<usize>),
    /// A's column pointers and row indices.
    a: (Vec<usize>, Vec<usize>),
}

/// A Clarabel solver kept for the next problem of the same pattern ([`Lsq::solve_cached`]).
#[derive(Default)]
pub struct SolverCache {
    solver: Option<(Pattern, DefaultSolver<f64>)>,
}

/// Terms w (a . x - t)^2 summed block by block into an [`Lsq`] ([`Lsq::squares`]); the last block
/// is added when it is dropped.
pub struct Squares<'a> {
    lsq: &'a mut Lsq,
    /// The block's first variable and number of variables (the range lo..lo + m).
    lo: usize,
    m: usize,
    /// The block's rows on lo..lo + m, each scaled by sqrt(2 w) (row-major, m each).
    rows: Vec<f64>,
}

impl Squares<'_> {
    /// Adds w (a . x - t)^2.
    pub fn add(&mut self, a: &[(usize, f64)], t: f64, w: f64) {
        self.add_combination(&[(1.0, a)], t, w);
    }

    /// Adds w (a . x - t)^2 with a = sum_k c_k row_k (`rows`: (c_k, row_k)).
    pub fn add_combination(&mut self, rows: &[(f64, &[(usize, f64)])], t: f64, w: f64) {
        if w == 0.0 {
            return;
        }
        let entries = || rows.iter().flat_map(|(c, r)| r.iter().map(move |&(i, v)| (i, c * v)));
        let Some((lo, hi)) = entries()
            .fold(None, |r: Option<(usize, usize)>, (i, _)| Some(r.map_or((i, i), |(a, b)| (a.min(i), b.max(i)))))
        else {
            self.lsq.constant += w * t * t;
            return;
        };
        // A row on another range of variables starts a new block.
        if (lo, hi + 1 - lo) != (self.lo, self.m) {
            self.flush();
            (self.lo, self.m) = (lo, hi + 1 - lo);
        }
        let start = self.rows.len();
        self.rows.resize(start + self.m, 0.0);
        let row = &mut self.rows[start..];
        for (i, v) in entries() {
            row[i - lo] += v;
        }
        let lsq = &mut *self.lsq;
        for (p, &dp) in row.iter().enumerate() {
            lsq.lin[lo + p] -= 2.0 * w * t * dp;
        }
        lsq.constant += w * t * t;
        // 2 w a a^T = (sqrt(2 w) a)(sqrt(2 w) a)^T.
        let s = (2.0 * w).sqrt();
        row.iter_mut().for_each(|v| *v *= s);
    }

    /// Adds the block's R^T R to the Hessian and empties it.
    fn flush(&mut self) {
        let (n, m, lo) = (self.lsq.n, self.m, self.lo);
        if m == 0 || self.rows.is_empty() {
            return;
        }
        let k = self.rows.len() / m;
        // R^T as an m x k column-major matrix is R's row-major storage.
        let rt = nalgebra::DMatrixView::from_slice(&self.rows, m, k);
        let mut gram = nalgebra::DMatrix::<f64>::zeros(m, m);
        gram.gemm(1.0, &rt, &rt.transpose(), 0.0);
        let hess = &mut self.lsq.hess;
        for q in 0..m {
            for p in 0..m {
                hess[(lo + p) * n + lo + q] += gram[(p, q)];
            }
        }
        for p in 0..m {
            self.lsq.scale = self.lsq.scale.max(hess[(lo + p) * n + lo + p]);
        }
        self.rows.clear();
    }
}

impl Drop for Squares<'_> {
    fn drop(&mut self) {
        self.flush();
    }
}

/// A CSC matrix from (row, col, value) triplets (duplicates summed in the order given).
fn csc(m: usize, n: usize, trip: impl Iterator<Item = (usize, usize, f64)>) -> CscMatrix<f64> {
    let mut trip: Vec<(usize, usize, f64)> = trip.collect();
    // Stable: the duplicates of an entry stay in the order given.
    trip.sort_by_key(|&(i, j, _)| (j, i));
    let mut colptr = vec![0; n + 1];
    let (mut rowval, mut nzval): (Vec<usize>, Vec<f64>) =
        (Vec::with_capacity(trip.len()), Vec::with_capacity(trip.len()));
    let mut last: Option<(usize, usize)> = None;
    for (i, j, v) in trip {
        if last == Some((i, j)) {
            *nzval.last_mut().expect("an entry before") += v;
            continue;
        }
        last = Some((i, j));
        rowval.push(i);
        nzval.push(v);
        colptr[j + 1] += 1;
    }
    for j in 0..n {
        colptr[j + 1] += colptr[j];
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}
