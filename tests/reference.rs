//! Any trajectory in the same loop (`validate --reference`), against oracles: our own DMP's
//! reference written as a reference file (positions, velocities, accelerations) runs step for step
//! as the DMP does (the same law); written with positions only, its derivatives are differences
//! and the run is within a milliradian of the DMP's; bad files are errors naming the line, the
//! column or the joint.
mod common;

use std::path::Path;
use std::sync::Arc;

use psm::closed_loop::RunOptions;
use psm::correspondence::{correspond, Options};
use psm::experiments::case::{learn_dmp, Target};
use psm::experiments::reference::JointReference;
use psm::experiments::{run_case, Case, Controller, RunSummary};
use psm::robot::{Model, Vec7};

/// The case m10 s01 e01 at 0 kg, and its DMP's reference over the run (t, q, qd, qdd at 1 ms).
fn case_and_dmp_reference() -> (Case, psm::dmp::Trajectory) {
    let case = Case::new("scaption", common::scaption(), 0.0, None).unwrap();
    let model = Model::yumi(case.demo.arm).unwrap();
    let c = correspond(&model, &case.demo, &Options::default());
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let dmp = learn_dmp(&case, &Target { c, goal }, &RunOptions::default());
    (case, dmp.policy.reference)
}

/// The trajectory as a reference file: t, q and, with `derivatives`, qd and qdd (every number as
/// Rust prints it, so that it reads back to the bit).
fn csv(traj: &psm::dmp::Trajectory, derivatives: bool) -> String {
    let mut s = String::from("# our DMP's reference\nt");
    let groups: &[&str] = if derivatives { &["q", "qd", "qdd"] } else { &["q"] };
    for g in groups {
        for j in 1..=7 {
            s.push_str(&format!(",{g}{j}"));
        }
    }
    s.push('\n');
    for k in 0..traj.len() {
        s.push_str(&format!("{:?}", traj.t[k]));
        let rows: Vec<&[f64]> = if derivatives { vec![traj.y(k), traj.yd(k), traj.ydd(k)] } else { vec![traj.y(k)] };
        for v in rows.into_iter().flatten() {
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    s
}

fn run_with(case: &Case, text: &str) -> Vec<RunSummary> {
    let model = Model::yumi(case.demo.arm).unwrap();
    let reference = JointReference::parse(text, Path::new("dmp.csv"), &model).unwrap();
    let case = Case { reference: Some(Arc::new(reference)), ..case.clone() };
    run_case(&case, &RunOptions::default())
}

fn metrics_of(rows: &[RunSummary], c: Controller) -> psm::closed_loop::Metrics {
    rows.iter().find(|r| r.controller == c).unwrap().metrics.clone().unwrap()
}

#[test]
fn our_dmps_reference_given_as_a_file_runs_as_the_dmp() {
    let (case, traj) = case_and_dmp_reference();
    let rows = run_with(&case, &csv(&traj, true));
    assert_eq!(rows.len(), 3, "PSM, DMP and the reference");
    let (dmp, given) = (metrics_of(&rows, Controller::Dmp), metrics_of(&rows, Controller::Reference));
    // The file's nominal end is its own length (the DMP's reference with its settling), so the
    // run lasts 3 s longer and settles further; every figure of the motion is the same.
    assert!(given.duration_s > dmp.duration_s && given.final_error_rad <= dmp.final_error_rad);
    let same =
        psm::closed_loop::Metrics { duration_s: dmp.duration_s, final_error_rad: dmp.final_error_rad, ..given.clone() };
    assert_eq!(same, dmp, "the same law on the same samples: the same run");
    let rows = run_with(&case, &csv(&traj, false));
    let (dmp, given) = (metrics_of(&rows, Controller::Dmp), metrics_of(&rows, Controller::Reference));
    assert!(
        (given.tracking_rms_rad - dmp.tracking_rms_rad).abs() < 1e-3,
        "{} vs {}",
        given.tracking_rms_rad,
        dmp.tracking_rms_rad
    );
    assert!((given.path_error_mean_rad - dmp.path_error_mean_rad).abs() < 1e-3);
    assert_ne!(given, dmp, "the differences are not the given derivatives (the control: the file's columns are used)");
}

#[test]
fn bad_reference_files_name_the_line_the_column_or_the_joint() {
    let model = Model::yumi(psm::Arm::Right).unwrap();
    let err = |text: &str| JointReference::parse(text, Path::new("r.csv"), &model).unwrap_err().to_string();
    let header = "t,q1,q2,q3,q4,q5,q6,q7\n";
    let row = |t: f64, q1: f64| format!("{t},{q1},-1,0,0,0,0,0\n");
    let e = err("time,q1\n0,0\n");
    assert!(e.contains("r.csv, line 1") && e.contains("expected t,q1..q7"), "{e}");
    let e = err(&format!("{header}{}{}{}", row(0.0, 0.0), row(0.1, 0.0), row(0.1, 0.0)));
    assert!(e.contains("line 4") && e.contains("does not increase"), "{e}");
    let e = err(&format!("{header}{}{}{}", row(0.0, 0.0), row(0.1, 3.5), row(0.2, 0.0)));
    assert!(e.contains("line 3") && e.contains("yumi_joint_1_r") && e.contains("outside"), "{e}");
    let e = err(&format!("{header}{}0.1,x,0,0,0,0,0,0\n", row(0.0, 0.0)));
    assert!(e.contains("line 3") && e.contains("column 2 (`q1`)"), "{e}");
    let e = err(&format!("{header}{}{}", row(0.0, 0.0), row(0.1, 0.0)));
    assert!(e.contains("at least 3"), "{e}");
    let ok = JointReference::parse(
        &format!("{header}{}{}{}", row(0.5, 0.0), row(0.6, 0.1), row(0.7, 0.2)),
        Path::new("r.csv"),
        &model,
    )
    .unwrap();
    assert_eq!(ok.t, vec![0.0, 0.09999999999999998, 0.19999999999999996], "time from the first sample");
    assert!((ok.qd[1][0] - 1.0).abs() < 1e-9 && (ok.qd[0][0] - 1.0).abs() < 1e-9, "central and one-sided differences");
}
