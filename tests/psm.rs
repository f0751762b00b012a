//! The PSM learner and controller against their oracles: plain least squares (the unconstrained
//! subproblems), finite differences (spline and PSTF derivatives), the demonstrations themselves
//! (imitation, offline closed loop), the constraints checked on a dense grid, and physics-free
//! properties of the controller (recovery, braking, serialisation).

use nalgebra::SVector;
use psm::closed_loop::polyline::distance_to_polyline;
use psm::correspondence::{correspond, Options};
use psm::demo::recording::{read, ReadOptions};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::phase_space::config::{ArrivalShape, Constraints, DepartureShape, PsmConfig};
use psm::phase_space::fit::algorithm2::{fit, FitError};
use psm::phase_space::fit::problem::{pstf_problem, spline_problem, Active, PstfRows};
use psm::phase_space::fit::sub_demo::SubDemo;
use psm::phase_space::policy::controller::Psm;
use psm::phase_space::policy::phase::{split, Transform};
use psm::phase_space::policy::pstf::{energy_form, Pstf};
use psm::phase_space::policy::rollout::{demo_start, rollout, StateJump};
use psm::phase_space::policy::spline::Splines;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::Vec7;
use psm::Data;

use psm::phase_space::policy::phase::RADIANS;

/// Joint-limit excess accepted at the samples [rad], where the limits are constraint rows: an
/// active limit is met to the solver's feasibility, not to zero.
const JOINT_SAMPLE_TOL: f64 = 1e-9;

/// Joint-limit excess accepted on the verification grid (10 points between samples) [rad]: the
/// limits are imposed at the samples and the midpoints between them, and a degree-6 piece bends a
/// little between those.
const JOINT_DENSE_TOL: f64 = 1e-5;

/// Residual accepted on equality constraints (continuity relative, boundary in rad, final
/// energy in rad^2/s^2): Clarabel's feasibility tolerance is 1e-8 relative on unit-normalised rows.
const EQ_TOL: f64 = 1e-7;

fn real(name: &str) -> (Model, Vec<f64>, Vec<[f64; 7]>) {
    let p = psm::demo::corpus::vicon(name);
    let d = read(&p, &ReadOptions::default()).unwrap();
    let m = Model::yumi(d.arm).unwrap();
    let c = correspond(&m, &d, &Options::default());
    (m, c.t, c.q)
}

fn synthetic(motion: Motion) -> (Model, Vec<f64>, Vec<[f64; 7]>) {
    let d = HumanArm::default().demonstrate(motion, Arm::Right).unwrap();
    let m = Model::yumi(Arm::Right).unwrap();
    let c = correspond(&m, &d, &Options::default());
    (m, c.t, c.q)
}

fn no_constraints() -> Constraints {
    Constraints {
        joint_limits: false,
        torque_limit: None,
        motor_efforts: false,
        effort_margin: 0.0,
        torque_margin: 0.0,
        continuity: false,
        accel_continuity: false,
        departure: false,
        speed_floor: None,
        speed_ceiling: None,
        arrival: false,
        boundary: false,
        final_energy: false,
        positive_energy: false,
    }
}

/// With no constraint active, each subproblem's Clarabel solution is the plain least-squares
/// solution of its normal equations (nalgebra, LU).
#[test]
fn unconstrained_subproblems_equal_plain_least_squares() {
    let (m, t, q) = real("m10_s01_e01_positions.txt.gz");
    let mut data = Data::new(&m);
    // Four cut points: every piece then has far more samples than coefficients, so the plain
    // solution is unique and well conditioned, and the comparison is of the solutions themselves.
    for preset in [PsmConfig::scaption(), PsmConfig::pour()] {
        let cfg = PsmConfig { constraints: no_constraints(), cut_points: 4, ..preset };
        let sub = SubDemo::new(&t, &q, split(&q, cfg.reversal_fraction, &RADIANS)[0], &cfg, &RADIANS);
        let mut sp = Splines::zeros(sub.cuts.clone(), cfg.degree, 6);
        // Splines with some shape, so the torque terms of the PSTF problem are not trivial.
        for (k, c) in sp.coef.iter_mut().enumerate() {
            *c = 0.01 * ((k % 7) as f64 - 3.0);
        }
        let pstf_lsq = pstf_problem(&m, &mut data, &sub, &sp, &cfg, PstfRows::default());
        let pstf = Pstf::from_params(sub.cuts.clone(), sub.shapes(), sub.e0, &pstf_lsq.solve(cfg.ridge).x);
        let spline_lsq = spline_problem(&m, &mut data, &sub, &pstf, &sp, &cfg, &Active::default());
        for (name, lsq) in [("PSTF", &pstf_lsq), ("spline", &spline_lsq)] {
            assert!(lsq.eq.is_empty() && lsq.le.is_empty());
            let out = lsq.solve(cfg.ridge);
            assert!(out.ok, "{name}: {}", out.status);
            let (h, g) = lsq.normal_equations(cfg.ridge);
            let x = h.lu().solve(&g).unwrap();
            // The same minimum: objective values, and for the splines the fitted functions at the
            // samples (their coefficients in a degree-6 power basis are only as well determined
            // as its conditioning allows).
            // Clarabel's gap tolerance is relative to the scale of its objective, whose size here
            // is that of the constant term sum w t^2 (the objective at x = 0).
            let (fc, fl) = (lsq.objective(&out.x), lsq.objective(x.as_slice()));
            let scale = lsq.objective(&vec![0.0; lsq.n]);
            assert!(
                (fc - fl).abs() <= 1e-8 * scale,
                "{} {name}: objective {fc:e} vs {fl:e} (scale {scale:e})",
                cfg.name
            );
            if name == "PSTF" {
                let dx = (nalgebra::DVector::from_vec(out.x.clone()) - &x).norm() / x.norm();
                assert!(dx < 1e-6, "{} PSTF: |dx|/|x| = {dx:e}", cfg.name);
            } else {
                let (a, b) = (
                    Splines { coef: out.x.clone(), ..sp.clone() },
                    Splines { coef: x.as_slice().to_vec(), ..sp.clone() },
                );
                let worst = sub
                    .x()
                    .iter()
                    .flat_map(|&xl| (0..6).map(move |i| (i, xl)))
                    .map(|(i, xl)| (a.eval(i, xl)[0] - b.eval(i, xl)[0]).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 1e-6, "{} spline: fitted functions differ by {worst:e} rad", cfg.name);
            }
        }
    }
}

#[test]
fn spline_and_pstf_derivatives_vs_finite_differences() {
    let cuts = vec![-1.2, -0.9, -0.5, -0.31, 0.0];
    let mut sp = Splines::zeros(cuts.clone(), 6, 6);
    for (k, c) in sp.coef.iter_mut().enumerate() {
        *c = ((k * 37 % 11) as f64 - 5.0) * 0.1;
    }
    let pstf = Pstf {
        cuts: cuts.clone(),
        k: vec![3.0, -2.0, 1.5, -4.0],
        c: vec![4.0, 1.0, -0.5, -2.0],
        e0: 0.3,
        arrival: ArrivalShape::Linear,
        departure: DepartureShape::Linear,
    };
    let h = 1e-6;
    for i in 0..6 {
        for x in [-1.15, -0.95, -0.7, -0.4, -0.05] {
            let [f, df, ddf] = sp.eval(i, x);
            let (fp, fm) = (sp.eval(i, x + h), sp.eval(i, x - h));
            assert!(((fp[0] - fm[0]) / (2.0 * h) - df).abs() < 1e-6 * (1.0 + df.abs()), "f' at {x}");
            assert!(((fp[1] - fm[1]) / (2.0 * h) - ddf).abs() < 1e-5 * (1.0 + ddf.abs()), "f'' at {x}");
            // f''' (the smoothing terms' row) against the difference of f''.
            let (r3, b3) = sp.basis(x, 3);
            let d3: f64 = b3.iter().enumerate().map(|(d, w)| w * sp.coef[sp.index(r3, i, d)]).sum();
            assert!(((fp[2] - fm[2]) / (2.0 * h) - d3).abs() < 1e-4 * (1.0 + d3.abs()), "f''' at {x}");
            // The rows the QPs use give the same numbers as evaluation.
            for (deriv, want) in [(0, f), (1, df), (2, ddf)] {
                let (r, b) = sp.basis(x, deriv);
                let got: f64 = b.iter().enumerate().map(|(d, w)| w * sp.coef[sp.index(r, i, d)]).sum();
                assert!((got - want).abs() < 1e-12 * (1.0 + want.abs()));
            }
        }
    }
    for x in [-1.1, -0.95, -0.6, -0.32, -0.1] {
        // dE_1/dq'_1 = qdd'_1 (eq. 10 is the integral of eq. 3).
        let de = (pstf.energy(x + h) - pstf.energy(x - h)) / (2.0 * h);
        assert!((de - pstf.accel(x)).abs() < 1e-6, "dE/dx at {x}: {de} vs {}", pstf.accel(x));
    }
    // E_1 is continuous at the cut points and starts at e0.
    assert!((pstf.energy(cuts[0]) - 0.3).abs() < 1e-15);
    for &p in &cuts[1..cuts.len() - 1] {
        assert!((pstf.energy(p - 1e-12) - pstf.energy(p + 1e-12)).abs() < 1e-9);
    }
}

/// A PSTF's laws agree at each x of `xs`: dE_1/dx = qdd'_1 and d qdd'_1/dx = `accel_slope`
/// (central differences of step `h`), and the QP's linear E_1 form = evaluation.
fn assert_laws_agree(pstf: &Pstf, xs: &[f64], h: f64) {
    let params = pstf.params();
    for &x in xs {
        let de = (pstf.energy(x + h) - pstf.energy(x - h)) / (2.0 * h);
        assert!((de - pstf.accel(x)).abs() < 1e-6, "dE/dx at {x}: {de} vs {}", pstf.accel(x));
        let da = (pstf.accel(x + h) - pstf.accel(x - h)) / (2.0 * h);
        assert!(
            (da - pstf.accel_slope(x)).abs() < 1e-5 * (1.0 + da.abs()),
            "da/dx at {x}: {da} vs {}",
            pstf.accel_slope(x)
        );
        let (coef, e0) = energy_form(&pstf.cuts, pstf.shapes(), pstf.e0, x);
        let e = coef.iter().fold(e0, |e, &(i, a)| e + a * params[i]);
        assert!((e - pstf.energy(x)).abs() < 1e-12, "the QP's E_1 form at {x}");
    }
}

/// `pstf` as a policy file written before the field `field` existed would load it.
fn written_without(pstf: &Pstf, field: &str) -> Pstf {
    let mut old = serde_json::to_value(pstf).unwrap();
    old.as_object_mut().unwrap().remove(field);
    serde_json::from_value(old).unwrap()
}

/// The minimum-jerk last segment (docs/psm.md, "Arrival shape") against finite differences
/// (dE_1/dx = qdd'_1, d qdd'_1/dx = `accel_slope`, the QP's linear forms = evaluation) and
/// against the closed form of a minimum-jerk stop: arriving with E_1(0) = 0 from speed v_c at
/// P_L = -u, the speed is `v_c (|x| / u)^(2/3)` and the phase jerk the constant
/// `v_c^3 / (4.5 u^2)`, where the linear shape's starts at `v_c^3 / u^2`.
#[test]
fn the_minimum_jerk_arrival_against_closed_forms() {
    let cuts = vec![-1.2, -0.7, -0.3, 0.0];
    let (u, vc) = (0.3, 1.4);
    // Segments 0 and 1 linear, continuous in qdd'_1 at -0.7; the last one k phi(x) with c = 0,
    // from E_1(P_L) = vc^2 / 2 to E_1(0) = 0: k = -E_1(P_L) / (3 u / 4).
    let mut pstf = Pstf {
        cuts: cuts.clone(),
        k: vec![1.0, 2.0, 0.0],
        c: vec![0.5, 0.0, 0.0],
        e0: 0.2,
        arrival: ArrivalShape::MinimumJerk,
        departure: DepartureShape::Linear,
    };
    pstf.c[1] = pstf.k[0] * -0.7 + pstf.c[0] - pstf.k[1] * -0.7;
    // E_1(P_L) = vc^2 / 2 sets e0.
    pstf.e0 += 0.5 * vc * vc - pstf.energy(-u);
    pstf.k[2] = -(0.5 * vc * vc) / (0.75 * u);
    assert_laws_agree(&pstf, &[-1.1, -0.8, -0.5, -0.29, -0.2, -0.1, -0.01], 1e-6);
    assert_eq!(pstf.accel(0.0), 0.0, "no acceleration left at the goal");
    assert!(pstf.energy(0.0).abs() < 1e-12, "E_1(0) = {}", pstf.energy(0.0));
    for x in [-0.2999f64, -0.2, -0.05, -0.003] {
        let want = vc * (x.abs() / u).powf(2.0 / 3.0);
        assert!((pstf.velocity(x) - want).abs() < 1e-9, "speed at {x}: {} vs {want}", pstf.velocity(x));
        let jerk = pstf.accel_slope(x) * pstf.velocity(x);
        assert!((jerk - vc.powi(3) / (4.5 * u * u)).abs() < 1e-9, "jerk at {x}: {jerk}");
    }
    // The same arrival in eq. 3's form, E_1 = k x^2 / 2 from the same speed: its jerk where the
    // segment starts is 4.5 times as large.
    let linear =
        Pstf { arrival: ArrivalShape::Linear, k: vec![pstf.k[0], pstf.k[1], vc * vc / (u * u)], ..pstf.clone() };
    let jerk = linear.accel_slope(-u + 1e-12) * linear.velocity(-u + 1e-12);
    assert!((jerk - vc.powi(3) / (u * u)).abs() < 1e-6, "the linear shape's jerk {jerk}");
    // A PSTF written before the shape was a choice was fitted linear, and loads so.
    assert_eq!(written_without(&pstf, "arrival").arrival, ArrivalShape::Linear);
}

/// The minimum-jerk first segment (`departure_shape`, docs/psm.md, "Departure shape") against
/// finite differences (dE_1/dx = qdd'_1, d qdd'_1/dx = `accel_slope`, the QP's linear forms =
/// evaluation) and against the closed form of a minimum-jerk start from rest with jerk j: with
/// c_0 = 0, E_1(P'_1) = 0 and k_0 = j^(2/3) (6 u)^(1/3) (u = P'_2 - P'_1), the speed after a
/// distance d is `j/2 (6 d / j)^(2/3)`, the phase jerk is j throughout, and d is reached at the
/// time `(6 d / j)^(1/3)` (eq. 3's linear form leaves rest only exponentially slowly).
#[test]
fn the_minimum_jerk_departure_against_closed_forms() {
    let cuts = vec![-1.2, -0.9, -0.4, 0.0];
    let (p0, u, j): (f64, f64, f64) = (-1.2, 0.3, 20.0);
    let k0 = f64::powf(j, 2.0 / 3.0) * (6.0 * u).cbrt();
    // Segment 0 k_0 phi(x) with c_0 = 0 from rest; segments 1 and 2 linear, continuous in
    // qdd'_1 at -0.9 (phi = 1 there).
    let mut pstf = Pstf {
        cuts: cuts.clone(),
        k: vec![k0, 1.0, -3.0],
        c: vec![0.0, 0.0, 0.0],
        e0: 0.0,
        arrival: ArrivalShape::Linear,
        departure: DepartureShape::MinimumJerk,
    };
    pstf.c[1] = k0 - pstf.k[1] * -0.9;
    pstf.c[2] = pstf.k[1] * -0.4 + pstf.c[1] - pstf.k[2] * -0.4;
    assert_laws_agree(&pstf, &[-1.19, -1.1, -0.95, -0.85, -0.5, -0.1], 1e-7);
    assert_eq!(pstf.accel(p0), 0.0, "no acceleration at the start");
    assert!((pstf.accel_on(0, -0.9) - pstf.accel_on(1, -0.9)).abs() < 1e-12, "continuous at P'_2");
    for d in [1e-4, 0.01, 0.1, 0.29] {
        let want = 0.5 * j * (6.0 * d / j).powf(2.0 / 3.0);
        assert!((pstf.velocity(p0 + d) - want).abs() < 1e-9 * want, "speed after {d}: {}", pstf.velocity(p0 + d));
        let jerk = pstf.accel_slope(p0 + d) * pstf.velocity(p0 + d);
        assert!((jerk - j).abs() < 1e-9 * j, "jerk after {d}: {jerk}");
        // The time from d / 2 to d, `(6 d / j)^(1/3) - (3 d / j)^(1/3)` (away from the start,
        // where 1 / qd'_1 is unbounded though integrable).
        let t = pstf.time_between(p0 + 0.5 * d, p0 + d);
        let want = (6.0 * d / j).cbrt() - (3.0 * d / j).cbrt();
        assert!((t - want).abs() < 1e-6 * want, "time from {} to {d}: {t} vs {want}", 0.5 * d);
    }
    // A PSTF written before the shape was a choice was fitted linear, and loads so.
    assert_eq!(written_without(&pstf, "departure").departure, DepartureShape::Linear);
}

#[test]
fn phase_transform_sign_rule_and_split() {
    let (_, t, q) = synthetic(Motion::Scaption);
    let pieces = split(&q, 0.05, &RADIANS);
    assert_eq!(pieces.len(), 2, "a raise and a lower");
    let peak = pieces[0].1;
    assert!((t[peak] - 1.6).abs() < 0.05, "turning point at the top of the raise: {} s", t[peak]);
    let cfg = PsmConfig::scaption();
    for &(a, b) in &pieces {
        let tr = Transform::fit(&q[a..=b], cfg.basis, &RADIANS);
        assert!(
            ((tr.v.transpose() * tr.v) - nalgebra::SMatrix::<f64, 7, 7>::identity()).norm() < 1e-12,
            "V orthogonal"
        );
        let x0 = tr.to_phase(&Vec7::from(q[a]))[0];
        let x1 = tr.to_phase(&Vec7::from(q[b]))[0];
        assert!(x0 < 0.0 && x1.abs() < 1e-12, "q'_1 rises to 0: {x0} -> {x1}");
        let back = tr.from_phase(&tr.to_phase(&Vec7::from(q[(a + b) / 2])));
        assert!((back - Vec7::from(q[(a + b) / 2])).norm() < 1e-12);
    }
    // A wobble smaller than the threshold is not a turning point.
    let wobbly: Vec<[f64; 7]> = (0..200)
        .map(|l| {
            let s = l as f64 / 199.0;
            std::array::from_fn(|i| (s + 0.01 * (40.0 * s).sin()) * (i as f64 + 1.0) * 0.1)
        })
        .collect();
    assert_eq!(split(&wobbly, 0.05, &RADIANS).len(), 1);
}

/// Imitation (only w^p_1 and w^s_4): the splines reproduce Q' at the samples (bounds stated in
/// docs/psm.md) on a real repetition, both sub-movements, and every constraint holds: within
/// 1e-3 rad RMS as printed (no smoothing), within 5e-3 rad with the default minimum-jerk
/// smoothing, which removes what lies above its cutoff.
#[test]
fn imitation_reproduces_q_prime_and_holds_every_constraint() {
    let (m, t, q) = real("m10_s01_e01_positions.txt.gz");
    for (cfg, bound) in
        [(PsmConfig { smoothing_hz: None, ..PsmConfig::scaption() }, 1e-3), (PsmConfig::scaption(), 5e-3)]
    {
        imitation_within(&m, &t, &q, &cfg, bound);
    }
}

fn imitation_within(m: &Model, t: &[f64], q: &[[f64; 7]], cfg: &PsmConfig, bound: f64) {
    let (psm, report) = fit(m, t, q, cfg).unwrap();
    assert_eq!(psm.sub_movements.len(), 2, "raise and lower");
    assert_eq!(report.status(), psm::phase_space::fit::algorithm2::FitStatus::Solved);
    for s in &report.sub_movements {
        let samples = (s.frames.1 - s.frames.0 + 1 - s.reversals) as f64;
        let rms = (s.terms.c4 / (6.0 * samples)).sqrt();
        assert!(rms < bound, "spline RMS {rms} rad, smoothing {:?}", cfg.smoothing_hz);
        let v = &s.verification;
        assert!(v.joint_limit_samples <= JOINT_SAMPLE_TOL && v.joint_limit_dense <= JOINT_DENSE_TOL, "{v:?}");
        assert!(
            v.continuity < EQ_TOL
                && v.accel_continuity < EQ_TOL
                && v.departure < EQ_TOL
                && v.speed_floor < EQ_TOL
                && v.boundary < EQ_TOL
                && v.final_energy < EQ_TOL
                && v.min_energy > 0.0,
            "{v:?}"
        );
        assert!(s.alternations.iter().all(|a| a.pstf.ok && a.spline.ok));
    }
}

/// The torque limit (eq. 14) holds at every sample and, within 0.05 N m, on the dense grid
/// (imitation at 0.5 kg under 16 N m, where the limit binds: results/sweeps/scaption).
#[test]
fn torque_limit_holds_at_samples_and_between_them() {
    let (m, t, q) = real("m10_s01_e01_positions.txt.gz");
    let m1 = m.with_payload(Payload::new(0.5)).unwrap();
    let cfg = PsmConfig::scaption().with_payload(0.5).with_torque_limit(Some(16.0));
    let (_, report) = fit(&m1, &t, &q, &cfg).unwrap();
    for s in &report.sub_movements {
        let v = &s.verification;
        assert!(v.torque_limit_samples <= 1e-6, "{v:?}");
        assert!(v.torque_limit_dense <= 0.05, "{v:?}");
        assert!(v.peak_torque <= 16.0 + 1e-6);
        assert!(
            v.joint_limit_samples <= JOINT_SAMPLE_TOL
                && v.continuity < EQ_TOL
                && v.accel_continuity < EQ_TOL
                && v.departure < EQ_TOL
                && v.speed_floor < EQ_TOL
                && v.boundary < EQ_TOL
        );
    }
}

/// A limit below the gravity torque of the held start is the certificate's error, before any QP
/// (the QP's own infeasibility, naming its families, is tested in closed_loop.rs at 16 N m).
#[test]
fn impossible_torque_limit_is_a_named_error() {
    let (m, t, q) = real("m10_s01_e01_positions.txt.gz");
    let cfg = PsmConfig::scaption().with_torque_limit(Some(2.0));
    let err = fit(&m, &t, &q, &cfg).unwrap_err();
    match &err {
        FitError::StaticallyInfeasible(c) => assert!(c.infeasible() && c.limit_nm < 2.0, "{err}"),
        other => panic!("expected the static certificate, got {other}"),
    }
    assert!(err.to_string().contains("statically infeasible: at frame"), "{err}");
}

/// Along the trade-off family (`PsmConfig::trade_off`) the learner's torque objective C2 falls
/// as the optimising weight rises: from pure imitation, to the pour preset, to a weight twenty
/// times the preset's.
#[test]
fn trade_off_weight_lowers_the_torque_objective() {
    use psm::phase_space::config::POUR_WEIGHT;
    for motion in [Motion::Pour, Motion::Scaption] {
        let (m, t, q) = synthetic(motion);
        let c2 =
            |cfg: &PsmConfig| fit(&m, &t, &q, cfg).unwrap().1.sub_movements.iter().map(|s| s.terms.c2).sum::<f64>();
        let c: Vec<f64> =
            [0.0, POUR_WEIGHT, 20.0 * POUR_WEIGHT].iter().map(|&w| c2(&PsmConfig::trade_off(w))).collect();
        assert!(c[1] < c[0] && c[2] < c[1], "{motion}: C2 {c:?}");
    }
}

/// Every synthetic motion, both presets: learned, solved, constraints verified; with the
/// imitation preset the offline closed loop follows the demonstrated path (time-free mean
/// distance below 0.01 rad, a fifth of the corpus bound; the timing is the PSTF's, a dwell at a
/// turning point the controller's pause: docs/psm.md, section 8) and reaches the goal.
#[test]
fn every_synthetic_motion_is_learned_with_both_presets() {
    for motion in Motion::ALL {
        let (m, t, q) = synthetic(motion);
        for cfg in [PsmConfig::scaption(), PsmConfig::pour()] {
            let (psm, report) = fit(&m, &t, &q, &cfg).unwrap_or_else(|e| panic!("{motion} {}: {e}", cfg.name));
            assert_eq!(report.status(), psm::phase_space::fit::algorithm2::FitStatus::Solved, "{motion} {}", cfg.name);
            for s in &report.sub_movements {
                let v = &s.verification;
                assert!(
                    v.joint_limit_samples <= JOINT_SAMPLE_TOL
                        && v.joint_limit_dense <= JOINT_DENSE_TOL
                        && v.continuity < EQ_TOL
                        && v.accel_continuity < EQ_TOL
                        && v.departure < EQ_TOL
                        && v.speed_floor < EQ_TOL
                        && v.boundary < EQ_TOL
                        && v.min_energy > 0.0,
                    "{motion} {}: {v:?}",
                    cfg.name
                );
            }
            let (q0, qd0) = demo_start(&t, &q);
            let r = rollout(&psm, q0, qd0, 0.001, 3.0 * t[t.len() - 1], None);
            assert!(
                r.time_to_goal_s.is_some() && r.final_error_rad < 1e-2,
                "{motion} {}: {:?} {}",
                cfg.name,
                r.time_to_goal_s,
                r.final_error_rad
            );
            if cfg.name == "scaption" {
                let demo: Vec<Vec7> = q.iter().map(|r| Vec7::from(*r)).collect();
                let path =
                    r.q.iter().map(|p| distance_to_polyline(&Vec7::from(*p), &demo)).sum::<f64>() / r.q.len() as f64;
                assert!(path < 0.01, "{motion}: time-free path error {path} rad");
            }
        }
    }
}

#[test]
fn every_real_scaption_repetition_is_learned_end_to_end() {
    let files = psm::demo::corpus::vicon_files(Some("m10")).unwrap();
    assert_eq!(files.len(), 38, "the shipped scaption recordings");
    for path in files {
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let (m, t, q) = real(&name);
        let (psm, report) = fit(&m, &t, &q, &PsmConfig::scaption()).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(report.status(), psm::phase_space::fit::algorithm2::FitStatus::Solved, "{name}");
        for s in &report.sub_movements {
            let v = &s.verification;
            assert!(
                v.joint_limit_samples <= JOINT_SAMPLE_TOL
                    && v.continuity < EQ_TOL
                    && v.accel_continuity < EQ_TOL
                    && v.departure < EQ_TOL
                    && v.speed_floor < EQ_TOL
                    && v.boundary < EQ_TOL
                    && v.final_energy < EQ_TOL
                    && v.min_energy > 0.0,
                "{name}: {v:?}"
            );
        }
        // From the state the policy is defined to start from, as the harness starts it.
        let (q0, qd0) = psm.start_state();
        let r = rollout(&psm, q0, qd0, 0.001, 3.0 * t[t.len() - 1], None);
        assert!(
            r.time_to_goal_s.is_some() && r.final_error_rad < 1e-2,
            "{name}: goal {:?}, final error {}",
            r.time_to_goal_s,
            r.final_error_rad
        );
    }
}

/// A push mid-motion (velocity and position) returns to the learned phase portrait and the
/// motion still reaches its goal. Eq. 9 as printed (no damping, no portrait pull) does not damp
/// the error: the reason for the two added terms.
#[test]
fn perturbation_recovery() {
    let (m, t, q) = synthetic(Motion::Scaption);
    let (psm, _) = fit(&m, &t, &q, &PsmConfig::scaption()).unwrap();
    let (q0, qd0) = demo_start(&t, &q);
    let mut dq = Vec7::zeros();
    dq[1] = 0.15;
    let mut dqd = Vec7::zeros();
    dqd[0] = -0.8;
    dqd[3] = 0.6;
    let push = StateJump { at_s: 0.8, dq, dqd };
    let r = rollout(&psm, q0, qd0, 0.001, 10.0, Some(push));
    assert!(
        r.time_to_goal_s.is_some() && r.final_error_rad < 1e-2,
        "pushed: {:?} {}",
        r.time_to_goal_s,
        r.final_error_rad
    );
    // Back on the portrait and on the path 0.5 s after the push.
    let k = (1.3 / 0.001) as usize;
    let qk = SVector::from(r.q[k]);
    let qdk = (SVector::from(r.q[k + 1]) - SVector::from(r.q[k - 1])) / 0.002;
    let c = psm.controller();
    let ph = c.phase(&qk, &qdk);
    assert!(
        (ph.xd - ph.portrait).abs() < 0.05 * ph.portrait.max(0.1),
        "phase velocity {} vs portrait {}",
        ph.xd,
        ph.portrait
    );
    let s = &psm.sub_movements[0];
    let qp = s.transform.to_phase(&qk);
    let off = (1..7).map(|i| (s.splines.eval(i - 1, qp[0])[0] - qp[i]).abs()).fold(0.0, f64::max);
    assert!(off < 0.01, "off the learned path by {off} rad");
    // Eq. 9 as printed: the same push leaves an error that has not died out 0.5 s later.
    let mut literal = psm.clone();
    literal.gains.d = 0.0;
    literal.gains.portrait = 0.0;
    let r = rollout(&literal, q0, qd0, 0.001, 1.3, Some(push));
    let qk = SVector::from(r.q[r.q.len() - 1]);
    let qp = s.transform.to_phase(&qk);
    let off_literal = (1..7).map(|i| (s.splines.eval(i - 1, qp[0])[0] - qp[i]).abs()).fold(0.0, f64::max);
    assert!(off_literal > 5.0 * off, "undamped eq. 9: off by {off_literal} vs {off}");
}

#[test]
fn b_branch_and_braking() {
    let (m, t, q) = synthetic(Motion::LateralRaise);
    let (psm, _) = fit(&m, &t, &q, &PsmConfig::scaption()).unwrap();
    // The portrait's law (eq. 3): without the entry from rest, which a fresh controller is in.
    let psm = psm::phase_space::policy::controller::Psm { entry_s: 0.0, ..psm };
    let s = &psm.sub_movements[0];
    let mut c = psm.controller();
    // Moving backwards along q'_1: qdd'_1 = b.
    let mut qp = Vec7::zeros();
    qp[0] = 0.5 * s.pstf.cuts[0];
    for i in 1..7 {
        qp[i] = s.splines.eval(i - 1, qp[0])[0];
    }
    let mut qdp = Vec7::zeros();
    qdp[0] = -0.3;
    let a = s.transform.v.transpose() * c.command(0.0, &s.transform.from_phase(&qp), &(s.transform.v * qdp));
    assert!((a[0] - psm.gains.b).abs() < 1e-12, "qdd'_1 = {} with qd'_1 < 0", a[0]);
    // CD = 1: brake to stop at q_ob; the motion halts before it.
    let q_ob = 0.3 * s.pstf.cuts[0];
    let mut c = psm.controller();
    c.set_obstacle(Some(q_ob));
    let (mut qq, mut qd) = demo_start(&t, &q);
    let mut reached = f64::NEG_INFINITY;
    for _ in 0..4000 {
        let a = c.command(0.0, &qq, &qd);
        qd += a * 0.001;
        qq += qd * 0.001;
        reached = reached.max(s.transform.to_phase(&qq)[0]);
    }
    let ph = c.phase(&qq, &qd);
    assert!(reached < q_ob + 1e-3 && ph.xd.abs() < 1e-2, "reached {reached} with q_ob {q_ob}, qd'_1 {}", ph.xd);
}

#[test]
fn policy_round_trip_gives_bit_identical_commands() {
    let (m, t, q) = real("m10_s10_e01_positions.txt.gz");
    let (mut psm, _) = fit(&m, &t, &q, &PsmConfig::scaption()).unwrap();
    psm.arm = Some(Arm::Left);
    let text = psm.to_json();
    let back = Psm::from_json(&text, "policy.json").unwrap();
    assert_eq!(back, psm);
    let (mut a, mut b) = (psm.controller(), back.controller());
    for (l, row) in q.iter().enumerate().step_by(7) {
        let qq = Vec7::from(*row);
        let qd = Vec7::from_fn(|i, _| 0.1 * ((l + i) as f64).sin());
        let (x, y) = (a.command(0.0, &qq, &qd), b.command(0.0, &qq, &qd));
        assert!(x.iter().zip(y.iter()).all(|(u, v)| u.to_bits() == v.to_bits()));
    }
    // Wrong format or version: a clear error naming the file.
    let e = Psm::from_json(&text.replace("\"version\": 1", "\"version\": 99"), "old.json").unwrap_err().to_string();
    assert!(e.contains("old.json") && e.contains("version 99"), "{e}");
    assert!(Psm::from_json("{}", "empty.json").unwrap_err().to_string().contains("empty.json"));
}

#[test]
fn config_is_validated_and_round_trips() {
    let c = PsmConfig::pour().with_payload(1.0).with_torque_limit(Some(16.0));
    let back = PsmConfig::from_json(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    let mut bad = PsmConfig::scaption();
    bad.theta = 1.5;
    assert!(bad.validate().unwrap_err().to_string().contains("theta"));
    let mut bad = PsmConfig::scaption();
    bad.weights.ws = [0.0; 3];
    assert!(bad.validate().unwrap_err().to_string().contains("weights.ws"));
    let bad = PsmConfig::scaption().with_torque_limit(Some(-1.0));
    assert!(bad.validate().unwrap_err().to_string().contains("torque_limit"));
    let mut bad = PsmConfig::scaption();
    bad.constraints.speed_floor = Some(1.5);
    assert!(bad.validate().unwrap_err().to_string().contains("constraints.speed_floor"));
    let bad = PsmConfig { smoothing_hz: Some(0.0), ..PsmConfig::scaption() };
    assert!(bad.validate().unwrap_err().to_string().contains("smoothing_hz"));
    for hz in [0.0, -1.0, f64::NAN] {
        let bad = PsmConfig { entry_change_hz: Some(hz), ..PsmConfig::scaption() };
        assert!(bad.validate().unwrap_err().to_string().contains("entry_change_hz"), "{hz}");
    }
    for f in [0.0, -1.0, f64::NAN] {
        let bad = PsmConfig { arrival_torque_change: Some(f), ..PsmConfig::scaption() };
        assert!(bad.validate().unwrap_err().to_string().contains("arrival_torque_change"), "{f}");
    }
    // A config file from before these fields reads with their defaults.
    let mut old: serde_json::Value = serde_json::to_value(PsmConfig::scaption()).unwrap();
    old.as_object_mut().unwrap().remove("smoothing_hz");
    old.as_object_mut().unwrap().remove("entry_change_hz");
    old.as_object_mut().unwrap().remove("goal_release");
    old.as_object_mut().unwrap().remove("arrival_torque_change");
    for f in ["accel_continuity", "departure", "speed_floor"] {
        old["constraints"].as_object_mut().unwrap().remove(f);
    }
    assert_eq!(PsmConfig::from_json(&old.to_string()).unwrap(), PsmConfig::scaption());
    assert!(PsmConfig::preset("dance").unwrap_err().to_string().contains("dance"));
    // A payload mismatch between model and config is refused.
    let (m, t, q) = synthetic(Motion::LateralRaise);
    assert!(fit(&m, &t, &q, &PsmConfig::scaption().with_payload(1.0)).is_err());
}

/// The learner's torque model (`model_torque`) along a fitted motion equals full inverse
/// dynamics (our RNEA, itself checked against MuJoCo's mj_inverse) at the path's state: q on the
/// path, qd = V [1, f'] sqrt(2 E_1) (eq. 6), qdd = V qdd_hat (eq. 7). Without Coriolis it equals
/// RNEA without velocity terms (eq. 11).
#[test]
fn fitted_torque_rows_match_full_inverse_dynamics() {
    use psm::phase_space::fit::torque_rows::model_torque;
    use psm::phase_space::policy::path::path_point;
    use psm::robot::rnea::{rnea, Terms};
    let (m, t, q) = real("m10_s01_e01_positions.txt.gz");
    let m1 = m.with_payload(Payload::new(1.0)).unwrap();
    let (policy, _) = fit(&m1, &t, &q, &PsmConfig::scaption().with_payload(1.0)).unwrap();
    let mut data = Data::new(&m1);
    let mut worst = 0.0f64;
    for s in &policy.sub_movements {
        let (a, b) = (s.pstf.cuts[0], s.pstf.cuts[s.pstf.cuts.len() - 1]);
        for k in 0..=40 {
            let x = a + (b - a) * k as f64 / 40.0;
            let (qhat, qddhat) = path_point(&s.pstf, &s.splines, x);
            let mut dir = Vec7::zeros();
            dir[0] = 1.0;
            for i in 0..6 {
                dir[i + 1] = s.splines.eval(i, x)[1];
            }
            let qj = s.transform.from_phase(&qhat);
            let qd = s.transform.v * dir * s.pstf.velocity(x);
            let qdd = s.transform.v * qddhat;
            for (coriolis, terms) in [(true, Terms::FULL), (false, Terms::NO_VELOCITY)] {
                let ours = model_torque(&m1, &mut data, &s.transform, &s.pstf, &s.splines, x, coriolis);
                let oracle = Vec7::from_column_slice(
                    rnea(&m1, &mut data, qj.as_slice(), qd.as_slice(), qdd.as_slice(), terms).unwrap(),
                );
                worst = worst.max((ours - oracle).amax() / oracle.amax().max(1.0));
            }
        }
    }
    assert!(worst < 1e-12, "model torque vs RNEA: {worst:e}");
}

/// A repetition that begins with a small backward drift along q'_1 (m10 s10 e02: 3 frames) starts
/// its first sub-movement at the turning point: the lowest q'_1, where it is at rest.
#[test]
fn sub_movement_starts_at_its_turning_point() {
    let (_, t, q) = real("m10_s10_e02_positions.txt.gz");
    let cfg = PsmConfig::scaption();
    let piece = split(&q, cfg.reversal_fraction, &RADIANS)[0];
    let sub = SubDemo::new(&t, &q, piece, &cfg, &RADIANS);
    let tr = &sub.transform;
    let x: Vec<f64> = (piece.0..=piece.1).map(|l| tr.to_phase(&Vec7::from(q[l]))[0]).collect();
    let lowest = x.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(x[0] > lowest, "the file no longer starts backwards");
    assert!(sub.frames.0 > piece.0, "{:?} vs {:?}", sub.frames, piece);
    assert_eq!(sub.qp[0][0], lowest);
    assert_eq!(sub.t[0], 0.0);
    assert!(sub.qp.windows(2).all(|w| w[1][0] > w[0][0]));
    // At rest there: far below the backward speed's energy at the first frame.
    let backward = 0.5 * ((x[1] - x[0]) / (t[1] - t[0])).powi(2);
    assert!(sub.e0 < 0.1 * backward, "e0 {} vs {}", sub.e0, backward);
}

/// The minimum-jerk smoothing (`smoothing_hz`) against finite differences of the motion itself:
/// on a real repetition whose first segment the unsmoothed pieces wiggle through (m10 s01 e02),
/// the offline closed loop's jerk (third differences of q on a 10 ms grid, the corpus metric's
/// grid) falls to less than a quarter, and the path stays within 0.01 rad of the demonstrated one.
#[test]
fn smoothing_lowers_the_learned_motions_jerk() {
    let (m, t, q) = real("m10_s01_e02_positions.txt.gz");
    let demo: Vec<Vec7> = q.iter().map(|r| Vec7::from(*r)).collect();
    let jerk = |cfg: &PsmConfig| -> (f64, f64) {
        let (psm, _) = fit(&m, &t, &q, cfg).unwrap();
        let (q0, qd0) = psm.start_state();
        let r = rollout(&psm, q0, qd0, 0.001, 2.0 * t[t.len() - 1], None);
        let g: Vec<Vec7> = r.q.iter().step_by(10).map(|p| Vec7::from(*p)).collect();
        let j: Vec<f64> =
            g.windows(4).map(|w| ((w[3] - w[2] * 3.0 + w[1] * 3.0 - w[0]) / 1e-6).norm_squared()).collect();
        let path = r.q.iter().map(|p| distance_to_polyline(&Vec7::from(*p), &demo)).sum::<f64>() / r.q.len() as f64;
        ((j.iter().sum::<f64>() / j.len() as f64).sqrt(), path)
    };
    let (rough, _) = jerk(&PsmConfig { smoothing_hz: None, ..PsmConfig::scaption() });
    let (smooth, path) = jerk(&PsmConfig::scaption());
    assert!(smooth < 0.25 * rough, "jerk RMS {smooth} rad/s^3 smoothed, {rough} without");
    assert!(path < 0.01, "time-free path error {path} rad");
}

/// The phase transform in inertia-scaled joint coordinates (`inertia_metric`): V V^-1 = I, unit
/// columns, the sign rule, and round trips, on m09 s02 e03 with the hand mapped (its wrist rolls
/// by radians where the shoulder moves less); the first direction then gives the wrist joints a
/// smaller share than in radians (the control: the same frames with the paper's scale).
#[test]
fn inertia_scaled_transform_is_an_exact_inverse_and_weighs_the_wrist_less() {
    use psm::phase_space::fit::algorithm2::phase_scale;
    let d = read(&psm::demo::corpus::vicon("m09_s02_e03_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options { mapping: psm::correspondence::Mapping::Hand, ..Options::default() });
    let cfg = PsmConfig { inertia_metric: true, ..PsmConfig::scaption() };
    let scale = phase_scale(&model, &mut Data::new(&model), &c.q, &cfg);
    assert!(scale.iter().all(|&w| w > 0.0) && scale[0] > 5.0 * scale[6], "sqrt of the inertia's diagonal: {scale:?}");
    let wrist_share = |tr: &Transform| {
        (4..7).map(|j| tr.v[(j, 0)].abs()).sum::<f64>() / (0..7).map(|j| tr.v[(j, 0)].abs()).sum::<f64>()
    };
    let scaled = Transform::fit(&c.q, cfg.basis, &scale);
    let radians = Transform::fit(&c.q, cfg.basis, &RADIANS);
    assert!(((scaled.v * scaled.inverse()) - nalgebra::SMatrix::<f64, 7, 7>::identity()).norm() < 1e-12);
    for i in 0..7 {
        assert!((scaled.v.column(i).norm() - 1.0).abs() < 1e-12, "column {i} of V is a unit vector");
    }
    let (x0, x1) = (scaled.to_phase(&Vec7::from(c.q[0]))[0], scaled.to_phase(&Vec7::from(c.q[c.q.len() - 1]))[0]);
    assert!(x0 < 0.0 && x1.abs() < 1e-12, "q'_1 rises to 0: {x0} -> {x1}");
    let mid = Vec7::from(c.q[c.q.len() / 2]);
    assert!((scaled.from_phase(&scaled.to_phase(&mid)) - mid).norm() < 1e-12);
    assert!(radians.inverse.is_none() && scaled.inverse.is_some());
    assert!(
        wrist_share(&scaled) < 0.95 * wrist_share(&radians),
        "wrist share of the first direction: {} scaled, {} in radians",
        wrist_share(&scaled),
        wrist_share(&radians)
    );
}
