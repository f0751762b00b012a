//! A plant the controller does not know: what MuJoCo's YuMi has that the controller's model (the
//! URDF's) lacks, as a distribution ([`Plant`], named or read from JSON) and as one seeded draw of
//! it ([`Draw`]). A draw changes MuJoCo only (joint friction, damping, armature, link masses and
//! centres of mass, the payload's centre of mass, the motors' limits) and the interface between
//! controller and robot ([`Interface`]: the control period, its delay, the encoders); the
//! controller keeps the URDF's model with the payload it believes. Every figure of the named
//! plants, with its source or the assumption it is: docs/plants.md.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::interface::{Encoder, Interface, SIM_STEP_S};
use crate::error::{ConfigError, InputError};

/// A plant as a distribution of draws. Every field defaults to the ideal plant's (a JSON file
/// names only what it changes). Joint arrays are in kinematic order (joint_1, 2, 7, 3, 4, 5, 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Plant {
    /// Its name (in the results' rows).
    pub name: String,
    /// Viscous damping added to each joint [N m s/rad].
    pub damping_nms: [f64; 7],
    /// Coulomb friction (MuJoCo's `frictionloss`) of each joint [N m].
    pub frictionloss_nm: [f64; 7],
    /// Rotor armature added to each joint [kg m^2].
    pub armature_kgm2: [f64; 7],
    /// Relative spread of the three above: each draw scales each joint's by a factor uniform in
    /// [1 - s, 1 + s], s in [0, 1).
    pub joint_spread: f64,
    /// Relative spread of each link's mass (and of its inertia, by the same factor): uniform in
    /// [1 - s, 1 + s], s in [0, 1).
    pub mass_spread: f64,
    /// Largest shift of each link's centre of mass along each of its axes [m] (uniform).
    pub com_shift_m: f64,
    /// The payload the controller believes, as a fraction of the true one (1: it knows it; 0: it
    /// does not know there is one); `--payload-belief KG` gives it in kilograms instead.
    pub payload_belief: f64,
    /// The true payload's centre of mass, from where the controller believes it [m] (payload
    /// body frame).
    pub payload_com_shift_m: [f64; 3],
    /// The motors' limits in the plant (MuJoCo's `forcerange`) as a fraction of the efforts the
    /// controller clamps at.
    pub motor_limit: f64,
    /// The control period [s]: a multiple of MuJoCo's 1 ms step; the torque is held in between.
    pub control_period_s: f64,
    /// Control periods between a measurement and the torque computed from it reaching the motors.
    pub delay_periods: usize,
    /// The joint encoders; none: the controller reads MuJoCo's exact state.
    pub encoder: Option<Encoder>,
}

impl Default for Plant {
    fn default() -> Self {
        Plant::ideal()
    }
}

impl Plant {
    /// The ideal plant: the controller's model exactly, its state read exactly, torque at every
    /// 1 ms step.
    pub fn ideal() -> Plant {
        Plant {
            name: "ideal".into(),
            damping_nms: [0.0; 7],
            frictionloss_nm: [0.0; 7],
            armature_kgm2: [0.0; 7],
            joint_spread: 0.0,
            mass_spread: 0.0,
            com_shift_m: 0.0,
            payload_belief: 1.0,
            payload_com_shift_m: [0.0; 3],
            motor_limit: 1.0,
            control_period_s: SIM_STEP_S,
            delay_periods: 0,
            encoder: None,
        }
    }

    /// The YuMi as we expect it (docs/plants.md gives each figure's source or assumption):
    /// strain-wave gear friction 2% of each joint's effort and viscous damping 1% of it per rad/s,
    /// both +-50% per draw; reflected rotor inertia; link masses +-20%, centres of mass +-1 cm;
    /// EGM's 4 ms period with one period of delay; encoders with noise.
    pub fn yumi() -> Plant {
        Plant {
            name: "yumi".into(),
            damping_nms: YUMI_EFFORT_NM.map(|e| DAMPING_PER_EFFORT * e),
            frictionloss_nm: YUMI_EFFORT_NM.map(|e| FRICTION_PER_EFFORT * e),
            armature_kgm2: [0.01, 0.01, 0.01, 0.01, 0.005, 0.005, 0.005],
            joint_spread: 0.5,
            mass_spread: 0.2,
            com_shift_m: 0.01,
            control_period_s: 0.004,
            delay_periods: 1,
            encoder: Some(Encoder { resolution_rad: 1e-5, noise_rad: 2e-5, velocity_cutoff_hz: 100.0 }),
            ..Plant::ideal()
        }
    }

    /// The ideal plant with a payload the controller does not know (it believes there is none).
    pub fn payload_unknown() -> Plant {
        Plant { name: "payload-unknown".into(), payload_belief: 0.0, ..Plant::ideal() }
    }

    /// The named plants.
    pub const NAMES: [&'static str; 3] = ["ideal", "yumi", "payload-unknown"];

    /// The plant called `name` ([`Plant::NAMES`]); an unknown name is an error listing them.
    pub fn named(name: &str) -> Result<Plant, InputError> {
        match name {
            "ideal" => Ok(Plant::ideal()),
            "yumi" => Ok(Plant::yumi()),
            "payload-unknown" => Ok(Plant::payload_unknown()),
            _ => Err(InputError::UnknownChoice {
                what: "plant",
                name: name.into(),
                valid: format!("{}, or a FILE.json", Plant::NAMES.join(", ")),
            }),
        }
    }

    /// A plant from its JSON text (the fields of [`Plant`]; those left out are the ideal plant's),
    /// checked.
    pub fn from_json(text: &str) -> Result<Plant, InputError> {
        let plant: Plant = serde_json::from_str(text).map_err(|e| InputError::OutOfRange {
            name: "plant",
            value: f64::NAN,
            message: format!("not a valid plant (docs/plants.md lists the fields): {e}"),
        })?;
        plant.validate()?;
        Ok(plant)
    }

    /// `--plant`'s value: a name of [`Plant::NAMES`] or a JSON file (ending in `.json`). Errors
    /// name the file.
    pub fn from_name_or_file(arg: &str) -> Result<Plant, ConfigError> {
        if !arg.ends_with(".json") {
            return Ok(Plant::named(arg)?);
        }
        let path = std::path::Path::new(arg);
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io { path: path.into(), source })?;
        Plant::from_json(&text).map_err(|source| ConfigError::File { path: path.into(), source })
    }

    /// Whether every draw is the same (no spread, no noise): one draw says all.
    pub fn is_deterministic(&self) -> bool {
        self.joint_spread == 0.0
            && self.mass_spread == 0.0
            && self.com_shift_m == 0.0
            && self.encoder.is_none_or(|e| e.noise_rad == 0.0)
    }

    /// Checks every figure; an error names the field and the rule.
    pub fn validate(&self) -> Result<(), InputError> {
        let bad = |name: &'static str, value: f64, message: &str| {
            Err(InputError::OutOfRange { name, value, message: message.into() })
        };
        for (name, v) in [
            ("damping_nms", &self.damping_nms),
            ("frictionloss_nm", &self.frictionloss_nm),
            ("armature_kgm2", &self.armature_kgm2),
        ] {
            if let Some(&x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
                return bad(name, x, "every joint's value must be finite and >= 0");
            }
        }
        for (name, s) in [("joint_spread", self.joint_spread), ("mass_spread", self.mass_spread)] {
            if !(0.0..1.0).contains(&s) {
                return bad(name, s, "a relative spread in [0, 1) (a factor 1 - s must stay > 0)");
            }
        }
        if !(self.com_shift_m.is_finite() && (0.0..=0.1).contains(&self.com_shift_m)) {
            return bad("com_shift_m", self.com_shift_m, "from 0 to 0.1 m");
        }
        if !(self.payload_belief.is_finite() && (0.0..=10.0).contains(&self.payload_belief)) {
            return bad("payload_belief", self.payload_belief, "a fraction of the true payload from 0 to 10");
        }
        if let Some(&x) = self.payload_com_shift_m.iter().find(|x| !(x.is_finite() && x.abs() <= 0.2)) {
            return bad("payload_com_shift_m", x, "each axis within 0.2 m");
        }
        if !(self.motor_limit.is_finite() && self.motor_limit > 0.0 && self.motor_limit <= 2.0) {
            return bad("motor_limit", self.motor_limit, "a fraction of the efforts in (0, 2]");
        }
        let steps = self.control_period_s / SIM_STEP_S;
        if !(steps.is_finite() && (1.0..=50.0).contains(&steps) && (steps - steps.round()).abs() < 1e-9) {
            return bad("control_period_s", self.control_period_s, "a whole number of 1 ms steps from 0.001 to 0.05 s");
        }
        self.interface(0).validate()
    }

    /// The interface of draw `seed` (its period in MuJoCo steps, its delay, its encoders).
    fn interface(&self, seed: u64) -> Interface {
        Interface {
            period_steps: (self.control_period_s / SIM_STEP_S).round() as usize,
            delay_periods: self.delay_periods,
            encoder: self.encoder,
            noise_seed: seed,
        }
    }

    /// Draw `trial` of the plant under `seed`: the same (seed, trial) gives the same draw.
    pub fn draw(&self, seed: u64, trial: usize) -> Draw {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(trial as u64);
        let mut factor = |s: f64| if s == 0.0 { 1.0 } else { rng.gen_range(1.0 - s..=1.0 + s) };
        let mut joints = |v: &[f64; 7]| std::array::from_fn(|j| v[j] * factor(self.joint_spread));
        let (damping_nms, frictionloss_nm, armature_kgm2) =
            (joints(&self.damping_nms), joints(&self.frictionloss_nm), joints(&self.armature_kgm2));
        let mass_factor = std::array::from_fn(|_| factor(self.mass_spread));
        let c = self.com_shift_m;
        let com_shift_m =
            std::array::from_fn(|_| std::array::from_fn(|_| if c == 0.0 { 0.0 } else { rng.gen_range(-c..=c) }));
        Draw {
            plant: self.name.clone(),
            trial,
            damping_nms,
            frictionloss_nm,
            armature_kgm2,
            mass_factor,
            com_shift_m,
            payload_belief: self.payload_belief,
            payload_com_shift_m: self.payload_com_shift_m,
            motor_limit: self.motor_limit,
            interface: self.interface(rng.gen()),
        }
    }
}

/// One plant drawn: concrete values for MuJoCo and the interface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Draw {
    /// The plant's name.
    pub plant: String,
    /// Which draw.
    pub trial: usize,
    /// Viscous damping added per joint [N m s/rad].
    pub damping_nms: [f64; 7],
    /// Coulomb friction per joint [N m].
    pub frictionloss_nm: [f64; 7],
    /// Armature added per joint [kg m^2].
    pub armature_kgm2: [f64; 7],
    /// Each link's mass and inertia factor.
    pub mass_factor: [f64; 7],
    /// Each link's centre-of-mass shift [m] (link frame).
    pub com_shift_m: [[f64; 3]; 7],
    /// The believed payload as a fraction of the true one.
    pub payload_belief: f64,
    /// The true payload's centre of mass from the believed one [m].
    pub payload_com_shift_m: [f64; 3],
    /// The plant's motor limits / the controller's efforts.
    pub motor_limit: f64,
    /// The control period, delay and encoders.
    pub interface: Interface,
}

/// A joint's Coulomb friction in the `yumi` plant per N m of its effort (assumption: docs/plants.md).
pub const FRICTION_PER_EFFORT: f64 = 0.02;
/// A joint's viscous damping in the `yumi` plant per N m of its effort [s/rad] (assumption).
pub const DAMPING_PER_EFFORT: f64 = 0.01;
/// The right arm's efforts in models/yumi/yumi.urdf [N m], kinematic order (a test reads the
/// URDF): the scale of the `yumi` plant's joint effects.
pub const YUMI_EFFORT_NM: [f64; 7] = [45.5, 47.0, 21.0, 17.0, 3.5, 2.5, 1.0];
