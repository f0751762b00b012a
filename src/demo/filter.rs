//! Zero-phase low-pass filtering of marker trajectories and differentiation.
//!
//! The usual choice for human motion capture (Winter, *Biomechanics and Motor Control of Human
//! Movement*, 4th ed., sec. 2.2): a Butterworth low-pass, here 4th order at 6 Hz by default, run
//! forward and backward so that it shifts nothing in time. Run twice, its gain is
//! `|H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2N))`: 1/2 at the cutoff.
//! Built as cascaded second-order sections (bilinear transform with pre-warping); the ends are
//! padded by odd reflection (as `scipy.signal.filtfilt`) and each pass starts in the steady
//! state of the ramp at its start, so that constants and straight lines pass unchanged.
use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// A zero-phase Butterworth low-pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LowPass {
    /// Filter order of one pass (even: 2, 4, 6, ...). The forward-backward run doubles it.
    pub order: usize,
    /// Cutoff frequency of one pass [Hz].
    pub cutoff_hz: f64,
}

impl Default for LowPass {
    fn default() -> Self {
        LowPass { order: 4, cutoff_hz: 6.0 }
    }
}

#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl LowPass {
    fn sections(&self, rate_hz: f64) -> Result<Vec<Biquad>, InputError> {
        if self.order == 0 || !self.order.is_multiple_of(2) || self.order > 16 {
            return Err(InputError::OutOfRange {
                name: "filter order",
                value: self.order as f64,
                message: "must be even, from 2 to 16".into(),
            });
        }
        if !(self.cutoff_hz > 0.0 && self.cutoff_hz < 0.5 * rate_hz) {
            return Err(InputError::OutOfRange {
                name: "cutoff_hz",
                value: self.cutoff_hz,
                message: format!("must be above 0 and below the Nyquist frequency {} Hz", 0.5 * rate_hz),
            });
        }
        let k = (std::f64::consts::PI * self.cutoff_hz / rate_hz).tan();
        let n = self.order;
        Ok((1..=n / 2)
            .map(|i| {
                let q = 1.0 / (2.0 * ((2 * i - 1) as f64 * std::f64::consts::PI / (2 * n) as f64).sin());
                let norm = 1.0 + k / q + k * k;
                let b0 = k * k / norm;
                Biquad { b: [b0, 2.0 * b0, b0], a: [2.0 * (k * k - 1.0) / norm, (1.0 - k / q + k * k) / norm] }
            })
            .collect())
    }

    /// Gain of the forward-backward filter at `f_hz` for sampling rate `rate_hz`.
    pub fn zero_phase_gain(&self, f_hz: f64, rate_hz: f64) -> f64 {
        let r = (std::f64::consts::PI * f_hz / rate_hz).tan() / (std::f64::consts::PI * self.cutoff_hz / rate_hz).tan();
        1.0 / (1.0 + r.powi(2 * self.order as i32))
    }

    /// Filters `x`, sampled at `rate_hz`, forward and backward.
    pub fn filtfilt(&self, x: &[f64], rate_hz: f64) -> Result<Vec<f64>, InputError> {
        let sections = self.sections(rate_hz)?;
        let n = x.len();
        if n < 2 {
            return Ok(x.to_vec());
        }
        let pad = (3 * (self.order + 1)).min(n - 1);
        // Odd reflection about each end: 2 x0 - x[pad..1], x, 2 x_end - x[end-1..end-pad].
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        let mut y = run(&sections, &ext);
        y.reverse();
        let mut z = run(&sections, &y);
        z.reverse();
        Ok(z[pad..pad + n].to_vec())
    }
}

impl LowPass {
    /// Every column of `rows` (frames of N coordinates), sampled at `rate_hz`, filtered by
    /// [`LowPass::filtfilt`].
    pub fn filtfilt_rows<const N: usize>(&self, rows: &[[f64; N]], rate_hz: f64) -> Result<Vec<[f64; N]>, InputError> {
        let mut out = rows.to_vec();
        for c in 0..N {
            let column: Vec<f64> = rows.iter().map(|r| r[c]).collect();
            for (r, v) in out.iter_mut().zip(self.filtfilt(&column, rate_hz)?) {
                r[c] = v;
            }
        }
        Ok(out)
    }
}

/// The sampling rate [Hz] of time stamps `t` [s] if they are uniform (every step within 1% of
/// the mean step); `None` for fewer than 2 stamps.
pub fn uniform_rate(t: &[f64]) -> Option<f64> {
    let n = t.len();
    if n < 2 {
        return None;
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    t.windows(2).all(|w| ((w[1] - w[0]) - dt).abs() <= 0.01 * dt).then_some(1.0 / dt)
}

/// One pass through the cascade, transposed direct form II. Each section starts in the steady
/// state of the ramp through the first two samples (value c, slope s per sample): a section of
/// unit DC gain turns that ramp into c + s (k - tau), tau its DC group delay, so constants and
/// lines pass without an edge transient.
fn run(sections: &[Biquad], x: &[f64]) -> Vec<f64> {
    let mut y = x.to_vec();
    let slope = if x.len() > 1 { x[1] - x[0] } else { 0.0 };
    for sec in sections {
        let [b0, b1, b2] = sec.b;
        let [a1, a2] = sec.a;
        let tau = (b1 + 2.0 * b2) / (b0 + b1 + b2) - (a1 + 2.0 * a2) / (1.0 + a1 + a2);
        let (c, x1) = (y[0], y[0] + slope);
        let (y0, y1) = (c - slope * tau, c + slope * (1.0 - tau));
        let mut z1 = y0 - b0 * c;
        let mut z2 = y1 - b0 * x1 - b1 * c + a1 * y0;
        for v in y.iter_mut() {
            let xin = *v;
            let out = b0 * xin + z1;
            z1 = b1 * xin - a1 * out + z2;
            z2 = b2 * xin - a2 * out;
            *v = out;
        }
    }
    y
}

/// Derivative of samples `x` at times `t` (strictly increasing): second-order central
/// differences inside (exact for quadratics, also on uneven steps), one-sided at the ends.
pub fn gradient(x: &[f64], t: &[f64]) -> Vec<f64> {
    let n = x.len();
    assert_eq!(n, t.len(), "gradient: x and t differ in length");
    if n < 2 {
        return vec![0.0; n];
    }
    let mut d = vec![0.0; n];
    d[0] = (x[1] - x[0]) / (t[1] - t[0]);
    d[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
    for i in 1..n - 1 {
        let (h1, h2) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        d[i] = (h1 * h1 * x[i + 1] - h2 * h2 * x[i - 1] + (h2 * h2 - h1 * h1) * x[i]) / (h1 * h2 * (h1 + h2));
    }
    d
}
