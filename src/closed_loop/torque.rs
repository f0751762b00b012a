//! The computed-torque law every policy runs under, and the hold of the other arm.
use crate::error::InputError;
use crate::robot::rnea::rnea_full_and_eq11;
use crate::robot::{Data, Model, Vec7};

/// One step of the computed-torque law.
#[derive(Debug, Clone, Copy)]
pub struct TorqueStep {
    /// Applied motor torques after the clamp [N m].
    pub tau: Vec7,
    /// Full inverse dynamics `M qdd + c(q, qd) + g` [N m].
    pub full: Vec7,
    /// The paper's eq. 11, `M qdd + g` [N m].
    pub no_coriolis: Vec7,
    /// Joints clamped at their motor limit.
    pub clamps: u8,
}

/// The computed-torque law: the torques for desired accelerations `qdd` at (q, qd) by our RNEA
/// (full, or eq. 11 when `coriolis` is false), clamped at the motors' `effort` [N m]. The same
/// law for every policy. Allocates nothing (`tests/no_allocation.rs`). An error when the state or
/// the command is not finite (a run that diverged), naming the vector.
pub fn computed_torque(
    model: &Model,
    data: &mut Data,
    q: &Vec7,
    qd: &Vec7,
    qdd: &Vec7,
    coriolis: bool,
    effort: &[f64],
) -> Result<TorqueStep, InputError> {
    let (mut full, mut no_coriolis) = (Vec7::zeros(), Vec7::zeros());
    rnea_full_and_eq11(
        model,
        data,
        q.as_slice(),
        qd.as_slice(),
        qdd.as_slice(),
        full.as_mut_slice(),
        no_coriolis.as_mut_slice(),
    )?;
    let mut tau = if coriolis { full } else { no_coriolis };
    let mut clamps = 0u8;
    for j in 0..7 {
        if tau[j].abs() > effort[j] {
            tau[j] = tau[j].clamp(-effort[j], effort[j]);
            clamps += 1;
        }
    }
    Ok(TorqueStep { tau, full, no_coriolis, clamps })
}

/// Torques that hold an arm at `home` [rad]: `g_home`, its gravity torques there [N m], plus
/// PD ([`HOLD_GAINS`]). The held arm stays within micro-radians of home, where g barely
/// changes, and with the YuMi's fixed base it does not act on the moving arm; g is computed once.
pub fn hold_torque(g_home: &[f64; 7], q: &[f64; 7], qd: &[f64; 7], home: &[f64; 7]) -> [f64; 7] {
    let (p, d) = HOLD_GAINS;
    std::array::from_fn(|j| g_home[j] + p * (home[j] - q[j]) - d * qd[j])
}

/// Stiffness [1/s^2] and damping [1/s] of the held arm's PD about home.
pub const HOLD_GAINS: (f64, f64) = (100.0, 20.0);
