//! Any joint trajectory, judged in the same loop as PSM and DMP (`validate --reference FILE.csv`):
//! a researcher's own method or another library's output, run under the DMP's law (its reference
//! by time plus the PSM's PD gains, computed torque with the controller's model), on the same
//! plant, with the same metrics.
//!
//! The file: comma-separated text, `#` lines are comments; a header `t,q1,...,q7`, optionally
//! followed by `qd1..qd7` and then `qdd1..qdd7`; t [s] strictly increasing, q [rad] in the arm's
//! kinematic order (joint_1, 2, 7, 3, 4, 5, 6) inside its limits, qd [rad/s], qdd [rad/s^2].
//! Without velocities or accelerations they are central differences of the samples (one-sided
//! at the ends). Resampled to MuJoCo's 1 ms by linear interpolation; after its last sample the
//! trajectory holds its last pose at rest.
use std::path::{Path, PathBuf};

use crate::closed_loop::DmpPolicy;
use crate::dmp::Trajectory;
use crate::error::DemoError;
use crate::robot::Model;

/// A joint trajectory read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReference {
    /// The file.
    pub source: PathBuf,
    /// Time from the first sample [s].
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<[f64; 7]>,
    /// Joint velocities [rad/s] (given, or differences of q).
    pub qd: Vec<[f64; 7]>,
    /// Joint accelerations [rad/s^2] (given, or differences of qd).
    pub qdd: Vec<[f64; 7]>,
}

/// The longest trajectory accepted [s].
pub const MAX_DURATION_S: f64 = 600.0;

impl JointReference {
    /// Reads `path` for the arm of `model` (its joint limits); errors name the file, the line and
    /// the column or joint, and say what is expected.
    pub fn read(path: &Path, model: &Model) -> Result<JointReference, DemoError> {
        let text = std::fs::read_to_string(path).map_err(|source| DemoError::Io { path: path.into(), source })?;
        Self::parse(&text, path, model)
    }

    /// Parses the text of a reference file (`path` names it in errors).
    pub fn parse(text: &str, path: &Path, model: &Model) -> Result<JointReference, DemoError> {
        let bad = |line: usize, message: String| DemoError::Parse { path: path.into(), line, message };
        let mut lines =
            text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (hline, header) = lines.next().ok_or_else(|| bad(1, "no header: expected `t,q1,...,q7`".into()))?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        let groups = column_groups(&names, header).map_err(|m| bad(hline + 1, m))?;
        let mut rows: Vec<Vec<f64>> = Vec::new();
        for (k, line) in lines {
            let row = numbers(line, &names).map_err(|m| bad(k + 1, m))?;
            if let Some(prev) = rows.last() {
                if row[0] <= prev[0] {
                    return Err(bad(
                        k + 1,
                        format!("t = {} s does not increase (the line before: {} s)", row[0], prev[0]),
                    ));
                }
            }
            for (j, joint) in model.joints.iter().enumerate() {
                let q = row[1 + j];
                if q < joint.lower - 1e-9 || q > joint.upper + 1e-9 {
                    return Err(bad(
                        k + 1,
                        format!(
                            "q{} = {q} rad is outside the limits of {} [{}, {}] rad",
                            j + 1,
                            joint.name,
                            joint.lower,
                            joint.upper
                        ),
                    ));
                }
            }
            rows.push(row);
        }
        if rows.len() < 3 {
            return Err(DemoError::Invalid {
                path: path.into(),
                message: format!("{} samples; a trajectory needs at least 3", rows.len()),
            });
        }
        let t0 = rows[0][0];
        let t: Vec<f64> = rows.iter().map(|r| r[0] - t0).collect();
        if t[t.len() - 1] > MAX_DURATION_S {
            return Err(DemoError::Invalid {
                path: path.into(),
                message: format!("{} s long; at most {MAX_DURATION_S} s", t[t.len() - 1]),
            });
        }
        let column =
            |g: usize| -> Vec<[f64; 7]> { rows.iter().map(|r| std::array::from_fn(|j| r[1 + 7 * g + j])).collect() };
        let q = column(0);
        let qd = if groups >= 2 { column(1) } else { differences(&t, &q) };
        let qdd = if groups >= 3 { column(2) } else { differences(&t, &qd) };
        Ok(JointReference { source: path.into(), t, q, qd, qdd })
    }

    /// Its duration [s].
    pub fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }

    /// The trajectory at MuJoCo's step `dt` [s], linearly interpolated, up to `until` [s]
    /// (holding its last pose at rest after its end), tracked by time with the PD `gains`
    /// (stiffness [1/s^2], damping [1/s]): the DMP's law.
    pub fn policy(&self, dt: f64, until: f64, gains: (f64, f64)) -> DmpPolicy {
        let samples = (until.max(self.duration()) / dt).round() as usize + 1;
        let mut traj =
            Trajectory { n: 7, t: Vec::new(), y_flat: Vec::new(), yd_flat: Vec::new(), ydd_flat: Vec::new() };
        let last = self.t.len() - 1;
        let mut seg = 0;
        for k in 0..samples {
            let tk = k as f64 * dt;
            traj.t.push(tk);
            if tk >= self.t[last] {
                traj.y_flat.extend_from_slice(&self.q[last]);
                traj.yd_flat.extend_from_slice(&[0.0; 7]);
                traj.ydd_flat.extend_from_slice(&[0.0; 7]);
                continue;
            }
            while self.t[seg + 1] <= tk {
                seg += 1;
            }
            let w = (tk - self.t[seg]) / (self.t[seg + 1] - self.t[seg]);
            for (flat, v) in
                [(&mut traj.y_flat, &self.q), (&mut traj.yd_flat, &self.qd), (&mut traj.ydd_flat, &self.qdd)]
            {
                flat.extend((0..7).map(|j| v[seg][j] + w * (v[seg + 1][j] - v[seg][j])));
            }
        }
        DmpPolicy { reference: traj, dt, gains, tau: self.duration() }
    }
}

/// How many groups of 7 columns the header `names` (the line `header`) has after `t`: 1 (q),
/// 2 (q, qd) or 3 (q, qd, qdd); an error says what is expected.
fn column_groups(names: &[&str], header: &str) -> Result<usize, String> {
    let expected = |n: usize| -> Vec<String> {
        let mut v = vec!["t".to_string()];
        for p in ["q", "qd", "qdd"].iter().take(n) {
            v.extend((1..=7).map(|j| format!("{p}{j}")));
        }
        v
    };
    let groups = match names.len() {
        8 => 1,
        15 => 2,
        22 => 3,
        n => return Err(format!("{n} columns; expected t,q1..q7 (8), with qd1..qd7 (15), and qdd1..qdd7 (22)")),
    };
    if names != expected(groups) {
        return Err(format!("header `{header}`; expected `{}`", expected(groups).join(",")));
    }
    Ok(groups)
}

/// The finite numbers of one line, as many as the header `names`; an error names the column.
fn numbers(line: &str, names: &[&str]) -> Result<Vec<f64>, String> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    if cells.len() != names.len() {
        return Err(format!("{} values; the header has {}", cells.len(), names.len()));
    }
    cells
        .iter()
        .enumerate()
        .map(|(c, cell)| {
            cell.parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| format!("column {} (`{}`): `{cell}` is not a finite number", c + 1, names[c]))
        })
        .collect()
}

/// Central differences of `v` over `t` (one-sided at the ends).
fn differences(t: &[f64], v: &[[f64; 7]]) -> Vec<[f64; 7]> {
    let n = t.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            std::array::from_fn(|j| (v[b][j] - v[a][j]) / (t[b] - t[a]))
        })
        .collect()
}
