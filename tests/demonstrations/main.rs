//! Readers, gap filling, torso frame, filter and synthetic generator against their oracles:
//! closed forms, the recordings themselves under rigid motions, exact round trips; and every bad
//! input a clear error with nothing written.
use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::{Rotation3, Vector3};
use psm::correspondence::{correspond, Options};
use psm::demo::csv::{parse_csv, read_csv};
use psm::demo::filter::{gradient, LowPass};
use psm::demo::markers::fill_gaps;
use psm::demo::recording::{self, ReadOptions};
use psm::demo::synthetic::{min_jerk, ArmAngles, HumanArm, Motion, POUR_DWELL_S, POUR_TILT_DEG};
use psm::demo::uiprmd::{read_markers, MARKERS};
use psm::demo::Demonstration;
use psm::robot::model::{Arm, Model};

mod formats;
mod implausible;

fn vicon(name: &str) -> PathBuf {
    psm::demo::corpus::vicon(name)
}

/// A fresh folder per call (tests run in parallel).
fn tmpdir(name: &str) -> PathBuf {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let d = std::env::temp_dir().join(format!("psm-test-{name}-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes marker tracks back out as a UI-PRMD text file (mm, lost = 0,0,0).
fn write_uiprmd(path: &Path, tracks: &[Vec<Option<Vector3<f64>>>]) {
    let mut s = String::new();
    for l in 0..tracks[0].len() {
        let row: Vec<String> = tracks
            .iter()
            .flat_map(|tr| match tr[l] {
                Some(p) => [p.x, p.y, p.z].map(|v| format!("{:?}", v * 1000.0)),
                None => ["0".to_string(), "0".to_string(), "0".to_string()],
            })
            .collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn zero_phase_butterworth_vs_its_closed_form_gain() {
    let f = LowPass::default();
    let rate = 100.0;
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    for freq in [0.5, 2.0, 6.0, 9.0, 15.0] {
        let x: Vec<f64> = t.iter().map(|t| (2.0 * std::f64::consts::PI * freq * t).sin()).collect();
        let y = f.filtfilt(&x, rate).unwrap();
        // Least-squares fit of y = a sin + b cos on the middle: gain sqrt(a^2 + b^2), phase atan2(b, a).
        let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for i in n / 4..3 * n / 4 {
            let (s, c) = (2.0 * std::f64::consts::PI * freq * t[i]).sin_cos();
            ss += s * s;
            sc += s * c;
            cc += c * c;
            ys += y[i] * s;
            yc += y[i] * c;
        }
        let det = ss * cc - sc * sc;
        let (a, b) = ((ys * cc - yc * sc) / det, (yc * ss - ys * sc) / det);
        let gain = (a * a + b * b).sqrt();
        let want = f.zero_phase_gain(freq, rate);
        assert!((gain - want).abs() < 1e-6, "{freq} Hz: gain {gain}, closed form {want}");
        assert!(b.atan2(a).abs() < 1e-6 || gain < 1e-6, "{freq} Hz: phase {} rad", b.atan2(a));
    }
    assert!((f.zero_phase_gain(6.0, rate) - 0.5).abs() < 1e-15, "half power twice: 1/2 at the cutoff");
    // A constant and a line pass unchanged (odd-reflection padding, steady-state start).
    let line: Vec<f64> = (0..200).map(|i| 0.3 + 0.01 * i as f64).collect();
    let y = f.filtfilt(&line, rate).unwrap();
    assert!(line.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-12), "a line must pass unchanged, ends included");
    assert!(LowPass { order: 3, cutoff_hz: 6.0 }.filtfilt(&line, rate).is_err());
    assert!(LowPass { order: 4, cutoff_hz: 60.0 }.filtfilt(&line, rate).is_err());
}

#[test]
fn gradient_is_exact_for_quadratics_on_uneven_steps() {
    let t = [0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.8];
    let x: Vec<f64> = t.iter().map(|t| 2.0 + 3.0 * t - 4.0 * t * t).collect();
    let d = gradient(&x, &t);
    for i in 1..t.len() - 1 {
        assert!((d[i] - (3.0 - 8.0 * t[i])).abs() < 1e-12);
    }
}

#[test]
fn gaps_are_filled_linearly_and_long_ones_refused() {
    let p = |x: f64| Some(Vector3::new(x, 2.0 * x, -x));
    let track = vec![p(0.0), p(1.0), None, None, None, p(5.0), p(6.0), None];
    let (filled, gaps) = fill_gaps(&track, 100.0, 0.05, "RWRA", Path::new("f.txt")).unwrap();
    assert!((filled[3] - Vector3::new(3.0, 6.0, -3.0)).norm() < 1e-12);
    assert!((filled[7] - Vector3::new(6.0, 12.0, -6.0)).norm() < 1e-12, "end held");
    assert_eq!(gaps.len(), 2);
    assert_eq!((gaps[0].first, gaps[0].last), (2, 4));
    let long: Vec<_> = (0..20).map(|i| if (5..12).contains(&i) { None } else { p(i as f64) }).collect();
    let e = fill_gaps(&long, 100.0, 0.05, "RWRA", Path::new("f.txt")).unwrap_err().to_string();
    assert!(e.contains("RWRA") && e.contains("5..=11") && e.contains("f.txt"), "{e}");
}

/// A recording turned about the vertical and moved gives the same torso-frame arm, hence the
/// same Q: the subject's facing does not leak into the robot motion. A lean (turn about x)
/// likewise.
#[test]
fn torso_frame_removes_facing_and_leaning() {
    let src = vicon("m10_s02_e01_positions.txt.gz"); // also has CLAV lost for 0.48 s
    let m = read_markers(&src, 100.0).unwrap();
    let dir = tmpdir("torso");
    let base = recording::read(&src, &ReadOptions::default()).unwrap();
    let model = Model::yumi(base.arm).unwrap();
    let q0 = correspond(&model, &base, &Options::default()).q;
    for (k, rot) in
        [Rotation3::from_euler_angles(0.0, 0.0, 1.1), Rotation3::from_euler_angles(0.25, 0.0, -0.6)].iter().enumerate()
    {
        let shift = Vector3::new(0.4, -1.3, 0.02);
        let moved: Vec<Vec<_>> =
            m.tracks.iter().map(|tr| tr.iter().map(|p| p.map(|p| rot * p + shift)).collect()).collect();
        let path = dir.join(format!("moved{k}.txt"));
        write_uiprmd(&path, &moved);
        let d = recording::read(&path, &ReadOptions::default()).unwrap();
        for l in 0..d.len() {
            assert!(
                (d.elbow[l] - base.elbow[l]).norm() < 1e-9 && (d.wrist[l] - base.wrist[l]).norm() < 1e-9,
                "frame {l}"
            );
        }
        let q = correspond(&model, &d, &Options::default()).q;
        let dq = q.iter().zip(&q0).flat_map(|(a, b)| (0..7).map(move |i| (a[i] - b[i]).abs())).fold(0.0, f64::max);
        assert!(dq < 1e-6, "rotation {k}: Q moved by {dq} rad");
    }
    // In the lab frame the same turn does change the arm.
    let lab = recording::read(&src, &ReadOptions { frame: recording::BodyFrame::Lab, ..Default::default() }).unwrap();
    assert!((lab.elbow[0] - base.elbow[0]).norm() > 0.01);
}

#[test]
fn lost_markers_in_the_real_files_are_handled() {
    // STRN lost in every frame and LWRB too (the still arm): read with CLAV, right arm.
    let d = recording::read(&vicon("m10_s05_e01_positions.txt.gz"), &ReadOptions::default()).unwrap();
    assert_eq!(d.arm, Arm::Right);
    // Taking the left arm there needs LWRB, lost throughout: a clear error.
    let e = recording::read(
        &vicon("m10_s05_e01_positions.txt.gz"),
        &ReadOptions { arm: Some(Arm::Left), ..Default::default() },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("LWRB") && e.contains("m10_s05_e01"), "{e}");
}

#[test]
fn csv_round_trip_is_exact_and_keeps_the_arm() {
    let d = recording::read(&vicon("m10_s10_e02_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let path = tmpdir("csv").join("demo.csv");
    d.write_csv(&path).unwrap();
    let back = read_csv(&path, None).unwrap();
    assert_eq!(back.arm, Arm::Left);
    assert_eq!(
        (back.t.clone(), back.shoulder.clone(), back.elbow.clone(), back.wrist.clone()),
        (d.t.clone(), d.shoulder.clone(), d.elbow.clone(), d.wrist.clone())
    );
    // The hand's markers come back too, to the bit, under the optional columns.
    assert!(d.hand.is_some(), "the recording has WRA, WRB and FIN");
    assert_eq!(back.hand, d.hand);
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .ends_with(psm::demo::csv::CSV_HAND_COLUMNS));
    assert_eq!(read_csv(&path, Some(Arm::Right)).unwrap().arm, Arm::Right);
    // Without the hand, the file has the ten columns of old and reads without a hand.
    let arm_only = Demonstration { hand: None, ..d };
    arm_only.write_csv(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap().lines().nth(1).unwrap(), psm::demo::csv::CSV_HEADER);
    assert_eq!(read_csv(&path, None).unwrap().hand, None);
}

#[test]
fn synthetic_arm_vs_closed_form() {
    let arm = HumanArm::default();
    let s = Vector3::from(arm.shoulder);
    let pose = |plane, elevation, rotation, flexion| {
        arm.pose(&ArmAngles { plane, elevation, rotation, flexion, pronation: 0.0 })
    };
    // Straight arm out to the right side at shoulder height.
    let (_, e, w) = pose(0.0, 90.0, 0.0, 0.0);
    assert!(
        (e - (s + Vector3::new(0.0, -0.30, 0.0))).norm() < 1e-12
            && (w - (s + Vector3::new(0.0, -0.55, 0.0))).norm() < 1e-12
    );
    // Straight forward; straight up.
    let (_, _, w) = pose(90.0, 90.0, 0.0, 0.0);
    assert!((w - (s + Vector3::new(0.55, 0.0, 0.0))).norm() < 1e-12);
    let (_, _, w) = pose(37.0, 180.0, 10.0, 0.0);
    assert!((w - (s + Vector3::new(0.0, 0.0, 0.55))).norm() < 1e-12);
    // Hanging, elbow at 90: forearm forward; external rotation 90: out to the right; internal: in.
    let (_, e, w) = pose(0.0, 0.0, 0.0, 90.0);
    assert!((w - e - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-12);
    let (_, e, w) = pose(0.0, 0.0, -90.0, 90.0);
    assert!((w - e - Vector3::new(0.0, -0.25, 0.0)).norm() < 1e-12);
    let (_, e, w) = pose(0.0, 0.0, 90.0, 90.0);
    assert!((w - e - Vector3::new(0.0, 0.25, 0.0)).norm() < 1e-12);
    // Minimum jerk: ends, middle, zero velocity and acceleration at the ends.
    assert_eq!((min_jerk(0.0), min_jerk(0.5), min_jerk(1.0)), (0.0, 0.5, 1.0));
    let h = 1e-5;
    assert!((min_jerk(h) / h).abs() < 1e-8 && ((1.0 - min_jerk(1.0 - h)) / h).abs() < 1e-8);
    // Limb lengths hold in every frame of every motion; noise is seeded.
    for motion in Motion::ALL {
        let d = arm.demonstrate(motion, Arm::Right).unwrap();
        for l in 0..d.len() {
            assert!(
                ((d.elbow[l] - d.shoulder[l]).norm() - 0.30).abs() < 1e-12
                    && ((d.wrist[l] - d.elbow[l]).norm() - 0.25).abs() < 1e-12
            );
        }
    }
    let noisy =
        |seed| HumanArm { noise_m: 0.003, seed, ..Default::default() }.demonstrate(Motion::Pour, Arm::Left).unwrap();
    assert_eq!(noisy(7), noisy(7));
    assert_ne!(noisy(7), noisy(8));
    let clean = arm.demonstrate(Motion::Pour, Arm::Left).unwrap();
    let n = noisy(7);
    let var = n.wrist.iter().zip(&clean.wrist).map(|(a, b)| (a - b).norm_squared()).sum::<f64>() / (3 * n.len()) as f64;
    assert!((var.sqrt() - 0.003).abs() < 0.0003, "noise sd {}", var.sqrt());
    assert_eq!(clean.arm, Arm::Left);
    assert!(clean.wrist.iter().all(|w| w.y > -0.1), "left arm is on the left");
}

#[test]
fn synthetic_hand_vs_closed_form() {
    let arm = HumanArm::default();
    let at = |rotation, flexion, pronation| {
        let a = ArmAngles { plane: 0.0, elevation: 0.0, rotation, flexion, pronation };
        let (_, _, w) = arm.pose(&a);
        let [radial, ulnar, finger] = arm.hand(&a);
        (w, radial, ulnar, finger)
    };
    // Hanging, elbow at 90 deg: forearm forward, neutral thumb up; the bar 6 cm across, the finger
    // marker 8 cm down the hand.
    let (w, radial, ulnar, finger) = at(0.0, 90.0, 0.0);
    assert!(
        (radial - w - Vector3::new(0.0, 0.0, 0.03)).norm() < 1e-12
            && (ulnar - w + Vector3::new(0.0, 0.0, 0.03)).norm() < 1e-12
    );
    assert!((finger - w - Vector3::new(0.08, 0.0, 0.0)).norm() < 1e-12);
    // Pronation 90 deg turns the right thumb in (to the left, +y); 180: down.
    let (w, radial, _, _) = at(0.0, 90.0, 90.0);
    assert!((radial - w - Vector3::new(0.0, 0.03, 0.0)).norm() < 1e-12);
    let (w, radial, _, _) = at(0.0, 90.0, 180.0);
    assert!((radial - w - Vector3::new(0.0, 0.0, -0.03)).norm() < 1e-12);
    // Straight hanging arm: the neutral thumb points forward.
    let (w, radial, _, finger) = at(0.0, 0.0, 0.0);
    assert!(
        (radial - w - Vector3::new(0.03, 0.0, 0.0)).norm() < 1e-12
            && (finger - w - Vector3::new(0.0, 0.0, -0.08)).norm() < 1e-12
    );
    // The pour: between the end of the reach and the end of the tilt the hand turns by exactly the
    // tilt, about the forearm (nothing else moves), and it is still for the whole dwell.
    let d = arm.demonstrate(Motion::Pour, Arm::Right).unwrap();
    let axes = d.hand_axes().expect("the synthetic arm has a hand");
    let keys = Motion::Pour.keyframes();
    let frame = |key: usize| (keys[1..=key].iter().map(|k| k.1).sum::<f64>() * arm.rate_hz).round() as usize;
    let angle = |a: usize, b: usize| psm::correspondence::hand_angle(&axes[a], &axes[b]).to_degrees();
    let tilt = angle(frame(1), frame(2));
    assert!(
        (tilt - POUR_TILT_DEG).abs() < 1e-9 && (90.0..=120.0).contains(&tilt),
        "tilt {tilt} deg (the pour asks 90-120)"
    );
    assert!((keys[3].1 - POUR_DWELL_S).abs() < 1e-12 && angle(frame(2), frame(3)) < 1e-9);
    assert!(d.synthetic && (d.wrist[frame(5)] - d.wrist[0]).norm() < 1e-12, "returns to rest");
}

// ---- bad input: each a clear error, and the CLI writes nothing ----

fn correspond_cli(args: &[&str]) -> (bool, String, Vec<String>) {
    let out = tmpdir("cli");
    let out_dir = out.join("result");
    let o = Command::new(env!("CARGO_BIN_EXE_correspond")).args(args).arg("--out").arg(&out_dir).output().unwrap();
    let written = std::fs::read_dir(&out_dir)
        .map(|r| r.map(|e| e.unwrap().file_name().into_string().unwrap()).collect())
        .unwrap_or_default();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned(), written)
}

fn bad_file(name: &str, text: &str, expect: &[&str]) {
    let path = tmpdir("bad").join(name);
    std::fs::write(&path, text).unwrap();
    let (ok, err, written) = correspond_cli(&["--demo", path.to_str().unwrap()]);
    assert!(!ok, "{name}: accepted");
    assert!(written.is_empty(), "{name}: wrote {written:?}");
    assert!(!err.contains("panicked"), "{name}: {err}");
    for e in expect {
        assert!(err.contains(e), "{name}: `{e}` not in `{err}`");
    }
}

fn uiprmd_text() -> String {
    let m = read_markers(&vicon("m10_s01_e01_positions.txt.gz"), 100.0).unwrap();
    let path = tmpdir("text").join("x.txt");
    write_uiprmd(&path, &m.tracks);
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn bad_uiprmd_files_are_clear_errors() {
    let text = uiprmd_text();
    let lines: Vec<&str> = text.lines().collect();
    // Truncated mid-row.
    let cut = &text[..text.len() - 300];
    bad_file("truncated.txt", cut, &["truncated.txt", &format!("line {}", lines.len()), "columns, expected 117"]);
    // A truncated gzip stream.
    let gz = std::fs::read(vicon("m10_s01_e01_positions.txt.gz")).unwrap();
    let path = tmpdir("gz").join("cut.txt.gz");
    std::fs::write(&path, &gz[..gz.len() / 2]).unwrap();
    let (ok, err, written) = correspond_cli(&["--demo", path.to_str().unwrap()]);
    assert!(!ok && written.is_empty() && err.contains("truncated"), "{err}");
    // Wrong column count on line 3.
    let mut l = lines.clone();
    let short = l[2].rsplitn(4, ',').last().unwrap().to_string();
    l[2] = &short;
    bad_file("columns.txt", &l.join("\n"), &["line 3", "114 columns"]);
    // The moving arm's wrist marker at 0,0,0 for one second.
    let k = MARKERS.iter().position(|m| *m == "RWRA").unwrap();
    let lost: Vec<String> = lines
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut c: Vec<&str> = row.split(',').collect();
            if (40..140.min(lines.len())).contains(&i) {
                for j in 0..3 {
                    c[3 * k + j] = "0";
                }
            }
            c.join(",")
        })
        .collect();
    bad_file("lost.txt", &lost.join("\n"), &["RWRA", "frames 40..=139", "--max-gap"]);
    // NaN.
    let nan = text.replacen(&lines[5][..lines[5].find(',').unwrap()], "nan", 1);
    bad_file("nan.txt", &nan, &["line 6", "NaN"]);
    // One frame.
    bad_file("one.txt", lines[0], &["1 frames", "at least 10"]);
}

#[test]
fn bad_csv_files_are_clear_errors() {
    let h = psm::demo::csv::CSV_HEADER;
    let row = |t: f64| format!("{t},0,-0.2,1.4,0,-0.2,1.1,0.1,-0.2,0.9");
    let good: Vec<String> = (0..12).map(|i| row(i as f64 * 0.01)).collect();
    bad_file("empty.csv", "", &["empty.csv", "empty"]);
    bad_file(
        "header.csv",
        &format!("t,shoulder_x,shoulder_y,shoulder_z,elbow_x,elbow_y,elbow_z,wrist_x,wrist_y\n{}", good.join("\n")),
        &["line 1", "missing: wrist_z"],
    );
    let mut back = good.clone();
    back[6] = row(0.02);
    bad_file("backwards.csv", &format!("{h}\n{}", back.join("\n")), &["frame 6", "does not increase"]);
    bad_file("one.csv", &format!("{h}\n{}", good[0]), &["1 frames"]);
    bad_file(
        "nan.csv",
        &format!("{h}\n{}\n0.5,NaN,0,0,0,0,0,0,0,0", good.join("\n")),
        &["line 14", "shoulder_x", "NaN"],
    );
    bad_file("cols.csv", &format!("{h}\n{}\n0.5,1,2", good.join("\n")), &["line 14", "3 columns"]);
    bad_file("arm.csv", &format!("# arm: middle\n{h}\n{}", good.join("\n")), &["line 1", "middle"]);
    // The hand's columns: all nine or none; a wrist bar of no width is named with its frame.
    let hh = format!("{h},{}", psm::demo::csv::CSV_HAND_COLUMNS);
    let hand_row = |t: f64, width: f64| format!("{},0.03,{width},0.9,0.03,0,0.9,0.1,0.03,0.88", row(t));
    let with_hand: Vec<String> = (0..12).map(|i| hand_row(i as f64 * 0.01, 0.06)).collect();
    bad_file("hand-cols.csv", &format!("{hh}\n{}", good.join("\n")), &["line 2", "10 columns, expected 19"]);
    let mut narrow = with_hand.clone();
    narrow[4] = hand_row(0.04, 0.0);
    bad_file("hand-narrow.csv", &format!("{hh}\n{}", narrow.join("\n")), &["frame 4", "wrist bar"]);
    let d = parse_csv(&format!("{hh}\n{}", with_hand.join("\n")), Path::new("hand.csv"), None).unwrap();
    let axes = d.hand_axes().unwrap();
    // Wrist bar along +y (ulnar at y = 0, radial at y = 0.06), finger 0.07 m along +x off the bar's
    // middle and 0.02 m below it: across = +y, long = the finger's direction in the x-z plane.
    let long = Vector3::new(0.07, 0.0, -0.02).normalize();
    assert!((axes[0].across - Vector3::y()).norm() < 1e-12 && (axes[0].long - long).norm() < 1e-12, "{:?}", axes[0]);
    // And a good one is read.
    let d = parse_csv(&format!("# arm: left\n{h}\n{}", good.join("\n")), Path::new("ok.csv"), None).unwrap();
    assert_eq!((d.arm, d.len()), (Arm::Left, 12));
    let _: Option<Demonstration> = None;
}

#[test]
fn cli_writes_q_frames_and_summary() {
    let dir = tmpdir("cli-ok");
    let csv = dir.join("export.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_correspond"))
        .args([
            "--demo",
            vicon("m10_s10_e01_positions.txt.gz").to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--export-csv",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/summary.json")).unwrap()).unwrap();
    for key in ["frames", "arm", "mean_axis_error_deg", "max_axis_error_deg", "limit_contacts", "seconds"] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["arm"], "left");
    let q = std::fs::read_to_string(dir.join("out/q.csv")).unwrap();
    assert!(q.starts_with("t,q1,q2,q3,q4,q5,q6,q7\n"));
    assert_eq!(q.lines().count(), 1 + summary["frames"].as_u64().unwrap() as usize);
    // The exported CSV runs through the CLI again and gives the same Q (no second filtering).
    let o = Command::new(env!("CARGO_BIN_EXE_correspond"))
        .args(["--demo", csv.to_str().unwrap(), "--no-filter", "--out", dir.join("again").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("again/q.csv")).unwrap(), q);
    // Synthetic motions say so.
    let o = Command::new(env!("CARGO_BIN_EXE_correspond"))
        .args(["--motion", "pour", "--out", dir.join("pour").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("synthetic"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("pour/summary.json")).unwrap()).unwrap();
    assert_eq!(s["synthetic"], true);
}

/// `learn --mapping hand` maps the hand (the policy's wrist joints move; `fit.json` says which
/// mapping); the default is the paper's mapping, whose wrist is held at rest (the control); an
/// unknown mapping is refused by name.
#[test]
fn learn_takes_the_mapping() {
    let demo = psm::demo::corpus::vicon("m09_s02_e03_positions.txt.gz");
    let dir = tmpdir("learn-mapping");
    let learn = |extra: &[&str], out: &str| {
        Command::new(env!("CARGO_BIN_EXE_learn"))
            .args(["--demo", demo.to_str().unwrap(), "--out", dir.join(out).to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap()
    };
    let wrist_travel = |out: &str| {
        let p = psm::phase_space::policy::controller::Psm::from_json(
            &std::fs::read_to_string(dir.join(out).join("policy.json")).unwrap(),
            out,
        )
        .unwrap();
        // From the start to each sub-movement's goal (a turning point, then the last frame).
        let start = p.start();
        p.sub_movements
            .iter()
            .map(|s| (4..7).map(|j| (s.transform.goal[j] - start[j]).abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let mapping = |out: &str| {
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(dir.join(out).join("fit.json")).unwrap())
            .unwrap()["mapping"]
            .clone()
    };
    let o = learn(&["--mapping", "hand"], "hand");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = learn(&[], "paper");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(mapping("hand"), "hand");
    assert_eq!(mapping("paper"), "paper");
    assert!(wrist_travel("paper") < 1e-9, "the paper's wrist is held: {}", wrist_travel("paper"));
    assert!(wrist_travel("hand") > 0.1, "the hand's wrist turns: {} rad", wrist_travel("hand"));
    let o = learn(&["--mapping", "elbow"], "bad");
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--mapping"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
