//! The plant's joint effects against closed forms, on a one-joint model in MuJoCo: viscous damping
//! (the velocity's decay), Coulomb friction (`frictionloss`: the stiction band and the sliding
//! acceleration), and the MJCF writer's plant options on the YuMi (what MuJoCo compiles is the
//! URDF's damping plus the extra, and the friction asked for; none by default).
mod common;

use mujoco_rs::prelude::*;
use psm::closed_loop::{metrics, run, Metrics, PsmPolicy, Record, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::Demonstration;
use psm::mujoco::mjcf::{mjcf_from_urdf_file, MjcfOptions};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::phase_space::policy::rollout::demo_start;
use psm::robot::model::YUMI_URDF;
use psm::robot::{Model, Payload, Vec7};

/// Inertia about the hinge [kg m^2] of the one-joint model (its body's; armature adds to it).
const I_ZZ: f64 = 0.05;
/// Time step [s].
const H: f64 = 0.001;

/// A body on a vertical hinge (no gravity about it), with the joint's `attributes`.
fn one_joint(attributes: &str) -> MjData<Box<MjModel>> {
    let xml = format!(
        r#"<mujoco><option timestep="{H}" integrator="Euler" gravity="0 0 0"/>
        <worldbody><body><joint name="j" type="hinge" axis="0 0 1" {attributes}/>
        <inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 {I_ZZ}"/></body></worldbody></mujoco>"#
    );
    MjData::new(Box::new(MjModel::from_xml_string(&xml).unwrap()))
}

/// Runs `steps` steps with `torque` [N m] applied from velocity `w0` [rad/s]; the velocity after.
fn spin(data: &mut MjData<Box<MjModel>>, w0: f64, torque: f64, steps: usize) -> f64 {
    data.qvel_mut()[0] = w0;
    for _ in 0..steps {
        data.qfrc_applied_mut()[0] = torque;
        data.step();
    }
    data.qvel()[0]
}

/// Viscous damping b on inertia M = I + armature: MuJoCo's Euler step treats it implicitly,
/// w_{k+1} = w_k M / (M + h b), which tends to w0 exp(-b t / M): with x = h b / M, after N steps
/// ln(w / w_exp) = N (x^2/2 - x^3/3 + ...), between 0 and N x^2 / 2. Without damping nothing
/// decays (the control: the decay is the damping's).
#[test]
fn damping_decays_the_velocity_as_the_closed_form() {
    let (b, armature, w0, steps) = (0.2, 0.01, 2.0, 1000);
    let m = I_ZZ + armature;
    let mut data = one_joint(&format!(r#"damping="{b}" armature="{armature}""#));
    let w = spin(&mut data, w0, 0.0, steps);
    let discrete = w0 * (m / (m + H * b)).powi(steps as i32);
    let continuous = w0 * (-b * steps as f64 * H / m).exp();
    assert!((w - discrete).abs() < 1e-12 * w0, "MuJoCo {w}, implicit Euler {discrete}");
    let x = H * b / m;
    let gap = (w / continuous).ln();
    assert!(gap > 0.0 && gap <= steps as f64 * x * x / 2.0, "MuJoCo {w}, exp {continuous}: ln ratio {gap}");
    let mut undamped = one_joint(&format!(r#"armature="{armature}""#));
    assert!((spin(&mut undamped, w0, 0.0, steps) - w0).abs() < 1e-12);
}

/// Coulomb friction f: a torque inside the band does not move the joint from rest (MuJoCo's
/// friction is a soft constraint: with its default solref the joint creeps, by less than 1% of
/// what the same torque does without friction); twice f slides it at (2f - f) / M. Without
/// friction the smaller torque accelerates it as M's closed form (the control).
#[test]
fn frictionloss_holds_inside_its_band_and_slides_outside() {
    let (f, t_s) = (0.3, 1.0);
    let steps = (t_s / H) as usize;
    let mut held = one_joint(&format!(r#"frictionloss="{f}""#));
    let w_in = spin(&mut held, 0.0, 0.5 * f, steps);
    let free_w = 0.5 * f / I_ZZ * t_s;
    assert!(w_in.abs() < 1e-2 * free_w, "inside the band: {w_in} rad/s (free: {free_w})");
    let mut sliding = one_joint(&format!(r#"frictionloss="{f}""#));
    let w_out = spin(&mut sliding, 0.0, 2.0 * f, steps);
    let expected = (2.0 * f - f) / I_ZZ * t_s;
    assert!((w_out - expected).abs() < 0.02 * expected, "outside the band: {w_out} rad/s, expected {expected}");
    let mut frictionless = one_joint("");
    let w_free = spin(&mut frictionless, 0.0, 0.5 * f, steps);
    assert!((w_free - free_w).abs() < 1e-9 * free_w, "{w_free} vs {free_w}");
}

/// The writer's plant options reach MuJoCo joint by joint, on top of the URDF's damping; the
/// defaults write none (the committed model has no friction, `tests/model_files.rs`).
#[test]
fn the_mjcf_writers_plant_options_reach_mujoco() {
    let nominal = mjcf_from_urdf_file(YUMI_URDF.as_ref(), &MjcfOptions::default()).unwrap();
    assert!(!nominal.contains("frictionloss"));
    let opts = MjcfOptions { extra_damping: 0.5, frictionloss: 0.2, ..MjcfOptions::default() };
    let plant = mjcf_from_urdf_file(YUMI_URDF.as_ref(), &opts).unwrap();
    let (m0, m1) = (MjModel::from_xml_string(&nominal).unwrap(), MjModel::from_xml_string(&plant).unwrap());
    let nv = m0.ffi().nv as usize;
    assert_eq!(nv, m1.ffi().nv as usize);
    assert!(nv >= 14, "both arms' joints: {nv}");
    for d in 0..nv {
        assert!((m1.dof_damping()[d] - m0.dof_damping()[d] - 0.5).abs() < 1e-12, "dof {d}");
        assert_eq!((m0.dof_frictionloss()[d], m1.dof_frictionloss()[d]), (0.0, 0.2), "dof {d}");
    }
}

/// The imitation PSM of `d` (learned on our model, no payload), and a function that runs it on a
/// rig from the demonstration's start and measures the run against the demonstration.
fn psm_runs_on(d: &Demonstration) -> impl Fn(Rig) -> (Record, Metrics) + '_ {
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, d, &Options::default());
    let (policy, _) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let (q0, qd0) = demo_start(&c.t, &c.q);
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    move |mut rig: Rig| {
        let mut p = PsmPolicy { controller: policy.controller(), duration: d.duration() };
        let rec = run(&mut rig, &mut p, &q0, &qd0, &RunOptions::default());
        let m = metrics(&rec, &model, &c.t, &c.q, &goal, None);
        (rec, m)
    }
}

/// Physics can disagree with the learner: the same PSM, run on a plant with joint friction and
/// damping its model does not know, follows the demonstration less well than on the ideal plant;
/// on a plant written with no mismatch (the control) it runs step for step as on the committed
/// model.
#[test]
fn a_plant_the_controller_does_not_know_moves_the_outcome() {
    let d = common::scaption();
    let on = psm_runs_on(&d);
    let (ideal, ideal_m) = on(Rig::yumi(d.arm, Payload::none()).unwrap());
    let (same, _) = on(Rig::on_plant(d.arm, Payload::none(), &MjcfOptions::default()).unwrap());
    assert_eq!(ideal.q, same.q, "a plant with no mismatch is the committed model");
    let rough = MjcfOptions { extra_damping: 0.5, frictionloss: 1.0, ..MjcfOptions::default() };
    let (_, rough_m) = on(Rig::on_plant(d.arm, Payload::none(), &rough).unwrap());
    assert!(
        rough_m.tracking_rms_rad > ideal_m.tracking_rms_rad + 0.005,
        "tracking RMS: ideal {} rad, with friction and damping {} rad",
        ideal_m.tracking_rms_rad,
        rough_m.tracking_rms_rad
    );
    assert!(rough_m.path_error_mean_rad > ideal_m.path_error_mean_rad, "{rough_m:?}");
}

/// A payload the controller does not know: the PSM learned and run believing there is none, on
/// MuJoCo's arm carrying 0.5 and 1.5 kg, follows the demonstration worse the heavier the payload;
/// told the true payload, the rig is the ideal one again and the run is the same step for step.
#[test]
fn an_unknown_payload_costs_tracking_and_the_truth_restores_it() {
    let d = common::scaption();
    let runs = psm_runs_on(&d);
    let on = |rig: Rig| {
        let (rec, m) = runs(rig);
        (rec, m.tracking_rms_rad)
    };
    let unknown = |kg: f64| on(Rig::yumi(d.arm, Payload::new(kg)).unwrap().believing(Payload::none()).unwrap());
    let (_, none) = on(Rig::yumi(d.arm, Payload::none()).unwrap());
    let ((_, light), (_, heavy)) = (unknown(0.5), unknown(1.5));
    assert!(none < light && light < heavy, "tracking RMS [rad]: 0 kg {none}, unknown 0.5 kg {light}, 1.5 kg {heavy}");
    let (told, _) = on(Rig::yumi(d.arm, Payload::new(1.5)).unwrap().believing(Payload::new(1.5)).unwrap());
    let (ideal, _) = on(Rig::yumi(d.arm, Payload::new(1.5)).unwrap());
    assert_eq!(told.q, ideal.q, "told the true payload, the run is the ideal one");
}
