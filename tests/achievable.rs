//! The demonstration's achievable time to goal (`closed_loop::achievable`), the timing bound's
//! reference, against closed forms: the lag of a start from rest on a motion that starts at speed,
//! none on one from rest to rest, and the motors' slowdown checked by inverse dynamics of the
//! motion actually slowed by it (exact derivatives, not the differences the function uses); and
//! the by-time tracking against the slowed demonstration on hand-made runs.
mod common;

use psm::closed_loop::achievable::achievable;
use psm::closed_loop::metrics::metrics;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::rnea::{rnea, Terms};
use psm::robot::{Data, Vec7};

/// A pose of the right arm away from its limits.
const Q0: [f64; 7] = [0.3, -1.2, 0.4, 0.5, 0.2, 0.1, 0.0];

/// q(t) = Q0 + A dir sin(w t) for t in [0, pi / (2 w)] at `rate` Hz, with its exact velocity and
/// acceleration: it starts at path speed A w and arrives at rest.
#[allow(clippy::type_complexity)]
fn sine(a: f64, w: f64, rate: f64) -> (Vec<f64>, Vec<[f64; 7]>, Vec<[f64; 7]>, Vec<[f64; 7]>) {
    let dir = [0.0, 0.8, 0.0, 0.6, 0.0, 0.0, 0.0];
    let n = (std::f64::consts::FRAC_PI_2 / w * rate).round() as usize;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 / rate).collect();
    let at = |f: &dyn Fn(f64) -> f64| -> Vec<[f64; 7]> {
        t.iter().map(|&s| std::array::from_fn(|j| f(s) * dir[j])).collect()
    };
    let q = t.iter().map(|&s| std::array::from_fn(|j| Q0[j] + a * (w * s).sin() * dir[j])).collect();
    (t.clone(), q, at(&|s| a * w * (w * s).cos()), at(&|s| -a * w * w * (w * s).sin()))
}

#[test]
fn a_start_in_motion_lags_by_three_quarters_of_its_speed_over_the_largest_acceleration() {
    let model = Model::yumi(Arm::Right).unwrap();
    // Slow enough that the motors need no slowdown: speed A w = 0.5 rad/s, a_max = A w^2 = 1.
    let (a, w) = (0.25, 2.0);
    let (t, q, _, _) = sine(a, w, 1000.0);
    let r = achievable(&model, &t, &q, q.len() - 1, None);
    assert_eq!(r.slowdown, 1.0, "{r:?}");
    let own = std::f64::consts::FRAC_PI_2 / w;
    assert!((r.own_s - own).abs() < 1e-3, "{r:?}");
    // The closed form 0.75 v / a_max = 0.75 / w, and no lag at the end (arrives at rest).
    assert!((r.start_s - 0.75 / w).abs() < 1e-3, "{r:?}");
    assert!(r.stop_s < 1e-3, "{r:?}");
    assert!((r.seconds - (own + 0.75 / w)).abs() < 2e-3, "{r:?}");
}

#[test]
fn a_motion_from_rest_to_rest_within_the_efforts_is_its_own_time() {
    let model = Model::yumi(Arm::Right).unwrap();
    // q(t) = Q0 + A (1 - cos w t) / 2 over half a period: rest to rest.
    let (a, w, n) = (0.4, std::f64::consts::PI, 200usize);
    let t: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
    let q: Vec<[f64; 7]> = t
        .iter()
        .map(|&s| std::array::from_fn(|j| Q0[j] + if j == 1 { 0.5 * a * (1.0 - (w * s).cos()) } else { 0.0 }))
        .collect();
    let r = achievable(&model, &t, &q, n, None);
    assert_eq!(r.slowdown, 1.0, "{r:?}");
    // The one-sided differences at the ends see a speed of order h: the lag is that small.
    assert!(r.start_s < 0.01 && r.stop_s < 0.01, "{r:?}");
    assert!((r.seconds - 1.0).abs() < 0.02, "{r:?}");
}

/// The largest |tau_j| / effort_j of the motion slowed by `c`, from its exact derivatives.
fn worst_effort_share(model: &Model, q: &[[f64; 7]], qd: &[[f64; 7]], qdd: &[[f64; 7]], c: f64, limit: f64) -> f64 {
    let mut data = Data::new(model);
    let effort: Vec<f64> = model.effort().into_iter().map(|e| e.min(limit)).collect();
    let mut worst = 0.0f64;
    for k in 0..q.len() {
        let v: Vec<f64> = qd[k].iter().map(|x| x / c).collect();
        let acc: Vec<f64> = qdd[k].iter().map(|x| x / (c * c)).collect();
        let tau = rnea(model, &mut data, &q[k], &v, &acc, Terms::FULL).unwrap();
        for j in 0..7 {
            worst = worst.max(tau[j].abs() / effort[j]);
        }
    }
    worst
}

#[test]
fn the_slowdown_is_the_least_that_brings_every_joint_within_its_effort() {
    let model = Model::yumi(Arm::Right).unwrap().with_payload(Payload::new(1.0)).unwrap();
    // Fast: 0.6 rad at 12 rad/s, far beyond the motors.
    let (t, q, qd, qdd) = sine(0.6, 12.0, 2000.0);
    for limit in [f64::INFINITY, 12.0] {
        let r = achievable(&model, &t, &q, q.len() - 1, limit.is_finite().then_some(limit));
        assert!(r.slowdown > 1.5 && r.slowdown.is_finite(), "{r:?}");
        // The differences' O(h^2) against the exact derivatives: within 1%.
        let at = worst_effort_share(&model, &q, &qd, &qdd, r.slowdown, limit);
        assert!((at - 1.0).abs() < 0.01, "limit {limit}: slowed by {:.3}, worst share {at:.4}", r.slowdown);
        let faster = worst_effort_share(&model, &q, &qd, &qdd, 0.97 * r.slowdown, limit);
        assert!(faster > 1.0, "limit {limit}: 3% faster is within the efforts ({faster:.4})");
        assert!((r.seconds - r.slowdown * (r.own_s + r.start_s + r.stop_s)).abs() < 1e-12, "{r:?}");
    }
    // A lower limit needs a larger slowdown.
    let free = achievable(&model, &t, &q, q.len() - 1, None).slowdown;
    let limited = achievable(&model, &t, &q, q.len() - 1, Some(12.0)).slowdown;
    assert!(limited > free, "{free} vs {limited}");
}

/// The sine's pose at time `s` (held at its end after it).
fn sine_at(a: f64, w: f64, s: f64) -> [f64; 7] {
    let dir = [0.0, 0.8, 0.0, 0.6, 0.0, 0.0, 0.0];
    std::array::from_fn(|j| Q0[j] + a * (w * s.min(std::f64::consts::FRAC_PI_2 / w)).sin() * dir[j])
}

#[test]
fn tracking_is_judged_against_the_achievable_timing() {
    let model = Model::yumi(Arm::Right).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let (a, w) = (0.6, 12.0);
    let (t, q, _, _) = sine(a, w, 1000.0);
    let goal = Vec7::from(q[q.len() - 1]);
    let n = 1000;
    let run = |at: &dyn Fn(f64) -> f64| {
        common::record((0..n).map(|k| sine_at(a, w, at(k as f64 * 0.001))).collect(), 0.001, |_| [0.0; 7])
    };
    // The slowdown and the start's lag the metrics use (up to the demonstration's arrival within
    // 0.01 rad of its goal).
    let own = run(&|s| s);
    let m = metrics(&own, &model, &t, &q, &goal, None);
    let (c, lag) = (m.demo_slowdown, m.demo_start_lag_s);
    // (a_max up to the arrival, a little short of the sine's end, where it peaks: within 5%.)
    assert!(c > 1.5 && (lag * w / 0.75 - 1.0).abs() < 0.05, "{m:?}");
    // The run on its own time tracks it by time exactly, not the achievable timing.
    assert!(m.tracking_rms_rad < 1e-6 && m.tracking_achievable_rms_rad > 0.02, "{m:?}");
    // A run that waits out the lag and then follows the demonstration slowed by c: the reverse.
    let timed = run(&|s| (s / c - lag).max(0.0));
    let m = metrics(&timed, &model, &t, &q, &goal, None);
    assert!(m.tracking_achievable_rms_rad < 1e-3 && m.tracking_rms_rad > 0.02, "{m:?}");
    // From rest to rest within the efforts the two figures are one.
    let slow = Model::yumi(Arm::Right).unwrap();
    let t: Vec<f64> = (0..=200).map(|k| k as f64 / 200.0).collect();
    let q: Vec<[f64; 7]> = t
        .iter()
        .map(|&s| std::array::from_fn(|j| Q0[j] + if j == 1 { 0.2 * (1.0 - (3.0 * s).cos()) } else { 0.0 }))
        .collect();
    let rec = common::record((0..1000).map(|k| q[(k / 5).min(200)]).collect(), 0.001, |_| [0.0; 7]);
    let m = metrics(&rec, &slow, &t, &q, &Vec7::from(q[200]), None);
    assert_eq!(m.demo_slowdown, 1.0, "{m:?}");
    assert!((m.tracking_achievable_rms_rad - m.tracking_rms_rad).abs() < 1e-3, "{m:?}");
}
