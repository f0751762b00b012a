//! Fixtures shared by the test files (each includes this module with `mod common;` and uses what
//! it needs): the shipped recordings read as the pipeline reads them, and hand-made records.
#![allow(dead_code)]

use psm::closed_loop::{Metrics, Record, RunOptions};
use psm::demo::recording::{read, ReadOptions};
use psm::demo::Demonstration;

/// A shipped UI-PRMD recording (`data/ui-prmd/vicon/NAME`), read with the default options.
pub fn recording(name: &str) -> Demonstration {
    let path = psm::demo::corpus::vicon(name);
    read(&path, &ReadOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The default scaption repetition (m10 s01 e01), as `validate` reads it.
pub fn scaption() -> Demonstration {
    recording(psm::demo::corpus::DEFAULT_SCAPTION)
}

/// A record that executes the joint angles `q` at step `dt` [s], with the torque `tau(k)` [N m]
/// at step k, no clamps, the reference on the executed angles and the other arm at zero.
pub fn record(q: Vec<[f64; 7]>, dt: f64, tau: impl Fn(usize) -> [f64; 7]) -> Record {
    let n = q.len();
    Record {
        t: (0..n).map(|k| k as f64 * dt).collect(),
        q_ref: q.clone(),
        q,
        tau: (0..n).map(tau).collect(),
        qdd_des: vec![[0.0; 7]; n],
        coriolis_share: vec![0.0; n],
        full_torque_norm: vec![0.0; n],
        clamps: vec![0; n],
        other_q: vec![[0.0; 7]; n],
        other_tau: vec![[0.0; 7]; n],
        diverged: None,
        start_s: 0.0,
    }
}

/// The DMP's metrics on `demo` at `payload_kg` [kg] (the imitation case, validate's loop): the
/// baseline a PSM run is held to.
pub fn dmp_metrics(demo: &Demonstration, payload_kg: f64) -> Metrics {
    let case = psm::experiments::Case::new("scaption", demo.clone(), payload_kg, None).unwrap();
    let rows = psm::experiments::run_case(&case, &RunOptions::default());
    psm::experiments::run_of(&rows, psm::experiments::Controller::Dmp)
        .and_then(|r| r.metrics.clone())
        .expect("the DMP ran")
}
