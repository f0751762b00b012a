//! Phase space transition functions (eq. 3) and their energy (eq. 10).
//!
//! Decision (docs/psm.md, "PSTF form"): the PSTF of segment j is `qdd'_1 = k_j q'_1 + c_j`, a
//! function of position. Eq. 3 prints `k_j qd'_1 + c_j`, but eq. 10's energy
//! `h = 1/2 k (q'_1^2 - P_j^2) + c (q'_1 - P_j)` is the integral over q'_1 of `k q'_1 + c`, and
//! only that reading makes E_1 linear in (k, c), C1 quadratic and eqs. 22-23 linear, as the paper
//! relies on. Then E_1(q'_1) = 1/2 qd'_1^2 along the motion:
//! `E_1(x) = E_1(P_j) + 1/2 k_j (x^2 - P_j^2) + c_j (x - P_j)`, `E_1(P_1) = 1/2 Qd'_{11}^2`.
//!
//! With [`ArrivalShape::MinimumJerk`] the last segment's k multiplies `phi(x) = (x / P_L)^(1/3)`
//! instead of x (docs/psm.md, "Arrival shape"): `qdd'_1 = k phi(x) + c`, and its energy term
//! `k (F(x) - F(P_L))`, `F(x) = -3/4 |P_L| |x / P_L|^(4/3)`. phi(0) = 0 as x is there, so the
//! arrival row (`c = 0`) reads as the linear form's.
//!
//! With [`DepartureShape::MinimumJerk`] a sub-movement's first segment is `k psi(x) + c`,
//! `psi = ((x - P'_1) / u)^(1/3)`, `u = P'_2 - P'_1` (docs/psm.md, "Departure shape"), its energy
//! term `k 3/4 u |psi(x)|^4`; psi(P'_1) = 0, so the departure row reads `c >= 0`.
use serde::{Deserialize, Serialize};

use super::phase::segment;
use crate::phase_space::config::{ArrivalShape, DepartureShape, Shapes};

/// The PSTFs of one sub-movement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pstf {
    /// Cut points P'_{r1} (s), strictly increasing, the last = 0 (the goal).
    pub cuts: Vec<f64>,
    /// k_j (s - 1) [1/s^2].
    pub k: Vec<f64>,
    /// c_j (s - 1) [rad/s^2].
    pub c: Vec<f64>,
    /// E_1 at the first cut point: 1/2 qd'_1^2 at the start [rad^2/s^2].
    pub e0: f64,
    /// The last segment's shape (the linear one for policy files without it).
    #[serde(default = "ArrivalShape::written_before")]
    pub arrival: ArrivalShape,
    /// The first segment's shape (the linear one for policy files without it).
    #[serde(default)]
    pub departure: DepartureShape,
}

impl Pstf {
    /// Number of (k, c) variables: 2 (s - 1), ordered k_0, c_0, k_1, c_1, ...
    pub fn nvars(cuts: usize) -> usize {
        2 * (cuts - 1)
    }

    /// The flat PSTF of `cuts`: k = c = 0, so E_1 = e0 everywhere (a start before any fit).
    pub fn flat(cuts: Vec<f64>, shapes: Shapes, e0: f64) -> Pstf {
        let n = Pstf::nvars(cuts.len()) / 2;
        Pstf { cuts, k: vec![0.0; n], c: vec![0.0; n], e0, arrival: shapes.arrival, departure: shapes.departure }
    }

    /// The shapes of its first and last segments.
    pub fn shapes(&self) -> Shapes {
        Shapes { departure: self.departure, arrival: self.arrival }
    }

    /// The (k, c) vector.
    pub fn params(&self) -> Vec<f64> {
        self.k.iter().zip(&self.c).flat_map(|(k, c)| [*k, *c]).collect()
    }

    /// From a (k, c) vector.
    pub fn from_params(cuts: Vec<f64>, shapes: Shapes, e0: f64, x: &[f64]) -> Pstf {
        Pstf {
            k: x.iter().step_by(2).copied().collect(),
            c: x.iter().skip(1).step_by(2).copied().collect(),
            cuts,
            e0,
            arrival: shapes.arrival,
            departure: shapes.departure,
        }
    }

    /// qdd'_1 at phase x (eq. 3, forward branch).
    pub fn accel(&self, x: f64) -> f64 {
        self.accel_on(segment(&self.cuts, x), x)
    }

    /// qdd'_1 at x by segment r's law (at a cut point, either side's value).
    pub fn accel_on(&self, r: usize, x: f64) -> f64 {
        let ([bk, bc], _) = basis_on(&self.cuts, self.shapes(), r, x);
        self.k[r] * bk + self.c[r] * bc
    }

    /// d qdd'_1 / d q'_1 at phase x [1/s^2]: the phase jerk is this times qd'_1.
    pub fn accel_slope(&self, x: f64) -> f64 {
        let (r, _, [dk, dc]) = basis(&self.cuts, self.shapes(), x);
        self.k[r] * dk + self.c[r] * dc
    }

    /// E_1(x) (eq. 10).
    /// [`energy_form`]'s sum applied to (k, c) without building the form: the controller calls
    /// this every step and allocates nothing.
    pub fn energy(&self, x: f64) -> f64 {
        energy_terms(&self.cuts, self.shapes(), x).fold(self.e0, |e, (t, wk, wc)| e + (self.k[t] * wk + self.c[t] * wc))
    }

    /// The learned phase portrait: qd'_1 = sqrt(2 E_1(x)) (0 where E_1 <= 0).
    pub fn velocity(&self, x: f64) -> f64 {
        (2.0 * self.energy(x)).max(0.0).sqrt()
    }

    /// The time the portrait takes from phase `a` to `b` [s], `integral dx / qd'_1(x)` (midpoint
    /// rule, 2,000 steps; the speed floored at 1e-9 rad/s).
    pub fn time_between(&self, a: f64, b: f64) -> f64 {
        let n = 2000;
        let h = (b - a) / n as f64;
        (0..n).map(|i| h / self.velocity(a + (i as f64 + 0.5) * h).max(1e-9)).sum()
    }
}

/// E_1(x) as a linear form in the (k, c) vector: (sparse coefficients, constant).
pub fn energy_form(cuts: &[f64], shapes: Shapes, e0: f64, x: f64) -> (Vec<(usize, f64)>, f64) {
    (energy_terms(cuts, shapes, x).flat_map(|(t, wk, wc)| [(2 * t, wk), (2 * t + 1, wc)]).collect(), e0)
}

/// qdd'_1 at x as a linear form in (k, c): (x's segment r, the weights of (k_r, c_r), and of their
/// slopes d/dx). `[x, 1]` and `[1, 0]` but on a minimum-jerk last or first segment, where k's is
/// phi(x) or psi(x).
pub fn basis(cuts: &[f64], shapes: Shapes, x: f64) -> (usize, [f64; 2], [f64; 2]) {
    let r = segment(cuts, x);
    let (b, d) = basis_on(cuts, shapes, r, x);
    (r, b, d)
}

/// [`basis`] on segment r (a cut point's value on either side).
pub fn basis_on(cuts: &[f64], shapes: Shapes, r: usize, x: f64) -> ([f64; 2], [f64; 2]) {
    match shape_of(cuts, shapes, r) {
        // phi = cbrt(x / P_L) = cbrt(-x / u); phi' = -1 / (3 u) |x / u|^(-2/3) (unbounded at the
        // goal, where the phase speed, which the jerk is this times, vanishes as |x|^(2/3)).
        Segment::Arrival(u) => {
            let s = -x / u;
            let slope = -1.0 / (3.0 * u * s.abs().powf(2.0 / 3.0).max(f64::MIN_POSITIVE));
            ([s.cbrt(), 1.0], [slope, 0.0])
        }
        // psi = cbrt((x - P'_1) / u); psi' = 1 / (3 u) |(x - P'_1) / u|^(-2/3) (unbounded at the
        // start).
        Segment::Departure(p0, u) => {
            let s = (x - p0) / u;
            let slope = 1.0 / (3.0 * u * s.abs().powf(2.0 / 3.0).max(f64::MIN_POSITIVE));
            ([s.cbrt(), 1.0], [slope, 0.0])
        }
        Segment::Linear => ([x, 1.0], [1.0, 0.0]),
    }
}

/// The law of one segment: k multiplies x, or a minimum-jerk end's phi or psi.
enum Segment {
    Linear,
    /// The last segment's, arriving at 0 from P_L = -u.
    Arrival(f64),
    /// The first segment's, leaving P'_1 (the first field) over u = P'_2 - P'_1.
    Departure(f64, f64),
}

/// Segment r's law: a minimum-jerk last segment (its goal the cut point 0), a minimum-jerk first
/// one (where it is not also the last), else linear.
fn shape_of(cuts: &[f64], shapes: Shapes, r: usize) -> Segment {
    let last = cuts.len() - 2;
    if shapes.arrival == ArrivalShape::MinimumJerk && r == last && cuts[last] < 0.0 {
        Segment::Arrival(-cuts[last])
    } else if shapes.departure == DepartureShape::MinimumJerk && r == 0 && r < last && cuts[1] > cuts[0] {
        Segment::Departure(cuts[0], cuts[1] - cuts[0])
    } else {
        Segment::Linear
    }
}

/// Eq. 10 integrated segment by segment up to x: for each segment t over [a, b] =
/// [P_t, min(P_{t+1}, x)], `(t, the integral of k's basis, of c's)`: `(b^2 - a^2) / 2` (or
/// F(b) - F(a) on a minimum-jerk last segment) and `b - a`.
fn energy_terms(cuts: &[f64], shapes: Shapes, x: f64) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
    let r = segment(cuts, x);
    (0..=r).map(move |t| {
        let (a, b) = (cuts[t], if t < r { cuts[t + 1] } else { x });
        let wk = match shape_of(cuts, shapes, t) {
            Segment::Arrival(u) => {
                let f = |x: f64| -0.75 * u * (x / u).abs().powf(4.0 / 3.0);
                f(b) - f(a)
            }
            Segment::Departure(p0, u) => {
                let f = |x: f64| 0.75 * u * ((x - p0) / u).abs().powf(4.0 / 3.0);
                f(b) - f(a)
            }
            Segment::Linear => 0.5 * (b * b - a * a),
        };
        (t, wk, b - a)
    })
}
