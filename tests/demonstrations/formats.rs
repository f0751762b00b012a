//! C3D and TRC recordings written by other programs (ezc3d and OpenSim's TRCFileAdapter, from
//! `data/mocap-formats/write.py`) against the UI-PRMD reader on the same recording; other label
//! sets through `--markers`; missing labels and long gaps as clear errors with nothing written.
use std::path::{Path, PathBuf};
use std::process::Command;

use psm::correspondence::{correspond, Options};
use psm::demo::markers::MarkerSet;
use psm::demo::recording::{self, read_markers, ReadOptions};
use psm::robot::model::{Arm, Model};

use super::{tmpdir, vicon};

fn fixture(ext: &str) -> PathBuf {
    psm::demo::corpus::repo_root().join("data/mocap-formats").join(format!("m10_s05_e01.{ext}"))
}

fn max_q_difference(a: &Path, b: &Path, opts: &ReadOptions) -> f64 {
    max_q_difference_with(a, opts, b, opts)
}

fn max_q_difference_with(a: &Path, a_opts: &ReadOptions, b: &Path, b_opts: &ReadOptions) -> f64 {
    let (da, db) = (recording::read(a, a_opts).unwrap(), recording::read(b, b_opts).unwrap());
    assert_eq!((da.arm, da.len()), (db.arm, db.len()));
    let model = Model::yumi(da.arm).unwrap();
    let (qa, qb) = (correspond(&model, &da, &Options::default()).q, correspond(&model, &db, &Options::default()).q);
    qa.iter().zip(&qb).flat_map(|(x, y)| (0..7).map(move |i| (x[i] - y[i]).abs())).fold(0.0, f64::max)
}

/// The same recording as C3D (float32 points) and as TRC (text): the same markers, lost where
/// UI-PRMD's 0,0,0 are, and the same Q to the writer's precision.
#[test]
fn c3d_and_trc_from_other_writers_give_the_uiprmd_q() {
    let src = vicon("m10_s05_e01_positions.txt.gz");
    let opts = ReadOptions::default();
    let reference = read_markers(&src, &opts).unwrap();
    for (ext, format, metres) in [("c3d", "C3D", 1e-6), ("trc", "TRC", 1e-9)] {
        let m = read_markers(&fixture(ext), &opts).unwrap();
        assert_eq!((m.format, m.rate_hz, m.frames()), (format, 100.0, reference.frames()));
        assert_eq!(m.labels, reference.labels, "{ext}: the Plug-in Gait labels in file order");
        for (k, (a, b)) in m.tracks.iter().zip(&reference.tracks).enumerate() {
            for (l, (p, q)) in a.iter().zip(b).enumerate() {
                match (p, q) {
                    (Some(p), Some(q)) => assert!((p - q).norm() < metres, "{ext} {} frame {l}", m.labels[k]),
                    (None, None) => {}
                    _ => panic!("{ext} {} frame {l}: lost in one file only", m.labels[k]),
                }
            }
        }
        let dq = max_q_difference(&fixture(ext), &src, &opts);
        assert!(dq < 1e-5, "{ext}: Q differs from the UI-PRMD reader's by {dq} rad");
        let d = recording::read(&fixture(ext), &opts).unwrap();
        assert_eq!(d.format, format);
    }
}

/// A TRC whose labels are not Plug-in Gait's: refused naming the label missing and the file's
/// labels; read with `--markers` (and `--arm`), the same Q as under Plug-in Gait's names.
#[test]
fn other_label_sets_read_through_markers() {
    let text = std::fs::read_to_string(fixture("trc")).unwrap();
    let renamed: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i != 3 {
                return l.to_string();
            }
            l.replace("RSHO", "R_Acromion")
                .replace("RELB", "R_LatEpicondyle")
                .replace("RWRA", "R_RadialStyloid")
                .replace("RWRB", "R_UlnarStyloid")
                .replace("RFIN", "R_Hand")
                .replace("C7\t", "Cervical7\t")
        })
        .collect();
    let path = tmpdir("labels").join("other.trc");
    std::fs::write(&path, renamed.join("\n")).unwrap();
    let e =
        recording::read(&path, &ReadOptions { arm: Some(Arm::Right), ..Default::default() }).unwrap_err().to_string();
    assert!(e.contains("no marker labelled `RSHO`") && e.contains("R_Acromion") && e.contains("--markers"), "{e}");
    let spec = "shoulder=R_Acromion,elbow=R_LatEpicondyle,wrist_radial=R_RadialStyloid,wrist_ulnar=R_UlnarStyloid,finger=R_Hand,c7=Cervical7";
    let opts = ReadOptions {
        arm: Some(Arm::Right),
        markers: MarkerSet::parse(spec, Some(Arm::Right)).unwrap(),
        ..Default::default()
    };
    let dq = max_q_difference_with(&path, &opts, &fixture("trc"), &ReadOptions::default());
    assert!(dq == 0.0, "relabelled: Q moved by {dq} rad");
    // The flag's own errors name it and say what to give.
    for (bad, want) in [("shoulder=A", "--arm"), ("elbo=A", "unknown role `elbo`"), ("shoulder", "not ROLE=LABEL")] {
        let e = MarkerSet::parse(bad, None).unwrap_err().to_string();
        assert!(e.contains("--markers") && e.contains(want), "{bad}: {e}");
    }
    let e = MarkerSet::parse("shoulder=A,elbow=B", Some(Arm::Left)).unwrap_err().to_string();
    assert!(e.contains("wrist_radial") && e.contains("missing"), "{e}");
}

/// `validate --demo` on a bad file: exit non-zero, a message naming the problem, no output folder.
fn validate_refuses(path: &Path, extra: &[&str], expect: &[&str]) {
    let out = tmpdir("validate-bad").join("result");
    let o = Command::new(env!("CARGO_BIN_EXE_validate"))
        .arg("--demo")
        .arg(path)
        .args(extra)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{}: accepted", path.display());
    assert!(!out.exists(), "{}: wrote {}", path.display(), out.display());
    assert!(!err.contains("panicked"), "{err}");
    for e in expect {
        assert!(err.contains(e), "`{e}` not in `{err}`");
    }
}

#[test]
fn missing_labels_and_long_gaps_end_in_clear_errors_with_nothing_written() {
    let text = std::fs::read_to_string(fixture("trc")).unwrap();
    let dir = tmpdir("trc-bad");
    // RWRA lost (its cells empty) for 0.3 s: longer than the 0.05 s that may be filled.
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if !(105..135).contains(&i) {
                return l.to_string();
            }
            let mut c: Vec<&str> = l.split('\t').collect();
            let k = 2 + 3 * 20; // RWRA is marker 20
            c[k..k + 3].copy_from_slice(&["", "", ""]);
            c.join("\t")
        })
        .collect();
    let gap = dir.join("gap.trc");
    std::fs::write(&gap, lines.join("\n")).unwrap();
    validate_refuses(&gap, &[], &["gap.trc", "RWRA", "frames 99..=128", "--max-gap"]);
    // A label missing from the file.
    let missing = dir.join("missing.trc");
    std::fs::write(&missing, text.replacen("\tRELB\t", "\tXELB\t", 1)).unwrap();
    validate_refuses(&missing, &[], &["missing.trc", "`RELB`", "right elbow", "--markers"]);
    // A C3D cut short, and a TRC whose time column skips a frame.
    let c3d = std::fs::read(fixture("c3d")).unwrap();
    let cut = dir.join("cut.c3d");
    std::fs::write(&cut, &c3d[..700]).unwrap();
    validate_refuses(&cut, &[], &["cut.c3d", "C3D"]);
    let skipped: Vec<&str> = text.lines().enumerate().filter(|(i, _)| *i != 50).map(|(_, l)| l).collect();
    let skip = dir.join("skip.trc");
    std::fs::write(&skip, skipped.join("\n")).unwrap();
    validate_refuses(&skip, &[], &["skip.trc", "line 51", "DataRate"]);
    // A bad --markers.
    validate_refuses(&fixture("trc"), &["--markers", "shoulder=RSHO"], &["--markers", "--arm"]);
}

/// Runs `validate` with `args` into a fresh folder; its report.md and summary.json.
fn validate_one(args: &[&str]) -> (String, serde_json::Value) {
    let out = tmpdir("one-case").join("result");
    let o = Command::new(env!("CARGO_BIN_EXE_validate")).args(args).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let summary = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (report, summary)
}

/// The report of one case says what ran: the input by its format and path, the fit, the runs,
/// the plots it wrote; no table of the default run, no empty cell, nothing about pushes that did
/// not run; the paper's figure only where the paper ran the case. summary.json says what was read.
#[test]
fn the_one_case_report_fits_the_case() {
    let trc = fixture("trc");
    let (report, summary) = validate_one(&["--demo", trc.to_str().unwrap(), "--payload", "1"]);
    assert!(report.contains("read as TRC") && report.contains("m10_s05_e01.trc"), "{report}");
    for absent in ["## Table III", "Experiment 2", "push", "UI-PRMD repetition", "| - |", ": ."] {
        assert!(!report.contains(absent), "`{absent}` in a report of one TRC case:\n{report}");
    }
    assert!(report.contains("plots/scaption-1kg-joints.svg") && report.contains("The paper ran no case like this one"));
    let input = &summary["input"];
    assert_eq!((input["format"].as_str(), input["frames"].as_u64()), (Some("TRC"), Some(318)));
    assert!(input["repairs"].as_array().is_some_and(Vec::is_empty));
    // The synthetic pour is a case of the paper's: its Table III figures beside ours.
    let (report, summary) = validate_one(&["--motion", "pour", "--payload", "1"]);
    assert!(report.contains("Beside the paper") && report.contains("PSM 84.6, DMP 110.6"), "{report}");
    assert!(report.contains("judged on the pour") && report.contains("## The task"), "{report}");
    assert_eq!(summary["input"]["synthetic"].as_bool(), Some(true));
}
