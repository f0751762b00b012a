//! Synthetic demonstrations from a parametric human arm, for the motions the paper names that no
//! public recording has: its six exercises and milk pouring. Milk pouring is **synthetic**
//! wherever it appears (the paper's own tea-making recordings are not public).
//!
//! The arm (right arm; a left one is its mirror image): shoulder at `shoulder` in the torso frame
//! (x forward, y left, z up); upper arm of length `upper_arm`, forearm `forearm`. Four angles:
//! - `plane` (phi): azimuth of the elevation plane, 0 = frontal plane (abduction, arm out to the
//!   side), 90 deg = sagittal (forward flexion);
//! - `elevation` (theta): angle of the upper arm from hanging straight down;
//! - `rotation` (psi): humeral axial rotation, 0 = the bent forearm points forward when the arm
//!   hangs, positive = internal (forearm towards the body);
//! - `flexion` (alpha): elbow flexion, 0 = straight.
//!
//! A motion is a list of key poses held by minimum-jerk transitions in those angles (Flash and
//! Hogan 1985: s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5), sampled at `rate_hz`, with optional
//! Gaussian marker noise (seeded).
use std::f64::consts::PI;
use std::path::PathBuf;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::demo::Demonstration;
use crate::error::DemoError;
use crate::robot::model::Arm;
use crate::robot::spatial::axis_angle;

/// The motions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    /// Shoulder press: hands from shoulder height to overhead and back.
    ShoulderPress,
    /// Lateral raise: straight arm raised sideways (frontal plane) to shoulder height.
    LateralRaise,
    /// Forward raise: straight arm raised forwards (sagittal plane) to shoulder height.
    ForwardRaise,
    /// External rotation: elbow at the side bent 90 deg, forearm swung outwards.
    ExternalRotation,
    /// Internal rotation: elbow at the side bent 90 deg, forearm swung across the body.
    InternalRotation,
    /// Scaption: straight arm raised in the scapular plane (35 deg in front of the frontal
    /// plane) to shoulder height.
    Scaption,
    /// Milk pouring (synthetic): reach to a carton, lift, tilt to pour into a cup, put it down.
    Pour,
}

impl Motion {
    /// All of them.
    pub const ALL: [Motion; 7] = [Motion::ShoulderPress, Motion::LateralRaise, Motion::ForwardRaise, Motion::ExternalRotation, Motion::InternalRotation, Motion::Scaption, Motion::Pour];

    /// The motion called `name` (as [`Motion::name`] spells it), if any.
    pub fn from_name(name: &str) -> Option<Motion> {
        Motion::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The name used in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Motion::ShoulderPress => "shoulder-press",
            Motion::LateralRaise => "lateral-raise",
            Motion::ForwardRaise => "forward-raise",
            Motion::ExternalRotation => "external-rotation",
            Motion::InternalRotation => "internal-rotation",
            Motion::Scaption => "scaption",
            Motion::Pour => "pour",
        }
    }

    /// Key poses [deg]: (plane, elevation, rotation, flexion) and the time to reach each from
    /// the one before [s] (the first is the start, time 0).
    pub fn keyframes(self) -> Vec<(ArmAngles, f64)> {
        let p = |plane: f64, elevation: f64, rotation: f64, flexion: f64, dt: f64| (ArmAngles { plane, elevation, rotation, flexion }, dt);
        match self {
            Motion::ShoulderPress => vec![p(0.0, 80.0, -90.0, 90.0, 0.0), p(0.0, 165.0, -90.0, 15.0, 1.5), p(0.0, 80.0, -90.0, 90.0, 1.5)],
            Motion::LateralRaise => vec![p(0.0, 10.0, 0.0, 8.0, 0.0), p(0.0, 90.0, 0.0, 8.0, 1.5), p(0.0, 10.0, 0.0, 8.0, 1.5)],
            Motion::ForwardRaise => vec![p(90.0, 10.0, 0.0, 8.0, 0.0), p(90.0, 90.0, 0.0, 8.0, 1.5), p(90.0, 10.0, 0.0, 8.0, 1.5)],
            Motion::ExternalRotation => vec![p(0.0, 10.0, 0.0, 90.0, 0.0), p(0.0, 10.0, -60.0, 90.0, 1.2), p(0.0, 10.0, 0.0, 90.0, 1.2)],
            Motion::InternalRotation => vec![p(0.0, 10.0, 0.0, 90.0, 0.0), p(0.0, 10.0, 70.0, 90.0, 1.2), p(0.0, 10.0, 0.0, 90.0, 1.2)],
            Motion::Scaption => vec![p(35.0, 12.0, 0.0, 8.0, 0.0), p(35.0, 94.0, 0.0, 8.0, 1.6), p(35.0, 12.0, 0.0, 8.0, 1.6)],
            // Rest -> reach down-forward to the carton -> lift it -> carry it across towards the
            // cup (in front of the body) -> tilt: raise the elbow out, as people do to pour ->
            // untilt -> carry back -> put it down -> rest.
            Motion::Pour => vec![
                p(60.0, 12.0, 0.0, 20.0, 0.0),
                p(70.0, 35.0, 10.0, 55.0, 1.0),
                p(70.0, 45.0, 10.0, 85.0, 0.8),
                p(95.0, 50.0, 30.0, 90.0, 1.0),
                p(80.0, 70.0, 45.0, 95.0, 0.8),
                p(95.0, 50.0, 30.0, 90.0, 0.8),
                p(70.0, 45.0, 10.0, 85.0, 1.0),
                p(70.0, 35.0, 10.0, 55.0, 0.8),
                p(60.0, 12.0, 0.0, 20.0, 1.0),
            ],
        }
    }
}

impl std::fmt::Display for Motion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The four angles of the human arm model [deg] (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArmAngles {
    /// Azimuth of the elevation plane [deg].
    pub plane: f64,
    /// Elevation from hanging [deg].
    pub elevation: f64,
    /// Humeral rotation, positive internal [deg].
    pub rotation: f64,
    /// Elbow flexion [deg].
    pub flexion: f64,
}

impl ArmAngles {
    fn lerp(&self, o: &ArmAngles, s: f64) -> ArmAngles {
        ArmAngles {
            plane: self.plane + (o.plane - self.plane) * s,
            elevation: self.elevation + (o.elevation - self.elevation) * s,
            rotation: self.rotation + (o.rotation - self.rotation) * s,
            flexion: self.flexion + (o.flexion - self.flexion) * s,
        }
    }
}

/// The parametric arm and the sampling.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HumanArm {
    /// Shoulder (glenohumeral centre) in the torso frame [m], right arm.
    pub shoulder: [f64; 3],
    /// Shoulder -> elbow [m].
    pub upper_arm: f64,
    /// Elbow -> wrist [m].
    pub forearm: f64,
    /// Sampling rate [Hz].
    pub rate_hz: f64,
    /// Time scale: every transition takes `speed`^-1 times its listed time.
    pub speed: f64,
    /// Standard deviation of the Gaussian noise added to each marker coordinate [m]; 0 for none.
    pub noise_m: f64,
    /// Seed of that noise.
    pub seed: u64,
}

impl Default for HumanArm {
    /// A 50th-percentile adult: upper arm 0.30 m, forearm 0.25 m (Winter, table 4.1), shoulder
    /// 0.18 m to the right of and 0.05 m below C7, 100 Hz like the Vicon recordings.
    fn default() -> Self {
        HumanArm { shoulder: [0.0, -0.18, -0.05], upper_arm: 0.30, forearm: 0.25, rate_hz: 100.0, speed: 1.0, noise_m: 0.0, seed: 0 }
    }
}

impl HumanArm {
    /// Elbow and wrist positions of the right arm at `a`, in the torso frame [m].
    pub fn pose(&self, a: &ArmAngles) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let rad = PI / 180.0;
        let s = Vector3::from(self.shoulder);
        let down = -Vector3::z();
        // Horizontal direction of the elevation plane: -y (out to the right) at 0, +x at 90 deg.
        let h = Vector3::new((a.plane * rad).sin(), -(a.plane * rad).cos(), 0.0);
        let elevate = axis_angle(&down.cross(&h).normalize(), a.elevation * rad);
        // Rest frame of the upper arm: along -z, forearm bends towards +x.
        let roll = axis_angle(&down, -a.rotation * rad);
        let u = elevate * down;
        let p = elevate * (roll * Vector3::x());
        let f = u * (a.flexion * rad).cos() + p * (a.flexion * rad).sin();
        let e = s + u * self.upper_arm;
        (s, e, e + f * self.forearm)
    }

    /// The demonstration of `motion` by `arm` (a left arm is the mirror image of the right).
    pub fn demonstrate(&self, motion: Motion, arm: Arm) -> Result<Demonstration, DemoError> {
        let source = PathBuf::from(format!("synthetic:{}", motion.name()));
        let bad = |message: String| DemoError::Invalid { path: source.clone(), message };
        if !(self.rate_hz > 0.0 && self.speed > 0.0 && self.upper_arm > 0.0 && self.forearm > 0.0 && self.noise_m >= 0.0) {
            return Err(bad(format!("rate {} Hz, speed {}, upper arm {} m, forearm {} m, noise {} m: all must be positive (noise may be 0)", self.rate_hz, self.speed, self.upper_arm, self.forearm, self.noise_m)));
        }
        let keys = motion.keyframes();
        let total: f64 = keys.iter().map(|k| k.1).sum::<f64>() / self.speed;
        let frames = (total * self.rate_hz).round() as usize + 1;
        let normal = Normal::new(0.0, self.noise_m.max(1e-300)).expect("finite sigma");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        let mut noise = || if self.noise_m > 0.0 { Vector3::from_fn(|_, _| normal.sample(&mut rng)) } else { Vector3::zeros() };
        let (mut t, mut sh, mut el, mut wr) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for l in 0..frames {
            let time = l as f64 / self.rate_hz;
            let a = angles_at(&keys, time * self.speed);
            let (s, e, w) = self.pose(&a);
            t.push(time);
            sh.push(s + noise());
            el.push(e + noise());
            wr.push(w + noise());
        }
        let mut d = Demonstration::new(source, Arm::Right, "torso", t, sh, el, wr)?;
        d.synthetic = true;
        Ok(if arm == Arm::Left { d.mirrored() } else { d })
    }
}

/// Minimum-jerk profile on [0, 1].
pub fn min_jerk(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)
}

fn angles_at(keys: &[(ArmAngles, f64)], time: f64) -> ArmAngles {
    let mut start = 0.0;
    for w in keys.windows(2) {
        let dt = w[1].1;
        if time <= start + dt {
            return w[0].0.lerp(&w[1].0, min_jerk((time - start) / dt));
        }
        start += dt;
    }
    keys[keys.len() - 1].0
}
