//! The DMP baseline against its defining properties: it reproduces a smooth demonstration, it
//! converges to its goal, a changed goal is reached, a start velocity is honoured.
use psm::correspondence::{correspond, Options};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::dmp::{Dmp, DmpConfig};
use psm::robot::model::{Arm, Model};

fn demo() -> (Vec<f64>, Vec<Vec<f64>>) {
    let d = HumanArm::default().demonstrate(Motion::LateralRaise, Arm::Right).unwrap();
    let m = Model::yumi(Arm::Right).unwrap();
    let c = correspond(&m, &d, &Options::default());
    (c.t, c.q.iter().map(|r| r.to_vec()).collect())
}

fn rms(traj: &psm::dmp::Trajectory, t: &[f64], q: &[Vec<f64>], dt: f64) -> f64 {
    let mut se = 0.0;
    for (l, tl) in t.iter().enumerate() {
        let k = (tl / dt).round() as usize;
        se += (0..7).map(|j| (traj.y(k)[j] - q[l][j]).powi(2)).sum::<f64>();
    }
    (se / (7 * t.len()) as f64).sqrt()
}

#[test]
fn reproduces_a_smooth_demonstration_with_50_basis_functions() {
    let (t, q) = demo();
    let dmp = Dmp::fit(&t, &q, DmpConfig::default());
    let traj = dmp.reproduce(0.001, dmp.tau);
    let e = rms(&traj, &t, &q, 0.001);
    assert!(e <= 1e-3, "RMS {e} rad with 50 basis functions");
    // 10 basis functions are visibly worse (method notes).
    let coarse = Dmp::fit(&t, &q, DmpConfig { basis: 10, ..Default::default() });
    assert!(rms(&coarse.reproduce(0.001, coarse.tau), &t, &q, 0.001) > 2.0 * e);
}

#[test]
fn converges_to_its_goal_and_to_a_changed_goal() {
    let (t, q) = demo();
    let dmp = Dmp::fit(&t, &q, DmpConfig::default());
    let traj = dmp.reproduce(0.001, 3.0 * dmp.tau);
    let last = traj.y(traj.len() - 1);
    for (j, (y, g)) in last.iter().zip(&dmp.goal).enumerate() {
        assert!((y - g).abs() < 1e-3, "joint {j}: {y} vs goal {g}");
    }
    let goal: Vec<f64> = dmp.goal.iter().map(|g| g + 0.2).collect();
    let moved = dmp.rollout(&dmp.y0, &dmp.yd0, &goal, dmp.tau, 0.001, 3.0 * dmp.tau);
    let last = moved.y(moved.len() - 1);
    for j in 0..7 {
        assert!((last[j] - goal[j]).abs() < 2e-3, "joint {j}: {} vs changed goal {}", last[j], goal[j]);
    }
}

#[test]
fn honours_a_start_velocity() {
    let (t, q) = demo();
    let dmp = Dmp::fit(&t, &q, DmpConfig::default());
    let yd0 = vec![0.5, -0.3, 0.2, 0.0, 0.1, 0.0, 0.0];
    let traj = dmp.rollout(&dmp.y0, &yd0, &dmp.goal, dmp.tau, 0.001, 3.0 * dmp.tau);
    for (j, v0) in yd0.iter().enumerate() {
        assert!((traj.yd(0)[j] - v0).abs() < 1e-12);
        assert!((traj.y(traj.len() - 1)[j] - dmp.goal[j]).abs() < 1e-3);
    }
    // Velocity and acceleration are consistent with the positions (no one-step lead).
    let k = 500;
    for j in 0..7 {
        let fd = (traj.y(k + 1)[j] - traj.y(k - 1)[j]) / 0.002;
        assert!((fd - traj.yd(k)[j]).abs() < 1e-4, "joint {j}: {fd} vs {}", traj.yd(k)[j]);
    }
}

#[test]
fn scaled_form_matches_the_unscaled_one_on_its_own_demonstration() {
    let (t, q) = demo();
    let a = Dmp::fit(&t, &q, DmpConfig::default());
    let b = Dmp::fit(&t, &q, DmpConfig { scaled: true, ..Default::default() });
    let (ta, tb) = (a.reproduce(0.001, a.tau), b.reproduce(0.001, b.tau));
    let d = ta.y_flat.iter().zip(&tb.y_flat).map(|(u, v)| (u - v).abs()).fold(0.0, f64::max);
    assert!(d < 1e-3, "scaled and unscaled reproductions differ by {d} rad");
}

/// The rollout as the equations read (module doc of psm::dmp): libm's exp for every basis
/// function at every RK4 stage, one joint at a time, the gate never skipped. The fast rollout
/// (shared basis, vectorised exp, negligible gated forcing skipped) must agree with it to 1e-12.
fn plain_rollout(d: &Dmp, dt: f64, t_end: f64) -> Vec<Vec<f64>> {
    let c = &d.config;
    let forcing = |j: usize, t: f64| {
        let x = (-c.alpha_x * t / d.tau).exp();
        let psi: Vec<f64> = d.centres.iter().zip(&d.widths).map(|(ci, hi)| (-hi * (x - ci).powi(2)).exp()).collect();
        let sum: f64 = psi.iter().sum();
        let f = psi.iter().zip(&d.weights[j]).map(|(p, w)| p * w).sum::<f64>() / sum * x;
        f / (1.0 + (50.0 * (t / d.tau - 1.05)).exp())
    };
    let steps = (t_end / dt).round() as usize;
    let mut out = vec![Vec::new(); steps + 1];
    for j in 0..d.y0.len() {
        let (mut y, mut z, g) = (d.y0[j], d.yd0[j] * d.tau, d.goal[j]);
        let deriv =
            |t: f64, y: f64, z: f64| ((c.alpha_y * (c.beta_y * (g - y) - z) + forcing(j, t)) / d.tau, z / d.tau);
        for (k, row) in out.iter_mut().enumerate() {
            row.push(y);
            let t = k as f64 * dt;
            let (z1, y1) = deriv(t, y, z);
            let (z2, y2) = deriv(t + dt / 2.0, y + y1 * dt / 2.0, z + z1 * dt / 2.0);
            let (z3, y3) = deriv(t + dt / 2.0, y + y2 * dt / 2.0, z + z2 * dt / 2.0);
            let (z4, y4) = deriv(t + dt, y + y3 * dt, z + z3 * dt);
            y += dt / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4);
            z += dt / 6.0 * (z1 + 2.0 * z2 + 2.0 * z3 + z4);
        }
    }
    out
}

#[test]
fn fast_rollout_matches_the_plain_equations_on_a_real_repetition() {
    use psm::demo::{corpus, recording};
    let d = recording::read(&corpus::vicon(corpus::DEFAULT_SCAPTION), &recording::ReadOptions::default()).unwrap();
    let m = Model::yumi(d.arm).unwrap();
    let c = correspond(&m, &d, &Options::default());
    let q: Vec<Vec<f64>> = c.q.iter().map(|r| r.to_vec()).collect();
    let dmp = Dmp::fit(&c.t, &q, DmpConfig::default());
    // tau + 3 s, the closed loop's reference (and the bench's workload).
    let t_end = dmp.tau + 3.0;
    let fast = dmp.reproduce(0.001, t_end);
    let plain = plain_rollout(&dmp, 0.001, t_end);
    assert_eq!(fast.len(), plain.len());
    let worst = (0..fast.len())
        .flat_map(|k| fast.y(k).iter().zip(&plain[k]).map(|(a, b)| (a - b).abs()).collect::<Vec<_>>())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "fast and plain rollouts differ by {worst:e} rad");
    // The reference moves: a comparison of two constants would prove nothing.
    let travel = (0..7)
        .map(|j| {
            plain.iter().map(|r| r[j]).fold(f64::MIN, f64::max) - plain.iter().map(|r| r[j]).fold(f64::MAX, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(travel > 0.5, "largest joint travel {travel} rad");
}
