//! The Monte Carlo over plants, against oracles: on the ideal plant it is the ideal run (the fit
//! shared by the draws changes nothing); a payload the controller does not know moves the
//! outcome and told the truth it is the ideal run again; a slower control period with delay
//! tracks worse; the intervals cover their true value as often as they claim (a simulation
//! with a known mean), the t quantiles agree with the printed table.
mod common;

use psm::closed_loop::{Plant, RunOptions};
use psm::experiments::plant_trials::{run_trials, trials_csv, trials_table, TrialRow, TrialSpec};
use psm::experiments::stats::{mean_interval, share_interval, t_975, t_975_expansion};
use psm::experiments::{run_case, Case, Controller};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn scaption_case(kg: f64) -> Case {
    Case::new("scaption", common::scaption(), kg, None).unwrap()
}

fn trials(case: &Case, plant: Plant, trials: usize, believed_kg: Option<f64>) -> Vec<TrialRow> {
    let spec = TrialSpec { plant, trials, seed: 3, believed_kg };
    run_trials(std::slice::from_ref(case), &spec, &RunOptions::default(), &|| ()).unwrap()
}

fn of(rows: &[TrialRow], c: Controller) -> &TrialRow {
    rows.iter().find(|r| r.controller == c).unwrap()
}

/// On the ideal plant one draw is run (every draw is the same) and its figures are the ideal
/// run's of `run_case`, for both controllers.
#[test]
fn the_ideal_plant_is_the_ideal_run() {
    let case = scaption_case(1.0);
    let rows = trials(&case, Plant::ideal(), 5, None);
    assert_eq!(rows.len(), 2, "one draw of a deterministic plant, PSM and DMP");
    let ideal = run_case(&case, &RunOptions::default());
    for c in [Controller::Psm, Controller::Dmp] {
        let m = ideal.iter().find(|r| r.controller == c).unwrap().metrics.clone().unwrap();
        let r = of(&rows, c);
        assert_eq!(
            (r.tracking_rms_rad, r.path_error_mean_rad, r.mean_sq_torque),
            (m.tracking_rms_rad, m.path_error_mean_rad, m.mean_sq_torque_norm),
            "{c}"
        );
    }
}

/// The PSM learned and run believing there is no payload, on the arm carrying 1 kg, follows the
/// demonstration differently from the ideal 1 kg run (it tracks worse); told the true payload
/// (`--payload-belief 1`) it is the ideal run again.
#[test]
fn an_unknown_payload_moves_the_outcome_and_the_truth_restores_it() {
    let case = scaption_case(1.0);
    let ideal = trials(&case, Plant::ideal(), 1, None);
    let unknown = trials(&case, Plant::payload_unknown(), 1, None);
    let told = trials(&case, Plant::payload_unknown(), 1, Some(1.0));
    for c in [Controller::Psm, Controller::Dmp] {
        let (i, u, t) = (of(&ideal, c), of(&unknown, c), of(&told, c));
        assert_eq!(u.believed_kg, 0.0);
        assert!(
            u.tracking_rms_rad > i.tracking_rms_rad + 0.01,
            "{c}: unknown {} vs ideal {}",
            u.tracking_rms_rad,
            i.tracking_rms_rad
        );
        assert_eq!((t.tracking_rms_rad, t.path_error_mean_rad), (i.tracking_rms_rad, i.path_error_mean_rad), "{c}");
    }
}

/// An 8 ms control period with a delay of one period follows the controller's own reference worse
/// than the ideal 1 ms loop, for both controllers (a plant of that period and no delay lies
/// between: the hold alone costs less than the hold and the delay).
#[test]
fn a_slower_control_period_with_delay_tracks_worse() {
    let case = scaption_case(0.0);
    let slow =
        |delay: usize| Plant { name: "slow".into(), control_period_s: 0.008, delay_periods: delay, ..Plant::ideal() };
    let (ideal, held, late) =
        (trials(&case, Plant::ideal(), 1, None), trials(&case, slow(0), 1, None), trials(&case, slow(1), 1, None));
    for c in [Controller::Psm, Controller::Dmp] {
        let (i, h, l) =
            (of(&ideal, c).reference_rms_rad, of(&held, c).reference_rms_rad, of(&late, c).reference_rms_rad);
        assert!(i < h && h < l, "{c}: reference RMS ideal {i}, 8 ms {h}, 8 ms late {l}");
    }
}

/// Random draws: N rows per controller, the same draws for PSM and DMP, the table and CSV carry
/// every row.
#[test]
fn draws_of_a_random_plant_are_shared_by_both_controllers() {
    let case = scaption_case(0.0);
    let plant = Plant { name: "masses".into(), mass_spread: 0.2, ..Plant::ideal() };
    let rows = trials(&case, plant, 3, None);
    assert_eq!(rows.len(), 6);
    for t in 0..3 {
        let psm = rows.iter().find(|r| r.trial == t && r.controller == Controller::Psm).unwrap();
        let dmp = rows.iter().find(|r| r.trial == t && r.controller == Controller::Dmp).unwrap();
        assert_eq!((psm.plant.as_str(), dmp.plant.as_str()), ("masses", "masses"));
    }
    assert_ne!(rows[0].tracking_rms_rad, rows[2].tracking_rms_rad, "draws differ");
    assert_eq!(trials_csv(&rows).lines().count(), 7);
    assert!(trials_table(&rows).contains("| m10_s01_e01_positions.txt.gz scaption-0kg | psm | 3/3 |"));
}

/// Of 2,000 samples of 8 normal draws with mean 1, the t interval covers 1 in 95% of them
/// (within 1.5 points); the Wilson interval of 0 of 10 starts at 0 and is not empty.
#[test]
fn the_intervals_cover_as_often_as_they_claim() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let n = Normal::new(1.0, 0.3).unwrap();
    let covered = (0..2000)
        .filter(|_| {
            let v: Vec<f64> = (0..8).map(|_| n.sample(&mut rng)).collect();
            let i = mean_interval(&v).unwrap();
            i.lo <= 1.0 && 1.0 <= i.hi
        })
        .count();
    let share = covered as f64 / 2000.0;
    assert!((share - 0.95).abs() < 0.015, "coverage {share}");
    let w = share_interval(0, 10).unwrap();
    assert!(w.lo == 0.0 && w.hi > 0.2 && w.hi < 0.35, "{w:?}");
    assert!((t_975_expansion(30) - t_975(30)).abs() < 2e-3, "{} vs {}", t_975_expansion(30), t_975(30));
    assert!(t_975(31) < t_975(30) && t_975(1000) > 1.96 && t_975(1000) < 1.965);
}

/// Each option of a plant, alone, moves the loop off the controller's own reference, for both
/// controllers: link masses, armature, damping, friction, the payload's centre of mass, weaker
/// motors, encoder noise (the ideal plant is the floor; its runs are the control). The payload's
/// centre of mass: `tests/plant_draws.rs`.
#[test]
fn each_mismatch_alone_moves_both_controllers_off_their_reference() {
    // At 0 kg neither controller saturates on the ideal plant (at 1 kg the DMP's clamps set its
    // distance to its reference, and a mismatch can move it either way).
    let case = scaption_case(0.0);
    let ideal = trials(&case, Plant::ideal(), 1, None);
    let yumi = Plant::yumi();
    let options = [
        Plant { name: "masses".into(), mass_spread: 0.3, ..Plant::ideal() },
        Plant { name: "armature".into(), armature_kgm2: yumi.armature_kgm2, ..Plant::ideal() },
        Plant { name: "damping".into(), damping_nms: yumi.damping_nms, ..Plant::ideal() },
        Plant { name: "friction".into(), frictionloss_nm: yumi.frictionloss_nm, ..Plant::ideal() },
        Plant { name: "weak-motors".into(), motor_limit: 0.3, ..Plant::ideal() },
        Plant { name: "encoders".into(), encoder: yumi.encoder, ..Plant::ideal() },
    ];
    for plant in options {
        let rows = trials(&case, plant.clone(), 1, None);
        for c in [Controller::Psm, Controller::Dmp] {
            let (i, p) = (of(&ideal, c).reference_rms_rad, of(&rows, c).reference_rms_rad);
            assert!(p > i, "{}: {c} reference RMS {p} rad, ideal {i} rad", plant.name);
        }
    }
}
