//! Solving an [`Lsq`] on Clarabel: the preconditioned problem, a solver kept between problems of
//! one sparsity pattern, constraints imposed lazily, and the families behind an infeasibility.
use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SupportedConeT, ZeroConeT};
use rayon::prelude::*;
use serde::Serialize;

use super::{Constraint, Family, Lsq, SolveStatus};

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
        self.solve_lazily_unless(ridge, skip, start, &|| false).expect("never stopped")
    }

    /// As [`Lsq::solve_lazily`], given up (`None`) before a round when `stop` says so.
    fn solve_lazily_unless(
        &self,
        ridge: f64,
        skip: &[Family],
        start: &[usize],
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<Solution> {
        let mut keep = vec![false; self.le.len()];
        for &k in start {
            keep[k] = true;
        }
        let mut spent = 0.0;
        let mut iterations = 0;
        for _ in 0..LAZY_ROUNDS {
            if stop() {
                return None;
            }
            let out = self.solve_in(ridge, skip, Some(&keep), DEFAULT_MAX_ITER, &mut SolverCache::default());
            spent += out.solve_s;
            iterations += out.iterations;
            if out.status.is_infeasible() {
                return Some(Solution { solve_s: spent, iterations, ..out });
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
                return Some(Solution { solve_s: spent, iterations, ..out });
            }
        }
        if stop() {
            return None;
        }
        let out = self.solve_without(ridge, skip);
        Some(Solution { solve_s: spent + out.solve_s, iterations: iterations + out.iterations, ..out })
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
        let imposed_le = |k: usize, c: &Constraint| !skip.contains(&c.2) && keep.is_none_or(|keep| keep[k]);
        let sc = self.scaled(ridge, skip, &imposed_le);
        let pattern = Pattern {
            size: sc.size,
            tol_feas: self.feasibility_tol,
            max_iter,
            ldl: self.ldl,
            p: (sc.p.colptr.clone(), sc.p.rowval.clone()),
            a: (sc.a.colptr.clone(), sc.a.rowval.clone()),
        };
        let Some(solver) = cache.solver_for(pattern, &sc) else {
            return Solution {
                status: SolveStatus::SetupError,
                ok: false,
                relaxed_from: None,
                iterations: 0,
                solve_s: 0.0,
                x: vec![0.0; self.n],
                certificate: Vec::new(),
                objective: f64::NAN,
                size: sc.size,
            };
        };
        solver.solve();
        let status = SolveStatus::from_clarabel(solver.solution.status);
        let x: Vec<f64> = solver.solution.x.iter().zip(&sc.dscale).map(|(y, d)| y * d).collect();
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
            size: sc.size,
        }
    }

    /// The problem as Clarabel sees it: the variables scaled by the inverse square root of the
    /// Hessian's diagonal (x = D y: the scaled Hessian has a unit diagonal; its minimiser does not
    /// change under this change of variables) and every imposed constraint row to unit length.
    fn scaled(&self, ridge: f64, skip: &[Family], imposed_le: &dyn Fn(usize, &Constraint) -> bool) -> Scaled {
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
        Scaled { p, lin, a, b, dscale, size: (n, eq.len(), le.len()) }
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
    ///
    /// `stop` is asked before each solve: once it says so, the diagnosis is given up and the
    /// result is empty (a caller whose error will not be reported).
    pub fn diagnose(&self, ridge: f64, infeasible: &Solution, stop: &(dyn Fn() -> bool + Sync)) -> Vec<Family> {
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
            families
                .par_iter()
                .copied()
                .filter(|f| self.solve_lazily_unless(ridge, &[*f], &support, stop).is_some_and(|s| s.ok))
                .collect()
        };
        let first = alone(&in_certificate);
        if stop() {
            return Vec::new();
        }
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

/// A problem as Clarabel sees it ([`Lsq::scaled`]): min 1/2 y^T P y + lin . y s.t. A y + s = b,
/// s in the zero cone (the equalities) then the nonnegative cone (the inequalities), x = D y.
struct Scaled {
    p: CscMatrix<f64>,
    lin: Vec<f64>,
    a: CscMatrix<f64>,
    b: Vec<f64>,
    /// D's diagonal.
    dscale: Vec<f64>,
    /// Variables, equality rows, inequality rows.
    size: (usize, usize, usize),
}

/// A Clarabel solver kept for the next problem of the same pattern ([`Lsq::solve_cached`]).
#[derive(Default)]
pub struct SolverCache {
    solver: Option<(Pattern, DefaultSolver<f64>)>,
}

impl SolverCache {
    /// A solver for the problem `sc` of `pattern`: the kept one with its values updated when the
    /// pattern is the same, else a new one (none when Clarabel rejects the problem).
    fn solver_for(&mut self, pattern: Pattern, sc: &Scaled) -> Option<&mut DefaultSolver<f64>> {
        let reuse = matches!(&self.solver, Some((kept, solver)) if *kept == pattern && solver.is_data_update_allowed());
        if reuse {
            let (_, solver) = self.solver.as_mut().expect("matched above");
            let updated = solver
                .update_P(&sc.p.nzval)
                .and_then(|_| solver.update_q(&sc.lin))
                .and_then(|_| solver.update_A(&sc.a.nzval))
                .and_then(|_| solver.update_b(&sc.b));
            if updated.is_err() {
                self.solver = None;
            }
        }
        if self.solver.as_ref().is_none_or(|(kept, _)| *kept != pattern) {
            let (_, eq, le) = sc.size;
            let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
            if eq > 0 {
                cones.push(ZeroConeT(eq));
            }
            if le > 0 {
                cones.push(NonnegativeConeT(le));
            }
            // Clarabel's own Ruiz equilibration is off: on top of the scaling of `Lsq::scaled` it
            // made the spline problems fail with NumericalError (docs/psm.md, section 7). Presolve
            // (it drops rows with infinite right-hand sides, which these problems do not have) is
            // off so that the solver can be kept for the next problem.
            let mut sb = DefaultSettingsBuilder::default();
            sb.verbose(false)
                .max_iter(pattern.max_iter)
                .equilibrate_enable(false)
                .presolve_enable(false)
                .tol_feas(pattern.tol_feas)
                .direct_solve_method(pattern.ldl.clarabel_name().to_string());
            let settings = sb.build().expect("valid settings");
            self.solver = DefaultSolver::new(&sc.p, &sc.lin, &sc.a, &sc.b, &cones, settings).ok().map(|s| (pattern, s));
        }
        self.solver.as_mut().map(|(_, s)| s)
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
