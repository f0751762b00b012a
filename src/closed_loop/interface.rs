//! Between the controller and the robot: how often the controller runs, how late its torque
//! arrives, and what it reads ([`Interface`]). The ideal interface reads MuJoCo's exact state and
//! applies each torque at the step it was computed for; a real one (ABB's EGM: 4 ms) samples the
//! encoders every period, estimates the velocity from them as a drive does, and its torque is
//! held (zero-order hold) and arrives a period late. [`Sensor`] is the encoders and the velocity
//! estimate at run time.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::robot::Vec7;

/// MuJoCo's step [s], the finest control period.
pub const SIM_STEP_S: f64 = 0.001;
/// The longest delay an interface may have [control periods].
pub const MAX_DELAY_PERIODS: usize = 4;

/// Joint encoders.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encoder {
    /// Resolution of a joint reading [rad]: readings are multiples of it.
    pub resolution_rad: f64,
    /// Standard deviation of the reading's noise before quantisation [rad] (Gaussian).
    pub noise_rad: f64,
    /// Cut-off of the first-order low-pass on the velocity estimated by differences of the
    /// readings [Hz].
    pub velocity_cutoff_hz: f64,
}

/// The controller's cycle and what it reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interface {
    /// The control period in MuJoCo steps (1: every step).
    pub period_steps: usize,
    /// Periods between a measurement and its torque reaching the motors.
    pub delay_periods: usize,
    /// The encoders; none: MuJoCo's exact state.
    pub encoder: Option<Encoder>,
    /// Seed of the encoders' noise.
    pub noise_seed: u64,
}

impl Interface {
    /// The ideal interface: exact state, every 1 ms step, no delay.
    pub fn ideal() -> Interface {
        Interface { period_steps: 1, delay_periods: 0, encoder: None, noise_seed: 0 }
    }

    /// The control period [s].
    pub fn period_s(&self) -> f64 {
        self.period_steps as f64 * SIM_STEP_S
    }

    /// Checks the period (1-50 of MuJoCo's 1 ms steps), the delay (at most
    /// [`MAX_DELAY_PERIODS`]) and the encoders (resolution and noise >= 0, cut-off
    /// > 0 and below the sampling's Nyquist rate).
    pub fn validate(&self) -> Result<(), InputError> {
        let bad =
            |name: &'static str, value: f64, message: String| Err(InputError::OutOfRange { name, value, message });
        if !(1..=50).contains(&self.period_steps) {
            return bad("period_steps", self.period_steps as f64, "from 1 to 50 MuJoCo steps of 1 ms".into());
        }
        if self.delay_periods > MAX_DELAY_PERIODS {
            return bad(
                "delay_periods",
                self.delay_periods as f64,
                format!("at most {} control periods", MAX_DELAY_PERIODS),
            );
        }
        if let Some(e) = self.encoder {
            if !(e.resolution_rad.is_finite()
                && e.resolution_rad >= 0.0
                && e.noise_rad.is_finite()
                && e.noise_rad >= 0.0)
            {
                return bad(
                    "encoder",
                    e.resolution_rad.min(e.noise_rad),
                    "resolution and noise finite and >= 0 [rad]".into(),
                );
            }
            let nyquist = 0.5 / self.period_s();
            if !(e.velocity_cutoff_hz > 0.0 && e.velocity_cutoff_hz < nyquist) {
                return bad(
                    "encoder.velocity_cutoff_hz",
                    e.velocity_cutoff_hz,
                    format!("> 0 and below the sampling's Nyquist rate, {nyquist} Hz"),
                );
            }
        }
        Ok(())
    }
}

/// The encoders at run time: readings of the true angles (noise, then quantisation) and the
/// velocity a drive estimates from them (backward difference over the period, low-passed).
/// Without encoders the exact state passes through. Allocates nothing.
pub struct Sensor {
    encoder: Option<Encoder>,
    period_s: f64,
    rng: ChaCha8Rng,
    last: Option<Vec7>,
    velocity: Vec7,
}

impl Sensor {
    /// The sensor of `interface`, for a run that starts at velocity `qd0` [rad/s] (known: the
    /// robot starts from a commanded rest).
    pub fn new(interface: &Interface, qd0: &Vec7) -> Sensor {
        Sensor {
            encoder: interface.encoder,
            period_s: interface.period_s(),
            rng: ChaCha8Rng::seed_from_u64(interface.noise_seed),
            last: None,
            velocity: *qd0,
        }
    }

    /// What the controller reads at a control instant, from the true (q, qd): (q, qd) measured.
    pub fn read(&mut self, q: &Vec7, qd: &Vec7) -> (Vec7, Vec7) {
        let Some(e) = self.encoder else { return (*q, *qd) };
        let noise = Normal::new(0.0, e.noise_rad).expect("noise checked >= 0");
        let reading = q.map(|x| {
            let noisy = x + if e.noise_rad > 0.0 { noise.sample(&mut self.rng) } else { 0.0 };
            if e.resolution_rad > 0.0 {
                (noisy / e.resolution_rad).round() * e.resolution_rad
            } else {
                noisy
            }
        });
        if let Some(last) = self.last {
            let raw = (reading - last) / self.period_s;
            let tau = 1.0 / (2.0 * std::f64::consts::PI * e.velocity_cutoff_hz);
            let alpha = self.period_s / (self.period_s + tau);
            self.velocity += (raw - self.velocity) * alpha;
        }
        self.last = Some(reading);
        (reading, self.velocity)
    }
}
