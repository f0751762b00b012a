//! The start, the end and the timing of a run: the measures against closed forms on hand-made
//! records, the PSM's entry from rest and its arrival in MuJoCo on real recordings, each against
//! a control that must fail it (the same policy without an entry; the fit without the arrival
//! row; the linear arrival shape), and the corpus's open bounds failing on a run that breaks them.
mod common;

use psm::closed_loop::metrics::{metrics, STEP_SPAN_S};
use psm::closed_loop::{run, PsmPolicy, Record, Rig, RunOptions};
use psm::correspondence::{correspond, Options};
use psm::demo::corpus::vicon;
use psm::demo::filter::LowPass;
use psm::demo::recording::{read, ReadOptions};
use psm::experiments::Controller;
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::model::{Arm, Model, Payload};
use psm::robot::rnea::gravity;
use psm::robot::{Data, Vec7};

/// A record of `n` steps of 1 ms at rest at `q`, with the torque `tau(k)`.
fn record(q: [f64; 7], n: usize, tau: impl Fn(usize) -> [f64; 7]) -> Record {
    common::record(vec![q; n], 0.001, tau)
}

#[test]
fn start_and_end_measures_against_closed_forms() {
    let model = Model::yumi(Arm::Right).unwrap();
    let q = [0.3, -1.2, 0.4, 0.5, 0.2, 0.1, 0.0];
    let g: [f64; 7] = gravity(&model, &mut Data::new(&model), &q).unwrap().try_into().unwrap();
    let t_demo = [0.0, 1.0];
    let q_demo = [q, q];
    let goal = Vec7::from(q);
    // Holding the pose with g(q) throughout: no step, the peak is g's largest.
    let held = metrics(&record(q, 2000, |_| g), &model, &t_demo, &q_demo, &goal, None);
    assert!(held.start_step_nm < 1e-12 && held.torque_change_nm < 1e-12, "{held:?}");
    assert!((held.start_peak_nm - g.iter().fold(0.0f64, |a, b| a.max(b.abs()))).abs() < 1e-12);
    // A step of 3 N m on joint 2 at the first control step: the start step is 3 exactly (the
    // robot held g(q) before t = 0).
    let stepped = metrics(
        &record(q, 2000, |_| std::array::from_fn(|j| g[j] + if j == 1 { 3.0 } else { 0.0 })),
        &model,
        &t_demo,
        &q_demo,
        &goal,
        None,
    );
    assert!((stepped.start_step_nm - 3.0).abs() < 1e-12, "{}", stepped.start_step_nm);
    // A ramp of 100 N m/s from t = 0: over one span of 20 ms it changes by 2 N m.
    let ramp = metrics(
        &record(q, 2000, |k| std::array::from_fn(|j| g[j] + if j == 0 { 100.0 * k as f64 * 0.001 } else { 0.0 })),
        &model,
        &t_demo,
        &q_demo,
        &goal,
        None,
    );
    assert!((ramp.start_step_nm - 100.0 * STEP_SPAN_S).abs() < 1e-9, "{}", ramp.start_step_nm);
    // The demonstration's own time to goal: a demonstration that arrives at t = 0.5 s and holds.
    let moving: Vec<[f64; 7]> = (0..=100)
        .map(|l| std::array::from_fn(|j| q[j] + if j == 0 { 0.2 * (1.0 - (l as f64 / 50.0).min(1.0)) } else { 0.0 }))
        .collect();
    let t: Vec<f64> = (0..=100).map(|l| l as f64 * 0.01).collect();
    let m = metrics(&record(q, 2000, |_| g), &model, &t, &moving, &goal, None);
    assert!((m.demo_time_to_goal_s - 0.48).abs() < 0.011, "{}", m.demo_time_to_goal_s);
    assert_eq!(m.demo_duration_s, 1.0);
}

/// m10 s01 e01 was cut while the arm rose (phase speed 2.6 rad/s at its first frame): the robot
/// starts at rest, and the PSM's entry takes it onto its portrait without a torque step.
#[test]
fn the_entry_from_rest_has_no_torque_step() {
    let d = common::recording("m10_s01_e01_positions.txt.gz");
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let (policy, report) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let entry = report.entry.as_ref().unwrap();
    assert!(entry.start_speed > 1.0, "the recording starts at {} rad/s", entry.start_speed);
    assert!(policy.entry_s >= PsmConfig::scaption().entry_min_s && entry.worst_ratio <= 1.0, "{entry:?}");
    let (q0, qd0) = policy.start_state();
    assert_eq!(qd0, Vec7::zeros(), "the policy starts at rest");
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let mut rig = Rig::yumi(d.arm, Payload::none()).unwrap();
    let g0: Vec<f64> = gravity(&model, &mut Data::new(&model), q0.as_slice()).unwrap().to_vec();
    let go = |p: &psm::phase_space::policy::controller::Psm, rig: &mut Rig| {
        let mut controller = PsmPolicy { controller: p.controller(), duration: d.duration() };
        let rec = run(rig, &mut controller, &q0, &qd0, &RunOptions::default());
        // The torque step at the first control step, from the held g(q_0).
        let first = rec.tau[0].iter().zip(&g0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        (metrics(&rec, &model, &c.t, &c.q, &goal, None), first)
    };
    let (m, first) = go(&policy, &mut rig);
    assert!(m.time_to_goal_s.is_some() && m.saturations == 0, "{m:?}");
    // At rest the entry commands no acceleration: the first torque is the held one.
    assert!(first < 1e-9, "first step {first} N m");
    // Over the first 0.1 s its sharpest 20 ms change stays within the corpus's bound of the DMP's
    // sharpest change anywhere in its run on the same file (the DMP also starts at rest).
    let dmp = common::dmp_metrics(&d, 0.0);
    assert!(
        m.start_step_nm <= psm::experiments::corpus_run::bounds::START_END_RATIO * dmp.torque_change_nm,
        "start step {} N m, the DMP's sharpest {} N m",
        m.start_step_nm,
        dmp.torque_change_nm
    );
    // The control: the same policy without its entry, from rest. The portrait asks for its speed
    // at once (the energy pull): a torque step of tens of N m at the first control step.
    let no_entry = psm::phase_space::policy::controller::Psm { entry_s: 0.0, ..policy.clone() };
    let (control, first) = go(&no_entry, &mut rig);
    assert!(
        first > 10.0 && control.start_step_nm > 3.0 * m.start_step_nm,
        "without the entry: first step {first} N m, start step {} N m",
        control.start_step_nm
    );
}

/// The arrival row: the last sub-movement reaches its goal with no acceleration left, so the
/// goal's PD law takes over without a step; without the row (the control) the PSTF still
/// brakes there.
#[test]
fn the_arrival_leaves_no_acceleration_at_the_goal() {
    for file in ["m10_s03_e02_positions.txt.gz", "m10_s02_e02_positions.txt.gz"] {
        let d = read(&vicon(file), &ReadOptions::default()).unwrap();
        let model = Model::yumi(d.arm).unwrap();
        let c = correspond(&model, &d, &Options::default());
        let at_goal = |cfg: &PsmConfig| {
            let (p, r) = fit(&model, &c.t, &c.q, cfg).unwrap();
            let last = p.sub_movements.last().unwrap();
            (last.pstf.accel(*last.pstf.cuts.last().unwrap()), r.sub_movements.last().unwrap().verification.arrival)
        };
        let (a, residual) = at_goal(&PsmConfig::scaption());
        assert!(a.abs() < 1e-8 && residual < 1e-8, "{file}: qdd'_1 at the goal {a}, verified {residual}");
        let mut without = PsmConfig::scaption();
        without.constraints.arrival = false;
        let (a, _) = at_goal(&without);
        assert!(a.abs() > 0.5, "{file}: without the arrival row qdd'_1 at the goal is {a} rad/s^2");
    }
}

/// The PSM's end step over the DMP's sharpest torque change anywhere on `file`'s single run
/// under `spec` (the corpus's end measure; `spec` names one payload and one kind).
fn end_step_ratio(file: &str, spec: &psm::experiments::corpus_run::CorpusSpec) -> f64 {
    let rows = psm::experiments::corpus_run::run_corpus(&[vicon(file)], spec, &RunOptions::default()).unwrap();
    let metrics = |c| rows.iter().find(|r| r.run.controller == c).unwrap().run.metrics.clone().unwrap();
    metrics(Controller::Psm).end_step_nm / metrics(Controller::Dmp).torque_change_nm
}

/// The minimum-jerk arrival (docs/psm.md, "Arrival shape") in MuJoCo on m10 s03 e03, a tuning
/// recording whose linear arrival brakes hardest where its last segment starts: the end's
/// largest 20 ms torque change within the corpus's bound (1.25x the DMP's sharpest change
/// anywhere) with it, and the control, eq. 3's linear shape with the same arrival row, over.
#[test]
fn the_minimum_jerk_arrival_changes_torque_no_faster_than_the_dmp() {
    use psm::experiments::corpus_run::{bounds, CorpusSpec};
    use psm::phase_space::config::ArrivalShape;
    let end_ratio = |shape| {
        let mut spec = CorpusSpec::new(&[0.0]);
        spec.config.arrival_shape = shape;
        end_step_ratio("m10_s03_e03_positions.txt.gz", &spec)
    };
    let (shaped, linear) = (end_ratio(ArrivalShape::MinimumJerk), end_ratio(ArrivalShape::Linear));
    assert!(shaped <= bounds::START_END_RATIO, "minimum-jerk arrival: end step {shaped:.2}x the DMP's");
    assert!(linear > bounds::START_END_RATIO, "the control, the linear arrival: end step {linear:.2}x");
}

/// The release at the goal (docs/psm.md, section 8, "Goal") in MuJoCo on m10 s05 e03 resampled
/// to 50 Hz at 1 kg, whose arrival reaches the goal region still braking: the goal's PD law takes
/// over from the portrait's acceleration, and the end's largest 20 ms torque change stays within
/// the corpus's bound (1.25x the DMP's sharpest change anywhere). The control, the same fit
/// handing over with a step to the PD law's own command, is over it.
#[test]
fn the_goal_law_takes_over_without_a_torque_step() {
    use psm::demo::derive::Derivation;
    use psm::experiments::corpus_run::{bounds, CorpusSpec};
    let end_ratio = |release| {
        let mut spec = CorpusSpec::new(&[1.0]);
        spec.config.goal_release = release;
        spec.derive = vec![Derivation::Resample { rate_hz: 50.0 }];
        spec.recorded = false;
        end_step_ratio("m10_s05_e03_positions.txt.gz", &spec)
    };
    let (released, stepped) = (end_ratio(true), end_ratio(false));
    assert!(released <= bounds::START_END_RATIO, "with the release: end step {released:.2}x the DMP's");
    assert!(stepped > bounds::START_END_RATIO, "the control, a step to the PD law: end step {stepped:.2}x");
}

/// The arrival's stop (`fit::arrival`) on m10 s06 e04's fitted last sub-movement against its
/// oracles: the torque `g + s h` on the grid equals the fit's model torque (full RNEA) on the
/// fitted PSTF, whose minimum-jerk last segment is that stop with s = E_1(P_L) - E_1(0); the
/// grid's times equal the integral of dx / qd'_1 along the PSTF; the largest 20 ms change equals
/// the same measure on a dense sampling in time of the model torque; and the cap is where that
/// change meets the step.
#[test]
fn the_arrivals_stop_against_the_model_torque_and_its_own_timing() {
    use psm::phase_space::fit::arrival::{energy_cap_along, Stop};
    use psm::phase_space::fit::torque_rows::model_torque;
    let d = read(&vicon("m10_s06_e04_positions.txt.gz"), &ReadOptions::default()).unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let mut data = Data::new(&model);
    let c = correspond(&model, &d, &Options::default());
    let (policy, _) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
    let last = policy.sub_movements.last().unwrap();
    let (tr, pstf, sp) = (&last.transform, &last.pstf, &last.splines);
    let p_l = pstf.cuts[pstf.cuts.len() - 2];
    let s = pstf.energy(p_l) - pstf.energy(0.0);
    let stop = Stop::along(&model, &mut data, tr, sp, p_l, true).unwrap();
    for (k, &x) in stop.x.iter().enumerate() {
        let want = model_torque(&model, &mut data, tr, pstf, sp, x, true);
        let err = (stop.torque(k, s) - want).amax();
        assert!(err < 1e-3, "torque at x = {x}: off by {err} N m");
    }
    // Time from P_L: x = P_L r^3, dx = 3 P_L r^2 dr, integrated by the midpoint rule where
    // s r^4 dwarfs eq. 22's epsilon.
    let time_to = |r_end: f64| {
        let n = 20_000;
        (0..n)
            .map(|i| {
                let r = 1.0 - (1.0 - r_end) * (i as f64 + 0.5) / n as f64;
                3.0 * p_l.abs() * r * r / pstf.velocity(p_l * r.powi(3)) * (1.0 - r_end) / n as f64
            })
            .sum::<f64>()
    };
    for (k, &x) in stop.x.iter().enumerate().filter(|(_, &x)| x / p_l >= 0.25f64.powi(3)) {
        let want = time_to((x / p_l).cbrt());
        assert!(
            (stop.time(k, s) - want).abs() < 1e-3 * want.max(1e-3),
            "time to {x}: {} s vs {want} s",
            stop.time(k, s)
        );
    }
    // The largest 20 ms change on a dense sampling in time (1 ms) of the model torque.
    let t_end = stop.time(stop.x.len() - 1, s);
    let dense: Vec<Vec7> = (0..=(t_end / 1e-3) as usize + 20)
        .map(|i| {
            let r = (1.0 - i as f64 * 1e-3 / t_end).max(0.0);
            model_torque(&model, &mut data, tr, pstf, sp, p_l * r.powi(3), true)
        })
        .collect();
    let brute = dense.windows(21).map(|w| (w[20] - w[0]).amax()).fold(0.0, f64::max);
    let grid = stop.largest_change(s);
    assert!((grid - brute).abs() < 0.02 * brute, "largest 20 ms change: grid {grid} N m, dense {brute} N m");
    let cap = energy_cap_along(&stop, 0.8 * grid).unwrap();
    assert!(cap < s && (stop.largest_change(cap) - 0.8 * grid).abs() < 1e-6, "cap {cap} of {s}");
    assert!(stop.largest_change(1.01 * cap) > 0.8 * grid);
}

/// The arrival's bound (docs/psm.md, section 3, "Arrival: no faster than the demonstration") in
/// MuJoCo on m10 s06 e04, an evaluation recording whose demonstrator reaches the last cut point
/// fast and overshoots the goal: with it the end's largest 20 ms torque change is within the
/// corpus's bound (1.25x the DMP's sharpest change anywhere); the control, the same fit without
/// the bound, brakes harder into the goal and is over it.
#[test]
fn the_arrival_changes_torque_no_faster_than_the_demonstration() {
    use psm::experiments::corpus_run::{bounds, CorpusSpec};
    let end_ratio = |factor| {
        let mut spec = CorpusSpec::new(&[0.0]);
        spec.config.arrival_torque_change = factor;
        end_step_ratio("m10_s06_e04_positions.txt.gz", &spec)
    };
    let default = PsmConfig::scaption().arrival_torque_change;
    assert!(default.is_some(), "the bound is on by default");
    let (bounded, unbounded) = (end_ratio(default), end_ratio(None));
    assert!(bounded <= bounds::START_END_RATIO, "with the bound: end step {bounded:.2}x the DMP's");
    assert!(unbounded > bounds::START_END_RATIO, "the control, no bound: end step {unbounded:.2}x");
}

/// The corpus's checks on a real run, and on copies of it whose PSM breaks one bound each (the
/// controls): every bound can fail, the gates fail `validate`, the open ones are reported.
#[test]
fn every_corpus_bound_fails_on_a_run_that_breaks_it() {
    use psm::experiments::corpus_run::{bounds, corpus_checks, run_corpus, CorpusSpec};
    let rows =
        run_corpus(&[vicon("m10_s01_e01_positions.txt.gz")], &CorpusSpec::new(&[0.0]), &RunOptions::default()).unwrap();
    let check = |rows: &[psm::experiments::corpus_run::CorpusRow], name: &str| {
        corpus_checks(rows).into_iter().find(|c| c.name.contains(name)).unwrap_or_else(|| panic!("no check {name}"))
    };
    for name in ["motor clamps", "never reach", "peak |tau| / the DMP's", "mean ||tau||^2", "path error"] {
        let c = check(&rows, name);
        assert!(c.passed && !c.open, "{name}: {c:?}");
    }
    let broken = |f: &dyn Fn(&mut psm::closed_loop::Metrics)| {
        let mut r = rows.clone();
        let psm = r.iter_mut().find(|r| r.run.controller == Controller::Psm).unwrap();
        f(psm.run.metrics.as_mut().unwrap());
        r
    };
    let c = check(&broken(&|m| m.saturations = 3), "motor clamps");
    assert!(!c.passed && c.fails(), "{c:?}");
    // (The DMP, started at rest on this fast start, peaks near 1.7x the PSM: the control needs more than 2x.)
    let c = check(&broken(&|m| m.peak_abs_torque.iter_mut().for_each(|p| *p *= 4.0)), "corpus: PSM peak");
    assert!(c.fails(), "{c:?}");
    let c = check(&broken(&|m| m.mean_sq_torque_norm *= 2.0), "mean ||tau||^2");
    assert!(c.fails(), "{c:?}");
    // The start's bounds are gates over the runs as recorded.
    for (name, f) in [
        (
            "corpus: PSM start torque change",
            &(|m: &mut psm::closed_loop::Metrics| m.start_step_nm = 1e3) as &dyn Fn(&mut psm::closed_loop::Metrics),
        ),
        ("corpus: PSM start peak", &|m| m.start_peak_nm = 1e3),
    ] {
        assert!(check(&rows, name).passed, "{name}");
        let c = check(&broken(f), name);
        assert!(!c.passed && !c.open && c.fails(), "{name}: {c:?}");
    }
    for (name, f) in [
        (
            "end torque change",
            &(|m: &mut psm::closed_loop::Metrics| m.end_step_nm = 1e3) as &dyn Fn(&mut psm::closed_loop::Metrics),
        ),
        ("end peak", &|m| m.end_peak_nm = 1e3),
        ("by-time tracking", &|m| m.tracking_achievable_rms_rad = 2.0 * bounds::TRACKING_RMS_RAD),
    ] {
        let c = check(&broken(f), name);
        assert!(!c.passed && c.open && !c.fails(), "{name}: {c:?}");
    }
    assert!(check(&rows, "corpus: PSM time to goal outside").passed);
    for late in [0.5, 1.5] {
        let c = check(
            &broken(&|m| m.time_to_goal_s = Some(late * m.demo_achievable_s)),
            "corpus: PSM time to goal outside",
        );
        assert!(!c.passed && c.fails(), "time to goal {late}x: {c:?}");
    }
}

/// The demonstration's sharpest torque change (the entry's bound) by central differences,
/// against the same measure on the exact derivatives of a smooth motion from rest,
/// `q(t) = q_0 + A (1 - cos w t)`, at 100 Hz: equal up to the differences' O(h^2).
#[test]
fn the_demonstrations_torque_change_against_exact_derivatives() {
    use psm::phase_space::fit::entry::{demo_torque_change, RATE_SPAN_S};
    use psm::robot::rnea::{rnea, Terms};
    let model = Model::yumi(Arm::Right).unwrap();
    let mut data = Data::new(&model);
    let q0 = [0.3, -1.2, 0.4, 0.5, 0.2, 0.1, 0.0];
    let a = [0.4, 0.5, -0.3, 0.2, 0.3, -0.2, 0.1];
    let w = 4.0;
    let h = 0.01;
    let t: Vec<f64> = (0..=100).map(|l| l as f64 * h).collect();
    let at = |t: f64, order: usize| -> [f64; 7] {
        std::array::from_fn(|j| match order {
            0 => q0[j] + a[j] * (1.0 - (w * t).cos()),
            1 => a[j] * w * (w * t).sin(),
            _ => a[j] * w * w * (w * t).cos(),
        })
    };
    let q: Vec<[f64; 7]> = t.iter().map(|&s| at(s, 0)).collect();
    let four_hz = LowPass { order: 4, cutoff_hz: 4.0 };
    let measured = demo_torque_change(&model, &mut data, &t, &q, None);
    let mut exact: Vec<Vec<f64>> =
        vec![rnea(&model, &mut data, &q0, &[0.0; 7], &[0.0; 7], Terms::FULL).unwrap().to_vec()];
    for &s in &t[1..t.len() - 1] {
        exact.push(rnea(&model, &mut data, &at(s, 0), &at(s, 1), &at(s, 2), Terms::FULL).unwrap().to_vec());
    }
    let span = (RATE_SPAN_S / h).round() as usize;
    let expected = exact
        .iter()
        .zip(exact.iter().skip(span))
        .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (v - u).abs()))
        .fold(0.0, f64::max);
    assert!(expected > 0.5, "the motion changes torque ({expected} N m)");
    assert!(
        (measured - expected).abs() <= 0.02 * expected,
        "central differences {measured} N m, exact derivatives {expected} N m"
    );
    // At rest throughout: no change at all.
    assert!(demo_torque_change(&model, &mut data, &t, &vec![q0; t.len()], None) < 1e-9);
    assert!(demo_torque_change(&model, &mut data, &t, &vec![q0; t.len()], Some(&four_hz)) < 1e-9);
    // The low-passed measure (`PsmConfig::entry_change_hz`) against the same exact derivatives,
    // on a motion from rest whose content is below the cutoff ((1 - cos)^2: no step), and on one
    // cut in motion (sin from a phase of 1 rad: the robot at rest steps to its first frames).
    let smooth = |s: f64, order: usize| -> [f64; 7] {
        let (c, sn) = ((w * s).cos(), (w * s).sin());
        std::array::from_fn(|j| match order {
            0 => q0[j] + a[j] * (1.0 - c).powi(2),
            1 => a[j] * 2.0 * (1.0 - c) * w * sn,
            _ => a[j] * 2.0 * w * w * (sn * sn + (1.0 - c) * c),
        })
    };
    let cut = |s: f64, order: usize| -> [f64; 7] {
        let p = w * s + 1.0;
        std::array::from_fn(|j| match order {
            0 => q0[j] + a[j] * p.sin(),
            1 => a[j] * w * p.cos(),
            _ => -a[j] * w * w * p.sin(),
        })
    };
    for (name, motion) in [("from rest", &smooth as &dyn Fn(f64, usize) -> [f64; 7]), ("cut in motion", &cut)] {
        let q: Vec<[f64; 7]> = t.iter().map(|&s| motion(s, 0)).collect();
        let mut exact: Vec<Vec<f64>> =
            vec![rnea(&model, &mut data, &q[0], &[0.0; 7], &[0.0; 7], Terms::FULL).unwrap().to_vec()];
        for &s in &t[1..t.len() - 1] {
            exact.push(
                rnea(&model, &mut data, &motion(s, 0), &motion(s, 1), &motion(s, 2), Terms::FULL).unwrap().to_vec(),
            );
        }
        let expected = exact
            .iter()
            .zip(exact.iter().skip(span))
            .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (v - u).abs()))
            .fold(0.0, f64::max);
        let low_passed = demo_torque_change(&model, &mut data, &t, &q, Some(&four_hz));
        assert!(
            (low_passed - expected).abs() <= 0.02 * expected,
            "{name}: low-passed {low_passed} N m, exact derivatives {expected} N m"
        );
        // The control: the same low-pass with the ends reflected (`LowPass::filtfilt_rows`) bends a
        // cut recording's start towards no acceleration, and its step from rest with it.
        if name == "cut in motion" {
            let reflected = four_hz.filtfilt_rows(&q, 1.0 / h).unwrap();
            let bent = demo_torque_change(&model, &mut data, &t, &reflected, None);
            assert!(bent < 0.8 * expected, "the control: reflected ends {bent} N m against {expected} N m");
        }
    }
}

/// The entry's ramps against finite differences: sigma from 0 to 1 with sigma' = 0 at both
/// ends, d sigma / ds as the difference quotient of sigma, and the peak |sigma''| (what sets the
/// entry's torque change) 4 for the S-curve, 10 / sqrt 3 for the quintic.
#[test]
fn the_entry_ramps_against_finite_differences() {
    use psm::phase_space::config::EntryRamp;
    for (ramp, peak) in [(EntryRamp::SCurve, 4.0), (EntryRamp::Quintic, 10.0 / 3f64.sqrt())] {
        assert_eq!(ramp.at(0.0), (0.0, 0.0), "{ramp:?}");
        assert_eq!(ramp.at(1.0), (1.0, 0.0), "{ramp:?}");
        assert_eq!(ramp.at(1.5), (1.0, 0.0), "{ramp:?}");
        let h = 1e-6;
        let mut most = 0.0f64;
        for k in 1..1000 {
            let s = k as f64 / 1000.0;
            let fd = (ramp.at(s + h).0 - ramp.at(s - h).0) / (2.0 * h);
            assert!((fd - ramp.at(s).1).abs() < 1e-5, "{ramp:?} at {s}: {fd} against {}", ramp.at(s).1);
            most = most.max(((ramp.at(s + h).1 - ramp.at(s - h).1) / (2.0 * h)).abs());
        }
        assert!((most - peak).abs() < 1e-3 * peak, "{ramp:?}: peak sigma'' {most}, expected {peak}");
    }
}

/// m10 s04 e03 starts almost at rest, but its first portrait asks for a large acceleration at
/// once: the entry is lengthened until it changes torque no faster than `entry_torque_change`
/// times the demonstration does, to the shortest such entry (a 3% shorter one is over the bound),
/// and in MuJoCo its start stays within the corpus's bound of the DMP's sharpest change. The
/// control: the same fit with the bound off keeps the shortest entry and breaks both.
#[test]
fn the_entry_changes_torque_no_faster_than_the_demonstration() {
    use psm::experiments::corpus_run::bounds::START_END_RATIO;
    let d = common::recording("m10_s04_e03_positions.txt.gz");
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let dmp = common::dmp_metrics(&d, 0.0);
    let goal = Vec7::from(c.q[c.q.len() - 1]);
    let start = |cfg: &PsmConfig| {
        let (policy, report) = fit(&model, &c.t, &c.q, cfg).unwrap();
        let entry = report.entry.unwrap();
        let mut rig = Rig::yumi(d.arm, Payload::none()).unwrap();
        let (q0, qd0) = policy.start_state();
        let rec = run(
            &mut rig,
            &mut PsmPolicy { controller: policy.controller(), duration: d.duration() },
            &q0,
            &qd0,
            &RunOptions::default(),
        );
        (policy, entry, metrics(&rec, &model, &c.t, &c.q, &goal, None))
    };
    let factor = PsmConfig::scaption().entry_torque_change.expect("on by default");
    let (policy, entry, m) = start(&PsmConfig::scaption());
    let shorter =
        psm::phase_space::fit::entry::torque_change(&model, &mut Data::new(&model), &policy, 0.97 * entry.seconds);
    assert!(entry.seconds > PsmConfig::scaption().entry_min_s, "lengthened: {entry:?}");
    assert!(entry.torque_change_nm <= factor * entry.demo_torque_change_nm, "{entry:?}");
    assert!(
        shorter > factor * entry.demo_torque_change_nm,
        "a 3% shorter entry changes torque by {shorter} N m, within the bound: {entry:?}"
    );
    assert!(
        m.start_step_nm <= START_END_RATIO * dmp.torque_change_nm,
        "start step {} N m, the DMP's sharpest {} N m",
        m.start_step_nm,
        dmp.torque_change_nm
    );
    let mut off = PsmConfig::scaption();
    off.entry_torque_change = None;
    let (_, entry, m) = start(&off);
    assert_eq!(entry.seconds, off.entry_min_s, "{entry:?}");
    assert!(entry.torque_change_nm > factor * entry.demo_torque_change_nm, "{entry:?}");
    assert!(
        m.start_step_nm > START_END_RATIO * dmp.torque_change_nm,
        "without the bound: start step {} N m, the DMP's sharpest {} N m",
        m.start_step_nm,
        dmp.torque_change_nm
    );
}

/// The demonstration's timing on real recordings in MuJoCo: the PSM's time to goal within the
/// corpus's bound of the demonstration's achievable time (`closed_loop::achievable`), and its
/// by-time tracking within its bound, on three tuning recordings. The control: the same policy with every energy doubled (its portrait runs
/// sqrt 2 faster, a PSM told the wrong timing) breaks both.
#[test]
fn the_psm_keeps_the_demonstrations_timing() {
    use psm::experiments::corpus_run::bounds::{TIME_TO_GOAL, TRACKING_RMS_RAD};
    for file in ["m10_s01_e02_positions.txt.gz", "m10_s02_e01_positions.txt.gz", "m10_s03_e04_positions.txt.gz"] {
        let d = read(&vicon(file), &ReadOptions::default()).unwrap();
        let model = Model::yumi(d.arm).unwrap();
        let c = correspond(&model, &d, &Options::default());
        let goal = Vec7::from(c.q[c.q.len() - 1]);
        let (policy, _) = fit(&model, &c.t, &c.q, &PsmConfig::scaption()).unwrap();
        let go = |p: &psm::phase_space::policy::controller::Psm| {
            let mut rig = Rig::yumi(d.arm, Payload::none()).unwrap();
            let (q0, qd0) = p.start_state();
            let rec = run(
                &mut rig,
                &mut PsmPolicy { controller: p.controller(), duration: d.duration() },
                &q0,
                &qd0,
                &RunOptions::default(),
            );
            let m = metrics(&rec, &model, &c.t, &c.q, &goal, None);
            (m.time_to_goal_s.expect("reaches the goal") / m.demo_achievable_s, m.tracking_rms_rad)
        };
        let (ratio, tracking) = go(&policy);
        assert!(
            ratio >= TIME_TO_GOAL.0 && ratio <= TIME_TO_GOAL.1,
            "{file}: time to goal {ratio:.3}x the demonstration's achievable"
        );
        assert!(tracking <= TRACKING_RMS_RAD, "{file}: by-time tracking {tracking:.3} rad");
        let mut fast = policy.clone();
        for s in &mut fast.sub_movements {
            s.pstf.k.iter_mut().chain(s.pstf.c.iter_mut()).for_each(|v| *v *= 2.0);
            s.pstf.e0 *= 2.0;
        }
        let (ratio, tracking) = go(&fast);
        assert!(
            ratio < TIME_TO_GOAL.0 && tracking > TRACKING_RMS_RAD,
            "{file}, energies doubled: time to goal {ratio:.3}x, tracking {tracking:.3} rad"
        );
    }
}

/// The figures of the settling after the demonstration's window against their closed forms: a
/// run on the demonstrated path by time until the window's end, then past the goal by
/// 0.2 sin(pi (t - 1)) rad along the path's direction for a second, then at the goal.
#[test]
fn settling_after_the_window_against_closed_forms() {
    let model = Model::yumi(Arm::Right).unwrap();
    let (q0, dir) = ([0.3, -1.2, 0.4, 0.5, 0.2, 0.1, 0.0], Vec7::from([0.6, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0]));
    let at = |s: f64| -> [f64; 7] { (Vec7::from(q0) + dir * s).into() };
    let t_demo: Vec<f64> = (0..=10).map(|l| 0.1 * l as f64).collect();
    let q_demo: Vec<[f64; 7]> = t_demo.iter().map(|&t| at(t)).collect();
    let goal = Vec7::from(at(1.0));
    let qs: Vec<[f64; 7]> = (0..=3000)
        .map(|k| {
            let t = k as f64 * 0.001;
            match t {
                t if t <= 1.0 => at(t),
                t if t < 2.0 => at(1.0 + 0.2 * (std::f64::consts::PI * (t - 1.0)).sin()),
                _ => at(1.0),
            }
        })
        .collect();
    let m = metrics(&common::record(qs, 0.001, |_| [0.0; 7]), &model, &t_demo, &q_demo, &goal, None);
    assert!((m.overshoot_rad - 0.2).abs() < 1e-12, "overshoot {}", m.overshoot_rad);
    // At the goal within 0.01 rad from t = 2 - asin(0.05) / pi on (the first step after it).
    let settle = 1.0 - (0.05f64).asin() / std::f64::consts::PI;
    let got = m.settle_after_window_s.unwrap();
    assert!((got - settle).abs() <= 0.001, "settles {got} s after the window, closed form {settle}");
    // Over the window the run is on the path; over its own time to goal it is off it beyond the goal.
    assert!(m.window_path_error_mean_rad < 1e-12, "{}", m.window_path_error_mean_rad);
    assert!(m.path_error_mean_rad > 0.01, "{}", m.path_error_mean_rad);
    // A run that never arrives has no overshoot and no settling.
    let away: Vec<[f64; 7]> = (0..=3000).map(|_| at(0.0)).collect();
    let m = metrics(&common::record(away, 0.001, |_| [0.0; 7]), &model, &t_demo, &q_demo, &goal, None);
    assert_eq!((m.overshoot_rad, m.settle_after_window_s), (0.0, None));
}

/// A departure from a turning point steps the torque no more than the entry may change it
/// (`SubDemo::departure_step_nm`, the departure row's bound): the lower of m09 s01 e02 at 1 kg
/// leaves the raised pose with a step in the commanded acceleration that, without the bound
/// (the control: `entry_torque_change` off, which also drops it), takes the PSM's peak in
/// MuJoCo over the corpus's 1.25x the DMP's; with it the peak stays within. Measured with the
/// holds as pauses (`hold_pauses`) and the speed ceiling (`Constraints::speed_ceiling`) off: with
/// the holds the lower leaves after the demonstrator's hesitation, from rest, and the same step
/// peaks at 1.14x the DMP's; with the ceiling it leaves more slowly, 0.99x (both within the
/// gate). The default (holds, ceiling and bound on) is held within the gate too.
#[test]
fn the_departure_from_a_turn_steps_the_torque_no_more_than_the_entry_may() {
    use psm::experiments::corpus_run::bounds::PEAK_TORQUE_RATIO;
    let d = common::recording("m09_s01_e02_positions.txt.gz");
    let peak = |default: bool, off: bool| {
        let mut case = psm::experiments::Case::new("scaption", d.clone(), 1.0, None).unwrap();
        if !default {
            case.config.hold_pauses = false;
            case.config.constraints.speed_ceiling = None;
        }
        if off {
            case.config.entry_torque_change = None;
        }
        let rows = psm::experiments::run_case(&case, &RunOptions::default());
        let of = |c| psm::experiments::run_of(&rows, c).and_then(|r| r.metrics.clone()).expect("ran");
        let (psm, dmp) = (of(Controller::Psm), of(Controller::Dmp));
        let max = |m: &psm::closed_loop::Metrics| m.peak_abs_torque.iter().copied().fold(0.0, f64::max);
        (max(&psm) / max(&dmp), psm.saturations)
    };
    for default in [false, true] {
        let (with, clamps) = peak(default, false);
        assert!(with <= PEAK_TORQUE_RATIO && clamps == 0, "default {default}: peak {with}x the DMP's, {clamps} clamps");
    }
    let (without, _) = peak(false, true);
    assert!(without > PEAK_TORQUE_RATIO, "without the bound: peak {without}x the DMP's");
}

/// The synthetic pour (minimum jerk, its sharpest torque change 0.2 N m) has no entry within
/// `entry_torque_change` times that: the portrait's own change inside the entry exceeds it. The
/// fit keeps the entry that changes torque least along its search (less than at 1.5 times and at
/// 1 / 1.5 times its T_e), well short of the cap, where the entry changes torque by more (the
/// control: the growth without the stop ends there).
#[test]
fn an_entry_that_cannot_meet_its_bound_changes_torque_least() {
    use psm::phase_space::config::MAX_ENTRY_S;
    use psm::phase_space::fit::entry::{torque_change, GROWTH};
    let d = psm::demo::input::load(
        None,
        Some(psm::demo::synthetic::Motion::Pour),
        &ReadOptions::default(),
        &psm::demo::synthetic::HumanArm::default(),
    )
    .unwrap();
    let model = Model::yumi(d.arm).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let cfg = PsmConfig::pour();
    let (policy, report) = fit(&model, &c.t, &c.q, &cfg).unwrap();
    let entry = report.entry.unwrap();
    let factor = cfg.entry_torque_change.unwrap();
    assert!(entry.torque_change_nm > factor * entry.demo_torque_change_nm, "the bound is met: {entry:?}");
    let change = |s: f64| torque_change(&model, &mut Data::new(&model), &policy, s);
    let at = change(entry.seconds);
    assert!((at - entry.torque_change_nm).abs() < 1e-12, "{at} against {entry:?}");
    assert!(at < change(entry.seconds * GROWTH) && at < change(entry.seconds / GROWTH), "{entry:?}");
    assert!(entry.seconds < 0.5 * MAX_ENTRY_S && change(MAX_ENTRY_S) > at, "{entry:?}");
}

/// The entry's torque model that the fit's entry rows use (`fit::entry_rows`): on the entry the
/// torque is the portrait's scaled by sigma^2, the held torque's share (1 - sigma^2) g, and what
/// the ramp adds, sigma' v M u. Along the entry of a fitted policy (m10 s01 e05 performed at 0.6
/// of its time, 1 kg), the ramp's part the rows take (the controller's command by our RNEA, less
/// the other two) against sigma' v(x) M(q) u from the S-curve's closed form, the PSTF's speed and
/// the joint-space inertia (CRBA), at every row's phase.
#[test]
fn the_entrys_torque_is_the_portraits_scaled_plus_its_ramp() {
    use psm::demo::derive::{derived_recording, Derivation};
    use psm::phase_space::fit::entry_rows::bounds;
    use psm::phase_space::policy::path::path_point;
    let kg = 1.0;
    let d = derived_recording(
        &vicon("m10_s01_e05_positions.txt.gz"),
        &ReadOptions::default(),
        Some(Derivation::TimeScale { factor: 0.6 }),
    )
    .unwrap();
    let model = Model::yumi(d.arm).unwrap().with_payload(Payload::new(kg)).unwrap();
    let c = correspond(&model, &d, &Options::default());
    let cfg = PsmConfig { payload_kg: kg, entry_torque_rows: false, ..PsmConfig::scaption() };
    let (policy, _) = fit(&model, &c.t, &c.q, &cfg).unwrap();
    let mut data = Data::new(&model);
    // Limits low enough that every step of the entry is near them: a row at every 5th step.
    let lim: [f64; 7] = std::array::from_fn(|j| 0.01 * model.effort()[j]);
    let entry_s = cfg.entry_min_s;
    let rows = bounds(&model, &mut data, &policy, entry_s, &lim, cfg.coriolis);
    assert!(rows.len() > 7 * 20, "{} rows", rows.len());
    let s = &policy.sub_movements[0];
    let mut largest = 0.0f64;
    for b in &rows {
        // The S-curve's sigma' from sigma: sigma = 2 u^2 (u <= 1/2), 1 - 2 (1 - u)^2 after.
        let sigma = b.sigma2.sqrt();
        let u = if sigma <= 0.5 { (sigma / 2.0).sqrt() } else { 1.0 - ((1.0 - sigma) / 2.0).sqrt() };
        let dsigma = 4.0 * u.min(1.0 - u) / entry_s;
        let (qhat, _) = path_point(&s.pstf, &s.splines, b.x);
        let q = s.transform.from_phase(&qhat);
        let mut du = Vec7::zeros();
        du[0] = 1.0;
        for i in 0..6 {
            du[i + 1] = s.splines.eval(i, b.x)[1];
        }
        let m = psm::robot::crba::mass_matrix(&model, &mut data, q.as_slice()).unwrap().clone();
        let mu = m * nalgebra::DVector::from_column_slice((s.transform.v * du).as_slice());
        let expected = dsigma * s.pstf.velocity(b.x) * mu[b.joint];
        let err = (b.ramp_nm - expected).abs();
        assert!(
            err <= 1e-3 * expected.abs() + 1e-3,
            "x {:.4} joint {}: the rows' ramp {:.4} N m, sigma' v M u {:.4}",
            b.x,
            b.joint + 1,
            b.ramp_nm,
            expected
        );
        largest = largest.max(expected.abs());
    }
    // The ramp's part is not small beside the tolerance (the entry runs from rest to a fast start).
    assert!(largest > 1.0, "largest ramp term {largest} N m");
}
