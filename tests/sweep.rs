//! Sweeps: a small payload sweep gives the expected rows; a resumed sweep, a sweep on another
//! thread count, and two merged shards give byte-identical `sweep.csv`; bad `--set` arguments
//! are clear errors listing what is valid.
mod common;

use std::path::{Path, PathBuf};

use psm::phase_space::config::PsmConfig;
use psm::sweep::{demo_sha256, merge, parse_set, parse_shard, run, Spec, SweepError};

use common::scaption as demo;

fn spec(d: &psm::demo::Demonstration) -> Spec {
    let base = PsmConfig::scaption();
    let axes = vec![parse_set("payload_kg=0:1:0.5", &base).unwrap()];
    Spec {
        motion: "scaption".into(),
        demo_name: "m10_s01_e01_positions.txt.gz".into(),
        demo_sha256: demo_sha256(d),
        arm: d.arm.to_string(),
        base,
        axes,
        settle_s: 3.0,
        task: None,
    }
}

fn dir(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("psm-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn csv(d: &Path) -> String {
    std::fs::read_to_string(d.join("sweep.csv")).unwrap()
}

#[test]
fn payload_sweep_resume_threads_and_shards() {
    let d = demo();
    let s = spec(&d);
    // Uninterrupted, 2 threads.
    let full = dir("full");
    let o = run(&s, &d, &full, 2, (0, 1)).unwrap();
    assert_eq!((o.grid, o.shard, o.ran, o.skipped), (3, 3, 3, 0));
    let text = csv(&full);
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..6], &["case", "key", "payload_kg", "controller", "fit_status", "mean_sq_torque_norm"]);
    assert!(
        header.contains(&"tracking_rms_rad")
            && header.contains(&"limit_violations")
            && header.contains(&"coriolis_share")
    );
    assert_eq!(rows.len(), 6, "{text}");
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), header.len());
        assert_eq!(r[col("case")], (k / 2).to_string());
        assert_eq!(r[col("payload_kg")], ["0.0", "0.5", "1.0"][k / 2]);
        assert_eq!(r[col("controller")], ["psm", "dmp"][k % 2]);
        assert_eq!(r[col("fit_status")], if k % 2 == 0 { "Solved" } else { "n/a (least squares)" });
        assert!(!r[col("time_to_goal_s")].is_empty());
    }
    // Torque grows with the payload, for both controllers.
    let torque = |k: usize| rows[k][col("mean_sq_torque_norm")].parse::<f64>().unwrap();
    assert!(torque(0) < torque(2) && torque(2) < torque(4) && torque(1) < torque(3) && torque(3) < torque(5));
    // The 0 kg rows are validate's runs of the same case (experiments::run_case), number for number.
    let case = psm::experiments::Case::new("scaption", d.clone(), 0.0, None).unwrap();
    let validate_rows = psm::experiments::run_case(&case, &psm::closed_loop::RunOptions::default());
    for (k, r) in validate_rows.iter().enumerate() {
        let m = r.metrics.as_ref().unwrap();
        assert_eq!(torque(k), m.mean_sq_torque_norm, "{}", r.run);
        assert_eq!(rows[k][col("tracking_rms_rad")].parse::<f64>().unwrap(), m.tracking_rms_rad);
    }
    assert!(full.join("sweep.svg").is_file() && full.join("report.md").is_file());

    // Interrupted after one shard's worth, one case file half-written, then resumed on 1 thread.
    let resumed = dir("resumed");
    run(&s, &d, &resumed, 1, (0, 2)).unwrap();
    let files: Vec<PathBuf> = std::fs::read_dir(resumed.join("cases")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(files.len(), 2);
    std::fs::write(&files[0], "{\"format\": \"psm-sweep-case\", \"vers").unwrap();
    let o = run(&s, &d, &resumed, 1, (0, 1)).unwrap();
    assert_eq!((o.ran, o.skipped), (2, 1));
    assert_eq!(csv(&resumed), text, "resumed sweep differs");

    // Two shards, merged.
    let (a, b, merged) = (dir("shard0"), dir("shard1"), dir("merged"));
    run(&s, &d, &a, 2, (0, 2)).unwrap();
    run(&s, &d, &b, 2, (1, 2)).unwrap();
    assert_eq!(merge(&[a.clone(), b.clone()], &merged).unwrap(), (3, 0));
    assert_eq!(csv(&merged), text, "merged shards differ from the unsharded sweep");
    // One shard alone merges with the rest missing, and says so.
    assert_eq!(merge(std::slice::from_ref(&a), &dir("half")).unwrap(), (2, 1));
    for p in [full, resumed, a, b, merged] {
        let _ = std::fs::remove_dir_all(p);
    }
}

#[test]
fn bad_set_arguments_are_clear_errors() {
    let base = PsmConfig::scaption();
    match parse_set("weights.w9=1,2", &base) {
        Err(e @ SweepError::UnknownKey { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("weights.w9")
                    && m.contains("payload_kg")
                    && m.contains("weights.wp[1]")
                    && m.contains("constraints.torque_limit")
                    && m.contains("gains.p"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
    for (arg, needle) in [
        ("payload_kg=2:0:0.1", "a <= b"),
        ("payload_kg=0:1", "three numbers"),
        ("payload_kg=0:1:0", "step > 0"),
        ("payload_kg=heavy", "not a number"),
        ("entry_ramp=linear", "quintic"),
        ("entry_ramp=2", "word"),
        // The preset's name is a label, not a setting: an unknown key, whose message lists the keys.
        ("name=x", "payload_kg"),
        ("payload_kg=-1", "payload_kg"),
        ("cut_points=6.5", "whole number"),
        ("constraints.joint_limits=3", "true or false"),
        ("payload_kg", "key=v1,v2"),
        ("payload_kg=", "no values"),
    ] {
        let e = parse_set(arg, &base).unwrap_err().to_string();
        assert!(e.contains(needle) && e.contains(arg.split('=').next().unwrap()), "{arg}: {e}");
    }
    assert!(!psm::sweep::grid::valid_keys(&base).iter().any(|k| k == "name"));
    // Every choice takes its variants' words, hyphenated ones too.
    for arg in ["basis=about-goal,centred", "arrival_shape=linear,minimum_jerk", "entry_ramp=quintic"] {
        assert!(parse_set(arg, &base).is_ok(), "{arg}: {:?}", parse_set(arg, &base).err());
    }
    assert_eq!(parse_set("payload_kg=0:2:0.05", &base).unwrap().values.len(), 41);
    assert_eq!(parse_set("payload_kg=0:2:0.05", &base).unwrap().values[3], serde_json::json!(0.15));
    assert_eq!(
        parse_set("constraints.torque_limit=none,16", &base).unwrap().values,
        vec![serde_json::Value::Null, serde_json::json!(16.0)]
    );
    assert!(parse_shard("2/2").is_err() && parse_shard("1/0").is_err() && parse_shard("x").is_err());
    assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
}

/// The `sweep` binary: a bad `--set` key fails before any work, exits non-zero, names the key and
/// lists the valid ones; a bad range and a bad shard are one-line errors; nothing is written.
#[test]
fn sweep_cli_rejects_bad_arguments() {
    let out = dir("cli");
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_sweep")).args(args).arg("--out").arg(&out).output().unwrap()
    };
    let o = run(&["--motion", "scaption", "--set", "gains.q=1,2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("gains.q")
            && err.contains("valid keys")
            && err.contains("gains.p")
            && err.contains("cut_points"),
        "{err}"
    );
    let o = run(&["--motion", "scaption", "--payload", "2:0:0.5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("payload_kg=2:0:0.5") && err.contains("a <= b"), "{err}");
    let o = run(&["--motion", "scaption", "--payload", "0,1", "--shard", "3/2"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--shard 3/2"), "{err}");
    assert!(!out.exists(), "a rejected sweep wrote {}", out.display());
}

/// The report names the first payload whose fit was solved only with the torque limits relaxed
/// (infeasible under them) apart from the feasible ones: on m10 s01 e01 under 16 N m the fit
/// holds the limit at 0 kg and needs it relaxed at 0.6 kg (results/sweeps/scaption).
#[test]
fn the_report_names_fits_solved_with_the_limits_relaxed() {
    let d = demo();
    let mut s = spec(&d);
    s.axes = vec![
        parse_set("payload_kg=0,0.6", &s.base).unwrap(),
        parse_set("constraints.torque_limit=16", &s.base).unwrap(),
    ];
    let out = dir("relaxed");
    run(&s, &d, &out, 2, (0, 1)).unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains(
            "- PSM fit first solved only with the torque limits relaxed at: payload_kg = 0.6, constraints.torque_limit = 16.0"
        ),
        "{report}"
    );
    assert!(report.contains("- PSM fit first infeasible under the limit at: never in this grid"), "{report}");
    let _ = std::fs::remove_dir_all(out);
}

/// `learn --set` (and `validate --corpus --set`, through the same `set_one`): one value of the
/// sweep's grammar applied after the preset and written into `config.json`; a grid, an unknown
/// key or a bad value is an error naming the argument, with nothing written.
#[test]
fn learn_takes_one_set_per_key() {
    let base = PsmConfig::scaption();
    assert_eq!(psm::sweep::grid::set_one(&base, "cut_points=7").unwrap().cut_points, 7);
    assert!(psm::sweep::grid::set_one(&base, "cut_points=6,7").unwrap_err().to_string().contains("one value"));
    let out = dir("learn-set");
    let learn = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_learn"))
            .args(["--motion", "pour", "--preset", "pour"])
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    for (args, says) in [
        (&["--set", "cut_points=6,7"][..], "one value"),
        (&["--set", "gains.q=1"][..], "valid keys"),
        (&["--set", "entry_ramp=linear"][..], "quintic"),
    ] {
        let o = learn(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(&format!("--set {}", args[1])) && err.contains(says), "{err}");
        assert!(!out.join("config.json").exists(), "a rejected learn wrote {}", out.display());
    }
    let o = learn(&["--set", "cut_points=7", "--set", "entry_portrait_change=false"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cfg: PsmConfig = serde_json::from_str(&std::fs::read_to_string(out.join("config.json")).unwrap()).unwrap();
    assert_eq!((cfg.cut_points, cfg.entry_portrait_change, cfg.name.as_str()), (7, false, "pour"));
    let _ = std::fs::remove_dir_all(out);
}
