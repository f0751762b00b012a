//! [`PsmConfig::validate`]: every field in its range, the error naming the field.
use super::{Constraints, Gains, PsmConfig, MAX_ENTRY_S};
use crate::error::InputError;
use crate::robot::Payload;

fn bad(name: &'static str, value: f64, message: &str) -> Result<(), InputError> {
    Err(InputError::OutOfRange { name, value, message: message.into() })
}

impl PsmConfig {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), InputError> {
        self.validate_problem()?;
        self.constraints.validate()?;
        self.validate_entry_and_smoothing()?;
        self.gains.validate()
    }

    /// The problem's size, weights and solver settings, and the payload.
    fn validate_problem(&self) -> Result<(), InputError> {
        if self.cut_points < 2 {
            return bad("cut_points", self.cut_points as f64, "must be at least 2");
        }
        if !(3..=12).contains(&self.degree) {
            return bad("degree", self.degree as f64, "must be from 3 to 12");
        }
        const NAMES: [&str; 6] =
            ["weights.wp[0]", "weights.wp[1]", "weights.wp[2]", "weights.ws[0]", "weights.ws[1]", "weights.ws[2]"];
        for (k, w) in self.weights.wp.iter().chain(&self.weights.ws).enumerate() {
            if !(w.is_finite() && *w >= 0.0) {
                return bad(NAMES[k], *w, "must be finite and >= 0");
            }
        }
        if self.weights.wp.iter().all(|w| *w == 0.0) {
            return bad("weights.wp", 0.0, "at least one PSTF weight must be > 0");
        }
        if self.weights.ws.iter().all(|w| *w == 0.0) {
            return bad("weights.ws", 0.0, "at least one spline weight must be > 0");
        }
        if !(self.theta > 0.0 && self.theta <= 1.0) {
            return bad("theta", self.theta, "must be in (0, 1]");
        }
        if self.alternations == 0 {
            return bad("alternations", 0.0, "must be at least 1");
        }
        if !(self.epsilon > 0.0 && self.epsilon.is_finite()) {
            return bad("epsilon", self.epsilon, "must be > 0");
        }
        if !(0.0..=Payload::MAX_MASS).contains(&self.payload_kg) {
            let message =
                format!("must be a mass from 0 to {} kg (no YuMi motor could hold more at reach)", Payload::MAX_MASS);
            return bad("payload_kg", self.payload_kg, &message);
        }
        if !(self.ridge >= 0.0 && self.tolerance >= 0.0 && self.roughness >= 0.0) {
            return bad("ridge", self.ridge, "ridge and tolerance must be >= 0");
        }
        Ok(())
    }

    /// The entry from rest, the reversal fraction and the demonstration's smoothing.
    fn validate_entry_and_smoothing(&self) -> Result<(), InputError> {
        if let Some(f) = self.entry_torque_change.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return bad("entry_torque_change", f, "must be above 0 (or none)");
        }
        if let Some(f) = self.arrival_torque_change.filter(|f| !(f.is_finite() && *f > 0.0)) {
            return bad("arrival_torque_change", f, "must be above 0 (or none)");
        }
        if let Some(hz) = self.entry_change_hz.filter(|hz| !(hz.is_finite() && *hz > 0.0)) {
            return bad("entry_change_hz", hz, "must be above 0 (or null: the joint angles as they come)");
        }
        if !(self.entry_min_s.is_finite() && self.entry_min_s > 0.0 && self.entry_min_s <= MAX_ENTRY_S) {
            return bad("entry_min_s", self.entry_min_s, "must be above 0 and at most 3 s");
        }
        if !(self.reversal_fraction >= 0.0 && self.reversal_fraction < 1.0) {
            return bad("reversal_fraction", self.reversal_fraction, "must be in [0, 1)");
        }
        if let Some(hz) = self.smoothing_hz {
            if !(hz.is_finite() && hz > 0.0) {
                return bad("smoothing_hz", hz, "must be above 0 (or null: no smoothing)");
            }
        }
        Ok(())
    }
}

impl Constraints {
    /// Checks the margins, the torque limit and the speed floor; the error names the field.
    pub fn validate(&self) -> Result<(), InputError> {
        if !(self.effort_margin >= 0.0 && self.effort_margin < 0.5) {
            return bad("constraints.effort_margin", self.effort_margin, "must be in [0, 0.5)");
        }
        if !(self.torque_margin >= 0.0 && self.torque_margin < 0.5) {
            return bad("constraints.torque_margin", self.torque_margin, "must be in [0, 0.5)");
        }
        if let Some(t) = self.torque_limit {
            if !(t > 0.0 && t.is_finite()) {
                return bad("constraints.torque_limit", t, "must be > 0 N m");
            }
        }
        if let Some(f) = self.speed_floor {
            if !(f.is_finite() && f > 0.0 && f < 1.0) {
                return bad(
                    "constraints.speed_floor",
                    f,
                    "must be above 0 and below 1 (a fraction of the demonstrated speed), or null: no floor",
                );
            }
        }
        if let Some(f) = self.speed_ceiling {
            if !(f.is_finite() && f > 1.0) {
                return bad(
                    "constraints.speed_ceiling",
                    f,
                    "must be above 1 (a multiple of the demonstrated speed), or null: no ceiling",
                );
            }
        }
        Ok(())
    }
}

impl Gains {
    /// Checks every gain (finite, >= 0) and the goal region (below 1); the error names it.
    pub fn validate(&self) -> Result<(), InputError> {
        for (name, v) in [
            ("gains.p", self.p),
            ("gains.d", self.d),
            ("gains.portrait", self.portrait),
            ("gains.b", self.b),
            ("gains.goal_p", self.goal_p),
            ("gains.goal_d", self.goal_d),
            ("gains.goal_region", self.goal_region),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v, "must be finite and >= 0");
            }
        }
        if self.goal_region >= 1.0 {
            return bad("gains.goal_region", self.goal_region, "must be below 1");
        }
        Ok(())
    }
}
