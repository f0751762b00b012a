//! The fits shared within a process (`experiments::run::fit_memo`): a key changes with every
//! input a fit reads (the model, the configuration, one bit of one joint angle), a value is
//! computed once per key and handed out after, and a shared fit is the fit a fresh call makes
//! (its policy and its status, compared as their JSON).
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use psm::experiments::run::case::{fit_psm_reported, Case, Target};
use psm::experiments::run::fit_memo::{key, shared, Memo};
use psm::phase_space::config::PsmConfig;
use psm::phase_space::fit::algorithm2::fit;
use psm::robot::model::{Arm, Model, Payload};

mod common;

#[test]
fn a_key_changes_with_every_input_of_a_fit() {
    let model = Model::yumi(Arm::Right).unwrap();
    let t: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
    let q: Vec<[f64; 7]> = t.iter().map(|&s| [s, 0.5 * s, 0.1, -0.2, 0.0, 0.3, s * s]).collect();
    let config = PsmConfig::scaption();
    let base = key(&model, &t, &q, &config);
    assert_eq!(base, key(&model.clone(), &t.clone(), &q.clone(), &config.clone()), "the same inputs, another key");
    let heavier = model.with_payload(Payload::new(0.5)).unwrap();
    assert_ne!(base, key(&heavier, &t, &q, &config), "the payload");
    assert_ne!(base, key(&model, &t, &q, &config.clone().with_payload(0.5)), "the configuration");
    assert_ne!(base, key(&model, &t, &q, &config.clone().with_torque_limit(Some(16.0))), "the torque limit");
    let mut nudged = q.clone();
    nudged[17][3] = f64::from_bits(nudged[17][3].to_bits() + 1);
    assert_ne!(base, key(&model, &t, &nudged, &config), "one bit of one joint angle");
    let mut later = t.clone();
    later[49] += 1e-12;
    assert_ne!(base, key(&model, &later, &q, &config), "one time stamp");
}

#[test]
fn a_value_is_computed_once_per_key() {
    static MEMO: OnceLock<Memo<usize>> = OnceLock::new();
    let calls = AtomicUsize::new(0);
    let compute = |v: usize| {
        let calls = &calls;
        move || {
            calls.fetch_add(1, Ordering::SeqCst);
            v
        }
    };
    assert_eq!(shared(&MEMO, [1; 32], compute(10)), 10);
    assert_eq!(shared(&MEMO, [1; 32], compute(20)), 10, "the first value is handed out");
    assert_eq!(calls.load(Ordering::SeqCst), 1);
    // The control: another key computes its own.
    assert_eq!(shared(&MEMO, [2; 32], compute(30)), 30);
    assert_eq!(calls.load(Ordering::SeqCst), 2);
}

#[test]
fn a_shared_fit_is_the_fit_a_fresh_call_makes() {
    let case = Case::new("scaption", common::scaption(), 1.0, None).unwrap();
    let model = Model::yumi(case.demo.arm).unwrap().with_payload(Payload::new(1.0)).unwrap();
    let target = Target::of(&case, &model);
    let first = fit_psm_reported(&case.config, &model, &target);
    let again = fit_psm_reported(&case.config, &model, &target);
    let (fresh, report) = fit(&model, &target.c.t, &target.c.q, &case.config).unwrap();
    let json = |r: &(psm::experiments::run::case::FittedPsm, _)| {
        let (policy, outcome) = r.0.as_ref().expect("fitted");
        (serde_json::to_string(policy).unwrap(), format!("{outcome:?}"))
    };
    let fresh_json = (
        serde_json::to_string(&fresh).unwrap(),
        format!("{:?}", psm::experiments::run::summary::FitOutcome::Fitted { status: report.status() }),
    );
    assert_eq!(json(&first), fresh_json);
    assert_eq!(json(&again), fresh_json);
    // The control: another payload's fit is another policy.
    let light = Model::yumi(case.demo.arm).unwrap();
    let other = fit_psm_reported(&case.config.clone().with_payload(0.0), &light, &Target::of(&case, &light));
    assert_ne!(json(&other).0, fresh_json.0);
}
