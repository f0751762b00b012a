//! Derived recordings: a recording changed the way a researcher's own recordings differ from the
//! clean repetitions in `data/`: cut from a session so that it starts and ends in motion,
//! performed faster or slower, captured at another rate, noisier, or of the other arm. Each kind
//! has a name ([`Derivation::name`], what `--derive` takes) and, where it draws random numbers, a
//! seed of its own mixed with the recording's name, so a derived recording is the same on every
//! run and machine. Nothing derived is committed: [`Derivation::apply`] makes it on the fly.
//!
//! A derivation works on the recording as captured (the markers before the reader's low-pass:
//! [`raw_options`]); the result is then low-passed as the reader would have
//! ([`derived_recording`]), so that noise meets the same filter a noisy recording would.
use std::path::Path;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::recording::{read_any, ReadOptions};
use super::Demonstration;
use crate::error::{DemoError, InputError};

/// One way of deriving a recording from another.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Derivation {
    /// The first and the last `fraction` of the frames removed, so that the recording starts and
    /// ends in motion (0 < fraction < 0.5).
    Cut {
        /// Share of the frames removed at each end.
        fraction: f64,
    },
    /// The motion performed `factor` times as long (same frames, time stamps scaled).
    TimeScale {
        /// Duration factor (> 0; < 1 is faster).
        factor: f64,
    },
    /// Resampled to `rate_hz` by cubic interpolation of every marker (uniform time stamps).
    Resample {
        /// The new rate [Hz].
        rate_hz: f64,
    },
    /// Independent Gaussian noise of standard deviation `sigma_m` on every marker coordinate.
    Noise {
        /// Standard deviation [m].
        sigma_m: f64,
        /// The kind's seed (mixed with the recording's name).
        seed: u64,
    },
    /// Mirrored through the body's sagittal plane: the same motion of the other arm.
    Mirror,
}

/// The seed of the noise kinds (mixed with the recording's name by [`Derivation::apply`]).
pub const NOISE_SEED: u64 = 20261218;

/// Every kind `--derive all` runs, in order.
pub fn all() -> Vec<Derivation> {
    vec![
        Derivation::Cut { fraction: 0.10 },
        Derivation::Cut { fraction: 0.25 },
        Derivation::TimeScale { factor: 0.6 },
        Derivation::TimeScale { factor: 1.5 },
        Derivation::Resample { rate_hz: 50.0 },
        Derivation::Resample { rate_hz: 200.0 },
        Derivation::Noise { sigma_m: 0.002, seed: NOISE_SEED },
        Derivation::Noise { sigma_m: 0.005, seed: NOISE_SEED },
        Derivation::Mirror,
    ]
}

/// The names `--derive` takes (those of [`all`], and `all`).
pub fn names() -> Vec<String> {
    all().iter().map(Derivation::name).collect()
}

/// The kinds a `--derive` list names (`cut10,noise2mm` or `all`); an unknown name is an error
/// listing the valid ones.
pub fn parse_list(list: &[String]) -> Result<Vec<Derivation>, InputError> {
    let mut out = Vec::new();
    for name in list {
        if name == "all" {
            out.extend(all());
            continue;
        }
        match all().into_iter().find(|d| d.name() == *name) {
            Some(d) => out.push(d),
            None => {
                return Err(InputError::UnknownChoice {
                    what: "--derive kind",
                    name: name.clone(),
                    valid: format!("all, {}", names().join(", ")),
                })
            }
        }
    }
    out.dedup();
    Ok(out)
}

impl Derivation {
    /// The kind's name: `cut10`, `cut25`, `time0.6`, `time1.5`, `rate50`, `rate200`, `noise2mm`,
    /// `noise5mm`, `mirror`.
    pub fn name(&self) -> String {
        match self {
            Self::Cut { fraction } => format!("cut{}", (fraction * 100.0).round()),
            Self::TimeScale { factor } => format!("time{factor}"),
            Self::Resample { rate_hz } => format!("rate{rate_hz}"),
            Self::Noise { sigma_m, .. } => format!("noise{}mm", (sigma_m * 1000.0).round()),
            Self::Mirror => "mirror".into(),
        }
    }

    /// `demo` changed by this kind; `demo.source` names the derived recording
    /// (`<source>~<kind>`). An error names the recording and why (e.g. too few frames left).
    pub fn apply(&self, demo: &Demonstration) -> Result<Demonstration, DemoError> {
        let invalid = |message: String| DemoError::Invalid { path: demo.source.clone(), message };
        let mut d = match *self {
            Self::Cut { fraction } => {
                if !(fraction > 0.0 && fraction < 0.5) {
                    return Err(invalid(format!("derive cut: fraction {fraction} must be in (0, 0.5)")));
                }
                let m = demo.len();
                let k = (fraction * m as f64).round() as usize;
                frames(demo, k, m - k)?
            }
            Self::TimeScale { factor } => {
                if !(factor.is_finite() && factor > 0.0) {
                    return Err(invalid(format!("derive time: factor {factor} must be > 0")));
                }
                let t0 = demo.t[0];
                Demonstration { t: demo.t.iter().map(|t| t0 + (t - t0) * factor).collect(), ..demo.clone() }
            }
            Self::Resample { rate_hz } => {
                if !(rate_hz.is_finite() && rate_hz > 0.0) {
                    return Err(invalid(format!("derive rate: {rate_hz} Hz must be > 0")));
                }
                resample(demo, rate_hz)
            }
            Self::Noise { sigma_m, seed } => {
                let normal = Normal::new(0.0, sigma_m).map_err(|e| invalid(format!("derive noise: {e}")))?;
                let mut rng = ChaCha8Rng::seed_from_u64(seed ^ fnv1a(&demo.source.to_string_lossy()));
                demo.map_tracks(|v| v.iter().map(|p| p + Vector3::from_fn(|_, _| normal.sample(&mut rng))).collect())
            }
            Self::Mirror => demo.mirrored(),
        };
        d.source = format!("{}~{}", demo.source.display(), self.name()).into();
        d.validate()?;
        Ok(d)
    }
}

/// Frames `a..b` of `demo`, time shifted to start at 0.
fn frames(demo: &Demonstration, a: usize, b: usize) -> Result<Demonstration, DemoError> {
    let d = Demonstration {
        t: demo.t[a..b].iter().map(|t| t - demo.t[a]).collect(),
        // Gaps and repairs are indexed by frame of the original; they no longer line up.
        gaps: Vec::new(),
        repairs: Vec::new(),
        ..demo.map_tracks(|v| v[a..b].to_vec())
    };
    d.validate()?;
    Ok(d)
}

/// `demo` at `rate_hz` over its own time span: Catmull-Rom (cubic Hermite with central-difference
/// slopes) through the frames, so that the positions and their first derivative are continuous.
fn resample(demo: &Demonstration, rate_hz: f64) -> Demonstration {
    let (t0, t1) = (demo.t[0], demo.t[demo.len() - 1]);
    let n = ((t1 - t0) * rate_hz).floor() as usize + 1;
    let t: Vec<f64> = (0..n).map(|k| t0 + k as f64 / rate_hz).collect();
    let moved = demo.map_tracks(|v| t.iter().map(|&x| cubic_at(&demo.t, v, x)).collect());
    Demonstration { gaps: Vec::new(), repairs: Vec::new(), t, ..moved }
}

/// The cubic Hermite interpolant of (`t`, `v`) at `x` (inside [t_0, t_last]), slopes by central
/// differences (one-sided at the ends).
fn cubic_at(t: &[f64], v: &[Vector3<f64>], x: f64) -> Vector3<f64> {
    let n = t.len();
    let i = match t.partition_point(|&ti| ti <= x) {
        0 => 0,
        k => (k - 1).min(n - 2),
    };
    let slope = |j: usize| -> Vector3<f64> {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
        (v[b] - v[a]) / (t[b] - t[a])
    };
    let h = t[i + 1] - t[i];
    let s = ((x - t[i]) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    v[i] * (2.0 * s3 - 3.0 * s2 + 1.0)
        + slope(i) * h * (s3 - 2.0 * s2 + s)
        + v[i + 1] * (-2.0 * s3 + 3.0 * s2)
        + slope(i + 1) * h * (s3 - s2)
}

/// FNV-1a of `s`: a recording's name as a seed, the same on every platform.
fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The options that read a recording as captured (no low-pass), otherwise `opts`.
pub fn raw_options(opts: &ReadOptions) -> ReadOptions {
    ReadOptions { filter: None, ..opts.clone() }
}

/// The recording at `path` (read as `opts` says) derived by `kind` (or as it is, for `None`):
/// read raw, derived, then low-passed by `opts.filter` as the reader would have.
pub fn derived_recording(
    path: &Path,
    opts: &ReadOptions,
    kind: Option<Derivation>,
) -> Result<Demonstration, DemoError> {
    let Some(kind) = kind else { return read_any(path, opts) };
    let raw = read_any(path, &raw_options(opts))?;
    let d = kind.apply(&raw)?;
    match &opts.filter {
        Some(f) => d.low_passed(f),
        None => Ok(d),
    }
}
