//! Everything that defines a PSM fit and its controller, with documented defaults, validated on
//! load, serialised with the results (docs/conventions.md, item 6). Presets for the paper's
//! experiments: [`PsmConfig::scaption`] and [`PsmConfig::pour`].
use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, InputError};

mod arrival;
mod constraints;
mod ramp;
mod validate;

pub use arrival::{ArrivalShape, DepartureShape, Shapes};
pub use constraints::Constraints;
pub use ramp::EntryRamp;

/// Which matrix's eigenvectors give the transform V of eq. 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Basis {
    /// The paper: eigenvectors of Q Q^T (not centred).
    Uncentred,
    /// Eigenvectors of (Q - Q_m 1^T)(Q - Q_m 1^T)^T: about the goal, the origin of Q'.
    AboutGoal,
    /// Eigenvectors of the covariance of Q (centred on its mean): principal components.
    Centred,
}

/// Weights of the basis objectives (eqs. 24, 25).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// w^p_1, w^p_2, w^p_3: C1 (energy difference), C2 (torque), C3 (torque change) in the PSTF problem.
    pub wp: [f64; 3],
    /// w^s_2, w^s_3, w^s_4: C2, C3, C4 (spline approximation error) in the spline problem.
    pub ws: [f64; 3],
}

/// Controller gains (eq. 9 and the additions of `docs/psm.md`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// p of eq. 9: pull of q'_i towards f_i(q'_1) [1/s^2].
    pub p: f64,
    /// Damping of that pull [1/s]; 0 is eq. 9 as printed (an undamped error), default 2 sqrt(p).
    pub d: f64,
    /// Pull of the phase energy qd'_1^2/2 towards the learned E_1(q'_1) [1/s]; 0 as printed.
    pub portrait: f64,
    /// b of eq. 3: the acceleration of q'_1 while qd'_1 < 0 [rad/s^2].
    pub b: f64,
    /// At the goal: PD gains (stiffness [1/s^2], damping [1/s]) that hold Q_m.
    pub goal_p: f64,
    /// A sub-movement is over when q'_1 >= -goal_region |P'_11| (a fraction of its phase range):
    /// near the goal E_1 -> epsilon and the portrait sqrt(2 E_1) turns steep, so a small energy
    /// deficit would stall the motion just short of q'_1 = 0.
    pub goal_region: f64,
    /// See `goal_p`.
    pub goal_d: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Gains { p: 100.0, d: 20.0, portrait: 20.0, b: 10.0, goal_p: 100.0, goal_d: 20.0, goal_region: 0.002 }
    }
}

/// The optimising weights of [`PsmConfig::trade_off`] at weight 1: (w^p_2, w^p_3) of the PSTF
/// problem and (w^s_2, w^s_3) of the spline problem (C2 torque, C3 torque change).
pub const TORQUE_WEIGHTS: ([f64; 2], [f64; 2]) = ([1e-4, 1e-3], [1.0, 10.0]);

/// The weight of the pour preset in [`PsmConfig::trade_off`]: the largest saving whose
/// end-effector path error stays within 3 cm and whose pour succeeds, at 0 and 1 kg
/// (`experiments::tradeoff::choose`; the `tradeoff` command checks it).
pub const POUR_WEIGHT: f64 = 5e-4;

/// The whole configuration of a PSM fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PsmConfig {
    /// Name (the preset's, or the user's).
    pub name: String,
    /// s: cut points per sub-movement (s - 1 segments), >= 2.
    pub cut_points: usize,
    /// p^o: degree of each spline piece, >= 3 (continuity up to the 2nd derivative needs 3).
    pub degree: usize,
    /// Objective weights (each >= 0; at least one PSTF and one spline weight > 0).
    pub weights: Weights,
    /// The constraints imposed.
    pub constraints: Constraints,
    /// theta: trust step of Algorithm 2, in (0, 1].
    pub theta: f64,
    /// Alternations of Algorithm 2 (the paper: 10).
    pub alternations: usize,
    /// Stop earlier when the relative change of (k, c) and A in an alternation is below this.
    pub tolerance: f64,
    /// epsilon of eq. 22 (the paper: 1e-5).
    pub epsilon: f64,
    /// Payload held at the end effector [kg].
    pub payload_kg: f64,
    /// Rows of the learner's torque model: eq. 11 linearised with the gravity gradient in the
    /// spline problem (`true`), or M and g frozen at the current iterate as the paper says.
    pub gravity_gradient: bool,
    /// The learner's torque model includes the Coriolis and centrifugal torques `C(q, qd) qd`
    /// (`true`, default: a fitted torque limit then holds for the full rigid-body dynamics the
    /// robot obeys), or is the paper's eq. 11, `M qdd + g` (`false`). docs/psm.md, section 5.
    #[serde(default = "default_true")]
    pub coriolis: bool,
    /// Transform basis of eq. 2.
    pub basis: Basis,
    /// The transform of eq. 2 (and the split into sub-movements) in joint coordinates scaled by
    /// the square roots of the joint-space inertia's diagonal at the demonstration's mean pose
    /// (payload included): the direction of most motion in kinetic energy, so that a wrist roll
    /// does not outweigh the shoulder (`false`: in radians, as the paper; docs/psm.md, "Phase
    /// metric").
    #[serde(default)]
    pub inertia_metric: bool,
    /// A reversal of q'_1 shorter than this fraction of its range is noise, not a turning point.
    pub reversal_fraction: f64,
    /// Weight of the splines' bending energy sum_i integral f_i''^2 dq'_1, relative to the
    /// spline problem's own scale (makes it unique and well conditioned; docs/psm.md).
    pub roughness: f64,
    /// Minimum-jerk smoothing of the imitation term C4 [Hz] (`None`: off). The spline problem
    /// adds `w^s_4 (f_s / omega_c^6) integral |d^3 q_hat / dt^3|^2 dt` along the learned motion
    /// (f_s the demonstration's frame rate, omega_c = 2 pi this): a smoothing spline in time
    /// whose gain falls to 1/2 at this frequency, so the path keeps what the demonstration's
    /// low-pass kept and not the wiggles a degree-6 piece puts between its samples
    /// (docs/psm.md, section 5). Default 3 Hz, measured on the corpus (docs/psm.md).
    #[serde(default = "default_smoothing_hz")]
    pub smoothing_hz: Option<f64>,
    /// Ridge of each least-squares problem, relative to its scale (a last guard of uniqueness).
    pub ridge: f64,
    /// A demonstrated rest between two sub-movements becomes a pause of the controller: the
    /// frames about the turning point in which q'_1 did not advance (a hold, a drift backwards),
    /// which the two fits drop (`SubMovement::pause_s`).
    /// Default true; false: no pauses (the paper's PSM, which has no time).
    #[serde(default = "default_true")]
    pub pauses: bool,
    /// With `pauses`, the time the demonstration spends inside a sub-movement without advancing
    /// q'_1 (a hesitation, a hold, a drift back: the frames both fits drop,
    /// `SubDemo::held_s`) becomes a pause as well, at the sub-movement's nearer end: a hold in
    /// the first half of its phase range before its start (the first sub-movement's before it
    /// leaves rest, less the entry's lag behind the portrait, `Entry::lag_s`), one in the second
    /// half at the turning point after it (the last sub-movement's is at its goal, where the
    /// robot rests anyway). Default true in the imitation preset, measured on the tuning part
    /// (docs/psm.md, section 8, "Holds"); false in the trade-off family, which keeps no timing.
    #[serde(default = "default_true")]
    pub hold_pauses: bool,
    /// The shortest entry from rest into the learned portrait [s] (`fit::entry`; the
    /// controller's ramp). Default 0.2 s, measured on the tuning recordings (docs/psm.md, "Entry").
    #[serde(default = "default_entry_min_s")]
    pub entry_min_s: f64,
    /// The entry's largest change of one joint's torque over 20 ms, at most this many times the
    /// demonstration's own sharpest change (`fit::entry`; `None`: not bounded, only the torque
    /// limits lengthen the entry).
    #[serde(default)]
    pub entry_torque_change: Option<f64>,
    /// The cutoff [Hz] of the zero-phase low-pass (4th order per pass, `demo::filter::LowPass`)
    /// through which the demonstration's joint angles go before its own sharpest torque change
    /// is taken (`fit::entry::demo_torque_change`, the reference of `entry_torque_change`): the
    /// second differences of marker noise are not the human's. The step from rest to the
    /// recording's first frames is taken as recorded (the filter reflects the recording about its
    /// ends and cannot see it). `None`: the joint angles as they come. Default 5 Hz, measured on
    /// the tuning part (docs/psm.md, "Entry: no faster than the demonstration").
    #[serde(default = "default_entry_change_hz")]
    pub entry_change_hz: Option<f64>,
    /// The minimum-jerk arrival's stop changes a joint's torque within 20 ms by at most this
    /// factor times the demonstration's own sharpest change (the entry's reference): the last
    /// sub-movement's energy at its last cut point is bounded accordingly (`fit::arrival`;
    /// `None`: not bounded). Default 1, measured on the tuning part (docs/psm.md, section 3,
    /// "Arrival: no faster than the demonstration").
    #[serde(default = "default_arrival_torque_change")]
    pub arrival_torque_change: Option<f64>,
    /// Whether the entry's torque-change bound allows what the learned portrait itself changes
    /// beyond the shortest entry, on its own timing (`fit::entry`; default on, docs/psm.md,
    /// "Entry: not smoother than the portrait").
    #[serde(default = "default_true")]
    pub entry_portrait_change: bool,
    /// Whether, where the torque limits lengthen the entry beyond what its torque-change bound
    /// asks, the first sub-movement is fitted again with eq. 14 on the entry's torque too
    /// (`fit::entry_rows`; default on, docs/psm.md, section 8, "Entry: planned in the fit").
    #[serde(default = "default_true")]
    pub entry_torque_rows: bool,
    /// The shape of the entry's ramp ([`EntryRamp`]; default the S-curve,
    /// docs/psm.md, "Entry").
    #[serde(default)]
    pub entry_ramp: EntryRamp,
    /// The last segment's shape where the arrival is on ([`ArrivalShape`]; default the
    /// minimum-jerk stop, docs/psm.md, "Arrival shape").
    #[serde(default)]
    pub arrival_shape: ArrivalShape,
    /// Each sub-movement's first segment's shape where the departure is on ([`DepartureShape`];
    /// default eq. 3's linear form, docs/psm.md, "Departure shape").
    #[serde(default)]
    pub departure_shape: DepartureShape,
    /// Whether the goal's PD law, taking over from the last sub-movement, starts from the
    /// portrait's acceleration and lets the difference go over the approach's remaining time
    /// (`Psm::goal_release`; default on, docs/psm.md, section 8, "The release at the goal"); off:
    /// its command steps to the PD law's own.
    #[serde(default = "default_true")]
    pub goal_release: bool,
    /// Controller gains.
    pub gains: Gains,
}

/// The longest entry from rest [s] (`fit::entry` grows it no further).
pub const MAX_ENTRY_S: f64 = 3.0;

fn default_true() -> bool {
    true
}

fn default_smoothing_hz() -> Option<f64> {
    Some(3.0)
}

fn default_entry_min_s() -> f64 {
    0.2
}

fn default_entry_change_hz() -> Option<f64> {
    Some(5.0)
}

fn default_arrival_torque_change() -> Option<f64> {
    Some(1.0)
}

impl PsmConfig {
    /// Experiment 1 of the paper: imitate (only w^p_1 and w^s_4 non-zero), 12 cut points.
    pub fn scaption() -> Self {
        PsmConfig {
            name: "scaption".into(),
            cut_points: 8,
            degree: 6,
            weights: Weights { wp: [1.0, 0.0, 0.0], ws: [0.0, 0.0, 1.0] },
            constraints: Constraints::default(),
            theta: 0.2,
            alternations: 10,
            tolerance: 1e-6,
            epsilon: 1e-5,
            payload_kg: 0.0,
            gravity_gradient: true,
            coriolis: true,
            basis: Basis::AboutGoal,
            inertia_metric: false,
            reversal_fraction: 0.05,
            ridge: 1e-9,
            roughness: 1e-8,
            smoothing_hz: default_smoothing_hz(),
            pauses: true,
            hold_pauses: true,
            entry_min_s: default_entry_min_s(),
            entry_torque_change: Some(1.4),
            entry_change_hz: default_entry_change_hz(),
            arrival_torque_change: default_arrival_torque_change(),
            entry_ramp: Default::default(),
            entry_portrait_change: true,
            entry_torque_rows: true,
            arrival_shape: Default::default(),
            departure_shape: Default::default(),
            goal_release: true,
            gains: Gains::default(),
        }
    }

    /// Experiment 2 of the paper: minimise torque and jerk while imitating, 6 cut points; the
    /// member [`POUR_WEIGHT`] of [`PsmConfig::trade_off`], chosen from the measured trade-off
    /// (`cargo run --release --bin tradeoff`, docs/results.md).
    pub fn pour() -> Self {
        PsmConfig { name: "pour".into(), ..Self::trade_off(POUR_WEIGHT) }
    }

    /// The family from pure imitation (`weight` 0) to torque-dominant of the paper's experiment
    /// 2: C1 and C4 at weight 1, C2 and C3 of both subproblems at `weight` times
    /// [`TORQUE_WEIGHTS`]. The roughness term (relative to the spline problem's scale, so it would
    /// grow with `weight`) stays at the imitation preset's guard 1e-8; C4 keeps its minimum-jerk
    /// smoothing (3 Hz), which shapes the path where qd'_1 is small. No acceleration-continuity,
    /// departure or speed-floor rows: they take from the PSTF the timing freedom the optimising
    /// terms use (measured, docs/psm.md, section 3).
    pub fn trade_off(weight: f64) -> Self {
        let ([p2, p3], [s2, s3]) = TORQUE_WEIGHTS;
        let constraints = Constraints {
            accel_continuity: false,
            departure: false,
            speed_floor: None,
            speed_ceiling: None,
            arrival: false,
            ..Constraints::default()
        };
        PsmConfig {
            name: format!("trade-off-{weight}"),
            cut_points: 6,
            weights: Weights { wp: [1.0, weight * p2, weight * p3], ws: [weight * s2, weight * s3, 1.0] },
            constraints,
            hold_pauses: false,
            ..Self::scaption()
        }
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Result<Self, InputError> {
        match name {
            "scaption" | "imitate" => Ok(Self::scaption()),
            "pour" => Ok(Self::pour()),
            other => Err(InputError::UnknownChoice {
                what: "preset",
                name: other.into(),
                valid: "scaption (imitate), pour".into(),
            }),
        }
    }

    /// The same with a payload [kg].
    pub fn with_payload(mut self, kg: f64) -> Self {
        self.payload_kg = kg;
        self
    }

    /// The same with a torque limit [N m] on every joint.
    pub fn with_torque_limit(mut self, nm: Option<f64>) -> Self {
        self.constraints.torque_limit = nm;
        self
    }

    /// The configuration of `--config FILE` (JSON, as `learn` writes `config.json`; validated),
    /// or else the preset named `preset`. Errors name the file or list the presets.
    pub fn from_file_or_preset(config: Option<&std::path::Path>, preset: &str) -> Result<Self, ConfigError> {
        match config {
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|source| ConfigError::Io { path: p.into(), source })?;
                Self::from_json(&text).map_err(|source| ConfigError::File { path: p.into(), source })
            }
            None => Ok(Self::preset(preset)?),
        }
    }

    /// The same with the command line's `--payload KG` and `--torque-limit NM` applied (each
    /// only if given), validated; an error names the flag.
    pub fn with_flags(mut self, payload_kg: Option<f64>, torque_limit_nm: Option<f64>) -> Result<Self, ConfigError> {
        if let Some(kg) = payload_kg {
            self.payload_kg = kg;
            self.validate().map_err(|source| ConfigError::Flag { flag: format!("--payload {kg}"), source })?;
        }
        if let Some(nm) = torque_limit_nm {
            self.constraints.torque_limit = Some(nm);
            self.validate().map_err(|source| ConfigError::Flag { flag: format!("--torque-limit {nm}"), source })?;
        }
        self.validate()?;
        Ok(self)
    }

    /// Reads a config from JSON and validates it.
    pub fn from_json(text: &str) -> Result<Self, InputError> {
        let c: PsmConfig = serde_json::from_str(text).map_err(|e| InputError::OutOfRange {
            name: "config",
            value: f64::NAN,
            message: format!("not a valid PSM config: {e}"),
        })?;
        c.validate()?;
        Ok(c)
    }
}
