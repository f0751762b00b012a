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
//! - `flexion` (alpha): elbow flexion, 0 = straight;
//! - `pronation` (rho): forearm rotation of the hand about the forearm's axis, 0 = neutral (the
//!   thumb, seen along the forearm, points away from the upper arm in the bending plane: up when
//!   the arm hangs with the forearm forward), positive = pronation (the right thumb turns in and
//!   down, as a hand tilts a carton to pour).
//!
//! The hand is a rigid segment in line with the forearm (no wrist flexion): Plug-in-Gait's wrist
//! bar WRA (thumb side) and WRB (little-finger side) `wrist_width / 2` either side of the wrist
//! centre across the hand, FIN `hand_length` from it along the hand ([`HumanArm::hand`]).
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

use crate::demo::{Demonstration, HandMarkers};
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
    /// Milk pouring (synthetic): from rest, bring the carton to a pour pose in front of the body
    /// (forearm forward and a little down, hand in front of the belly), tilt it by 105 deg (forearm pronation), dwell
    /// 1 s while it pours, untilt, return to rest.
    Pour,
}

impl Motion {
    /// All of them.
    pub const ALL: [Motion; 7] = [
        Motion::ShoulderPress,
        Motion::LateralRaise,
        Motion::ForwardRaise,
        Motion::ExternalRotation,
        Motion::InternalRotation,
        Motion::Scaption,
        Motion::Pour,
    ];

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

    /// Key poses [deg]: (plane, elevation, rotation, flexion, pronation) and the time to reach
    /// each from the one before [s] (the first is the start, time 0). A key equal to the one
    /// before is a dwell.
    pub fn keyframes(self) -> Vec<(ArmAngles, f64)> {
        let p = |plane: f64, elevation: f64, rotation: f64, flexion: f64, dt: f64| {
            (ArmAngles { plane, elevation, rotation, flexion, pronation: 0.0 }, dt)
        };
        let tilted = |(a, dt): (ArmAngles, f64), pronation: f64| (ArmAngles { pronation, ..a }, dt);
        match self {
            Motion::ShoulderPress => {
                vec![p(0.0, 80.0, -90.0, 90.0, 0.0), p(0.0, 165.0, -90.0, 15.0, 1.5), p(0.0, 80.0, -90.0, 90.0, 1.5)]
            }
            Motion::LateralRaise => {
                vec![p(0.0, 10.0, 0.0, 8.0, 0.0), p(0.0, 90.0, 0.0, 8.0, 1.5), p(0.0, 10.0, 0.0, 8.0, 1.5)]
            }
            Motion::ForwardRaise => {
                vec![p(90.0, 10.0, 0.0, 8.0, 0.0), p(90.0, 90.0, 0.0, 8.0, 1.5), p(90.0, 10.0, 0.0, 8.0, 1.5)]
            }
            Motion::ExternalRotation => {
                vec![p(0.0, 10.0, 0.0, 90.0, 0.0), p(0.0, 10.0, -60.0, 90.0, 1.2), p(0.0, 10.0, 0.0, 90.0, 1.2)]
            }
            Motion::InternalRotation => {
                vec![p(0.0, 10.0, 0.0, 90.0, 0.0), p(0.0, 10.0, 70.0, 90.0, 1.2), p(0.0, 10.0, 0.0, 90.0, 1.2)]
            }
            Motion::Scaption => {
                vec![p(35.0, 12.0, 0.0, 8.0, 0.0), p(35.0, 94.0, 0.0, 8.0, 1.6), p(35.0, 12.0, 0.0, 8.0, 1.6)]
            }
            // Rest (arm hanging, elbow slightly bent) -> the pour pose close to the body: upper
            // arm 10 deg forward of hanging, elbow at 70 deg (the forearm 20 deg below the
            // horizontal), turned 40 deg in, the hand in front of the belly over a cup on a table
            // -> tilt (pronation 105 deg) -> dwell 1 s -> untilt -> rest.
            Motion::Pour => {
                let (rest, pose) = (p(40.0, 10.0, 0.0, 20.0, 0.0), p(80.0, 10.0, 40.0, 70.0, 1.2));
                vec![
                    rest,
                    pose,
                    tilted(pose, POUR_TILT_DEG).with_dt(0.8),
                    tilted(pose, POUR_TILT_DEG).with_dt(POUR_DWELL_S),
                    pose.with_dt(0.8),
                    rest.with_dt(1.2),
                ]
            }
        }
    }
}

/// The synthetic pour's tilt of the hand [deg] (forearm pronation at the pour pose).
pub const POUR_TILT_DEG: f64 = 105.0;
/// The synthetic pour's dwell at the tilted pour pose [s].
pub const POUR_DWELL_S: f64 = 1.0;

/// A key pose with another transition time.
trait WithDt {
    fn with_dt(self, dt: f64) -> Self;
}

impl WithDt for (ArmAngles, f64) {
    fn with_dt(self, dt: f64) -> Self {
        (self.0, dt)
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
    /// Forearm pronation of the hand, 0 = neutral [deg].
    #[serde(default)]
    pub pronation: f64,
}

impl ArmAngles {
    fn lerp(&self, o: &ArmAngles, s: f64) -> ArmAngles {
        ArmAngles {
            plane: self.plane + (o.plane - self.plane) * s,
            elevation: self.elevation + (o.elevation - self.elevation) * s,
            rotation: self.rotation + (o.rotation - self.rotation) * s,
            flexion: self.flexion + (o.flexion - self.flexion) * s,
            pronation: self.pronation + (o.pronation - self.pronation) * s,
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
    /// Distance between the wrist bar's two markers [m].
    #[serde(default = "default_wrist_width")]
    pub wrist_width: f64,
    /// Wrist centre -> finger marker, along the hand [m].
    #[serde(default = "default_hand_length")]
    pub hand_length: f64,
}

fn default_wrist_width() -> f64 {
    0.06
}

fn default_hand_length() -> f64 {
    0.08
}

impl Default for HumanArm {
    /// A 50th-percentile adult: upper arm 0.30 m, forearm 0.25 m (Winter, table 4.1), shoulder
    /// 0.18 m to the right of and 0.05 m below C7, 100 Hz like the Vicon recordings; a wrist
    /// bar 0.06 m wide and the finger marker 0.08 m down the hand (the back of the hand below the
    /// second knuckle, about 0.4 of a 0.19 m hand: Winter, table 4.1).
    fn default() -> Self {
        HumanArm {
            shoulder: [0.0, -0.18, -0.05],
            upper_arm: 0.30,
            forearm: 0.25,
            rate_hz: 100.0,
            speed: 1.0,
            noise_m: 0.0,
            seed: 0,
            wrist_width: default_wrist_width(),
            hand_length: default_hand_length(),
        }
    }
}

impl HumanArm {
    /// Elbow and wrist positions of the right arm at `a`, in the torso frame [m].
    pub fn pose(&self, a: &ArmAngles) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (s, e, w, _) = self.segments(a);
        (s, e, w)
    }

    /// The hand's markers of the right arm at `a` (WRA, WRB, FIN; module docs), in the torso
    /// frame [m].
    pub fn hand(&self, a: &ArmAngles) -> [Vector3<f64>; 3] {
        let (_, e, w, across) = self.segments(a);
        let long = (w - e).normalize();
        [w + across * (self.wrist_width / 2.0), w - across * (self.wrist_width / 2.0), w + long * self.hand_length]
    }

    /// Shoulder, elbow, wrist [m] and the hand's across axis (unit, little-finger to thumb side).
    fn segments(&self, a: &ArmAngles) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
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
        // Neutral thumb: in the bending plane, orthogonal to the forearm, away from the upper
        // arm; pronation turns it about the forearm, inwards for the right arm (about -f).
        let thumb = p * (a.flexion * rad).cos() - u * (a.flexion * rad).sin();
        let across = axis_angle(&f, -a.pronation * rad) * thumb;
        let e = s + u * self.upper_arm;
        (s, e, e + f * self.forearm, across)
    }

    /// The demonstration of `motion` by `arm` (a left arm is the mirror image of the right).
    pub fn demonstrate(&self, motion: Motion, arm: Arm) -> Result<Demonstration, DemoError> {
        let source = PathBuf::from(format!("synthetic:{}", motion.name()));
        let bad = |message: String| DemoError::Invalid { path: source.clone(), message };
        if !(self.rate_hz > 0.0
            && self.speed > 0.0
            && self.upper_arm > 0.0
            && self.forearm > 0.0
            && self.noise_m >= 0.0
            && self.wrist_width > 0.0
            && self.hand_length > 0.0)
        {
            return Err(bad(format!("rate {} Hz, speed {}, upper arm {} m, forearm {} m, wrist width {} m, hand length {} m, noise {} m: all must be positive (noise may be 0)", self.rate_hz, self.speed, self.upper_arm, self.forearm, self.wrist_width, self.hand_length, self.noise_m)));
        }
        let keys = motion.keyframes();
        let total: f64 = keys.iter().map(|k| k.1).sum::<f64>() / self.speed;
        let frames = (total * self.rate_hz).round() as usize + 1;
        let normal = Normal::new(0.0, self.noise_m.max(1e-300)).expect("finite sigma");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        let mut noise =
            || if self.noise_m > 0.0 { Vector3::from_fn(|_, _| normal.sample(&mut rng)) } else { Vector3::zeros() };
        let (mut t, mut sh, mut el, mut wr) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut hand = HandMarkers { radial: Vec::new(), ulnar: Vec::new(), finger: Vec::new() };
        for l in 0..frames {
            let time = l as f64 / self.rate_hz;
            let a = angles_at(&keys, time * self.speed);
            let (s, e, w) = self.pose(&a);
            let [radial, ulnar, finger] = self.hand(&a);
            t.push(time);
            sh.push(s + noise());
            el.push(e + noise());
            wr.push(w + noise());
            hand.radial.push(radial + noise());
            hand.ulnar.push(ulnar + noise());
            hand.finger.push(finger + noise());
        }
        let mut d = Demonstration::new(source, Arm::Right, "torso", t, sh, el, wr)?.with_hand(hand)?;
        d.synthetic = true;
        d.format = "synthetic".into();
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
