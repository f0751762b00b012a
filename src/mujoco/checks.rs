//! Agreement checks between our rigid-body model and its oracles: MuJoCo (FK, mass matrix,
//! inverse dynamics with Coriolis, payload changes, energy, gravity compensation), finite
//! differences (Jacobians) and RNEA itself (CRBA columns). The test suite asserts them;
//! `validate` prints them as a table. Each returns the worst error it met and the tolerance it
//! is held to; tolerances are in [`tol`], each with the reason for its size.
use mujoco_rs::mujoco_c::mjtDisableBit;
use nalgebra::{DMatrix, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::error::ModelError;
use crate::mujoco::sim::Sim;
use crate::robot::crba::mass_matrix;
use crate::robot::data::Data;
use crate::robot::fk::{forward_kinematics, frame_pose};
use crate::robot::jacobian::link_jacobian;
use crate::robot::model::{Arm, Model, Payload};
use crate::robot::rnea::{gravity, rnea, Terms};

/// Tolerances, each with why it is that size.
pub mod tol {
    /// FK vs MuJoCo, absolute [m] and on rotation-matrix entries: both compose the same
    /// transforms in double precision, differing by rounding only (~1e-15 per product).
    pub const FK: f64 = 1e-9;
    /// Mass matrix, gravity and full inverse dynamics vs MuJoCo, relative (2-norm of the
    /// difference over the 2-norm of MuJoCo's value): MuJoCo diagonalises each inertia at
    /// compile time and works about the centre of mass, we work about link origins; the two
    /// agree to rounding, far below this.
    pub const DYNAMICS_REL: f64 = 1e-8;
    /// CRBA vs the columns of M built by RNEA, relative: the same model, two algorithms.
    pub const CRBA_RNEA_REL: f64 = 1e-12;
    /// Finite-difference step [rad] for Jacobians (central differences, error O(h^2)).
    pub const FD_STEP: f64 = 1e-6;
    /// Jacobian vs central differences, absolute: truncation ~h^2 = 1e-12 plus rounding
    /// ~eps/h = 2e-10.
    pub const JACOBIAN_FD: f64 = 1e-8;
    /// Payload change: the change in g and M that 1 kg causes, ours vs MuJoCo's, relative.
    pub const PAYLOAD_REL: f64 = 1e-8;
    /// Smallest order of convergence of the energy drift accepted for RK4 (4 in theory; 3.5
    /// leaves room for the drift's own noise between two step sizes).
    pub const ENERGY_ORDER_RK4: f64 = 3.5;
    /// Smallest order accepted for MuJoCo's semi-implicit Euler (1 in theory).
    pub const ENERGY_ORDER_EULER: f64 = 0.8;
    /// Gravity compensation: largest joint motion [rad] in 2 s when the motors apply our g(q).
    /// Exact compensation leaves only rounding, amplified by the unstable hanging poses.
    pub const GRAVITY_HOLD: f64 = 1e-6;
    /// URDF vs compiled MJCF, absolute, SI units: the MJCF is written with round-trip decimal
    /// numbers; MuJoCo's eigen-decomposition of inertias adds rounding only.
    pub const MJCF_AGREEMENT: f64 = 1e-9;
}

/// The outcome of one check.
#[derive(Debug, Clone, Serialize)]
pub struct CheckResult {
    /// What was checked.
    pub name: String,
    /// The worst error met (unit in `unit`).
    pub worst: f64,
    /// What it is held to.
    pub tolerance: f64,
    /// `worst <= tolerance`.
    pub passed: bool,
    /// How many states (or runs) were checked.
    pub samples: usize,
    /// Unit or kind of error.
    pub unit: String,
    /// Where the worst error was met.
    pub detail: String,
    /// A bound the method does not meet yet on every run: reported with its verdict, but its
    /// failure does not fail `validate` (docs/results.md lists them).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub open: bool,
}

impl CheckResult {
    pub(crate) fn new(name: &str, worst: f64, tolerance: f64, samples: usize, unit: &str, detail: String) -> Self {
        CheckResult {
            name: name.into(),
            worst,
            tolerance,
            passed: worst <= tolerance && worst.is_finite(),
            samples,
            unit: unit.into(),
            detail,
            open: false,
        }
    }

    /// The same check marked open ([`CheckResult::open`]).
    pub fn opened(self) -> Self {
        CheckResult { open: true, ..self }
    }

    /// Whether this check fails `validate`: failed and not open.
    pub fn fails(&self) -> bool {
        !self.passed && !self.open
    }

    /// The check's result as reports show it: `pass`, `FAIL`, or `fail (open)` for an open bound.
    pub fn verdict(&self) -> &'static str {
        match (self.passed, self.open) {
            (true, _) => "pass",
            (false, false) => "FAIL",
            (false, true) => "fail (open)",
        }
    }
}

/// A random state inside the joint limits: q uniform in [lower, upper], qd uniform within
/// +-the speed limit, qdd uniform in +-10 rad/s^2.
pub fn random_state(model: &Model, rng: &mut impl Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model.joints.iter().map(|j| rng.gen_range(j.lower..=j.upper)).collect();
    let qd = model.joints.iter().map(|j| rng.gen_range(-j.velocity..=j.velocity)).collect();
    let qdd = model.joints.iter().map(|_| rng.gen_range(-10.0..=10.0)).collect();
    (q, qd, qdd)
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(1e-300)
}

/// Our model of `arm` and MuJoCo, both holding `payload`, constraints off in MuJoCo so that
/// its inverse dynamics is the smooth rigid-body one (no contact or limit forces).
pub fn setup(arm: Arm, payload: Payload) -> Result<(Model, Sim), ModelError> {
    let model = Model::yumi(arm)?.with_payload(payload).expect("valid payload");
    let mut sim = Sim::yumi()?;
    sim.set_payload(arm, payload).expect("valid payload");
    sim.data.model_opt_mut().disableflags |= mjtDisableBit::mjDSBL_CONSTRAINT as i32;
    Ok((model, sim))
}

/// FK vs MuJoCo `xpos`/`xmat` for every link, the gripper and the payload.
pub fn fk_vs_mujoco(arm: Arm, payload: Payload, states: usize, seed: u64) -> Result<CheckResult, ModelError> {
    let (model, mut sim) = setup(arm, payload)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let frames: Vec<(usize, usize)> = model
        .frames
        .iter()
        .enumerate()
        .filter_map(|(k, f)| {
            sim.model().name_to_id(mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_BODY, &f.name).map(|b| (k, b))
        })
        .collect();
    let (mut worst, mut detail) = (0.0f64, String::new());
    for s in 0..states {
        let (q, _, _) = random_state(&model, &mut rng);
        forward_kinematics(&model, &mut data, &q).expect("sized q");
        sim.set_arm_state(arm, &q, &[0.0; 7]).expect("sized");
        sim.data.kinematics();
        let bodies = sim.arm(arm).bodies.clone();
        let mut compare = |name: &str, pos: &Vector3<f64>, rot: &Matrix3<f64>, b: usize, worst: &mut f64| {
            let xp = sim.data.xpos()[b];
            let xm = sim.data.xmat()[b];
            let mut e = 0.0f64;
            for r in 0..3 {
                e = e.max((pos[r] - xp[r]).abs());
                for c in 0..3 {
                    e = e.max((rot[(r, c)] - xm[3 * r + c]).abs());
                }
            }
            if e > *worst {
                *worst = e;
                detail = format!("{name}, state {s}");
            }
        };
        for (i, &b) in bodies.iter().enumerate() {
            let p = data.link_pose[i];
            compare(&model.joints[i].link, &p.pos, &p.rot, b, &mut worst);
        }
        for &(k, b) in &frames {
            let p = frame_pose(&model, &data, k);
            compare(&model.frames[k].name, &p.pos, &p.rot, b, &mut worst);
        }
    }
    Ok(CheckResult::new(
        &format!("FK vs MuJoCo xpos/xmat ({arm}, {} kg)", payload.mass),
        worst,
        tol::FK,
        states,
        "m, abs",
        detail,
    ))
}

/// M(q) by CRBA vs MuJoCo `mj_fullM`.
pub fn mass_matrix_vs_mujoco(arm: Arm, payload: Payload, states: usize, seed: u64) -> Result<CheckResult, ModelError> {
    let (model, mut sim) = setup(arm, payload)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut worst, mut at) = (0.0f64, 0);
    for s in 0..states {
        let (q, _, _) = random_state(&model, &mut rng);
        let ours = mass_matrix(&model, &mut data, &q).expect("sized").clone();
        let theirs = sim.mass_matrix(arm, &q).expect("sized");
        let e = (&ours - &theirs).norm() / theirs.norm();
        if e > worst {
            worst = e;
            at = s;
        }
    }
    Ok(CheckResult::new(
        &format!("M(q) CRBA vs mj_fullM ({arm}, {} kg)", payload.mass),
        worst,
        tol::DYNAMICS_REL,
        states,
        "relative",
        format!("state {at}"),
    ))
}

/// g(q) vs MuJoCo `mj_inverse` at rest, and full RNEA (Coriolis included) vs `mj_inverse`.
pub fn inverse_dynamics_vs_mujoco(
    arm: Arm,
    payload: Payload,
    states: usize,
    seed: u64,
) -> Result<[CheckResult; 2], ModelError> {
    let (model, mut sim) = setup(arm, payload)?;
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut wg, mut wf, mut ag, mut af) = (0.0f64, 0.0f64, 0, 0);
    for s in 0..states {
        let (q, qd, qdd) = random_state(&model, &mut rng);
        let g = gravity(&model, &mut data, &q).expect("sized").to_vec();
        let gm = sim.inverse(arm, &q, &[0.0; 7], &[0.0; 7]).expect("sized");
        let e = rel(&g, &gm);
        if e > wg {
            wg = e;
            ag = s;
        }
        let t = rnea(&model, &mut data, &q, &qd, &qdd, Terms::FULL).expect("sized").to_vec();
        let tm = sim.inverse(arm, &q, &qd, &qdd).expect("sized");
        let e = rel(&t, &tm);
        if e > wf {
            wf = e;
            af = s;
        }
    }
    Ok([
        CheckResult::new(
            &format!("g(q) vs mj_inverse ({arm}, {} kg)", payload.mass),
            wg,
            tol::DYNAMICS_REL,
            states,
            "relative",
            format!("state {ag}"),
        ),
        CheckResult::new(
            &format!("RNEA (with Coriolis) vs mj_inverse ({arm}, {} kg)", payload.mass),
            wf,
            tol::DYNAMICS_REL,
            states,
            "relative",
            format!("state {af}"),
        ),
    ])
}

/// CRBA vs the columns of M that RNEA gives: column i = tau(q, 0, e_i) without gravity.
pub fn crba_vs_rnea(model: &Model, states: usize, seed: u64) -> CheckResult {
    let mut data = Data::new(model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nv = model.nv();
    let mut worst = 0.0f64;
    for _ in 0..states {
        let (q, _, _) = random_state(model, &mut rng);
        let m = mass_matrix(model, &mut data, &q).expect("sized").clone();
        let mut cols = DMatrix::zeros(nv, nv);
        let zero = vec![0.0; nv];
        for i in 0..nv {
            let mut e = vec![0.0; nv];
            e[i] = 1.0;
            let t = rnea(model, &mut data, &q, &zero, &e, Terms { velocity: false, gravity: false }).expect("sized");
            for r in 0..nv {
                cols[(r, i)] = t[r];
            }
        }
        worst = worst.max((&m - &cols).norm() / cols.norm());
    }
    CheckResult::new(
        &format!("CRBA vs RNEA columns ({} kg)", model.payload().mass),
        worst,
        tol::CRBA_RNEA_REL,
        states,
        "relative",
        String::new(),
    )
}

/// Geometric Jacobian of every link origin and of the payload point vs central finite
/// differences of FK (position, and rotation through the log map).
pub fn jacobian_vs_finite_differences(model: &Model, states: usize, seed: u64) -> CheckResult {
    let mut data = Data::new(model);
    let mut fd = Data::new(model);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let nv = model.nv();
    let h = tol::FD_STEP;
    let mut points: Vec<(usize, Vector3<f64>, String)> =
        (0..nv).map(|i| (i, Vector3::zeros(), model.joints[i].link.clone())).collect();
    if let Some(f) = model.payload_frame() {
        let fr = &model.frames[f];
        points.push((fr.parent, fr.placement.pos, fr.name.clone()));
    }
    let (mut worst, mut detail) = (0.0f64, String::new());
    for s in 0..states {
        let (q, _, _) = random_state(model, &mut rng);
        forward_kinematics(model, &mut data, &q).expect("sized");
        for (link, point, name) in &points {
            link_jacobian(model, &mut data, *link, point);
            for j in 0..nv {
                let mut qp = q.clone();
                qp[j] += h;
                forward_kinematics(model, &mut fd, &qp).expect("sized");
                let (pp, rp) = (fd.link_pose[*link].transform_point(point), fd.link_pose[*link].rot);
                let mut qm = q.clone();
                qm[j] -= h;
                forward_kinematics(model, &mut fd, &qm).expect("sized");
                let (pm, rm) = (fd.link_pose[*link].transform_point(point), fd.link_pose[*link].rot);
                let dv = (pp - pm) / (2.0 * h);
                // R(q+h) R(q-h)^T = exp(2h [w]x): its skew part is 2h w to O(h^3). (The log map
                // through acos would lose sqrt(eps) ~ 1e-8 rad near the identity.)
                let d = rp * rm.transpose();
                let dr = Vector3::new(d[(2, 1)] - d[(1, 2)], d[(0, 2)] - d[(2, 0)], d[(1, 0)] - d[(0, 1)]) / (4.0 * h);
                for r in 0..3 {
                    let e = (data.jacobian[(r, j)] - dv[r]).abs().max((data.jacobian[(r + 3, j)] - dr[r]).abs());
                    if e > worst {
                        worst = e;
                        detail = format!("{name}, joint {}, state {s}", model.joints[j].name);
                    }
                }
            }
        }
    }
    CheckResult::new(
        &format!("Jacobians vs central differences ({} kg)", model.payload().mass),
        worst,
        tol::JACOBIAN_FD,
        states,
        "abs",
        detail,
    )
}

/// The change that `mass` kg at the payload makes to g(q) and M(q): ours vs MuJoCo's.
pub fn payload_change_vs_mujoco(arm: Arm, mass: f64, states: usize, seed: u64) -> Result<CheckResult, ModelError> {
    let (m0, mut sim) = setup(arm, Payload::none())?;
    let m1 = m0.with_payload(Payload::new(mass)).expect("valid");
    let mut d0 = Data::new(&m0);
    let mut d1 = Data::new(&m1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut worst, mut at) = (0.0f64, 0);
    for s in 0..states {
        let (q, _, _) = random_state(&m0, &mut rng);
        sim.set_payload(arm, Payload::none()).expect("valid");
        let g0m = sim.inverse(arm, &q, &[0.0; 7], &[0.0; 7]).expect("sized");
        let mm0 = sim.mass_matrix(arm, &q).expect("sized");
        sim.set_payload(arm, Payload::new(mass)).expect("valid");
        let g1m = sim.inverse(arm, &q, &[0.0; 7], &[0.0; 7]).expect("sized");
        let mm1 = sim.mass_matrix(arm, &q).expect("sized");
        let g0 = gravity(&m0, &mut d0, &q).expect("sized").to_vec();
        let g1 = gravity(&m1, &mut d1, &q).expect("sized").to_vec();
        let ours: Vec<f64> = g1.iter().zip(&g0).map(|(a, b)| a - b).collect();
        let theirs: Vec<f64> = g1m.iter().zip(&g0m).map(|(a, b)| a - b).collect();
        let e_g = rel(&ours, &theirs);
        let dm = mass_matrix(&m1, &mut d1, &q).expect("sized") - mass_matrix(&m0, &mut d0, &q).expect("sized");
        let dmm = &mm1 - &mm0;
        let e_m = (&dm - &dmm).norm() / dmm.norm();
        let e = e_g.max(e_m);
        if e > worst {
            worst = e;
            at = s;
        }
    }
    Ok(CheckResult::new(
        &format!("payload 0 -> {mass} kg: change in g, M vs MuJoCo ({arm})"),
        worst,
        tol::PAYLOAD_REL,
        states,
        "relative",
        format!("state {at}"),
    ))
}
