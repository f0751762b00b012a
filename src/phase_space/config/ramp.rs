//! The shape of the entry's ramp: how the policy's phase speed rises from rest onto its first
//! portrait over T_e (`policy::controller::Psm::entry_s`; docs/psm.md, section 8, "Entry").
use serde::{Deserialize, Serialize};

/// The shape of the entry's ramp `sigma(s)`, s = t / T_e (docs/psm.md, section 8, "Entry"):
/// sigma rises from 0 to 1 with sigma' = 0 at both ends, so the commanded acceleration starts at
/// 0 and ends on the portrait's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EntryRamp {
    /// The constant-jerk S-curve: sigma' a triangle (4 s, then 4 (1 - s)), the least peak
    /// |sigma''| (4) of any such ramp, so the least torque change for a given T_e.
    #[default]
    SCurve,
    /// The quintic smoothstep `10 s^3 - 15 s^4 + 6 s^5` (sigma'' also 0 at both ends, peak
    /// |sigma''| 10 / sqrt(3) = 5.77); policies written before the ramp was a choice.
    Quintic,
}

impl EntryRamp {
    /// (sigma, d sigma / ds) at `s`; (1, 0) from s = 1 on.
    pub fn at(self, s: f64) -> (f64, f64) {
        if s >= 1.0 {
            return (1.0, 0.0);
        }
        let s = s.max(0.0);
        match self {
            EntryRamp::SCurve if s <= 0.5 => (2.0 * s * s, 4.0 * s),
            EntryRamp::SCurve => (1.0 - 2.0 * (1.0 - s) * (1.0 - s), 4.0 * (1.0 - s)),
            EntryRamp::Quintic => (s * s * s * (10.0 - 15.0 * s + 6.0 * s * s), 30.0 * s * s * (1.0 - s) * (1.0 - s)),
        }
    }

    /// The ramp of a policy file without the field: the quintic, as it was fitted.
    pub fn written_before() -> EntryRamp {
        EntryRamp::Quintic
    }
}
