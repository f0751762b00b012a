//! Summary statistics of the experiment tables: the mean and the median (the middle value, or
//! the mean of the two middle values of an even count), and 95% intervals over draws: a mean's
//! (Student's t) and a share's (Wilson).

/// The mean of `v` (NaN when empty).
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The median of `v` (`None` when empty).
pub fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 { s[n / 2] } else { 0.5 * (s[n / 2 - 1] + s[n / 2]) })
}

/// A mean with its 95% confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The estimate.
    pub mean: f64,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The mean of `v` and its 95% confidence interval, mean +- t(0.975, n - 1) s / sqrt(n) (Student's
/// t, the draws independent); the interval is the mean itself for one value, `None` when empty.
pub fn mean_interval(v: &[f64]) -> Option<Interval> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    let m = mean(v);
    if n == 1 {
        return Some(Interval { mean: m, lo: m, hi: m });
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = t_975(n - 1) * (var / n as f64).sqrt();
    Some(Interval { mean: m, lo: m - half, hi: m + half })
}

/// The share `k / n` and its 95% Wilson score interval (sound at 0 and n, unlike the normal
/// approximation); `None` when n is 0.
pub fn share_interval(k: usize, n: usize) -> Option<Interval> {
    if n == 0 {
        return None;
    }
    let (p, n) = (k as f64 / n as f64, n as f64);
    let z = Z_975;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    Some(Interval { mean: p, lo: (centre - half).max(0.0), hi: (centre + half).min(1.0) })
}

/// The standard normal's 0.975 quantile.
pub const Z_975: f64 = 1.959963984540054;

/// Student's t distribution's 0.975 quantile with `df` degrees of freedom: the printed table
/// (to 3 decimals) up to 30, beyond it the Cornish-Fisher expansion in 1/df (its error there is
/// below 1e-3, a test compares it with the table at 30).
pub fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::INFINITY,
        1..=30 => TABLE[df - 1],
        _ => t_975_expansion(df),
    }
}

/// The Cornish-Fisher expansion of t(0.975, df) to the second order in 1/df.
pub fn t_975_expansion(df: usize) -> f64 {
    let (z, v) = (Z_975, df as f64);
    z + (z.powi(3) + z) / (4.0 * v) + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
}
