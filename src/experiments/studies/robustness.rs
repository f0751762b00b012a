//! Robustness curves: one outcome of PSM and DMP against the size of one mismatch between plant
//! and controller, the rest ideal: the payload the controller believes (-100% to +100% of the
//! true one), the joints' Coulomb friction, viscous damping and rotor armature (each 0 to 3x the
//! `yumi` plant's assumption), the control period (1-8 ms, with a delay of one period), the
//! encoders' noise (0-10x the `yumi` plant's). Each point is one run of each controller on the
//! plant of that size (`plant_trials`; the encoders' noise drawn with seed 0).
use serde::Serialize;

use super::plant_trials::{run_trials, TrialRow, TrialSpec};
use crate::closed_loop::interface::Encoder;
use crate::closed_loop::{Plant, RunOptions};
use crate::experiments::error::ExperimentError;
use crate::experiments::run::case::Case;
use crate::experiments::run::run_key::Controller;

/// A mismatch swept.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mismatch {
    /// The believed payload's error, % of the true payload.
    PayloadBelief,
    /// Coulomb friction, a factor of the `yumi` plant's.
    Friction,
    /// The control period [ms], delay one period.
    Period,
    /// Viscous damping, a factor of the `yumi` plant's.
    Damping,
    /// Rotor armature, a factor of the `yumi` plant's.
    Armature,
    /// The encoders' noise, a factor of the `yumi` plant's (its resolution and velocity filter).
    EncoderNoise,
}

impl Mismatch {
    /// Every mismatch, in the order of the files.
    pub const ALL: [Mismatch; 6] = [
        Mismatch::PayloadBelief,
        Mismatch::Friction,
        Mismatch::Period,
        Mismatch::Damping,
        Mismatch::Armature,
        Mismatch::EncoderNoise,
    ];

    /// Its name (the files' stem).
    pub fn name(self) -> &'static str {
        match self {
            Mismatch::PayloadBelief => "payload-belief",
            Mismatch::Friction => "friction",
            Mismatch::Period => "period",
            Mismatch::Damping => "damping",
            Mismatch::Armature => "armature",
            Mismatch::EncoderNoise => "encoder-noise",
        }
    }

    /// The x axis's label.
    pub fn x_label(self) -> &'static str {
        match self {
            Mismatch::PayloadBelief => "believed payload - true payload [% of the true payload]",
            Mismatch::Friction => "Coulomb friction [x the yumi plant's]",
            Mismatch::Period => "control period [ms] (delay: one period)",
            Mismatch::Damping => "viscous damping [x the yumi plant's]",
            Mismatch::Armature => "rotor armature [x the yumi plant's]",
            Mismatch::EncoderNoise => "encoder noise [x the yumi plant's]",
        }
    }

    /// The sizes swept.
    pub fn sizes(self) -> Vec<f64> {
        match self {
            Mismatch::PayloadBelief => (-4..=4).map(|k| 25.0 * k as f64).collect(),
            Mismatch::Friction | Mismatch::Damping | Mismatch::Armature => (0..=6).map(|k| 0.5 * k as f64).collect(),
            Mismatch::EncoderNoise => vec![0.0, 1.0, 2.0, 5.0, 10.0],
            Mismatch::Period => (1..=8).map(f64::from).collect(),
        }
    }

    /// The ideal plant with this mismatch of `size`.
    pub fn plant(self, size: f64) -> Plant {
        let name = format!("{}={size}", self.name());
        let yumi = Plant::yumi();
        match self {
            Mismatch::PayloadBelief => Plant { name, payload_belief: 1.0 + size / 100.0, ..Plant::ideal() },
            Mismatch::Friction => {
                Plant { name, frictionloss_nm: yumi.frictionloss_nm.map(|f| f * size), ..Plant::ideal() }
            }
            Mismatch::Period => Plant { name, control_period_s: size / 1000.0, delay_periods: 1, ..Plant::ideal() },
            Mismatch::Damping => Plant { name, damping_nms: yumi.damping_nms.map(|d| d * size), ..Plant::ideal() },
            Mismatch::Armature => Plant { name, armature_kgm2: yumi.armature_kgm2.map(|a| a * size), ..Plant::ideal() },
            Mismatch::EncoderNoise => {
                let encoder = yumi.encoder.map(|e| Encoder { noise_rad: e.noise_rad * size, ..e });
                Plant { name, encoder, ..Plant::ideal() }
            }
        }
    }
}

/// One point of a curve: a controller's run on one case at one size of one mismatch.
#[derive(Debug, Clone, Serialize)]
pub struct CurvePoint {
    /// The mismatch.
    pub mismatch: Mismatch,
    /// Its size (in the unit of [`Mismatch::x_label`]).
    pub size: f64,
    /// The run.
    pub run: TrialRow,
}

/// Every curve of `mismatches` on `cases`: one run per controller, case and size; `done` is
/// called after each mismatch's size.
pub fn curves(
    cases: &[Case],
    mismatches: &[Mismatch],
    done: &(dyn Fn(Mismatch, f64) + Sync),
) -> Result<Vec<CurvePoint>, ExperimentError> {
    let mut points = Vec::new();
    for &m in mismatches {
        for size in m.sizes() {
            let spec = TrialSpec { plant: m.plant(size), trials: 1, seed: 0, believed_kg: None };
            let rows = run_trials(cases, &spec, &RunOptions::default(), &|| ())?;
            points.extend(rows.into_iter().map(|run| CurvePoint { mismatch: m, size, run }));
            done(m, size);
        }
    }
    Ok(points)
}

/// The CSV of one mismatch's points: size, recording, case, controller and the run's outcomes.
pub fn curve_csv(points: &[CurvePoint]) -> String {
    let mut out = String::from("mismatch,size,recording,case,controller,believed_kg,goal_reached,clamps,reference_rms_rad,tracking_rms_rad,path_error_mean_rad,final_error_rad,peak_nm,mean_sq_torque\n");
    for p in points {
        let r = &p.run;
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            p.mismatch.name(),
            p.size,
            r.recording,
            r.case,
            r.controller,
            r.believed_kg,
            r.goal_reached,
            r.clamps,
            r.reference_rms_rad,
            r.tracking_rms_rad,
            r.path_error_mean_rad,
            r.final_error_rad,
            r.peak_nm,
            r.mean_sq_torque
        ));
    }
    out
}

/// The four panels' values of a run: own reference RMS, by-time tracking RMS, final distance to
/// the goal, peak torque.
pub fn panel_values(r: &TrialRow) -> [f64; 4] {
    [r.reference_rms_rad, r.tracking_rms_rad, r.final_error_rad, r.peak_nm]
}

/// The panels' captions, in the order of [`panel_values`].
pub const PANELS: [&str; 4] =
    ["own reference RMS [rad]", "by-time tracking RMS [rad]", "final distance to the goal [rad]", "peak |tau| [N m]"];

/// One line of a curve: a case and controller (label `case controller`) and its (size, the four
/// panels' values) points, in the order of the sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSeries {
    /// Its label.
    pub label: String,
    /// (size, [`panel_values`]) per size.
    pub points: Vec<(f64, [f64; 4])>,
}

/// The series of one mismatch's points, one per case and controller.
pub fn series_of(points: &[CurvePoint]) -> Vec<CurveSeries> {
    let mut series: Vec<CurveSeries> = Vec::new();
    for p in points {
        let label = format!("{} {}", p.run.case, if p.run.controller == Controller::Psm { "PSM" } else { "DMP" });
        let point = (p.size, panel_values(&p.run));
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(CurveSeries { label, points: vec![point] }),
        }
    }
    series
}
