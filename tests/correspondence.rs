//! The correspondence (eq. 1, Algorithm 1, and the hand's frame) against its oracles: the robot's
//! own axes and hand frame (round trip), the real UI-PRMD recordings, and the two solvers against
//! each other.
use std::path::PathBuf;

use nalgebra::Vector3;
use psm::correspondence::{correspond, paper_step, robot_hand_axes, targets, Mapping, Options, Solver};
use psm::demo::recording::{self, ReadOptions};
use psm::demo::synthetic::{HumanArm, Motion};
use psm::demo::{Demonstration, HandMarkers};
use psm::robot::fk::forward_kinematics;
use psm::robot::model::{Arm, Model};
use psm::Data;

fn vicon() -> PathBuf {
    psm::demo::corpus::vicon_dir()
}

fn files(prefix: &str) -> Vec<PathBuf> {
    let v = psm::demo::corpus::vicon_files(Some(prefix.trim_end_matches('_'))).unwrap();
    assert!(!v.is_empty(), "no {prefix} files in {}", vicon().display());
    v
}

/// Largest joint step between consecutive frames [rad].
fn max_step(q: &[[f64; 7]]) -> f64 {
    q.windows(2).map(|w| (0..7).map(|i| (w[1][i] - w[0][i]).abs()).fold(0.0, f64::max)).fold(0.0, f64::max)
}

/// A smooth robot motion inside the limits -> its own elbow and wrist axes as a demonstration
/// -> the solver recovers those axes to 1e-6 rad.
#[test]
fn round_trip_robot_axes_are_recovered() {
    for arm in Arm::BOTH {
        let model = Model::yumi(arm).unwrap();
        let mut data = Data::new(&model);
        let (mut t, mut s, mut e, mut w) = (vec![], vec![], vec![], vec![]);
        let mut truth = vec![];
        for l in 0..300 {
            let time = l as f64 / 100.0;
            let mut q = [0.0; 7];
            for (i, qi) in q.iter_mut().enumerate().take(4) {
                let j = &model.joints[i];
                let (mid, half) = ((j.lower + j.upper) / 2.0, (j.upper - j.lower) / 2.0);
                *qi = mid + 0.6 * half * (0.7 * time * (i + 1) as f64 + i as f64).sin();
            }
            forward_kinematics(&model, &mut data, &q).unwrap();
            let ae = data.link_pose[2].rot * model.axis[2];
            let aw = data.link_pose[4].rot * model.axis[4];
            truth.push((ae, aw));
            t.push(time);
            s.push(Vector3::zeros());
            e.push(ae * 0.3);
            w.push(ae * 0.3 + aw * 0.25);
        }
        let demo = Demonstration::new("round-trip".into(), arm, "body", t, s, e, w).unwrap();
        let c = correspond(&model, &demo, &Options::default());
        for (l, q) in c.q.iter().enumerate() {
            forward_kinematics(&model, &mut data, q).unwrap();
            let ae = data.link_pose[2].rot * model.axis[2];
            let aw = data.link_pose[4].rot * model.axis[4];
            let err = ae.angle(&truth[l].0).max(aw.angle(&truth[l].1));
            assert!(err < 1e-6, "{arm} frame {l}: axis error {err:e} rad");
            for (i, j) in model.joints.iter().enumerate() {
                assert!(q[i] >= j.lower && q[i] <= j.upper, "{arm} frame {l}: joint {i} out of range");
            }
        }
    }
}

/// A smooth motion of all seven joints inside the limits -> the robot's arm axes and its hand
/// frame as a demonstration with hand markers (wrist bar 6 cm wide, finger marker 8 cm beyond)
/// -> the hand mapping recovers the hand frame to 1e-5 rad at every frame on both arms (the motion
/// passes within 0.006 rad of the wrist's singularity, where the step weight that keeps the two
/// rolls from drifting costs ~2e-6 rad there), and the
/// paper's mapping leaves exactly the rotation between the rest wrist's hand and the true one
/// (nalgebra's rotation angle, independent of the code's own).
#[test]
fn round_trip_robot_hand_frame_is_recovered() {
    for arm in Arm::BOTH {
        let model = Model::yumi(arm).unwrap();
        let mut data = Data::new(&model);
        let (mut t, mut s, mut e, mut w) = (vec![], vec![], vec![], vec![]);
        let mut hand = HandMarkers { radial: vec![], ulnar: vec![], finger: vec![] };
        let (mut truth, mut rest_error) = (vec![], vec![]);
        for l in 0..200 {
            let time = l as f64 / 100.0;
            let mut q = [0.0; 7];
            for (i, qi) in q.iter_mut().enumerate() {
                let j = &model.joints[i];
                let (mid, half) = ((j.lower + j.upper) / 2.0, (j.upper - j.lower) / 2.0);
                *qi = mid + 0.4 * half * ((0.3 + 0.1 * i as f64) * time + i as f64).sin();
            }
            forward_kinematics(&model, &mut data, &q).unwrap();
            let ae = data.link_pose[2].rot * model.axis[2];
            let aw = data.link_pose[4].rot * model.axis[4];
            let h = robot_hand_axes(&data);
            let true_rot = data.link_pose[6].rot;
            let mut rest = q;
            rest[4..7].copy_from_slice(&[0.0; 3]);
            forward_kinematics(&model, &mut data, &rest).unwrap();
            let rest_rot = data.link_pose[6].rot;
            rest_error.push(nalgebra::Rotation3::from_matrix(&(rest_rot.transpose() * true_rot)).angle());
            truth.push(true_rot);
            t.push(time);
            s.push(Vector3::zeros());
            e.push(ae * 0.3);
            let wrist = ae * 0.3 + aw * 0.25;
            w.push(wrist);
            hand.radial.push(wrist + h.across * 0.03);
            hand.ulnar.push(wrist - h.across * 0.03);
            hand.finger.push(wrist + h.long * 0.08);
        }
        let demo = Demonstration::new("round-trip".into(), arm, "body", t, s, e, w).unwrap().with_hand(hand).unwrap();
        let c = correspond(&model, &demo, &Options { mapping: Mapping::Hand, ..Default::default() });
        assert_eq!(c.mapping, Mapping::Hand);
        for (l, q) in c.q.iter().enumerate() {
            forward_kinematics(&model, &mut data, q).unwrap();
            let err = nalgebra::Rotation3::from_matrix(&(data.link_pose[6].rot.transpose() * truth[l])).angle();
            assert!(err < 1e-5, "{arm} frame {l}: hand frame off by {err:e} rad");
            assert!(
                c.frames[l].hand_error_deg.unwrap() < 1e-3,
                "{arm} frame {l}: reported {:?} deg",
                c.frames[l].hand_error_deg
            );
            for (i, j) in model.joints.iter().enumerate() {
                assert!(q[i] >= j.lower && q[i] <= j.upper, "{arm} frame {l}: joint {i} out of range");
            }
        }
        let paper = correspond(&model, &demo, &Options::default());
        assert_eq!(paper.mapping, Mapping::Paper, "the paper's mapping is the default");
        for (l, f) in paper.frames.iter().enumerate() {
            let want = rest_error[l].to_degrees();
            assert!(
                (f.hand_error_deg.unwrap() - want).abs() < 1e-3,
                "{arm} frame {l}: paper mapping reports {:?} deg, the rest wrist is {want} deg off",
                f.hand_error_deg
            );
        }
    }
}

/// On every real recording (three exercises, seven subjects, both arms) the hand mapping matches
/// the hand's frame (three wrist joints for three rotational degrees of freedom) to 0.01 deg at
/// every frame where no wrist joint moves at its velocity limit, never steps a joint past what
/// its velocity limit reaches in a frame, stays within the joint limits, keeps eq. 1's joints 1-4
/// as the paper's mapping sets them, and leaves far less of the hand's orientation than the paper's
/// three-marker mapping (which holds the wrist at rest).
#[test]
fn every_recording_maps_the_hand() {
    for path in files("m07_").into_iter().chain(files("m09_")).chain(files("m10_")) {
        let demo = recording::read(&path, &ReadOptions::default()).unwrap();
        assert!(demo.hand.is_some(), "{}: no hand markers read", path.display());
        let model = Model::yumi(demo.arm).unwrap();
        let c = correspond(&model, &demo, &Options { mapping: Mapping::Hand, ..Default::default() });
        let s = c.summary(demo.arm, Solver::Fast, 0.0);
        assert_eq!(s.mapping, Mapping::Hand);
        assert!(s.mean_axis_error_deg < 0.1 && s.limit_violations == 0, "{}: {s:?}", path.display());
        for l in 1..c.q.len() {
            let dt = demo.t[l] - demo.t[l - 1];
            let mut at_speed_limit = false;
            for j in 4..7 {
                let (step, reach) = ((c.q[l][j] - c.q[l - 1][j]).abs(), model.joints[j].velocity * dt);
                assert!(
                    step <= reach * (1.0 + 1e-12),
                    "{} frame {l}: joint {} steps {step} rad, its velocity limit reaches {reach}",
                    path.display(),
                    model.joints[j].name
                );
                at_speed_limit |= step >= reach * (1.0 - 1e-9);
            }
            let err = c.frames[l].hand_error_deg.unwrap();
            assert!(
                at_speed_limit || err < 0.01,
                "{} frame {l}: hand error {err} deg with no wrist joint at its velocity limit",
                path.display()
            );
        }
        let paper = correspond(&model, &demo, &Options::default());
        let ps = paper.summary(demo.arm, Solver::Fast, 0.0);
        assert!(
            ps.hand_error_mean_deg.unwrap() > 10.0
                && s.hand_error_mean_deg.unwrap() < 0.25 * ps.hand_error_mean_deg.unwrap(),
            "{}: hand error mean {:?} deg (hand) against {:?} (paper)",
            path.display(),
            s.hand_error_mean_deg,
            ps.hand_error_mean_deg
        );
        assert!(
            c.q.iter().zip(&paper.q).all(|(a, b)| (0..4).all(|i| a[i] == b[i])),
            "{}: joints 1-4 differ between mappings",
            path.display()
        );
    }
}

/// Measured bound, stated in docs/correspondence.md: every scaption repetition maps exactly
/// (the problem is square: 4 seen joints, 4 constraints) within the YuMi's limits.
const SCAPTION_MEAN_AXIS_ERROR_DEG: f64 = 1e-6;
/// Largest joint step between frames at 100 Hz seen on the scaption files (0.043 rad),
/// with margin: a jump between solution branches would be far larger.
const SCAPTION_MAX_STEP_RAD: f64 = 0.1;

#[test]
fn every_scaption_recording_maps_within_bound_and_limits_on_both_arms() {
    let mut arms_seen = std::collections::HashSet::new();
    for path in files("m10_") {
        let demo = recording::read(&path, &ReadOptions::default()).unwrap();
        arms_seen.insert(demo.arm);
        // The subject's own arm, then the mirror image on the robot's other arm.
        for d in [demo.clone(), demo.mirrored()] {
            let model = Model::yumi(d.arm).unwrap();
            let c = correspond(&model, &d, &Options::default());
            let s = c.summary(d.arm, Solver::Fast, 0.0);
            assert!(
                s.mean_axis_error_deg < SCAPTION_MEAN_AXIS_ERROR_DEG,
                "{}: {} arm mean axis error {} deg",
                path.display(),
                d.arm,
                s.mean_axis_error_deg
            );
            assert_eq!(s.limit_violations, 0, "{}", path.display());
            for (l, q) in c.q.iter().enumerate() {
                for (i, j) in model.joints.iter().enumerate() {
                    assert!(q[i] >= j.lower && q[i] <= j.upper, "{} frame {l} joint {}", path.display(), j.name);
                }
            }
            assert!(max_step(&c.q) < SCAPTION_MAX_STEP_RAD, "{}: step {}", path.display(), max_step(&c.q));
        }
    }
    assert_eq!(arms_seen.len(), 2, "the files hold left- and right-arm subjects");
}

#[test]
fn moving_arm_is_found_left_for_s10_right_for_s01() {
    let d = recording::read(&vicon().join("m10_s10_e01_positions.txt.gz"), &ReadOptions::default()).unwrap();
    assert_eq!(d.arm, Arm::Left);
    let d = recording::read(&vicon().join("m10_s01_e01_positions.txt.gz"), &ReadOptions::default()).unwrap();
    assert_eq!(d.arm, Arm::Right);
    // The README's example frame: arm hanging down at the start (humeral elevation ~12 deg).
    let down = (d.elbow[0] - d.shoulder[0]).normalize();
    assert!(down.angle(&-Vector3::z()).to_degrees() < 25.0, "upper arm {down:?}");
}

/// Abduction and internal/external rotation recordings map too (any recording of this kind).
#[test]
fn other_exercises_map() {
    for path in files("m07_").into_iter().chain(files("m09_")) {
        let d = recording::read(&path, &ReadOptions::default()).unwrap();
        let model = Model::yumi(d.arm).unwrap();
        let s = correspond(&model, &d, &Options::default()).summary(d.arm, Solver::Fast, 0.0);
        assert!(s.mean_axis_error_deg < 0.1 && s.limit_violations == 0, "{}: {s:?}", path.display());
    }
}

/// Both solvers meet eq. 1 on a real repetition: per frame their objectives differ by less than
/// the paper's stopping threshold u (the paper stops at u, the fast solver at ~1e-10).
#[test]
fn fast_and_paper_reach_the_same_objective() {
    let d = recording::read(&vicon().join("m10_s01_e01_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let fast = correspond(&model, &d, &Options::default());
    let paper = correspond(&model, &d, &Options { solver: Solver::Paper, ..Default::default() });
    let u = Options::default().u;
    for (l, (f, p)) in fast.frames.iter().zip(&paper.frames).enumerate() {
        assert!(!p.capped, "frame {l}: paper solver hit its cap");
        assert!(
            p.objective < u && (f.objective - p.objective).abs() < u,
            "frame {l}: fast {} paper {}",
            f.objective,
            p.objective
        );
    }
    // The paper knows no joint limits; its answers here leave them (reported, not hidden).
    assert!(paper.summary(d.arm, Solver::Paper, 0.0).limit_violations > 0);
}

/// Algorithm 1 exactly as printed (J^w applied to the difference of unit vectors) does not
/// converge: the reason for the one change our `paper` solver makes (docs/correspondence.md).
#[test]
fn algorithm_1_as_printed_does_not_converge() {
    let d = recording::read(&vicon().join("m10_s01_e01_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let mut data = Data::new(&model);
    let tg = targets(&model, &d)[0];
    let opts = Options::default();
    let mut q = [0.0; 7];
    let objective = |q: &[f64; 7], data: &mut Data| {
        forward_kinematics(&model, data, q).unwrap();
        (tg.elbow - data.link_pose[2].rot * model.axis[2]).norm()
            + (tg.wrist - data.link_pose[4].rot * model.axis[4]).norm()
    };
    let start = objective(&q, &mut data);
    let mut best = start;
    for _ in 0..200_000 {
        forward_kinematics(&model, &mut data, &q).unwrap();
        let e = tg.elbow - data.link_pose[2].rot * model.axis[2];
        paper_step(&model, &data, &mut q, 2, &e, &opts);
        forward_kinematics(&model, &mut data, &q).unwrap();
        let e = tg.wrist - data.link_pose[4].rot * model.axis[4];
        paper_step(&model, &data, &mut q, 4, &e, &opts);
        best = best.min(objective(&q, &mut data));
    }
    assert!(best > 100.0 * opts.u, "printed form reached {best} from {start}");
    // From the same start, the one change (error as a rotation, a x d) converges to u.
    let mut q = [0.0; 7];
    let (_, capped) = psm::correspondence::solve_paper(&model, &mut data, &tg, &mut q, &opts);
    assert!(!capped && objective(&q, &mut data) < opts.u);
}

#[test]
fn every_synthetic_motion_maps() {
    for motion in Motion::ALL {
        for arm in Arm::BOTH {
            let d = HumanArm { noise_m: 0.002, seed: 3, ..Default::default() }.demonstrate(motion, arm).unwrap();
            assert!(d.synthetic && d.source.to_str().unwrap().starts_with("synthetic:"));
            let d = d.low_passed(&Default::default()).unwrap();
            let model = Model::yumi(arm).unwrap();
            let c = correspond(&model, &d, &Options::default());
            let s = c.summary(arm, Solver::Fast, 0.0);
            assert_eq!(s.frames, d.len());
            // Forward raise to 90 degrees meets the YuMi's joint_2 limit (~0.03 deg mean error,
            // 0.8 deg at worst); every other motion maps exactly.
            assert!(s.mean_axis_error_deg < 0.1 && s.limit_violations == 0, "{motion} {arm}: {s:?}");
            assert!(max_step(&c.q) < 0.3, "{motion} {arm}: step {}", max_step(&c.q));
        }
    }
}
