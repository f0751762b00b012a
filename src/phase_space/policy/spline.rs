//! The splines f_i(q'_1), i = 2..n (eqs. 5-8): one polynomial of degree p^o per segment between
//! cut points, for each transformed coordinate after the first.
//!
//! Decision (docs/psm.md, "Spline basis"): each piece is written in the scaled local variable
//! `u = (x - P_r) / h_r`, `h_r = P_{r+1} - P_r`, instead of the raw powers of q'_1 of eq. 8. The
//! function space is the same (degree-p^o polynomials per segment); the coefficients are better
//! conditioned. Derivatives with respect to q'_1: `df/dx = (df/du) / h`, `d2f/dx2 = (d2f/du2) / h^2`.
use serde::{Deserialize, Serialize};

use super::phase::segment;

/// The splines of one sub-movement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Splines {
    /// Cut points (s).
    pub cuts: Vec<f64>,
    /// p^o.
    pub degree: usize,
    /// Number of functions (n - 1).
    pub functions: usize,
    /// Coefficients, index [`Splines::index`] ((s - 1) x (n - 1) x (p^o + 1)).
    pub coef: Vec<f64>,
}

impl Splines {
    /// All-zero splines.
    pub fn zeros(cuts: Vec<f64>, degree: usize, functions: usize) -> Splines {
        let n = (cuts.len() - 1) * functions * (degree + 1);
        Splines { cuts, degree, functions, coef: vec![0.0; n] }
    }

    /// Number of coefficients.
    pub fn nvars(&self) -> usize {
        self.coef.len()
    }

    /// Index of coefficient `d` of function `i` (0-based: f_{i+2}) on segment `r`.
    pub fn index(&self, r: usize, i: usize, d: usize) -> usize {
        (r * self.functions + i) * (self.degree + 1) + d
    }

    /// The weights of f_i^(deriv)(x) on the coefficients of its segment: (segment, weights for
    /// d = 0..=p^o). deriv in 0..=p^o (the smoothing terms use 3). x must lie within the cut points (the learner's samples do).
    pub fn basis(&self, x: f64, deriv: usize) -> (usize, Vec<f64>) {
        let r = segment(&self.cuts, x);
        (
            r,
            local_basis(
                self.degree,
                self.cuts[r + 1] - self.cuts[r],
                (x - self.cuts[r]) / (self.cuts[r + 1] - self.cuts[r]),
                deriv,
            ),
        )
    }

    /// f_i, f_i', f_i'' at x (i 0-based). Outside the cut points the splines continue as
    /// straight lines (value and slope of the end they leave, f'' = 0): a degree-p^o piece
    /// extrapolated runs away within a fraction of a segment, and a controller handed over just
    /// before a sub-movement's first cut point, or past its last, must see a sane path.
    pub fn eval(&self, i: usize, x: f64) -> [f64; 3] {
        let (first, last) = (self.cuts[0], self.cuts[self.cuts.len() - 1]);
        let end = if x < first {
            Some((0, first))
        } else if x > last {
            Some((self.cuts.len() - 2, last))
        } else {
            None
        };
        match end {
            Some((r, p)) => {
                let [f, df, _] = self.eval_on(r, i, p);
                [f + df * (x - p), df, 0.0]
            }
            None => self.eval_on(segment(&self.cuts, x), i, x),
        }
    }

    /// f_i, f_i', f_i'' at x with the polynomial of segment r (for continuity checks at a cut).
    pub fn eval_on(&self, r: usize, i: usize, x: f64) -> [f64; 3] {
        let h = self.cuts[r + 1] - self.cuts[r];
        let u = (x - self.cuts[r]) / h;
        let a = &self.coef[self.index(r, i, 0)..=self.index(r, i, self.degree)];
        // Horner for the value and both derivatives in u.
        let (mut f, mut df, mut ddf) = (0.0, 0.0, 0.0);
        for d in (0..=self.degree).rev() {
            ddf = ddf * u + 2.0 * df;
            df = df * u + f;
            f = f * u + a[d];
        }
        [f, df / h, ddf / (h * h)]
    }
}

/// Weights of the `deriv`-th derivative (with respect to x) of sum_d a_d u^d at u, for segment
/// length h.
pub fn local_basis(degree: usize, h: f64, u: f64, deriv: usize) -> Vec<f64> {
    (0..=degree)
        .map(|d| {
            if d < deriv {
                return 0.0;
            }
            let falling: f64 = (0..deriv).map(|k| (d - k) as f64).product();
            falling * u.powi((d - deriv) as i32) / h.powi(deriv as i32)
        })
        .collect()
}
