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
mod solve;
mod status;

pub use solve::{
    Ldl, Solution, SolverCache, CERTIFICATE_SHARE, DEFAULT_FEASIBILITY_TOL, DEFAULT_MAX_ITER, LAZY_ROUNDS,
    LAZY_START_SHARE, LAZY_VIOLATION,
};
pub use status::{Family, SolveStatus};

/// A sparse row: (variable index, coefficient).
pub type Row = Vec<(usize, f64)>;

/// A constraint: its row, right-hand side and family.
pub type Constraint = (Row, f64, Family);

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
    pub eq: Vec<Constraint>,
    /// Inequalities row . x <= rhs.
    pub le: Vec<Constraint>,
    /// Clarabel's feasibility tolerance `tol_feas` for this problem (relative, on the scaled
    /// rows); [`DEFAULT_FEASIBILITY_TOL`] unless the problem's builder sets another.
    pub feasibility_tol: f64,
    /// Clarabel's LDL^T backend for the KKT systems.
    pub ldl: Ldl,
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
