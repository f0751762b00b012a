//! The plants the controller does not know, against oracles: the named plants' figures against
//! the URDF they are derived from, every draw physically valid in MuJoCo (positive masses, mass
//! matrix positive definite, the triangle inequality), the control period's zero-order hold and
//! delay step for step, the encoders' quantisation and noise, the drive's velocity estimate
//! against a first-order low-pass's closed form, and MuJoCo's forcerange as the motor limit.
mod common;

use psm::closed_loop::interface::{Encoder, Interface, Sensor};
use psm::closed_loop::plant::{Plant, DAMPING_PER_EFFORT, FRICTION_PER_EFFORT, YUMI_EFFORT_NM};
use psm::closed_loop::{run, Policy, Record, Rig, RunOptions};
use psm::robot::{Arm, Model, Payload, Vec7};

#[test]
fn the_yumi_plants_joint_effects_follow_the_urdfs_efforts() {
    let effort = Model::yumi(Arm::Right).unwrap().effort();
    assert_eq!(effort, YUMI_EFFORT_NM.to_vec(), "models/yumi/yumi.urdf's efforts, kinematic order");
    let p = Plant::yumi();
    for (j, e) in effort.iter().enumerate() {
        assert!((p.frictionloss_nm[j] - FRICTION_PER_EFFORT * e).abs() < 1e-12);
        assert!((p.damping_nms[j] - DAMPING_PER_EFFORT * e).abs() < 1e-12);
    }
    p.validate().unwrap();
    assert!(!p.is_deterministic() && Plant::ideal().is_deterministic() && Plant::payload_unknown().is_deterministic());
}

#[test]
fn draws_are_seeded_and_stay_inside_the_plants_spreads() {
    let p = Plant::yumi();
    assert_eq!(p.draw(7, 3), p.draw(7, 3));
    assert_ne!(p.draw(7, 3).mass_factor, p.draw(7, 4).mass_factor);
    assert_ne!(p.draw(7, 3).mass_factor, p.draw(8, 3).mass_factor);
    for trial in 0..50 {
        let d = p.draw(1, trial);
        for j in 0..7 {
            let f = d.frictionloss_nm[j] / p.frictionloss_nm[j];
            assert!((1.0 - p.joint_spread..=1.0 + p.joint_spread).contains(&f), "friction factor {f}");
            let m = d.mass_factor[j];
            assert!((1.0 - p.mass_spread..=1.0 + p.mass_spread).contains(&m), "mass factor {m}");
            assert!(d.com_shift_m[j].iter().all(|s| s.abs() <= p.com_shift_m));
        }
    }
    let ideal = Plant::ideal().draw(1, 0);
    assert!(ideal.mass_factor == [1.0; 7] && ideal.frictionloss_nm == [0.0; 7]);
    assert_eq!(ideal.interface, Interface { noise_seed: ideal.interface.noise_seed, ..Interface::ideal() });
}

/// Every link of a drawn plant has a positive mass and principal inertias that meet the triangle
/// inequality, and MuJoCo's mass matrix of the arm is positive definite (its Cholesky factor
/// exists) at random poses; the masses are the URDF's times the draw's factors.
#[test]
fn drawn_plants_are_physically_valid_in_mujoco() {
    let p = Plant { mass_spread: 0.9, com_shift_m: 0.05, ..Plant::yumi() };
    let nominal = Rig::yumi(Arm::Right, Payload::none()).unwrap();
    for trial in 0..20 {
        let d = p.draw(11, trial);
        let mut rig = Rig::drawn(Arm::Right, Payload::new(1.0), None, &d).unwrap();
        let bodies = rig.sim.arm(Arm::Right).bodies.clone();
        for (k, &b) in bodies.iter().enumerate() {
            let (m, m0) = (rig.sim.model().body_mass()[b], nominal.sim.model().body_mass()[b]);
            assert!(m > 0.0 && (m - m0 * d.mass_factor[k]).abs() < 1e-12 * m0, "link {k}: {m} vs {m0}");
            let [a, bb, c] = rig.sim.model().body_inertia()[b];
            assert!(a + bb >= c && bb + c >= a && a + c >= bb, "link {k}: {a} {bb} {c}");
        }
        let q: [f64; 7] = std::array::from_fn(|j| 0.3 * ((trial * 7 + j) as f64).sin());
        let mm = rig.sim.mass_matrix(Arm::Right, &q).unwrap();
        assert!(mm.cholesky().is_some(), "draw {trial}: mass matrix not positive definite");
    }
}

/// A policy that commands the time it was asked at (qdd = t on every joint) and remembers the
/// joint angles it was given.
struct Clock {
    seen: Vec<(f64, Vec7)>,
}

impl Policy for Clock {
    fn command(&mut self, t: f64, q: &Vec7, _qd: &Vec7) -> (Vec7, Vec7) {
        self.seen.push((t, *q));
        (Vec7::repeat(t), *q)
    }
    fn nominal_end(&self) -> f64 {
        0.1
    }
}

/// The clock policy run for 0.1 s from home on `interface`: the record and what the policy saw.
fn clock_run(interface: Interface) -> (Record, Clock) {
    let mut rig = Rig::yumi(Arm::Right, Payload::none()).unwrap();
    rig.interface = interface;
    let mut clock = Clock { seen: Vec::new() };
    let q0 = Vec7::from(psm::mujoco::mjcf::YUMI_HOME_RIGHT);
    let rec = run(&mut rig, &mut clock, &q0, &Vec7::zeros(), &RunOptions { settle_s: 0.0, ..RunOptions::default() });
    (rec, clock)
}

/// At a 4 ms period with a delay of one period, the command on the motors at step k is the one
/// computed at the control instant one period before the last (the first one until then), held
/// for the period; the policy is asked every 4 ms only. The ideal interface (the control) asks it
/// every step and applies its answer at once.
#[test]
fn the_control_period_holds_the_torque_and_delays_it_one_period() {
    let slow = Interface { period_steps: 4, delay_periods: 1, ..Interface::ideal() };
    slow.validate().unwrap();
    let (rec, clock) = clock_run(slow);
    let (t, qdd) = (&rec.t, &rec.qdd_des);
    assert_eq!(clock.seen.len(), t.len().div_ceil(4), "asked once per period");
    for (k, (&tk, cmd)) in t.iter().zip(qdd).enumerate() {
        let instant = (k / 4) * 4;
        let computed_at = if instant < 4 { 0.0 } else { t[instant - 4] };
        assert!((cmd[0] - computed_at).abs() < 1e-12, "step {k} (t {tk}): command of t = {}", cmd[0]);
    }
    let (rec, clock) = clock_run(Interface::ideal());
    assert_eq!(clock.seen.len(), rec.t.len());
    assert!(rec.t.iter().zip(&rec.qdd_des).all(|(tk, c)| (c[0] - tk).abs() < 1e-15));
}

/// The encoders' readings are multiples of their resolution, and off the true angles by the
/// noise's standard deviation (within 10%, over every reading of a run); without noise or
/// resolution (the control) the policy reads the true angles.
#[test]
fn encoders_quantise_and_add_their_noise() {
    let (res, sigma) = (1e-5, 2e-4);
    let enc = Encoder { resolution_rad: res, noise_rad: sigma, velocity_cutoff_hz: 100.0 };
    let noisy = Interface { encoder: Some(enc), noise_seed: 5, ..Interface::ideal() };
    let (rec, clock) = clock_run(noisy);
    let mut sq = 0.0;
    let mut n = 0;
    for ((_, read), truth) in clock.seen.iter().zip(&rec.q) {
        for j in 0..7 {
            let steps = read[j] / res;
            assert!((steps - steps.round()).abs() < 1e-6, "reading {} not a multiple of {res}", read[j]);
            sq += (read[j] - truth[j]).powi(2);
            n += 1;
        }
    }
    let sd = (sq / n as f64).sqrt();
    assert!((sd - sigma).abs() < 0.1 * sigma, "reading error {sd} rad, noise {sigma} rad");
    let (rec, exact) = clock_run(Interface::ideal());
    assert!(exact.seen.iter().zip(&rec.q).all(|((_, read), truth)| read.as_slice() == truth.as_slice()));
}

/// The drive's velocity estimate (backward differences of the readings over the period T, then
/// the first-order low-pass y += a (x - y), a = T / (T + 1 / (2 pi f_c))) on a sine of angular
/// frequency w: after the transient its amplitude is the closed form of that discrete filter,
/// 2 sin(w T / 2) / T * a / |1 - (1 - a) e^(-i w T)| (within 0.5%); a faster cut-off follows the
/// true amplitude more closely (the control: the filter is what attenuates).
#[test]
fn the_velocity_estimate_is_a_first_order_low_pass_of_the_readings() {
    let (period, w, amp) = (0.004, 2.0 * std::f64::consts::PI * 20.0, 0.1);
    let amplitude = |fc: f64| {
        let enc = Encoder { resolution_rad: 0.0, noise_rad: 0.0, velocity_cutoff_hz: fc };
        let i = Interface { period_steps: 4, encoder: Some(enc), ..Interface::ideal() };
        let mut s = Sensor::new(&i, &Vec7::repeat(amp * w));
        // The estimate's sine and cosine parts over 80 whole periods of the sine, after 1000 samples.
        let (mut a, mut b, n) = (0.0, 0.0, 1000);
        for k in 0..2000 {
            let t = k as f64 * period;
            let (_, v) = s.read(&Vec7::repeat(amp * (w * t).sin()), &Vec7::zeros());
            if k >= 1000 {
                a += v[0] * (w * t).sin();
                b += v[0] * (w * t).cos();
            }
        }
        2.0 / n as f64 * (a * a + b * b).sqrt()
    };
    for fc in [40.0, 80.0] {
        let alpha = period / (period + 1.0 / (2.0 * std::f64::consts::PI * fc));
        let (c, s) = ((w * period).cos(), (w * period).sin());
        let filter = alpha / ((1.0 - (1.0 - alpha) * c).powi(2) + ((1.0 - alpha) * s).powi(2)).sqrt();
        let expected = amp * 2.0 * (w * period / 2.0).sin() / period * filter;
        let got = amplitude(fc);
        assert!((got - expected).abs() < 0.005 * expected, "f_c {fc} Hz: amplitude {got}, closed form {expected}");
    }
    assert!(amplitude(80.0) > amplitude(40.0));
}

/// MuJoCo's forcerange is the plant's motor limit: with the plant's motors at half the efforts the
/// controller clamps at, the force MuJoCo applies never exceeds half the effort, while the
/// controller commands more; the nominal motors (the control) apply what is commanded.
#[test]
fn the_plants_motor_limit_is_mujocos_forcerange() {
    let weak = Plant { motor_limit: 0.5, ..Plant::ideal() };
    let mut rig = Rig::drawn(Arm::Right, Payload::new(1.0), None, &weak.draw(0, 0)).unwrap();
    let q0 = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let effort = rig.model.effort();
    let command = [effort[0], effort[1], effort[2], effort[3], 0.0, 0.0, 0.0];
    rig.sim.set_arm_state(Arm::Right, &q0, &[0.0; 7]).unwrap();
    rig.sim.set_arm_ctrl(Arm::Right, &command).unwrap();
    rig.sim.data.step();
    let applied = rig.sim.arm_actuator_force(Arm::Right);
    for j in 0..4 {
        assert!((applied[j].abs() - 0.5 * effort[j]).abs() < 1e-9, "joint {j}: {} of {}", applied[j], effort[j]);
    }
    let mut nominal = Rig::yumi(Arm::Right, Payload::new(1.0)).unwrap();
    nominal.sim.set_arm_state(Arm::Right, &q0, &[0.0; 7]).unwrap();
    nominal.sim.set_arm_ctrl(Arm::Right, &command).unwrap();
    nominal.sim.data.step();
    let full = nominal.sim.arm_actuator_force(Arm::Right);
    assert!((0..4).all(|j| (full[j] - effort[j]).abs() < 1e-9), "{full:?}");
}

#[test]
fn bad_plants_are_errors_naming_the_field() {
    let e = Plant::from_json(r#"{"control_period_s": 0.0025}"#).unwrap_err().to_string();
    assert!(e.contains("control_period_s"), "{e}");
    let e = Plant::from_json(r#"{"mass_spread": 1.2}"#).unwrap_err().to_string();
    assert!(e.contains("mass_spread"), "{e}");
    let e = Plant::from_json(r#"{"frictionlos_nm": [0,0,0,0,0,0,0]}"#).unwrap_err().to_string();
    assert!(e.contains("frictionlos_nm"), "{e}");
    let e = Plant::named("real").unwrap_err().to_string();
    assert!(e.contains("yumi") && e.contains("FILE.json"), "{e}");
    let p = Plant::from_json(r#"{"name": "slow", "control_period_s": 0.008}"#).unwrap();
    assert_eq!((p.name.as_str(), p.draw(0, 0).interface.period_steps), ("slow", 8));
}

/// The true payload's centre of mass, moved by s from where the controller believes it, changes
/// the static torques MuJoCo needs (`mj_inverse` at rest) by the closed form
/// -(z_i x s) . (m g) at every joint i (z_i its axis in the world): none for a shift along gravity,
/// and the one the formula gives for a horizontal one.
#[test]
fn the_payloads_centre_of_mass_moves_the_static_torques_as_the_closed_form() {
    let (arm, kg) = (Arm::Right, 1.0);
    let q = [0.3, -1.0, 0.5, 0.2, 0.4, 0.3, 0.1];
    let torques = |world_shift: [f64; 3]| {
        let mut rig = Rig::yumi(arm, Payload::new(kg)).unwrap();
        rig.sim.set_arm_state(arm, &q, &[0.0; 7]).unwrap();
        rig.sim.data.forward();
        // The shift is given in the world; the plant takes it in the payload body's frame.
        let body = rig.sim.arm(arm).payload_body.unwrap();
        let r = rig.sim.data.xmat()[body];
        let local: [f64; 3] = std::array::from_fn(|c| (0..3).map(|k| r[3 * k + c] * world_shift[k]).sum());
        rig.sim.shift_payload_com(arm, local).unwrap();
        let tau = rig.sim.inverse(arm, &q, &[0.0; 7], &[0.0; 7]).unwrap();
        let dofs = rig.sim.arm(arm).dof.clone();
        let axes: Vec<[f64; 3]> =
            dofs.iter().map(|&d| rig.sim.data.xaxis()[rig.sim.model().dof_jntid()[d] as usize]).collect();
        let g = rig.sim.model().opt().gravity;
        (tau, axes, g)
    };
    let (base, axes, g) = torques([0.0; 3]);
    let (vertical, _, _) = torques([0.0, 0.0, 0.04]);
    for j in 0..7 {
        assert!(
            (vertical[j] - base[j]).abs() < 1e-9,
            "joint {j}: a shift along gravity moved {}",
            vertical[j] - base[j]
        );
    }
    let s = [0.03, -0.02, 0.0];
    let (moved, _, _) = torques(s);
    let cross =
        |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    for j in 0..7 {
        let zs = cross(axes[j], s);
        let expected = -(0..3).map(|k| zs[k] * kg * g[k]).sum::<f64>();
        assert!(
            (moved[j] - base[j] - expected).abs() < 1e-9,
            "joint {j}: {} vs the closed form {expected}",
            moved[j] - base[j]
        );
    }
    assert!((0..7).any(|j| (moved[j] - base[j]).abs() > 0.05), "the horizontal shift moves some joint's torque");
}
