//! One monotone sub-movement of a demonstration in its transformed coordinates (eq. 2), with its
//! cut points (eq. 4), start energy and boundary directions: what both subproblems are built on.
use serde::{Deserialize, Serialize};

use crate::demo::filter::gradient;
use crate::phase_space::config::{ArrivalShape, DepartureShape, PsmConfig, Shapes};
use crate::phase_space::policy::phase::{cut_points, Transform};
use crate::robot::Vec7;

/// One monotone sub-movement of a demonstration, in its transformed coordinates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SubDemo {
    /// Frames of the demonstration it spans (inclusive): from its lowest q'_1 (a leading
    /// backward drift is dropped) to its goal.
    pub frames: (usize, usize),
    /// Time stamps of the kept samples [s], from the sub-movement's start.
    pub t: Vec<f64>,
    /// V and Q_m.
    pub transform: Transform,
    /// Q' per kept sample (q'_1 strictly increasing).
    pub qp: Vec<Vec7>,
    /// dQ'/dt per sample.
    pub qpd: Vec<Vec7>,
    /// Frames dropped because q'_1 did not advance (noise reversals, holds, overshoot).
    pub reversals: usize,
    /// Largest fall of q'_1 below its running maximum [rad].
    pub reversal_depth: f64,
    /// Cut points P'_{r1}.
    pub cuts: Vec<f64>,
    /// E_1 at the start: max(1/2 Qd'_{11}^2, epsilon) [rad^2/s^2].
    pub e0: f64,
    /// Path directions df_i/dq'_1 at the start and the end (eqs. 19, 21), `n - 1` each.
    pub dir_start: Vec<f64>,
    /// See `dir_start`.
    pub dir_end: Vec<f64>,
    /// The time of the frames dropped just before the goal [s]: from the last advancing sample to
    /// the frame before the goal, where q'_1 stopped short of the goal (a hold at it); 0 when
    /// none was dropped there.
    pub rest_at_goal_s: f64,
    /// The time of the frames dropped inside the sub-movement [s] (q'_1 not advancing: a
    /// hesitation, a hold, a drift back), those of each gap between two kept samples counted as
    /// `rest_at_goal_s` is; [in the first half of the phase range, in the second half]. The gap
    /// before the goal is `rest_at_goal_s`, not counted here.
    #[serde(default)]
    pub held_s: [f64; 2],
    /// The largest torque step [N m] the departure may make, one joint: for a sub-movement after
    /// the first (it leaves a turning point near rest, where the command steps from the hold to
    /// the PSTF's `qdd'_1(P'_1)`), `PsmConfig::entry_torque_change` times the demonstration's
    /// own sharpest change (`entry::demo_torque_change`); `None` for the first (it has the entry)
    /// or without that factor.
    #[serde(default)]
    pub departure_step_nm: Option<f64>,
    /// The largest change of a joint's torque within 20 ms [N m] the minimum-jerk arrival's stop
    /// may make (`fit::arrival`): for the last sub-movement with the arrival on,
    /// `PsmConfig::arrival_torque_change` times the demonstration's own sharpest change; `None`
    /// otherwise.
    #[serde(default)]
    pub arrival_step_nm: Option<f64>,
    /// Eq. 14 on the entry from rest, as bounds on the portrait's torque (`entry_rows`): empty
    /// but where the first sub-movement is refitted for its entry.
    #[serde(default)]
    pub entry_bounds: Vec<EntryBound>,
    /// The shape of its last segment: `cfg.arrival_shape` where the arrival is on (the last
    /// sub-movement), else linear (policy::pstf).
    #[serde(default = "ArrivalShape::written_before")]
    pub arrival: ArrivalShape,
    /// The shape of its first segment: `cfg.departure_shape` where the departure is on, else
    /// linear (policy::pstf).
    #[serde(default)]
    pub departure: DepartureShape,
}

impl SubDemo {
    /// The sub-movement of frames `a..=b` of (t, q) under `cfg`.
    ///
    /// Rule for noise (docs/psm.md, "Monotone phase"): the PSM needs q'_1 to increase. A sample is
    /// kept only if its q'_1 exceeds the last kept one by more than 1e-4 of the phase range and lies
    /// before the goal; the frame of lowest q'_1 (the start) and the last frame (the goal) are
    /// always kept, frames before the start dropped. Dropped samples
    /// (small reversals, holds, overshoot past the goal) carry no phase information; they are
    /// counted in `reversals`. Velocities come from all frames before dropping.
    /// `scale`: the joint coordinates' scale of the transform ([`Transform::fit`]).
    pub fn new(t: &[f64], q: &[[f64; 7]], (a, b): (usize, usize), cfg: &PsmConfig, scale: &Vec7) -> SubDemo {
        let q = &q[a..=b];
        let t_all: Vec<f64> = t[a..=b].iter().map(|v| v - t[a]).collect();
        let transform = Transform::fit(q, cfg.basis, scale);
        let raw: Vec<Vec7> = q.iter().map(|r| transform.to_phase(&Vec7::from(*r))).collect();
        let n = raw.len();
        let mut qpd_all = vec![Vec7::zeros(); n];
        for c in 0..7 {
            let d = gradient(&raw.iter().map(|p| p[c]).collect::<Vec<_>>(), &t_all);
            for (l, v) in d.into_iter().enumerate() {
                qpd_all[l][c] = v;
            }
        }
        // Start at the lowest q'_1 (the last frame attaining it): a piece that begins with a
        // small backward drift (below `reversal_fraction`, so not a sub-movement of its own)
        // starts at its true turning point, at rest, not at frame a moving backwards; from frame a
        // the PSTF would have to jump from the backward speed's energy to the demonstrated one
        // within a fraction of a millimetre of phase (measured in docs/psm.md, section 1).
        let s0 = (0..n - 1).rev().min_by(|&i, &j| raw[i][0].total_cmp(&raw[j][0])).unwrap_or(0);
        let range = (raw[n - 1][0] - raw[s0][0]).abs().max(1e-12);
        let step = 1e-4 * range;
        let mut keep = vec![s0];
        let mut depth = 0.0f64;
        let mut best = raw[s0][0];
        for l in s0 + 1..n - 1 {
            let x = raw[l][0];
            depth = depth.max(best - x);
            best = best.max(x);
            if x > raw[*keep.last().unwrap()][0] + step && x < raw[n - 1][0] - step {
                keep.push(l);
            }
        }
        keep.push(n - 1);
        let reversals = n - keep.len();
        let qp: Vec<Vec7> = keep.iter().map(|&l| raw[l]).collect();
        let qpd: Vec<Vec7> = keep.iter().map(|&l| qpd_all[l]).collect();
        let t: Vec<f64> = keep.iter().map(|&l| t_all[l] - t_all[s0]).collect();
        let m = qp.len();
        let x: Vec<f64> = qp.iter().map(|p| p[0]).collect();
        let cuts = cut_points(&x, cfg.cut_points);
        let e0 = (0.5 * qpd[0][0] * qpd[0][0]).max(cfg.epsilon);
        // Path direction at each end: the chord over the first (last) 2% of the phase range, as
        // Qd'_i / Qd'_1 is 0/0 at rest.
        let range = x[m - 1] - x[0];
        let k0 = (1..m).find(|&l| x[l] - x[0] >= 0.02 * range).unwrap_or(m - 1);
        let k1 = (0..m - 1).rev().find(|&l| x[m - 1] - x[l] >= 0.02 * range).unwrap_or(0);
        let dir_start = (1..7).map(|i| (qp[k0][i] - qp[0][i]) / (x[k0] - x[0])).collect();
        let dir_end = (1..7).map(|i| (qp[m - 1][i] - qp[k1][i]) / (x[m - 1] - x[k1])).collect();
        let rest_at_goal_s = if n >= 2 && keep.len() >= 2 { t_all[n - 2] - t_all[keep[keep.len() - 2]] } else { 0.0 };
        let mut held_s = [0.0; 2];
        for w in keep.windows(2).take(keep.len().saturating_sub(2)) {
            if w[1] - w[0] > 1 {
                let half = usize::from(raw[w[0]][0] - raw[s0][0] >= 0.5 * range);
                held_s[half] += t_all[w[1] - 1] - t_all[w[0]];
            }
        }
        SubDemo {
            frames: (a + s0, b),
            t,
            transform,
            qp,
            qpd,
            reversals,
            reversal_depth: depth,
            cuts,
            e0,
            dir_start,
            dir_end,
            rest_at_goal_s,
            held_s,
            departure_step_nm: None,
            arrival_step_nm: None,
            entry_bounds: Vec::new(),
            arrival: if cfg.constraints.arrival { cfg.arrival_shape } else { ArrivalShape::Linear },
            departure: if cfg.constraints.departure { cfg.departure_shape } else { DepartureShape::Linear },
        }
    }

    /// The shapes of its first and last segments.
    pub fn shapes(&self) -> Shapes {
        Shapes { departure: self.departure, arrival: self.arrival }
    }

    /// q'_1 of each sample.
    pub fn x(&self) -> Vec<f64> {
        self.qp.iter().map(|p| p[0]).collect()
    }
}

/// One side of eq. 14 on the entry's torque from rest at phase `x` (`entry_rows`):
/// `sign (sigma2 tau_joint(x) + held_nm + ramp_nm (1/2 + E_1(x) / (2 energy))) <= limit`,
/// sign + for `upper`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EntryBound {
    /// The phase q'_1 [rad].
    pub x: f64,
    /// The joint (0-based).
    pub joint: usize,
    /// `true` for the upper side, `false` for the lower.
    pub upper: bool,
    /// sigma^2 of the ramp there.
    pub sigma2: f64,
    /// The held torque's share, (1 - sigma^2) g_j [N m].
    pub held_nm: f64,
    /// What the ramp adds at the current fit's speed, sigma' v_0 [M u]_j [N m].
    pub ramp_nm: f64,
    /// The current fit's E_1 there, E_0 [rad^2/s^2].
    pub energy: f64,
    /// The joint's limit [N m].
    pub limit: f64,
}
