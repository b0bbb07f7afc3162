//! One error type for the whole core, and the table of rules: every rule a
//! design or an option can break has a stable numeric code (the `status`
//! column of a batch), a name, the condition it requires (as the
//! comparison `lhs op rhs`, in the parameters' names) and a sentence saying
//! what breaking it means (docs/model.md §3).

use std::fmt;

macro_rules! rule_table {
    ($( $(#[$doc:meta])* $variant:ident = $code:literal, $name:literal, ($lhs:literal, $op:literal, $rhs:literal), $text:literal, $fix:literal; )*) => {
        /// A feasibility or validity rule a design (or an option) can break.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(i32)]
        pub enum Rule {
            $( $(#[$doc])* $variant = $code, )*
        }

        /// Every rule, in code order.
        pub const RULES: &[Rule] = &[ $( Rule::$variant, )* ];

        impl Rule {
            /// The rule's name (snake case, stable).
            pub fn name(self) -> &'static str {
                match self { $( Rule::$variant => $name, )* }
            }
            /// The condition the rule requires, in the parameters' names
            /// (`d < l2+l3+ls`).
            pub fn condition(self) -> &'static str {
                match self { $( Rule::$variant => concat!($lhs, " ", $op, " ", $rhs), )* }
            }
            /// The condition as (lhs, op, rhs): `("d", "<", "l2+l3+ls")`; op is
            /// `is` for a rule that is no comparison.
            pub fn comparison(self) -> (&'static str, &'static str, &'static str) {
                match self { $( Rule::$variant => ($lhs, $op, $rhs), )* }
            }
            /// What breaking the rule means, in words.
            pub fn text(self) -> &'static str {
                match self { $( Rule::$variant => $text, )* }
            }
            /// What to change so that the rule holds, in words (the fix a
            /// study or the explorer names when its designs break it).
            pub fn fix(self) -> &'static str {
                match self { $( Rule::$variant => $fix, )* }
            }
            /// The rule with this status code, if any.
            pub fn from_code(code: i32) -> Option<Rule> {
                match code { $( $code => Some(Rule::$variant), )* _ => None }
            }
        }
    };
}

rule_table! {
    /// A value is NaN or infinite.
    NotFinite = 1, "not_finite", ("value", "is", "finite"), "a value is NaN or infinite", "give finite numbers";
    /// A length, the gear ratio, La, Ra, vt, dt or t_end must be > 0.
    NotPositive = 2, "not_positive", ("value", ">", "0"), "a length, the gear ratio, a resistance, an inductance, the armature voltage or a time must be positive", "give a value > 0";
    /// A mass, inertia, stiffness, friction or damping must be >= 0.
    Negative = 3, "negative", ("value", ">=", "0"), "a mass, inertia, stiffness, friction or damping must not be negative", "give a value >= 0";
    /// d >= L: the slider never reaches the right stop.
    RightStopUnreached = 4, "right_stop_unreached", ("d", "<", "l2+l3+ls"), "the slider never reaches the right stop", "lower d below l2+l3+ls (or lengthen l2, l3 or ls)";
    /// L >= 2 l1 + d: the slider is always pressed on the right stop.
    RightStopAlwaysHeld = 5, "right_stop_always_held", ("d", ">", "l2+l3+ls-2*l1"), "the slider never leaves the right stop", "raise d above l2+l3+ls-2*l1 (or lengthen the crank l1)";
    /// e >= L: the slider is always pressed on the left stop.
    LeftStopAlwaysHeld = 6, "left_stop_always_held", ("e", "<", "l2+l3+ls"), "the slider never leaves the left stop", "lower e below l2+l3+ls (or lengthen l2, l3 or ls)";
    /// L >= 2 l1 + e: the slider never reaches the left stop.
    LeftStopUnreached = 7, "left_stop_unreached", ("e", ">", "l2+l3+ls-2*l1"), "the slider never reaches the left stop", "raise e above l2+l3+ls-2*l1 (or lengthen the crank l1)";
    /// e >= d: the stops are not ordered.
    StopsNotOrdered = 8, "stops_not_ordered", ("e", "<", "d"), "the left stop must lie left of the right stop", "keep the left stop e below the right stop d";
    /// d <= l2 + l3: the cylinder would reach zero length.
    CylinderCollapses = 9, "cylinder_collapses", ("d", ">", "l2+l3"), "the cylinder would shrink to zero length at the right stop", "raise d above l2+l3 (or shorten l2 or l3)";
    /// L <= l1: the conventional mechanism cannot turn a full revolution.
    CrankTooLong = 10, "crank_too_long", ("l1", "<", "l2+l3+ls"), "the crank cannot turn a full revolution", "shorten the crank l1 below l2+l3+ls";
    /// The reduced mass is not positive.
    ReducedMassNotPositive = 11, "reduced_mass_not_positive", ("m1 l1^2/3 + jm gr^2", ">", "0"), "the reduced mass must be positive: the crank or the rotor needs a mass", "give the crank a mass m1 or the rotor an inertia jm";
    /// An option has a value outside its range, or a drive is incompletely specified.
    BadOption = 12, "bad_option", ("option", "is", "valid"), "an option has a value outside its range, or a drive is incompletely specified", "correct the option or the drive's values the message names";
    /// The integration broke down (divergence, or too many stage changes in one step).
    IntegrationFailed = 13, "integration_failed", ("integration", "is", "successful"), "the integration broke down", "use a shorter step dt (or tol), or check the design's values";
    /// The run was interrupted (Ctrl-C) before this design was computed.
    Interrupted = 14, "interrupted", ("run", "is", "not interrupted"), "the run was interrupted before this design was computed", "run the study again (a store resumes where it stopped)";
    /// A name (parameter, option, metric, channel, choice) is not known.
    UnknownName = 15, "unknown_name", ("name", "is", "known"), "a name is not one of the known names", "use one of the known names (the message suggests the nearest)";
    /// A value has the wrong type (a string where a number is needed, ...).
    WrongType = 16, "wrong_type", ("value", "is", "of the right type"), "a value has the wrong type", "give a number (or a text with a unit, such as \"150 mm\")";
    /// With tol: no step could be chosen (the pilot runs disagree at every refinement, or tol needs too many steps).
    AccuracyNotReached = 17, "accuracy_not_reached", ("error_estimate", "<=", "tol"), "no step reaches the accuracy target tol: the runs at h and 2h disagree at every pilot step, or tol needs too many steps", "loosen tol (e.g. 1e-6) or give a fixed dt";
    /// A value's magnitude is outside what the model represents in f64 (docs/reliability.md).
    OutOfRange = 18, "out_of_range", ("|value|", "in", "{0} or [1e-12, 1e12]"), "a value's magnitude is outside the range the model represents (0, or 1e-12 to 1e12 in SI units)", "give the value in SI units (m, kg, s) within 1e-12 to 1e12";
    /// The fixed step is too long for the fastest motion the design can reach.
    StepTooLong = 19, "step_too_long", ("dt", "<=", "step limit"), "the step is too long for the fastest motion the design can reach or reached (the crank turns more than 0.5 rad a step, or the armature's time constant la/ra is below dt/2.5)", "use a shorter step dt (the message gives one that passes), or tol";
    /// The run's energy ledger does not close within what its step achieves.
    LedgerOpen = 20, "ledger_open", ("ledger closure", "<=", "ledger bound"), "the run's energy ledger does not close within what RK4 achieves at its step: the step does not resolve the design's dynamics (stiff friction, a drive far outside its range, a step too long)", "use a shorter step dt, or check the drive and the friction";
    /// The run ended before the crank completed a revolution: no
    /// per-revolution metric (NaN), the run-level ones given.
    NoRevolution = 21, "no_revolution", ("revolutions", ">=", "1"), "the crank completed no revolution before t_end: the metrics of a revolution are NaN (the run's own, peaks and times, are given)", "raise t_end (a revolution at the drive's speed must fit, start-up included), or give a drive strong enough to turn the mechanism";
}

impl Rule {
    /// The numeric code used as `status` in batch results (0 = ok).
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// An invalid parameter: which one, and the rule it breaks.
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

/// The shortest text that reads back as `v`, in exponent form when very
/// small or large (`5e-324`, not 324 digits), without a trailing `.0`.
fn short(v: f64) -> String {
    let s = format!("{v:?}");
    match s.strip_suffix(".0") {
        Some(t) => t.to_string(),
        None => s,
    }
}

/// A number for a message: a derived bound, rounded to 6 significant digits
/// (`0.07`, not `0.06999999999999999`).
pub fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return short(v);
    }
    short(format!("{v:.5e}").parse().unwrap_or(v))
}

/// A value the user gave, for a message: as given when short, else to 10
/// significant digits.
pub fn val(v: f64) -> String {
    let s = short(v);
    if s.len() <= 12 || !v.is_finite() {
        s
    } else {
        short(format!("{v:.9e}").parse().unwrap_or(v))
    }
}

/// Validate a finite, strictly positive scalar (dt, t_end, La, Ra ...).
pub fn check_positive(name: &str, v: f64) -> Result<()> {
    check_finite(name, v)?;
    if v <= 0.0 {
        return Err(Error::new(
            name,
            Rule::NotPositive,
            format!("{name}={} must be > 0", val(v)),
        ));
    }
    Ok(())
}

/// Validate a finite, non-negative scalar (jm, bm, ...).
pub fn check_nonnegative(name: &str, v: f64) -> Result<()> {
    check_finite(name, v)?;
    if v < 0.0 {
        return Err(Error::new(
            name,
            Rule::Negative,
            format!("{name}={} must be >= 0", val(v)),
        ));
    }
    Ok(())
}

/// Smallest magnitude (other than 0) of a value the model accepts, SI units.
pub const MAG_MIN: f64 = 1e-12;
/// Largest magnitude of a value the model accepts, SI units: products of a
/// few such values (m l² θ̇², kt i, ...) stay far inside f64's range.
pub const MAG_MAX: f64 = 1e12;

/// Whether `v` is 0 or of a magnitude in [`MAG_MIN`, `MAG_MAX`].
#[inline(always)]
pub fn representable(v: f64) -> bool {
    let a = v.abs();
    a == 0.0 || (MAG_MIN..=MAG_MAX).contains(&a)
}

/// The error of a value outside [`representable`].
pub fn out_of_range(name: &str, v: f64) -> Error {
    Error::new(
        name,
        Rule::OutOfRange,
        format!(
            "{name}={} is outside the range the model represents: |{name}| must be 0 or in \
             [{MAG_MIN:e}, {MAG_MAX:e}] (SI units)",
            val(v)
        ),
    )
}

/// Validate a finite scalar (NaN and ±inf refused), whatever its
/// magnitude: for values with a range of their own (tol).
pub fn check_not_nan_or_inf(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::new(
            name,
            Rule::NotFinite,
            format!("{name}={} must be finite", val(v)),
        ));
    }
    Ok(())
}

/// Validate a finite scalar of any sign (omega, theta0, vt, ...), of a
/// magnitude the model represents ([`representable`]).
pub fn check_finite(name: &str, v: f64) -> Result<()> {
    check_not_nan_or_inf(name, v)?;
    if !representable(v) {
        return Err(out_of_range(name, v));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(num(0.06999999999999999), "0.07");
        assert_eq!(num(0.18), "0.18");
        assert_eq!(val(0.0699), "0.0699");
        assert_eq!(val(5e-324), "5e-324");
        assert!(val(0.1 + 0.2).len() <= 16);
        assert!(val(1.0 / 3.0e300).len() <= 16);
    }

    #[test]
    fn codes_round_trip() {
        for (i, r) in RULES.iter().enumerate() {
            assert_eq!(r.code(), i as i32 + 1);
            assert_eq!(Rule::from_code(r.code()), Some(*r));
        }
    }
}
