//! The PSM on the recordings where each failure kind of the corpus run was found, in MuJoCo at 0 and
//! 1 kg against the DMP on the same file and loop (imitation preset), held to the corpus bounds
//! (`experiments::corpus_run::bounds`): no motor clamp, the goal reached and held, peak |tau|,
//! jerk RMS and mean ||tau||^2 within their ratios of the DMP's, the time-free path error below
//! its bound.
use psm::closed_loop::metrics::peak;
use psm::closed_loop::{RunOptions, GOAL_TOL_RAD};
use psm::correspondence::{correspond, Options};
use psm::demo::corpus::vicon;
use psm::demo::recording::{read, ReadOptions};
use psm::experiments::corpus_run::{bounds, psm_dmp_rows, run_corpus, CorpusSpec};
use psm::robot::Model;

/// Runs `files` at 0 and 1 kg and asserts every bound on each PSM run.
fn within_bounds(files: &[&str]) {
    let paths: Vec<_> = files.iter().map(|f| vicon(f)).collect();
    let rows = run_corpus(&paths, &CorpusSpec::new(&[0.0, 1.0]), &RunOptions::default()).unwrap();
    assert_eq!(rows.len(), 4 * files.len());
    let runs = psm_dmp_rows(&rows);
    assert_eq!(runs.len(), rows.len() / 2, "every PSM run has its DMP run");
    for (psm, dmp) in runs {
        let what = format!("{} at {} kg", psm.recording, psm.run.payload_kg);
        let p = psm.run.metrics.as_ref().unwrap_or_else(|| panic!("{what}: {}", psm.run.fit));
        let d = dmp.run.metrics.as_ref().unwrap();
        assert_eq!(p.saturations, 0, "{what}: motor clamps");
        assert!(
            p.time_to_goal_s.is_some() && p.final_error_rad < GOAL_TOL_RAD,
            "{what}: goal {:?}, final error {}",
            p.time_to_goal_s,
            p.final_error_rad
        );
        let (pk, jk, ms) = (peak(p) / peak(d), p.jerk_rms / d.jerk_rms, p.mean_sq_torque_norm / d.mean_sq_torque_norm);
        assert!(ms <= bounds::MEAN_SQ_TORQUE_RATIO, "{what}: mean ||tau||^2 {ms:.3}x the DMP's");
        assert!(pk <= bounds::PEAK_TORQUE_RATIO, "{what}: peak |tau| {pk:.3}x the DMP's");
        assert!(jk <= bounds::JERK_RATIO, "{what}: jerk RMS {jk:.2}x the DMP's");
        assert!(p.path_error_mean_rad <= bounds::PATH_ERROR_RAD, "{what}: path error {} rad", p.path_error_mean_rad);
    }
}

/// After the goal: repetitions that end in motion and pass their goal's phase (m10 s06 e05 clamped
/// 1,806 times at 0 kg and never reached its goal at 1 kg; its wrist joints swung past the
/// learned range).
#[test]
fn repetitions_ending_in_motion_settle_at_their_goal() {
    let files = ["m10_s06_e05_positions.txt.gz", "m10_s06_e04_positions.txt.gz"];
    for f in files {
        // The demonstration's last frame is in motion (joint speed above 0.2 rad/s): the goal is
        // reached with speed, and `time_to_goal_s` (from then on within GOAL_TOL_RAD to the end
        // of the run) says that the PSM stops there and stays.
        let d = read(&vicon(f), &ReadOptions::default()).unwrap();
        let c = correspond(&Model::yumi(d.arm).unwrap(), &d, &Options::default());
        let n = c.q.len();
        let speed =
            (0..7).map(|j| ((c.q[n - 1][j] - c.q[n - 2][j]) / (c.t[n - 1] - c.t[n - 2])).powi(2)).sum::<f64>().sqrt();
        assert!(speed > 0.2, "{f}: ends at {speed} rad/s");
    }
    within_bounds(&files);
}

/// Hand-overs between the raise and the lower (torque ringing, joint-2 peaks at the motor limit).
#[test]
fn hand_overs_without_ringing() {
    within_bounds(&["m07_s02_e01_positions.txt.gz", "m10_s02_e02_positions.txt.gz"]);
}

/// Starts: joints that start one after the other (a steep path at the first cut point), a
/// recording that starts with a small backward drift.
#[test]
fn starts_without_a_torque_step() {
    within_bounds(&["m10_s04_e03_positions.txt.gz", "m10_s10_e03_positions.txt.gz"]);
}

/// Pauses: a lower that starts with a short move, a reversal and a pause at the top (subject s02),
/// where the fit let the phase speed fall to eq. 23's floor and the arm stalled raised for longer
/// than the demonstrator paused (mean ||tau||^2 up to 1.21x the DMP's before the speed floor).
#[test]
fn pauses_do_not_stall_the_arm() {
    within_bounds(&["m10_s02_e01_positions.txt.gz", "m10_s02_e05_positions.txt.gz"]);
}

/// Steps of the commanded acceleration at cut points and on arrival, which clamped the wrist
/// motors (2.5 and 1 N m).
#[test]
fn no_acceleration_steps_on_the_wrist() {
    within_bounds(&["m10_s04_e02_positions.txt.gz", "m10_s01_e05_positions.txt.gz"]);
}
