//! The DMP baseline: one discrete Dynamic Movement Primitive per joint, learned from the rows of
//! Q, exactly as the paper does (Ijspeert, Nakanishi, Hoffmann, Pastor, Schaal, *Neural Comput.*
//! 25, 2013, eqs. 2.1-2.3, with Pastor et al. 2009's start and goal handling):
//!
//! ```text
//! tau zd = alpha_y (beta_y (g - y) - z) + s f(x)      tau yd = z      tau xd = -alpha_x x
//! f(x)   = sum_i psi_i(x) w_i / sum_i psi_i(x) * x,   psi_i(x) = exp(-h_i (x - c_i)^2)
//! ```
//!
//! Defaults as the best-kept public implementation: alpha_y = 25, beta_y = alpha_y / 4,
//! alpha_x = ln(100) (so x(tau) = 0.01), centres at equally spaced times, widths such that
//! neighbouring basis functions cross at 0.8, weights by ridge least squares over all basis
//! functions at once, tau = the demonstration's duration, start at its start position and
//! velocity.
//!
//! Decision (docs/dmp.md): the forcing term is **not** scaled, s = 1 (`scaled: false`). Ijspeert
//! 2013 scales it by (g - y0); a UI-PRMD repetition (a raise and a lower) returns to its start, so
//! g - y0 is near 0 for every joint and the scaled form divides the target by nearly nothing.
//! `scaled: true` gives Ijspeert's form. Integration: RK4 on (y, z) with x(t) = exp(-alpha_x t /
//! tau) evaluated exactly at every stage, so the forcing term is never read a step early.
//!
//! Decision: a sigmoid gate switches the forcing term off after tau (`gating`). Past tau the
//! normalised basis leaves the last kernel in charge, whose weight no sample constrains; on the
//! 7.2 s synthetic pouring it drove the reference 2.4 rad away from the goal and into the joint
//! limits. With the gate (and ridge 1e-6) the deviation after tau is what the velocity at tau
//! gives.
//!
//! Speed (figures in results/benchmarks.md): the phase and the 50 basis activations are
//! shared by all joints and evaluated once per RK4 stage time; their exps by a vectorised kernel
//! ([`exp`], within 2 ulp of libm, the same bits on every x86_64) and only where above its floor;
//! the gated forcing is skipped once it is below 1e-16 rad. The rollout agrees with a plain
//! transcription of the equations to 1e-12 rad (tests/dmp.rs).
use serde::{Deserialize, Serialize};

use crate::demo::filter::gradient;

mod exp;

/// DMP settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DmpConfig {
    /// Basis functions per joint.
    pub basis: usize,
    /// alpha_y [1] (the time constant is tau).
    pub alpha_y: f64,
    /// beta_y [1].
    pub beta_y: f64,
    /// alpha_x of the canonical system.
    pub alpha_x: f64,
    /// Scale the forcing term by (g - y0) (Ijspeert 2013) or not.
    pub scaled: bool,
    /// Ridge of the weight regression, relative to the largest diagonal of Phi^T Phi.
    pub ridge: f64,
    /// Gate the forcing term off after tau with a sigmoid 1 / (1 + exp(50 (t / tau - 1.05)))
    /// (0.92 at tau, below 1e-3 from 1.2 tau), as dmpbbo's sigmoid gating system does.
    pub gating: bool,
}

impl Default for DmpConfig {
    fn default() -> Self {
        DmpConfig {
            basis: 50,
            alpha_y: 25.0,
            beta_y: 25.0 / 4.0,
            alpha_x: 100f64.ln(),
            scaled: false,
            ridge: 1e-6,
            gating: true,
        }
    }
}

/// A learned DMP for every joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dmp {
    /// Settings.
    pub config: DmpConfig,
    /// tau: the demonstration's duration [s].
    pub tau: f64,
    /// Start y0 of each joint [rad].
    pub y0: Vec<f64>,
    /// Start velocity of each joint [rad/s].
    pub yd0: Vec<f64>,
    /// Goal g of each joint [rad].
    pub goal: Vec<f64>,
    /// Centres c_i in x.
    pub centres: Vec<f64>,
    /// Widths h_i.
    pub widths: Vec<f64>,
    /// Weights w_i, one row per joint.
    pub weights: Vec<Vec<f64>>,
}

/// A DMP's reference trajectory: samples at `t`, each of `n` joints, stored flat (sample-major).
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// Joints per sample.
    pub n: usize,
    /// Time [s].
    pub t: Vec<f64>,
    /// Positions [rad], `n` per sample ([`Trajectory::y`]).
    pub y_flat: Vec<f64>,
    /// Velocities [rad/s], `n` per sample.
    pub yd_flat: Vec<f64>,
    /// Accelerations [rad/s^2], `n` per sample.
    pub ydd_flat: Vec<f64>,
}

impl Trajectory {
    fn with_capacity(n: usize, samples: usize) -> Self {
        Trajectory {
            n,
            t: Vec::with_capacity(samples),
            y_flat: Vec::with_capacity(n * samples),
            yd_flat: Vec::with_capacity(n * samples),
            ydd_flat: Vec::with_capacity(n * samples),
        }
    }

    /// Positions of sample k [rad].
    pub fn y(&self, k: usize) -> &[f64] {
        &self.y_flat[k * self.n..(k + 1) * self.n]
    }

    /// Velocities of sample k [rad/s].
    pub fn yd(&self, k: usize) -> &[f64] {
        &self.yd_flat[k * self.n..(k + 1) * self.n]
    }

    /// Accelerations of sample k [rad/s^2].
    pub fn ydd(&self, k: usize) -> &[f64] {
        &self.ydd_flat[k * self.n..(k + 1) * self.n]
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

impl Dmp {
    /// Learns one DMP per joint from samples `q` (rows: frames) at times `t`.
    pub fn fit(t: &[f64], q: &[Vec<f64>], config: DmpConfig) -> Dmp {
        let n = q[0].len();
        let m = q.len();
        let tau = t[m - 1] - t[0];
        let ts: Vec<f64> = t.iter().map(|v| v - t[0]).collect();
        let (cx, hx) = basis(&config);
        let xs: Vec<f64> = ts.iter().map(|&tt| (-config.alpha_x * tt / tau).exp()).collect();
        // Phi (frames x basis, flat): the normalised activations times x, shared by every joint.
        let k = cx.len();
        let mut phi = vec![0.0; m * k];
        for (l, &x) in xs.iter().enumerate() {
            activations_into(&cx, &hx, x, &mut phi[l * k..(l + 1) * k]);
        }
        let row = |l: usize| &phi[l * k..(l + 1) * k];
        // Phi^T Phi, its upper triangle summed over the frames in order and mirrored (the same
        // bits as the full double loop, half the work).
        let mut ata = nalgebra::DMatrix::<f64>::zeros(k, k);
        for l in 0..m {
            let r = row(l);
            for j in 0..k {
                let col = &mut ata.as_mut_slice()[j * k..j * k + j + 1];
                for (a, ri) in col.iter_mut().zip(r) {
                    *a += ri * r[j];
                }
            }
        }
        for j in 0..k {
            for i in j + 1..k {
                ata[(i, j)] = ata[(j, i)];
            }
        }
        let scale = (0..k).map(|i| ata[(i, i)]).fold(0.0f64, f64::max);
        for i in 0..k {
            ata[(i, i)] += config.ridge * scale.max(1e-300);
        }
        let chol = ata.cholesky().expect("ridge makes Phi^T Phi positive definite");
        let (mut y0, mut yd0, mut goal, mut weights) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for j in 0..n {
            let y: Vec<f64> = q.iter().map(|r| r[j]).collect();
            let yd = gradient(&y, &ts);
            let ydd = gradient(&yd, &ts);
            let (s, g) = (scale_of(&config, y[0], y[m - 1]), y[m - 1]);
            let target: Vec<f64> = (0..m)
                .map(|l| {
                    (tau * tau * ydd[l] - config.alpha_y * (config.beta_y * (g - y[l]) - tau * yd[l]))
                        / (s * gate(&config, ts[l], tau))
                })
                .collect();
            let atb = nalgebra::DVector::from_fn(k, |i, _| (0..m).map(|l| row(l)[i] * target[l]).sum::<f64>());
            weights.push(chol.solve(&atb).iter().copied().collect());
            y0.push(y[0]);
            yd0.push(yd[0]);
            goal.push(g);
        }
        Dmp { config, tau, y0, yd0, goal, centres: cx, widths: hx, weights }
    }

    /// The forcing term of joint j at phase x.
    pub fn forcing(&self, j: usize, x: f64) -> f64 {
        let mut a = vec![0.0; self.centres.len()];
        activations_into(&self.centres, &self.widths, x, &mut a);
        dot(&a, &self.weights[j])
    }

    /// Integrates the DMP from `y0`, `yd0` towards `goal` (each per joint; the learned ones by
    /// default) with duration `tau`, for `t_end` seconds at step `dt`: RK4 on (y, z). The phase
    /// x(t) = exp(-alpha_x t / tau) is exact at every stage, and the basis activations are
    /// evaluated once per stage time for all joints (the forcing depends on time alone); nothing
    /// is allocated per step.
    pub fn rollout(&self, y0: &[f64], yd0: &[f64], goal: &[f64], tau: f64, dt: f64, t_end: f64) -> Trajectory {
        let n = y0.len();
        let c = &self.config;
        let steps = (t_end / dt).round() as usize;
        let mut out = Trajectory::with_capacity(n, steps + 1);
        let mut y = y0.to_vec();
        let mut z: Vec<f64> = yd0.iter().map(|v| v * tau).collect();
        let s: Vec<f64> = (0..n).map(|j| scale_of(c, y0[j], goal[j])).collect();
        let k = self.centres.len();
        let mut a = vec![0.0; k];
        // The weights in blocks of LANES joints, basis-major within a block (padded with zeros),
        // so that a block's sums over the basis stay in registers and run side by side.
        let blocks = n.div_ceil(LANES);
        let mut w = vec![0.0; blocks * k * LANES];
        for (j, wj) in self.weights.iter().enumerate() {
            for (i, wji) in wj.iter().enumerate() {
                w[((j / LANES) * k + i) * LANES + j % LANES] = *wji;
            }
        }
        // The largest |s_j w_ji|: with the activations times x summing to x <= 1, it bounds every
        // |s_j f_j|, and so the gated forcing by gate(t) times it.
        let bound =
            self.weights.iter().zip(&s).flat_map(|(wj, sj)| wj.iter().map(move |v| (v * sj).abs())).fold(0.0, f64::max);
        // s_j gate(t) f_j(x(t)) of every joint at a stage time.
        let mut forcing_at = |tt: f64, f: &mut [f64]| {
            let g = gate(c, tt, tau);
            if g * bound < NEGLIGIBLE_FORCING {
                f.iter_mut().for_each(|v| *v = 0.0);
                return;
            }
            activations_into(&self.centres, &self.widths, (-c.alpha_x * tt / tau).exp(), &mut a);
            for (b, fb) in f.chunks_mut(LANES).enumerate() {
                let mut acc = [0.0; LANES];
                for (ai, wi) in a.iter().zip(w[b * k * LANES..(b + 1) * k * LANES].chunks_exact(LANES)) {
                    for (v, wij) in acc.iter_mut().zip(wi) {
                        *v += ai * wij;
                    }
                }
                for (l, fj) in fb.iter_mut().enumerate() {
                    *fj = s[b * LANES + l] * g * acc[l];
                }
            }
        };
        // dz/dt and dy/dt of joint j given its forcing.
        let deriv = |j: usize, f: f64, y: f64, z: f64| -> (f64, f64) {
            ((c.alpha_y * (c.beta_y * (goal[j] - y) - z) + f) / tau, z / tau)
        };
        let (mut f0, mut fh, mut f1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        // The last stage time of a step is often, to the bit, the next step's first: then its
        // forcing is reused (the same bits as evaluating it again).
        let mut f1_at = f64::NAN;
        for k in 0..=steps {
            let tt = k as f64 * dt;
            if tt == f1_at {
                std::mem::swap(&mut f0, &mut f1);
            } else {
                forcing_at(tt, &mut f0);
            }
            out.t.push(tt);
            out.y_flat.extend_from_slice(&y);
            out.yd_flat.extend(z.iter().map(|v| v / tau));
            out.ydd_flat.extend((0..n).map(|j| deriv(j, f0[j], y[j], z[j]).0 / tau));
            if k == steps {
                break;
            }
            forcing_at(tt + dt / 2.0, &mut fh);
            f1_at = tt + dt;
            forcing_at(f1_at, &mut f1);
            for j in 0..n {
                let (z1, y1) = deriv(j, f0[j], y[j], z[j]);
                let (z2, y2) = deriv(j, fh[j], y[j] + y1 * dt / 2.0, z[j] + z1 * dt / 2.0);
                let (z3, y3) = deriv(j, fh[j], y[j] + y2 * dt / 2.0, z[j] + z2 * dt / 2.0);
                let (z4, y4) = deriv(j, f1[j], y[j] + y3 * dt, z[j] + z3 * dt);
                y[j] += dt / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4);
                z[j] += dt / 6.0 * (z1 + 2.0 * z2 + 2.0 * z3 + z4);
            }
        }
        out
    }

    /// The learned reproduction: from the demonstration's start and velocity to its goal, tau
    /// its duration.
    pub fn reproduce(&self, dt: f64, t_end: f64) -> Trajectory {
        self.rollout(&self.y0, &self.yd0, &self.goal, self.tau, dt, t_end)
    }
}

/// The sigmoid gate of the forcing term at time t (1 when gating is off).
fn gate(c: &DmpConfig, t: f64, tau: f64) -> f64 {
    if c.gating {
        1.0 / (1.0 + (50.0 * (t / tau - 1.05)).exp())
    } else {
        1.0
    }
}

fn scale_of(c: &DmpConfig, y0: f64, g: f64) -> f64 {
    if c.scaled && (g - y0).abs() > 1e-9 {
        g - y0
    } else {
        1.0
    }
}

/// Centres at equally spaced times over [0, tau] (in x, which depends on t / tau only), widths
/// so that neighbours cross at 0.8.
fn basis(c: &DmpConfig) -> (Vec<f64>, Vec<f64>) {
    let k = c.basis.max(2);
    let cx: Vec<f64> = (0..k).map(|i| (-c.alpha_x * (i as f64 / (k - 1) as f64)).exp()).collect();
    let mut hx: Vec<f64> = cx.windows(2).map(|w| -(0.8f64.ln()) / (w[1] - w[0]).powi(2)).collect();
    hx.push(*hx.last().expect("k >= 2"));
    (cx, hx)
}

/// Joints whose forcing sums run side by side in the rollout (registers of one block).
const LANES: usize = 8;

/// A gated forcing term bounded by this [rad] is taken as 0 and the basis is not evaluated: it
/// acts as a goal offset of at most 1e-16 / (alpha_y beta_y) rad (6e-19 rad with the defaults),
/// far below the 1e-12 the rollout is held to (tests/dmp.rs, against a plain transcription). The
/// gate falls below it about 1.9 tau after the start, so the settling after tau runs without it.
const NEGLIGIBLE_FORCING: f64 = 1e-16;

/// The normalised basis activations times x at phase x, psi_i(x) / sum_k psi_k(x) * x, into `out`.
/// exp is evaluated only over the run of exponents above the vectorised exp's floor (the
/// exponent -h_i (x - c_i)^2 is unimodal over the sorted centres, so the run is contiguous;
/// outside it the activation is 0 either way).
fn activations_into(cx: &[f64], hx: &[f64], x: f64, out: &mut [f64]) {
    for ((o, c), h) in out.iter_mut().zip(cx).zip(hx) {
        *o = -h * (x - c).powi(2);
    }
    let lo = out.iter().position(|e| *e >= exp::LOW).unwrap_or(out.len());
    let hi = out.iter().rposition(|e| *e >= exp::LOW).map_or(lo, |i| i + 1);
    out[..lo].iter_mut().for_each(|v| *v = 0.0);
    out[hi..].iter_mut().for_each(|v| *v = 0.0);
    exp::exp_nonpositive(&mut out[lo..hi]);
    let sum: f64 = out.iter().sum::<f64>().max(1e-300);
    for o in out.iter_mut() {
        *o = *o / sum * x;
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, w)| p * w).sum()
}
