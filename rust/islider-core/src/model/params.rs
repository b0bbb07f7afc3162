//! Mechanism parameters (docs/model.md §1) and their feasibility rules
//! (docs/model.md §3). SI units throughout. The field list below is the
//! one table of the parameters: the struct, the names, units, long names,
//! defaults and the conversions to and from arrays all come from it.

use crate::error::{num, out_of_range, representable, val, Error, Result, Rule, MAG_MAX, MAG_MIN};
use crate::simd::lanes::Real;
use crate::vocab::Entry;

macro_rules! params_table {
    ($( $(#[$doc:meta])* $field:ident : $unit:literal, $default:expr, $long:literal; )*) => {
        /// Mechanism parameters; `Default` gives the paper's section 5 values.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            $( $(#[$doc])* pub $field: f64, )*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $field: $default, )* }
            }
        }

        /// The parameters' table: name, unit, long name (in field order).
        pub const PARAMS: &[Entry] = &[
            $( Entry { name: stringify!($field), unit: $unit, long_name: $long, definition: "" }, )*
        ];

        /// Number of fields.
        pub const N_FIELDS: usize = [$( stringify!($field), )*].len();

        /// The field names, in order; the same names in Python.
        pub const FIELDS: [&str; N_FIELDS] = [$( stringify!($field), )*];

        impl Params {
            /// The parameters as an array in the order of [`FIELDS`].
            pub fn to_array(&self) -> [f64; N_FIELDS] {
                [$( self.$field, )*]
            }

            /// Parameters from an array in the order of [`FIELDS`].
            pub fn from_array(a: &[f64; N_FIELDS]) -> Self {
                let mut p = Params::default();
                for (i, v) in a.iter().enumerate() {
                    p.set_index(i, *v);
                }
                p
            }

            /// Set field number `i` (see [`FIELDS`]; out of range does nothing).
            #[inline]
            pub fn set_index(&mut self, i: usize, v: f64) {
                #[allow(non_camel_case_types)]
                #[repr(usize)]
                enum Index { $( $field, )* }
                match i {
                    $( x if x == Index::$field as usize => self.$field = v, )*
                    _ => {}
                }
            }
        }
    };
}

params_table! {
    /// Crank length OA [m].
    l1: "m", 0.065, "crank OA length";
    /// Rod AB length [m].
    l2: "m", 0.052, "rod AB length";
    /// Rod CD length [m].
    l3: "m", 0.053, "rod CD length";
    /// Free length of the cylinder BC [m].
    ls: "m", 0.075, "cylinder free length";
    /// Right stop: x_D = l1 + d [m].
    d: "m", 0.16, "right stop";
    /// Left stop: x_D = l1 + e [m].
    e: "m", 0.07, "left stop";
    /// Crank mass [kg].
    m1: "kg", 1.311, "crank mass";
    /// Rod AB mass [kg].
    m2: "kg", 0.32, "rod AB mass";
    /// Rod CD mass [kg].
    m3: "kg", 0.32, "rod CD mass";
    /// Slider mass [kg].
    m4: "kg", 3.0, "slider mass";
    /// Cylinder (or spring) mass [kg].
    ms: "kg", 0.5, "cylinder mass";
    /// Gravity [m/s²], acting along −Y.
    g: "m/s^2", 9.81, "gravity";
    /// Slider Coulomb friction coefficient [-].
    mu: "1", 0.1, "slider friction coefficient";
    /// Spring stiffness [N/m] (spring and hooke cylinder models).
    k: "N/m", 100.0, "cylinder spring stiffness";
    /// Gear ratio motor/crank [-].
    gr: "1", 1.0, "gear ratio";
    /// Supply pressure of the pressure cylinder, gauge [Pa] (`cylinder="pressure"`).
    pc: "Pa", 6.0e5, "cylinder supply pressure (gauge; pressure cylinder)";
    /// Bore of the pressure cylinder [m] (`cylinder="pressure"`).
    bore: "m", 0.032, "cylinder bore (pressure cylinder)";
}

/// Units of each field, in the order of [`FIELDS`].
pub const UNITS: [&str; N_FIELDS] = {
    let mut u = [""; N_FIELDS];
    let mut i = 0;
    while i < N_FIELDS {
        u[i] = PARAMS[i].unit;
        i += 1;
    }
    u
};

/// The sign rule of a field (docs/model.md §3).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sign {
    /// Lengths and the gear ratio: > 0.
    Positive,
    /// Masses, friction and stiffness: ≥ 0.
    NonNegative,
    /// No sign rule.
    Any,
}

/// Fields with a sign rule (as `check_common` tests them).
const POSITIVE: [&str; 7] = ["l1", "l2", "l3", "ls", "d", "e", "gr"];
const NON_NEGATIVE: [&str; 9] = ["m1", "m2", "m3", "m4", "ms", "mu", "k", "pc", "bore"];

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

const fn index_of(name: &str) -> usize {
    let mut i = 0;
    while i < N_FIELDS {
        if same(name, FIELDS[i]) {
            return i;
        }
        i += 1;
    }
    panic!("not a field")
}

const fn indices<const K: usize>(names: [&str; K]) -> [usize; K] {
    let mut ix = [0; K];
    let mut i = 0;
    while i < K {
        ix[i] = index_of(names[i]);
        i += 1;
    }
    ix
}

/// The fields of [`POSITIVE`] and [`NON_NEGATIVE`] as indices into [`FIELDS`].
const POSITIVE_IX: [usize; 7] = indices(POSITIVE);
const NON_NEGATIVE_IX: [usize; 9] = indices(NON_NEGATIVE);

/// The sign rule of each field, in the order of [`FIELDS`].
const SIGNS: [Sign; N_FIELDS] = {
    let mut s = [Sign::Any; N_FIELDS];
    let mut k = 0;
    while k < POSITIVE_IX.len() {
        s[POSITIVE_IX[k]] = Sign::Positive;
        k += 1;
    }
    let mut k = 0;
    while k < NON_NEGATIVE_IX.len() {
        s[NON_NEGATIVE_IX[k]] = Sign::NonNegative;
        k += 1;
    }
    s
};

/// The rules of `check` on field number `i` alone, branch-free: finite, 0
/// or a magnitude in [MAG_MIN, MAG_MAX] (rule 18; NaN and ±inf fail it, so
/// it stands for the finiteness rule too) and its sign rule. A batch whose
/// designs share most fields tests those once (`batch::parallel::dwell_batch`).
#[inline(always)]
pub fn field_plainly_ok<R: Real>(i: usize, v: R) -> R::Mask {
    let (zero, m) = (R::splat(0.0), v.abs());
    let at_least = |a: R, b: f64| R::or(R::splat(b).lt(a), a.eq(R::splat(b)));
    let at_most = |a: R, b: f64| R::or(a.lt(R::splat(b)), a.eq(R::splat(b)));
    let in_range = R::or(
        m.eq(zero),
        R::and(at_least(m, MAG_MIN), at_most(m, MAG_MAX)),
    );
    // (an index past the fields has no sign rule: `set_index` ignores it)
    match SIGNS.get(i) {
        Some(Sign::Positive) => R::and(in_range, zero.lt(v)),
        Some(Sign::NonNegative) => R::and(in_range, at_least(v, 0.0)),
        _ => in_range,
    }
}

/// The rules of `check` between fields (the mechanism's geometry), for a
/// design whose every field passes [`field_plainly_ok`]; branch-free, on
/// one design or on lanes of them.
#[inline(always)]
pub fn geometry_plainly_ok<R: Real>([l1, l2, l3, ls, d, e]: [R; 6], intermittent: bool) -> R::Mask {
    let big_l = l2 + l3 + ls;
    if intermittent {
        let two = R::splat(2.0);
        let a = R::and(d.lt(big_l), big_l.lt(two * l1 + d));
        let b = R::and(e.lt(big_l), big_l.lt(two * l1 + e));
        R::and(R::and(a, b), R::and(e.lt(d), (l2 + l3).lt(d)))
    } else {
        l1.lt(big_l)
    }
}

/// The fields [`geometry_plainly_ok`] reads, in its order: l1, l2, l3, ls, d, e.
pub const GEOMETRY_IX: [usize; 6] = indices(["l1", "l2", "l3", "ls", "d", "e"]);

impl Params {
    /// Index of a field name in [`FIELDS`].
    pub fn field_index(name: &str) -> Option<usize> {
        FIELDS.iter().position(|f| *f == name)
    }

    /// Full length of the connecting rod with the cylinder at its free length,
    /// L = l2 + l3 + ls [m].
    pub fn big_l(&self) -> f64 {
        self.l2 + self.l3 + self.ls
    }

    /// Check the rules that do not depend on the mechanism: every value
    /// finite, lengths and the gear ratio positive, masses, friction and
    /// stiffness non-negative. This is what `Params(...)` checks in Python.
    pub fn validate_common(&self) -> Result<()> {
        self.check_common(true)
            .map_err(|(name, rule, message)| Error::new(name, rule, message))
    }

    /// Check every rule of docs/model.md §3 for a mechanism:
    /// `intermittent = true` adds the stop rules, `false` checks the
    /// conventional mechanism (no stops, only L > l1).
    pub fn validate(&self, intermittent: bool) -> Result<()> {
        self.check(intermittent, true)
            .map_err(|(name, rule, message)| Error::new(name, rule, message))
    }

    /// The rule this design breaks, if any, without building a message or
    /// allocating (the hot path of large batches).
    #[inline]
    pub fn violation(&self, intermittent: bool) -> Option<Rule> {
        if self.plainly_feasible(intermittent) {
            return None;
        }
        self.check(intermittent, false)
            .err()
            .map(|(_, rule, _)| rule)
    }

    /// A branch-free test equal to `check` passing (the same rules, all
    /// evaluated at once); a design it does not accept goes through `check`,
    /// which finds the rule. Only a fast path, tested equal to `check`.
    #[inline(always)]
    fn plainly_feasible(&self, intermittent: bool) -> bool {
        let a = self.to_array();
        let fields = (0..N_FIELDS).fold(true, |ok, i| ok & field_plainly_ok(i, a[i]));
        fields & self.geometry_plainly_ok(intermittent)
    }

    /// [`geometry_plainly_ok`] of this design.
    #[inline(always)]
    pub fn geometry_plainly_ok(&self, intermittent: bool) -> bool {
        let a = self.to_array();
        geometry_plainly_ok(GEOMETRY_IX.map(|i| a[i]), intermittent)
    }

    #[inline(always)]
    fn check_common(&self, with_message: bool) -> std::result::Result<(), Failure> {
        let fail = |name: &'static str, rule: Rule, msg: &dyn Fn() -> String| {
            Err((name, rule, if with_message { msg() } else { String::new() }))
        };
        let a = self.to_array();
        for (name, v) in FIELDS.iter().zip(a.iter()) {
            if !v.is_finite() {
                return fail(name, Rule::NotFinite, &|| {
                    format!("{name}={} must be finite", val(*v))
                });
            }
        }
        for (name, v) in FIELDS.iter().zip(a.iter()) {
            if !representable(*v) {
                let e = out_of_range(name, *v);
                return fail(name, e.rule, &|| e.message.clone());
            }
        }
        for (name, i) in POSITIVE.into_iter().zip(POSITIVE_IX) {
            let v = a[i];
            if v <= 0.0 {
                let what = if name == "gr" {
                    "the gear ratio"
                } else {
                    "a length"
                };
                return fail(name, Rule::NotPositive, &|| {
                    format!("{name}={} must be > 0: {what}", val(v))
                });
            }
        }
        for (name, i) in NON_NEGATIVE.into_iter().zip(NON_NEGATIVE_IX) {
            let v = a[i];
            if v < 0.0 {
                return fail(name, Rule::Negative, &|| {
                    format!("{name}={} must be >= 0", val(v))
                });
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn check(&self, intermittent: bool, with_message: bool) -> std::result::Result<(), Failure> {
        self.check_common(with_message)?;
        // "{param}={value} must be {condition with the bound's value}: {the rule's text}"
        let fail = |name: &'static str, rule: Rule, value: f64, bound: f64| {
            let message = if with_message {
                let (_, op, rhs) = rule.comparison();
                let shown = if FIELDS.contains(&rhs) {
                    format!("{rhs}={}", val(bound))
                } else {
                    format!("{rhs} = {}", num(bound))
                };
                format!(
                    "{name}={} must be {op} {shown}: {}",
                    val(value),
                    rule.text()
                )
            } else {
                String::new()
            };
            Err((name, rule, message))
        };
        let big_l = self.big_l();
        if !intermittent {
            if big_l <= self.l1 {
                return fail("l1", Rule::CrankTooLong, self.l1, big_l);
            }
            return Ok(());
        }
        if self.d >= big_l {
            return fail("d", Rule::RightStopUnreached, self.d, big_l);
        }
        if big_l >= 2.0 * self.l1 + self.d {
            return fail(
                "d",
                Rule::RightStopAlwaysHeld,
                self.d,
                big_l - 2.0 * self.l1,
            );
        }
        if self.e >= big_l {
            return fail("e", Rule::LeftStopAlwaysHeld, self.e, big_l);
        }
        if big_l >= 2.0 * self.l1 + self.e {
            return fail("e", Rule::LeftStopUnreached, self.e, big_l - 2.0 * self.l1);
        }
        if self.e >= self.d {
            return fail("e", Rule::StopsNotOrdered, self.e, self.d);
        }
        if self.d <= self.l2 + self.l3 {
            return fail("d", Rule::CylinderCollapses, self.d, self.l2 + self.l3);
        }
        Ok(())
    }
}

/// A broken rule: (parameter, rule, message; empty when not asked for).
type Failure = (&'static str, Rule, String);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_equals_the_full_check() {
        let mut state = 7u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let specials = [
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            0.0,
            -0.0,
            -1e-3,
            1e300,
            1e-30,
        ];
        let (mut accepted, mut refused) = (0, 0);
        for i in 0..400_000 {
            let mut p = Params::default();
            for f in 0..N_FIELDS {
                let base = Params::default().to_array()[f];
                let v = if i % 97 == f {
                    specials[i % specials.len()]
                } else {
                    base * (0.3 + 1.4 * rnd())
                };
                p.set_index(f, v);
            }
            for intermittent in [true, false] {
                let fast = p.plainly_feasible(intermittent);
                let full = p.check(intermittent, false).is_ok();
                assert_eq!(fast, full, "{p:?} intermittent={intermittent}");
                if full {
                    accepted += 1
                } else {
                    refused += 1
                }
            }
        }
        assert!(accepted > 1000 && refused > 1000, "{accepted} {refused}");
    }
}
