//! Oracles that need no simulator: central finite differences judge the Jacobians, RNEA
//! judges CRBA column by column, and closed forms judge a pendulum and a planar 2-link arm.
use std::f64::consts::PI;
use std::path::Path;

use psm::mujoco::checks;
use psm::robot::crba::mass_matrix;
use psm::robot::fk::forward_kinematics;
use psm::robot::model::{Arm, ChainSpec, Model, Payload};
use psm::robot::rnea::{coriolis, gravity, rnea, Terms};
use psm::Data;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const G: f64 = 9.81;

#[test]
fn jacobian_vs_central_differences() {
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0] {
            let m = Model::yumi(arm).unwrap().with_payload(Payload::new(mass)).unwrap();
            let r = checks::jacobian_vs_finite_differences(&m, 1000, 11);
            assert!(r.passed, "{}: {:e} ({})", r.name, r.worst, r.detail);
        }
    }
}

#[test]
fn crba_vs_rnea_columns() {
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0] {
            let mut m = Model::yumi(arm).unwrap().with_payload(Payload::new(mass)).unwrap();
            let r = checks::crba_vs_rnea(&m, 1000, 12);
            assert!(r.passed, "{}: {:e}", r.name, r.worst);
            m.set_armature(&[0.1, 0.1, 0.05, 0.05, 0.02, 0.02, 0.01]).unwrap();
            let r = checks::crba_vs_rnea(&m, 1000, 13);
            assert!(r.passed, "with armature: {}: {:e}", r.name, r.worst);
        }
    }
}

fn link(name: &str, mass: f64, com: [f64; 3], i: [f64; 3]) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{} {} {}" rpy="0 0 0"/><mass value="{mass}"/><inertia ixx="{}" iyy="{}" izz="{}" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
        com[0], com[1], com[2], i[0], i[1], i[2]
    )
}

/// A pendulum about y: mass m, COM at distance l below the pivot, inertia Iyy about the COM.
/// M = Iyy + m l^2, g(q) = m g l sin q, c = 0.
#[test]
fn pendulum_vs_closed_form() {
    let (m, l, iyy) = (1.7, 0.35, 0.02);
    let urdf = format!(
        r#"<robot name="pendulum"><link name="world"/>
        <joint name="mount" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0 0 1" rpy="0 0 0"/></joint>
        <link name="base"/>
        <joint name="hinge" type="revolute"><parent link="base"/><child link="bob"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-4" upper="4" effort="10" velocity="10"/></joint>
        {}</robot>"#,
        link("bob", m, [0.0, 0.0, -l], [iyy, iyy, 0.01])
    );
    let spec = ChainSpec { base_link: "base".into(), tip_link: "bob".into(), payload_link: None };
    let model = Model::from_urdf_str(&urdf, Path::new("pendulum.urdf"), &spec).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..1000 {
        let q: f64 = rng.gen_range(-PI..PI);
        let qd: f64 = rng.gen_range(-5.0..5.0);
        let qdd: f64 = rng.gen_range(-10.0..10.0);
        let mm = mass_matrix(&model, &mut data, &[q]).unwrap()[(0, 0)];
        assert!((mm - (iyy + m * l * l)).abs() < 1e-14);
        let g = gravity(&model, &mut data, &[q]).unwrap()[0];
        assert!((g - m * G * l * q.sin()).abs() < 1e-13, "g {g} vs {}", m * G * l * q.sin());
        let c = coriolis(&model, &mut data, &[q], &[qd]).unwrap()[0];
        assert!(c.abs() < 1e-13);
        let t = rnea(&model, &mut data, &[q], &[qd], &[qdd], Terms::FULL).unwrap()[0];
        assert!((t - ((iyy + m * l * l) * qdd + m * G * l * q.sin())).abs() < 1e-12);
        forward_kinematics(&model, &mut data, &[q]).unwrap();
        // the bob's frame turns with q about y: its x axis is (cos q, 0, -sin q)
        let x = data.link_pose[0].rot.column(0).into_owned();
        assert!((x - nalgebra::Vector3::new(q.cos(), 0.0, -q.sin())).norm() < 1e-14);
    }
}

/// The planar 2-link arm of every robotics textbook (Spong, Hutchinson, Vidyasagar, sec. 7.3),
/// in the x-z plane, joints about -y so that positive angles turn x towards +z, gravity -z.
#[test]
fn planar_two_link_vs_closed_form() {
    let (m1, m2, l1, lc1, lc2, i1, i2) = (2.0, 1.3, 0.5, 0.22, 0.18, 0.031, 0.017);
    let urdf = format!(
        r#"<robot name="planar2"><link name="base"/>
        <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-4" upper="4" effort="10" velocity="10"/></joint>
        {}
        <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="{l1} 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/><limit lower="-4" upper="4" effort="10" velocity="10"/></joint>
        {}</robot>"#,
        link("link1", m1, [lc1, 0.0, 0.0], [i1 / 2.0, i1, i1 / 2.0]),
        link("link2", m2, [lc2, 0.0, 0.0], [i2 / 2.0, i2, i2 / 2.0]),
    );
    let spec = ChainSpec { base_link: "base".into(), tip_link: "link2".into(), payload_link: None };
    let model = Model::from_urdf_str(&urdf, Path::new("planar2.urdf"), &spec).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..1000 {
        let q: [f64; 2] = [rng.gen_range(-PI..PI), rng.gen_range(-PI..PI)];
        let qd: [f64; 2] = [rng.gen_range(-5.0..5.0), rng.gen_range(-5.0..5.0)];
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let m22 = m2 * lc2 * lc2 + i2;
        let mm = mass_matrix(&model, &mut data, &q).unwrap().clone();
        assert!(
            (mm[(0, 0)] - m11).abs() < 1e-13
                && (mm[(0, 1)] - m12).abs() < 1e-13
                && (mm[(1, 0)] - m12).abs() < 1e-13
                && (mm[(1, 1)] - m22).abs() < 1e-13,
            "{mm}"
        );
        let h = -m2 * l1 * lc2 * s2;
        let c_ref = [h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]), -h * qd[0] * qd[0]];
        let c = coriolis(&model, &mut data, &q, &qd).unwrap().to_vec();
        assert!((c[0] - c_ref[0]).abs() < 1e-12 && (c[1] - c_ref[1]).abs() < 1e-12, "{c:?} vs {c_ref:?}");
        let g12 = (q[0] + q[1]).cos();
        let g_ref = [(m1 * lc1 + m2 * l1) * G * q[0].cos() + m2 * lc2 * G * g12, m2 * lc2 * G * g12];
        let g = gravity(&model, &mut data, &q).unwrap().to_vec();
        assert!((g[0] - g_ref[0]).abs() < 1e-12 && (g[1] - g_ref[1]).abs() < 1e-12, "{g:?} vs {g_ref:?}");
        forward_kinematics(&model, &mut data, &q).unwrap();
        let elbow = data.link_pose[1].pos;
        assert!((elbow - nalgebra::Vector3::new(l1 * q[0].cos(), 0.0, l1 * q[0].sin())).norm() < 1e-14);
    }
}

/// The closed-form gravity Jacobian (robot::at_pose) against central differences of RNEA's
/// gravity torques, at random poses of both arms with and without payload; and the one-pass
/// terms at a pose against M, g and c computed one by one (the same bits).
/// `check(arm, payload, model, data, q, rng)` at 20 random poses within the joint limits of each
/// arm, with and without a 1 kg payload.
fn at_random_poses(seed: u64, mut check: impl FnMut(Arm, f64, &Model, &mut Data, &[f64], &mut ChaCha8Rng)) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for arm in Arm::BOTH {
        for mass in [0.0, 1.0] {
            let m = Model::yumi(arm).unwrap().with_payload(Payload::new(mass)).unwrap();
            let mut data = Data::new(&m);
            for _ in 0..20 {
                let q: Vec<f64> = m.joints.iter().map(|j| rng.gen_range(j.lower..j.upper)).collect();
                check(arm, mass, &m, &mut data, &q, &mut rng);
            }
        }
    }
}

#[test]
fn gravity_jacobian_and_pose_terms_vs_rnea() {
    use psm::robot::at_pose::terms_at_pose;
    at_random_poses(7, |arm, mass, m, data, q, rng| {
        let qds: Vec<f64> = (0..14).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let (mut g, mut c, mut dg) = (vec![0.0; 7], vec![0.0; 14], vec![0.0; 49]);
        let mass_matrix_once = terms_at_pose(m, data, q, &qds, &mut g, &mut c, Some(&mut dg)).unwrap().clone();
        assert_eq!(mass_matrix_once, *mass_matrix(m, data, q).unwrap());
        assert_eq!(g, gravity(m, data, q).unwrap());
        assert_eq!(&c[..7], coriolis(m, data, q, &qds[..7]).unwrap());
        assert_eq!(&c[7..], coriolis(m, data, q, &qds[7..]).unwrap());
        let h = 1e-6;
        let scale = g.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        for j in 0..7 {
            let (mut a, mut b) = (q.to_vec(), q.to_vec());
            a[j] += h;
            b[j] -= h;
            let ga = gravity(m, data, &a).unwrap().to_vec();
            let gb = gravity(m, data, &b).unwrap().to_vec();
            for i in 0..7 {
                let fd = (ga[i] - gb[i]) / (2.0 * h);
                assert!(
                    (dg[i * 7 + j] - fd).abs() < 1e-6 * scale,
                    "{arm:?} {mass} kg: dg{i}/dq{j} {} vs {fd}",
                    dg[i * 7 + j]
                );
            }
        }
    });
}

/// The three-pass torque parts along a path (M u, M w + c(q, u), g) against M, c and g computed
/// one by one, on both arms with and without a payload, with and without the velocity terms.
#[test]
fn path_torque_parts_vs_mass_matrix_and_rnea() {
    use psm::robot::at_pose::{path_torque_parts, PathTorqueParts};
    at_random_poses(13, |arm, mass, m, data, q, rng| {
        let u: Vec<f64> = (0..7).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let w: Vec<f64> = (0..7).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let mm = mass_matrix(m, data, q).unwrap().clone();
        let (mu_ref, mw_ref) =
            (&mm * nalgebra::DVector::from_column_slice(&u), &mm * nalgebra::DVector::from_column_slice(&w));
        let c = coriolis(m, data, q, &u).unwrap().to_vec();
        let g_ref = gravity(m, data, q).unwrap().to_vec();
        for velocity in [true, false] {
            let (mut mu, mut mwc, mut g) = (vec![0.0; 7], vec![0.0; 7], vec![0.0; 7]);
            let out = PathTorqueParts { mu: &mut mu, mwc: &mut mwc, g: &mut g };
            path_torque_parts(m, data, q, &u, &w, velocity, out).unwrap();
            let scale = mu_ref.iter().chain(mw_ref.iter()).chain(&c).fold(1.0f64, |a, v| a.max(v.abs()));
            for i in 0..7 {
                let mwc_ref = mw_ref[i] + if velocity { c[i] } else { 0.0 };
                assert!(
                    (mu[i] - mu_ref[i]).abs() < 1e-12 * scale,
                    "{arm:?} {mass} kg joint {i}: M u {} vs {}",
                    mu[i],
                    mu_ref[i]
                );
                assert!(
                    (mwc[i] - mwc_ref).abs() < 1e-12 * scale,
                    "{arm:?} {mass} kg joint {i}: M w + c {} vs {mwc_ref} (velocity terms {velocity})",
                    mwc[i]
                );
                assert_eq!(g[i], g_ref[i], "{arm:?} {mass} kg joint {i}: g");
            }
        }
    });
}

/// The bilinear RNEA pass against the exact central difference of a quadratic,
/// (c(u + w) - c(u - w)) / 2, with c from RNEA itself, on both arms with and without a payload,
/// and against a small central difference of c in the velocity (the derivative's definition).
#[test]
fn coriolis_derivatives_vs_central_differences() {
    use psm::robot::at_pose::coriolis_derivatives;
    at_random_poses(11, |arm, mass, m, data, q, rng| {
        let u: Vec<f64> = (0..7).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let dirs: Vec<f64> = (0..21).map(|_| rng.gen_range(-2.0..2.0)).collect();
        let mut dc = vec![0.0; 21];
        coriolis_derivatives(m, data, q, &u, &dirs, &mut dc).unwrap();
        for (w, d) in dirs.chunks(7).zip(dc.chunks(7)) {
            let mut at = |s: f64| -> Vec<f64> {
                let qd: Vec<f64> = u.iter().zip(w).map(|(a, b)| a + s * b).collect();
                coriolis(m, data, q, &qd).unwrap().to_vec()
            };
            let (plus, minus) = (at(1.0), at(-1.0));
            let (hp, hm) = (at(1e-5), at(-1e-5));
            let scale = plus.iter().chain(&minus).fold(1.0f64, |a, v| a.max(v.abs()));
            for i in 0..7 {
                let exact = (plus[i] - minus[i]) / 2.0;
                assert!((d[i] - exact).abs() < 1e-12 * scale, "{arm:?} {mass} kg joint {i}: {} vs {exact}", d[i]);
                let fd = (hp[i] - hm[i]) / 2e-5;
                assert!(
                    (d[i] - fd).abs() < 1e-7 * scale,
                    "{arm:?} {mass} kg joint {i}: {} vs finite difference {fd}",
                    d[i]
                );
            }
        }
    });
}
