//! The shapes of a sub-movement's end segments' PSTFs (`policy::pstf`; docs/psm.md, section 3):
//! the last one's, the approach to the final goal ("Arrival shape"), and the first one's, the
//! departure from its start ("Departure shape").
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

/// How a sub-movement's first segment leaves its start (x = q'_1 from P'_1 towards P'_2) where
/// the departure is on (`Constraints::departure`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepartureShape {
    /// `qdd'_1 = k x + c`: eq. 3's form.
    #[default]
    Linear,
    /// `qdd'_1 = k ((x - P'_1) / (P'_2 - P'_1))^(1/3) + c`: the start of a minimum-jerk motion,
    /// whose acceleration rises from c as the cube root of the distance travelled.
    MinimumJerk,
}

/// The shapes of a sub-movement's first and last segments (`policy::pstf::basis_on`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Shapes {
    /// The first segment's.
    pub departure: DepartureShape,
    /// The last segment's.
    pub arrival: ArrivalShape,
}
