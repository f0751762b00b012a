//! A run's figures as the cells of the CSV tables (`sweep.csv`, `corpus.csv`, `plant.csv`).
use super::metrics::{peak, Metrics};

/// The metric columns of the CSV tables (`sweep.csv`, `corpus.csv`), in order.
pub const METRIC_COLUMNS: [&str; 35] = [
    "mean_sq_torque_norm",
    "peak_abs_torque_max",
    "peak_abs_torque",
    "limit_violations",
    "worst_violation_nm",
    "worst_violation_joint",
    "worst_violation_t_s",
    "limit_held",
    "saturations",
    "tracking_rms_rad",
    "tracking_max_rad",
    "ee_rms_m",
    "time_to_goal_s",
    "final_error_rad",
    "path_error_mean_rad",
    "path_error_max_rad",
    "ee_path_error_mean_m",
    "jerk_rms",
    "coriolis_share",
    "duration_s",
    "demo_duration_s",
    "demo_time_to_goal_s",
    "start_peak_nm",
    "start_step_nm",
    "arrival_s",
    "end_peak_nm",
    "end_step_nm",
    "torque_change_nm",
    "window_path_error_mean_rad",
    "overshoot_rad",
    "settle_after_window_s",
    "demo_achievable_s",
    "demo_slowdown",
    "demo_start_lag_s",
    "tracking_achievable_rms_rad",
];

fn num(v: f64) -> String {
    format!("{v:?}")
}

fn opt_num(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// The CSV cells of one run's metrics (see [`METRIC_COLUMNS`]; numbers as Rust prints an f64; `peak_abs_torque` as 7 numbers joined
/// by `;`); empty cells when there was no run.
pub fn metric_cells(metrics: Option<&Metrics>) -> Vec<String> {
    let Some(m) = metrics else { return vec![String::new(); METRIC_COLUMNS.len()] };
    let worst = m.worst_violation;
    vec![
        num(m.mean_sq_torque_norm),
        num(peak(m)),
        m.peak_abs_torque.iter().map(|v| num(*v)).collect::<Vec<_>>().join(";"),
        m.limit_violations.to_string(),
        opt_num(worst.map(|w| w.0)),
        worst.map_or(String::new(), |w| w.1.to_string()),
        opt_num(worst.map(|w| w.2)),
        m.limit_held.map_or(String::new(), |h| h.to_string()),
        m.saturations.to_string(),
        num(m.tracking_rms_rad),
        num(m.tracking_max_rad),
        num(m.ee_rms_m),
        opt_num(m.time_to_goal_s),
        num(m.final_error_rad),
        num(m.path_error_mean_rad),
        num(m.path_error_max_rad),
        num(m.ee_path_error_mean_m),
        num(m.jerk_rms),
        num(m.coriolis_share),
        num(m.duration_s),
        num(m.demo_duration_s),
        num(m.demo_time_to_goal_s),
        num(m.start_peak_nm),
        num(m.start_step_nm),
        opt_num(m.arrival_s),
        num(m.end_peak_nm),
        num(m.end_step_nm),
        num(m.torque_change_nm),
        num(m.window_path_error_mean_rad),
        num(m.overshoot_rad),
        opt_num(m.settle_after_window_s),
        num(m.demo_achievable_s),
        num(m.demo_slowdown),
        num(m.demo_start_lag_s),
        num(m.tracking_achievable_rms_rad),
    ]
}
