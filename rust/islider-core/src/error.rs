//! One error type for the whole core. Every rule of MODEL.md section 3 has a
//! [`Rule`] with a stable numeric code (the `status` column of a batch).

use std::fmt;

/// A feasibility or validity rule a design (or an option) can break.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Rule {
    /// A value is NaN or infinite.
    NotFinite = 1,
    /// A length (or the gear ratio, La, Ra, dt, t_end) must be > 0.
    NotPositive = 2,
    /// A mass, inertia, stiffness, friction or damping must be >= 0.
    Negative = 3,
    /// d >= L: the slider never reaches the right stop.
    RightStopUnreached = 4,
    /// L >= 2 l1 + d: the slider is always pressed on the right stop.
    RightStopAlwaysHeld = 5,
    /// e >= L: the slider is always pressed on the left stop.
    LeftStopAlwaysHeld = 6,
    /// L >= 2 l1 + e: the slider never reaches the left stop.
    LeftStopUnreached = 7,
    /// e >= d: the stops are not ordered.
    StopsNotOrdered = 8,
    /// d <= l2 + l3: the cylinder would reach zero length.
    CylinderCollapses = 9,
    /// L <= l1: the conventional mechanism cannot turn a full revolution.
    CrankTooLong = 10,
    /// The reduced mass is not positive.
    ReducedMassNotPositive = 11,
    /// An option has an unknown value or a drive is incompletely specified.
    BadOption = 12,
    /// The integration broke down (too many stage changes in one step).
    IntegrationFailed = 13,
    /// The run was interrupted (Ctrl-C) before this design was computed.
    Interrupted = 14,
}

impl Rule {
    /// The numeric code used as `status` in batch results (0 = ok).
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// An invalid parameter: which one, its value, and the rule it breaks.
#[derive(Clone, Debug, PartialEq)]
pub struct Error {
    /// The parameter name as the user spells it (`d`, `l1`, `dt`, ...).
    pub param: String,
    /// The rule broken.
    pub rule: Rule,
    /// A sentence that names the parameter, its value and the rule.
    pub message: String,
}

impl Error {
    pub fn new(param: &str, rule: Rule, message: String) -> Self {
        Error {
            param: param.to_string(),
            rule,
            message,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;
