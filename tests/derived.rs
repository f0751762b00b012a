//! Derived recordings (`demo::derive`): each kind against what it says it does, on a real
//! UI-PRMD repetition as captured (the closed forms of a cut, a time scale, an interpolation that
//! passes through its nodes, noise of a known spread, a mirror), and each kind in MuJoCo on the
//! recordings the default `validate` samples for it, PSM against the DMP, held to the corpus's gate
//! bounds (`experiments::corpus_run::bounds`).
use psm::closed_loop::metrics::peak;
use psm::closed_loop::RunOptions;
use psm::demo::corpus::{vicon, vicon_files};
use psm::demo::derive::{all, derived_recording, parse_list, raw_options, Derivation, NOISE_SEED};
use psm::demo::recording::{read, ReadOptions};
use psm::experiments::corpus_run::{bounds, psm_dmp_rows, run_corpus, CorpusSpec};
use psm::experiments::Controller;
use psm::Arm;

const FILE: &str = "m10_s01_e01_positions.txt.gz";

fn raw() -> psm::demo::Demonstration {
    read(&vicon(FILE), &raw_options(&ReadOptions::default())).unwrap()
}

#[test]
fn a_cut_starts_and_ends_in_motion() {
    let d = raw();
    let c = Derivation::Cut { fraction: 0.25 }.apply(&d).unwrap();
    let k = (0.25 * d.len() as f64).round() as usize;
    assert_eq!(c.len(), d.len() - 2 * k);
    assert_eq!(c.t[0], 0.0);
    assert_eq!(c.wrist[0], d.wrist[k], "the cut's first frame is the original's frame {k}");
    assert_eq!(c.wrist[c.len() - 1], d.wrist[d.len() - 1 - k]);
    // In motion at both ends: the wrist moves at more than 0.3 m/s there (over 5 frames).
    let speed = |w: &[nalgebra::Vector3<f64>], l: usize| (w[l + 5] - w[l]).norm() / 0.05;
    let n = c.len();
    assert!(
        speed(&c.wrist, 0) > 0.3 && speed(&c.wrist, n - 6) > 0.3,
        "start {} m/s, end {} m/s",
        speed(&c.wrist, 0),
        speed(&c.wrist, n - 6)
    );
    assert!(c.source.to_string_lossy().ends_with("~cut25"));
}

#[test]
fn a_time_scale_stretches_the_time_stamps_only() {
    let d = raw();
    for factor in [0.6, 1.5] {
        let s = Derivation::TimeScale { factor }.apply(&d).unwrap();
        assert!((s.duration() - factor * d.duration()).abs() < 1e-12, "{factor}: {} s", s.duration());
        assert_eq!(s.elbow, d.elbow);
        assert!((s.uniform_rate().unwrap() - 100.0 / factor).abs() < 1e-9);
    }
}

#[test]
fn a_resampling_keeps_the_frames_it_passes() {
    let d = raw();
    let up = Derivation::Resample { rate_hz: 200.0 }.apply(&d).unwrap();
    assert!((up.uniform_rate().unwrap() - 200.0).abs() < 1e-9);
    assert_eq!(up.len(), 2 * (d.len() - 1) + 1);
    // Every second sample is an original frame: the cubic Hermite passes through its nodes.
    for l in 0..d.len() {
        assert!((up.wrist[2 * l] - d.wrist[l]).norm() < 1e-12, "frame {l}");
    }
    // Between two frames it stays within the neighbourhood of the chord (no overshoot of a
    // wiggle): within 2 mm of the midpoint for a 100 Hz arm motion.
    for l in 0..d.len() - 1 {
        assert!((up.wrist[2 * l + 1] - (d.wrist[l] + d.wrist[l + 1]) / 2.0).norm() < 2e-3, "between {l} and {}", l + 1);
    }
    let down = Derivation::Resample { rate_hz: 50.0 }.apply(&d).unwrap();
    assert!((down.uniform_rate().unwrap() - 50.0).abs() < 1e-9);
    for l in 0..down.len() {
        assert!((down.shoulder[l] - d.shoulder[2 * l]).norm() < 1e-12);
    }
}

#[test]
fn noise_has_the_spread_it_names_and_its_seed() {
    let d = raw();
    let kind = Derivation::Noise { sigma_m: 0.005, seed: NOISE_SEED };
    let n = kind.apply(&d).unwrap();
    let diffs: Vec<f64> = n
        .wrist
        .iter()
        .zip(&d.wrist)
        .chain(n.elbow.iter().zip(&d.elbow))
        .flat_map(|(a, b)| (a - b).iter().copied().collect::<Vec<_>>())
        .collect();
    let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
    let sd = (diffs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / diffs.len() as f64).sqrt();
    assert!((sd - 0.005).abs() < 0.0005, "spread {sd} m");
    assert!(mean.abs() < 0.0005, "mean {mean} m");
    // The same kind on the same recording: the same bits; on another recording: other noise.
    assert_eq!(kind.apply(&d).unwrap().wrist, n.wrist);
    let other = read(&vicon("m10_s01_e02_positions.txt.gz"), &raw_options(&ReadOptions::default())).unwrap();
    let o = kind.apply(&other).unwrap();
    assert_ne!(o.wrist[0] - other.wrist[0], n.wrist[0] - d.wrist[0]);
}

#[test]
fn a_mirror_is_the_other_arm() {
    let d = raw();
    let m = Derivation::Mirror.apply(&d).unwrap();
    assert_eq!(d.arm, Arm::Right);
    assert_eq!(m.arm, Arm::Left);
    for l in 0..d.len() {
        assert_eq!((m.wrist[l].x, m.wrist[l].y, m.wrist[l].z), (d.wrist[l].x, -d.wrist[l].y, d.wrist[l].z));
    }
}

#[test]
fn kinds_by_name_and_bad_names() {
    assert_eq!(parse_list(&["all".into()]).unwrap(), all());
    assert_eq!(
        parse_list(&["cut10".into(), "mirror".into()]).unwrap(),
        vec![Derivation::Cut { fraction: 0.1 }, Derivation::Mirror]
    );
    let e = parse_list(&["cut33".into()]).unwrap_err().to_string();
    assert!(e.contains("--derive") && e.contains("`cut33`") && e.contains("noise5mm") && e.contains("rate200"), "{e}");
    // A cut of half the recording or more is an error naming the recording, not a panic.
    let d = raw();
    let short = Derivation::Cut { fraction: 0.6 }.apply(&d).unwrap_err().to_string();
    assert!(short.contains(FILE) && short.contains("(0, 0.5)"), "{short}");
}

#[test]
fn a_derived_recording_is_low_passed_as_the_reader_would() {
    // Derived by a kind that changes nothing (a time scale of 1),
    // the recording read raw, derived and low-passed is the reader's own within the filter's
    // difference of frame (lab before the torso transform, torso after): a few tenths of a mm.
    let path = vicon(FILE);
    let read_as_is = read(&path, &ReadOptions::default()).unwrap();
    let derived =
        derived_recording(&path, &ReadOptions::default(), Some(Derivation::TimeScale { factor: 1.0 })).unwrap();
    let worst = read_as_is.wrist.iter().zip(&derived.wrist).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(worst < 2e-3, "{worst} m");
}

/// Each kind in MuJoCo on the recordings the default `validate` samples for it (2 per kind,
/// seeded), at 0 and 1 kg: the gate bounds on every PSM run against the DMP on the same run.
fn gate_bounds_hold(kind: &str) {
    let files = vicon_files(None).unwrap();
    let mut spec = CorpusSpec::new(&[0.0, 1.0]);
    spec.derive = parse_list(&[kind.into()]).unwrap();
    spec.derive_sample = Some(2);
    // The derived runs only: the recordings as recorded are the corpus run's own.
    spec.recorded = false;
    let rows = run_corpus(&files, &spec, &RunOptions::default()).unwrap();
    assert_eq!(rows.len(), 2 * 2 * 2);
    let runs = psm_dmp_rows(&rows);
    assert_eq!(runs.len(), rows.len() / 2, "every PSM run has its DMP run");
    for (psm, dmp) in runs {
        let what = format!("{} ~{kind} at {} kg", psm.recording, psm.run.payload_kg);
        let p = psm.run.metrics.as_ref().unwrap_or_else(|| panic!("{what}: {}", psm.run.fit));
        let d = dmp.run.metrics.as_ref().unwrap();
        assert_eq!(p.saturations, 0, "{what}: motor clamps");
        assert!(p.time_to_goal_s.is_some(), "{what}: goal never reached");
        assert!(peak(p) / peak(d) <= bounds::PEAK_TORQUE_RATIO, "{what}: peak {:.3}x", peak(p) / peak(d));
        assert!(p.jerk_rms / d.jerk_rms <= bounds::JERK_RATIO, "{what}: jerk {:.3}x", p.jerk_rms / d.jerk_rms);
        assert!(
            p.mean_sq_torque_norm / d.mean_sq_torque_norm <= bounds::MEAN_SQ_TORQUE_RATIO,
            "{what}: mean ||tau||^2 {:.3}x",
            p.mean_sq_torque_norm / d.mean_sq_torque_norm
        );
        assert!(p.path_error_mean_rad <= bounds::PATH_ERROR_RAD, "{what}: path error {}", p.path_error_mean_rad);
    }
}

#[test]
fn cut_recordings_in_mujoco() {
    gate_bounds_hold("cut10");
    gate_bounds_hold("cut25");
}

/// A recording cut to start and end in motion cannot be executed in its own time from rest: its
/// timing is judged against the achievable time (`closed_loop::achievable`: a start from rest and
/// a stop at the goal at the demonstrator's largest path acceleration). On two tuning recordings
/// cut by 25% the PSM arrives within the timing bound of that, where against the cut recording's
/// own time (the control: the reference without the robot's rests) the same runs are over it.
#[test]
fn cut_recordings_are_timed_against_the_achievable_time() {
    let files = [vicon("m10_s02_e01_positions.txt.gz"), vicon("m10_s03_e01_positions.txt.gz")];
    let mut spec = CorpusSpec::new(&[0.0]);
    spec.derive = parse_list(&["cut25".into()]).unwrap();
    spec.recorded = false;
    let rows = run_corpus(&files, &spec, &RunOptions::default()).unwrap();
    for (psm, _) in psm_dmp_rows(&rows) {
        let p = psm.run.metrics.as_ref().unwrap();
        let arrived = p.time_to_goal_s.expect("reaches the goal");
        let (achieved, own) = (arrived / p.demo_achievable_s, arrived / p.demo_time_to_goal_s);
        let what = format!("{} ~cut25: {achieved:.3}x the achievable, {own:.3}x its own", psm.recording);
        assert!((bounds::TIME_TO_GOAL.0..=bounds::TIME_TO_GOAL.1).contains(&achieved), "{what}");
        assert!(own > bounds::TIME_TO_GOAL.1, "{what}");
        assert_eq!(p.demo_slowdown, 1.0, "{what}: no slowdown at 0 kg");
    }
}

#[test]
fn time_scaled_recordings_in_mujoco() {
    gate_bounds_hold("time0.6");
    gate_bounds_hold("time1.5");
}

#[test]
fn resampled_recordings_in_mujoco() {
    gate_bounds_hold("rate50");
    gate_bounds_hold("rate200");
}

#[test]
fn noisy_recordings_in_mujoco() {
    gate_bounds_hold("noise2mm");
    gate_bounds_hold("noise5mm");
}

#[test]
fn mirrored_recordings_in_mujoco() {
    gate_bounds_hold("mirror");
}

/// m10 s02 e05 with 5 mm of marker noise splits off a short last sub-movement whose departure,
/// final-energy and arrival rows cannot all hold: the fit drops the departure row (one of the
/// rows this implementation adds to the paper's problem), says so in its status, and its policy
/// reaches the goal in MuJoCo. The controls: with the departure row already off the same fit is
/// plainly `Solved`; an infeasibility of the paper's own rows (torque limits with the boundary
/// directions, m10 s03 e03 with the same noise at 1 kg) is still an error.
#[test]
fn a_fit_infeasible_only_with_an_added_row_is_made_without_it() {
    use psm::correspondence::{correspond, Options};
    use psm::phase_space::config::PsmConfig;
    use psm::phase_space::fit::algorithm2::{fit, FitError};
    use psm::phase_space::fit::report::FitStatus;
    let noisy = |file: &str| {
        derived_recording(
            &vicon(file),
            &ReadOptions::default(),
            Some(Derivation::Noise { sigma_m: 0.005, seed: NOISE_SEED }),
        )
        .unwrap()
    };
    let d = noisy("m10_s02_e05_positions.txt.gz");
    let model = psm::Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let (policy, report) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).expect("fitted without the departure row");
    assert_eq!(
        report.status(),
        FitStatus::AddedRowsDropped {
            arrival_step: true,
            departure: true,
            arrival: false,
            speed_floor: false,
            speed_ceiling: false,
            accel_continuity: false
        }
    );
    assert!(report.status().to_string().contains("departure"), "{}", report.status());
    assert!(policy.sub_movements.len() >= 3, "the noise split off a sub-movement: {}", policy.sub_movements.len());
    let mut off = PsmConfig::scaption();
    off.constraints.departure = false;
    let (_, plain) = fit(&model, &c.t, &c.q, &off).unwrap();
    assert!(plain.status().is_solved(), "{}", plain.status());
    let rows = run_corpus(
        &[vicon("m10_s02_e05_positions.txt.gz")],
        &CorpusSpec {
            derive: vec![Derivation::Noise { sigma_m: 0.005, seed: NOISE_SEED }],
            recorded: false,
            ..CorpusSpec::new(&[0.0])
        },
        &RunOptions::default(),
    )
    .unwrap();
    let psm = rows.iter().find(|r| r.run.controller == Controller::Psm).unwrap().run.metrics.as_ref().expect("a run");
    assert!(psm.time_to_goal_s.is_some() && psm.saturations == 0, "{psm:?}");
    let d = noisy("m10_s03_e03_positions.txt.gz");
    let model = psm::Model::yumi(d.arm).unwrap().with_payload(psm::Payload::new(1.0)).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let cfg = PsmConfig { payload_kg: 1.0, ..PsmConfig::scaption() };
    match fit(&model, &c.t, &c.q, &cfg) {
        Err(FitError::Infeasible { families, .. }) => {
            assert!(families.contains(&psm::phase_space::fit::qp::Family::Boundary), "{families:?}")
        }
        other => panic!("the paper's rows are not relaxed: {:?}", other.map(|(_, r)| r.status())),
    }
}

/// Slowed 1.5x, m10 s04 e05 changes torque so gently (0.42 N m over 20 ms along its own timing)
/// that its learned portrait changes more by itself soon after the start, where the entry has
/// handed over. Held to the demonstration's bound alone, the entry grew to its 3 s cap and the
/// arm crept behind the demonstration; allowed what the portrait itself changes beyond the
/// shortest entry (`entry_portrait_change`), the entry is short, the start stays within its
/// bound and the run keeps the demonstration's timing. The control, the allowance off: the 3 s
/// entry and by-time tracking far over its bound.
#[test]
fn an_entry_is_not_asked_to_be_smoother_than_its_portrait() {
    let run = |allow: bool| {
        let (p, d) = derived_run("m10_s04_e05_positions.txt.gz", "time1.5", 0.0, |c| c.entry_portrait_change = allow);
        (
            p.tracking_achievable_rms_rad,
            p.start_step_nm / d.torque_change_nm,
            p.time_to_goal_s.unwrap() / p.demo_achievable_s,
        )
    };
    let (tracking, start, timing) = run(true);
    assert!(tracking <= bounds::TRACKING_RMS_RAD, "by-time tracking {tracking:.3} rad");
    assert!(start <= bounds::START_END_RATIO, "start step {start:.2}x the DMP's sharpest");
    assert!((bounds::TIME_TO_GOAL.0..=bounds::TIME_TO_GOAL.1).contains(&timing), "time to goal {timing:.3}x");
    let (tracking, _, timing) = run(false);
    assert!(tracking > 2.0 * bounds::TRACKING_RMS_RAD, "the control: by-time tracking {tracking:.3} rad");
    assert!(timing > bounds::TIME_TO_GOAL.1, "the control: time to goal {timing:.3}x");
}

/// Marker noise raises a real recording's own sharpest torque change as recorded (its second
/// differences: the reference of the entry's torque-change bound), and the low-passed measure
/// (`PsmConfig::entry_change_hz`, the default) keeps at most a quarter of that rise: on the two
/// recordings whose starts broke the start-step bound at 2 mm with the measure as recorded.
#[test]
fn marker_noise_does_not_loosen_the_entrys_bound() {
    use psm::correspondence::{correspond, Options};
    use psm::demo::filter::LowPass;
    use psm::phase_space::config::PsmConfig;
    use psm::phase_space::fit::entry::demo_torque_change;
    let cutoff_hz = PsmConfig::scaption().entry_change_hz.expect("low-passed by default");
    let low_pass = LowPass { order: 4, cutoff_hz };
    for file in ["m10_s02_e02_positions.txt.gz", "m10_s04_e04_positions.txt.gz"] {
        let joints = |kind: Option<Derivation>| {
            let d = derived_recording(&vicon(file), &ReadOptions::default(), kind).unwrap();
            let model = psm::Model::yumi(d.arm).unwrap();
            let c = correspond(&model, &d, &Options::default());
            (model, c.t, c.q)
        };
        let (model, t, clean) = joints(None);
        let (_, tn, noisy) = joints(Some(Derivation::Noise { sigma_m: 0.002, seed: NOISE_SEED }));
        let mut data = psm::Data::new(&model);
        let change = |t: &[f64], q: &[[f64; 7]], f: Option<&LowPass>, data: &mut psm::Data| {
            demo_torque_change(&model, data, t, q, f)
        };
        let (raw_clean, raw_noisy) = (change(&t, &clean, None, &mut data), change(&tn, &noisy, None, &mut data));
        let (lp_clean, lp_noisy) =
            (change(&t, &clean, Some(&low_pass), &mut data), change(&tn, &noisy, Some(&low_pass), &mut data));
        assert!(raw_noisy > 1.5 * raw_clean, "{file}: the control, as recorded {raw_clean} -> {raw_noisy} N m");
        // The low-pass keeps at most a quarter of what the noise adds to the measure as recorded.
        assert!(
            (lp_noisy - lp_clean).abs() <= 0.25 * (raw_noisy - raw_clean),
            "{file}: low-passed {lp_clean} -> {lp_noisy} N m with 2 mm of marker noise, as recorded {raw_clean} -> {raw_noisy}"
        );
    }
}

/// The PSM's and the DMP's metrics on `file` derived by `kind` at `kg`, under the imitation
/// preset as `configure` changes it.
fn derived_run(
    file: &str,
    kind: &str,
    kg: f64,
    configure: impl Fn(&mut psm::phase_space::config::PsmConfig),
) -> (psm::closed_loop::Metrics, psm::closed_loop::Metrics) {
    let mut spec = CorpusSpec::new(&[kg]);
    configure(&mut spec.config);
    spec.derive = parse_list(&[kind.into()]).unwrap();
    spec.recorded = false;
    let rows = run_corpus(&[vicon(file)], &spec, &RunOptions::default()).unwrap();
    let (psm, dmp) = psm_dmp_rows(&rows).into_iter().next().unwrap();
    (psm.run.metrics.clone().unwrap(), dmp.run.metrics.clone().unwrap())
}

/// Performed at 0.6 of its time and carrying 1 kg, a raise needs nearly the motors' efforts, and
/// the shortest entry from rest within the torque-change bound would overrun the fit's torque
/// limits where its ramp adds acceleration to the portrait's (`fit::entry_rows`). Planned in the
/// fit (`entry_torque_rows`, the default), the first sub-movement is refitted with eq. 14 on the
/// entry's torque: the entry keeps its shortest length, no motor clamps, and the run tracks the
/// demonstration by time within the bound. The control, the rows off: the limits lengthen the
/// entry instead, and its lag puts the run over the tracking bound.
#[test]
fn an_entry_the_limits_would_lengthen_is_planned_in_the_fit() {
    let run = |rows: bool| {
        let (p, d) = derived_run("m10_s01_e05_positions.txt.gz", "time0.6", 1.0, |c| c.entry_torque_rows = rows);
        (p.tracking_achievable_rms_rad, p.saturations, peak(&p) / peak(&d), p.start_step_nm / d.torque_change_nm)
    };
    let (tracking, clamps, peak_ratio, start) = run(true);
    assert_eq!(clamps, 0, "motor clamps");
    assert!(tracking <= bounds::TRACKING_RMS_RAD, "by-time tracking {tracking:.3} rad");
    assert!(peak_ratio <= bounds::PEAK_TORQUE_RATIO, "peak {peak_ratio:.2}x the DMP's");
    assert!(start <= bounds::START_END_RATIO, "start step {start:.2}x the DMP's sharpest");
    let (tracking, clamps, _, _) = run(false);
    assert_eq!(clamps, 0, "the control: motor clamps");
    assert!(tracking > bounds::TRACKING_RMS_RAD, "the control: by-time tracking {tracking:.3} rad");
}
