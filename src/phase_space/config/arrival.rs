//! The shape of the last segment's PSTF, the approach to the final goal (`policy::pstf`;
//! docs/psm.md, section 3, "Arrival shape").
use serde::{Deserialize, Serialize};

/// How the last sub-movement's last segment approaches its goal (x = q'_1 -> 0 from P_L < 0)
/// where the arrival is on (`Constraints::arrival`, the row c_L = 0): both then arrive with no
/// acceleration left.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ArrivalShape {
    /// `qdd'_1 = k x`: eq. 3's form; the phase speed falls as |x| (an exponential approach), and
    /// the jerk `k qd'_1` is largest where the segment starts, `qd'^3 / P_L^2` (epsilon aside).
    Linear,
    /// `qdd'_1 = k (x / P_L)^(1/3)`: the end of a minimum-jerk stop, whose speed falls as
    /// |x|^(2/3), reaching the goal in finite time; its jerk is constant near the goal, and for the
    /// same speed at P_L it is `qd'^3 / (4.5 P_L^2)` where the segment starts (docs/psm.md).
    #[default]
    MinimumJerk,
}

impl ArrivalShape {
    /// The shape of a policy file without the field: the linear one, as it was fitted.
    pub fn written_before() -> ArrivalShape {
        ArrivalShape::Linear
    }
}
