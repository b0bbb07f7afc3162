//! Mechanism parameters (MODEL.md section 1) and their feasibility rules
//! (MODEL.md section 3). SI units throughout.

use crate::error::{Error, Result, Rule};

/// Mechanism parameters; `Default` gives the paper's section 5 values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Crank length OA [m].
    pub l1: f64,
    /// Rod AB length [m].
    pub l2: f64,
    /// Rod CD length [m].
    pub l3: f64,
    /// Free length of the cylinder BC [m].
    pub ls: f64,
    /// Right stop: x_D = l1 + d [m].
    pub d: f64,
    /// Left stop: x_D = l1 + e [m].
    pub e: f64,
    /// Crank mass [kg].
    pub m1: f64,
    /// Rod AB mass [kg].
    pub m2: f64,
    /// Rod CD mass [kg].
    pub m3: f64,
    /// Slider mass [kg].
    pub m4: f64,
    /// Cylinder (or spring) mass [kg].
    pub ms: f64,
    /// Gravity [m/s²], acting along −Y.
    pub g: f64,
    /// Slider Coulomb friction coefficient [-].
    pub mu: f64,
    /// Spring stiffness [N/m] (spring and hooke cylinder models).
    pub k: f64,
    /// Gear ratio motor/crank [-].
    pub gr: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            l1: 0.065,
            l2: 0.052,
            l3: 0.053,
            ls: 0.075,
            d: 0.16,
            e: 0.07,
            m1: 1.311,
            m2: 0.32,
            m3: 0.32,
            m4: 3.0,
            ms: 0.5,
            g: 9.81,
            mu: 0.1,
            k: 100.0,
            gr: 1.0,
        }
    }
}

/// The field names, in order; the same names in Python.
pub const FIELDS: [&str; 15] = [
    "l1", "l2", "l3", "ls", "d", "e", "m1", "m2", "m3", "m4", "ms", "g", "mu", "k", "gr",
];

/// Units of each field, in the order of [`FIELDS`].
pub const UNITS: [&str; 15] = [
    "m", "m", "m", "m", "m", "m", "kg", "kg", "kg", "kg", "kg", "m/s^2", "1", "N/m", "1",
];

impl Params {
    /// Index of a field name in [`FIELDS`].
    pub fn field_index(name: &str) -> Option<usize> {
        FIELDS.iter().position(|f| *f == name)
    }

    /// The parameters as an array in the order of [`FIELDS`].
    pub fn to_array(&self) -> [f64; 15] {
        [
            self.l1, self.l2, self.l3, self.ls, self.d, self.e, self.m1, self.m2, self.m3,
            self.m4, self.ms, self.g, self.mu, self.k, self.gr,
        ]
    }

    /// Parameters from an array in the order of [`FIELDS`].
    pub fn from_array(a: &[f64; 15]) -> Self {
        Params {
            l1: a[0],
            l2: a[1],
            l3: a[2],
            ls: a[3],
            d: a[4],
            e: a[5],
            m1: a[6],
            m2: a[7],
            m3: a[8],
            m4: a[9],
            ms: a[10],
            g: a[11],
            mu: a[12],
            k: a[13],
            gr: a[14],
        }
    }

    /// Set field number `i` (see [`FIELDS`]; out of range does nothing).
    #[inline]
    pub fn set_index(&mut self, i: usize, v: f64) {
        let f = match i {
            0 => &mut self.l1,
            1 => &mut self.l2,
            2 => &mut self.l3,
            3 => &mut self.ls,
            4 => &mut self.d,
            5 => &mut self.e,
            6 => &mut self.m1,
            7 => &mut self.m2,
            8 => &mut self.m3,
            9 => &mut self.m4,
            10 => &mut self.ms,
            11 => &mut self.g,
            12 => &mut self.mu,
            13 => &mut self.k,
            14 => &mut self.gr,
            _ => return,
        };
        *f = v;
    }

    /// Full length of the connecting rod with the cylinder at its free length,
    /// L = l2 + l3 + ls [m].
    pub fn big_l(&self) -> f64 {
        self.l2 + self.l3 + self.ls
    }

    /// Check every rule of MODEL.md section 3 that does not depend on the
    /// drive. `intermittent = false` checks the conventional mechanism (no
    /// stops, only L > l1).
    pub fn validate(&self, intermittent: bool) -> Result<()> {
        self.check(intermittent, true).map_err(|(name, rule, message)| Error::new(name, rule, message))
    }

    /// The rule this design breaks, if any, without building a message or
    /// allocating (the hot path of large batches).
    #[inline]
    pub fn violation(&self, intermittent: bool) -> Option<Rule> {
        if self.plainly_feasible(intermittent) {
            return None;
        }
        self.check(intermittent, false).err().map(|(_, rule, _)| rule)
    }

    /// A branch-free test that implies `check` passes (the same rules, all
    /// evaluated at once); a design it does not accept goes through `check`,
    /// which finds the rule. Only a fast path, tested to never accept what
    /// `check` refuses.
    #[inline(always)]
    fn plainly_feasible(&self, intermittent: bool) -> bool {
        let a = self.to_array();
        // NaN or ±inf anywhere makes the sum NaN
        let finite = a.iter().fold(0.0, |s, v| s + v * 0.0) == 0.0;
        let positive = (self.l1 > 0.0)
            & (self.l2 > 0.0)
            & (self.l3 > 0.0)
            & (self.ls > 0.0)
            & (self.d > 0.0)
            & (self.e > 0.0)
            & (self.gr > 0.0);
        let nonneg = (self.m1 >= 0.0)
            & (self.m2 >= 0.0)
            & (self.m3 >= 0.0)
            & (self.m4 >= 0.0)
            & (self.ms >= 0.0)
            & (self.mu >= 0.0)
            & (self.k >= 0.0);
        let big_l = self.big_l();
        let geometry = if intermittent {
            (self.d < big_l)
                & (big_l < 2.0 * self.l1 + self.d)
                & (self.e < big_l)
                & (big_l < 2.0 * self.l1 + self.e)
                & (self.e < self.d)
                & (self.d > self.l2 + self.l3)
        } else {
            big_l > self.l1
        };
        finite & positive & nonneg & geometry
    }

    #[inline(always)]
    fn check(&self, intermittent: bool, with_message: bool) -> std::result::Result<(), (&'static str, Rule, String)> {
        macro_rules! fail {
            ($name:expr, $rule:expr, $($fmt:tt)*) => {
                return Err((
                    $name,
                    $rule,
                    if with_message { format!($($fmt)*) } else { String::new() },
                ))
            };
        }
        let a = self.to_array();
        for (name, v) in FIELDS.iter().zip(a.iter()) {
            if !v.is_finite() {
                fail!(name, Rule::NotFinite, "{name}={v} must be finite");
            }
        }
        for (name, v) in [
            ("l1", self.l1),
            ("l2", self.l2),
            ("l3", self.l3),
            ("ls", self.ls),
            ("d", self.d),
            ("e", self.e),
            ("gr", self.gr),
        ] {
            if v <= 0.0 {
                let what = if name == "gr" { "the gear ratio" } else { "a length" };
                fail!(name, Rule::NotPositive, "{name}={v} must be > 0: {what}");
            }
        }
        for (name, v) in [
            ("m1", self.m1),
            ("m2", self.m2),
            ("m3", self.m3),
            ("m4", self.m4),
            ("ms", self.ms),
            ("mu", self.mu),
            ("k", self.k),
        ] {
            if v < 0.0 {
                fail!(name, Rule::Negative, "{name}={v} must be >= 0");
            }
        }
        let big_l = self.big_l();
        if !intermittent {
            if big_l <= self.l1 {
                fail!("l1", Rule::CrankTooLong, "l1={} must be < l2+l3+ls={}: the crank cannot turn a full revolution",
                        self.l1, big_l);
            }
            return Ok(());
        }
        if self.d >= big_l {
            fail!("d", Rule::RightStopUnreached, "d={} must be < l2+l3+ls={}: the slider never reaches the right stop",
                    self.d, big_l);
        }
        if big_l >= 2.0 * self.l1 + self.d {
            fail!("d", Rule::RightStopAlwaysHeld, "d={} must be > l2+l3+ls-2*l1={}: the slider never leaves the right stop",
                    self.d,
                    big_l - 2.0 * self.l1);
        }
        if self.e >= big_l {
            fail!("e", Rule::LeftStopAlwaysHeld, "e={} must be < l2+l3+ls={}: the slider never leaves the left stop",
                    self.e, big_l);
        }
        if big_l >= 2.0 * self.l1 + self.e {
            fail!("e", Rule::LeftStopUnreached, "e={} must be > l2+l3+ls-2*l1={}: the slider never reaches the left stop",
                    self.e,
                    big_l - 2.0 * self.l1);
        }
        if self.e >= self.d {
            fail!("e", Rule::StopsNotOrdered, "e={} must be < d={}: the left stop must lie left of the right stop",
                    self.e, self.d);
        }
        if self.d <= self.l2 + self.l3 {
            fail!("d", Rule::CylinderCollapses, "d={} must be > l2+l3={}: the cylinder would shrink to zero length at the right stop",
                    self.d,
                    self.l2 + self.l3);
        }
        Ok(())
    }
}

/// Validate a finite, strictly positive scalar option (dt, t_end, La, Ra ...).
pub fn check_positive(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::new(name, Rule::NotFinite, format!("{name}={v} must be finite")));
    }
    if v <= 0.0 {
        return Err(Error::new(name, Rule::NotPositive, format!("{name}={v} must be > 0")));
    }
    Ok(())
}

/// Validate a finite, non-negative scalar (jm, bm, ...).
pub fn check_nonnegative(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::new(name, Rule::NotFinite, format!("{name}={v} must be finite")));
    }
    if v < 0.0 {
        return Err(Error::new(name, Rule::Negative, format!("{name}={v} must be >= 0")));
    }
    Ok(())
}

/// Validate a finite scalar of any sign (omega, theta0, vt, ...).
pub fn check_finite(name: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::new(name, Rule::NotFinite, format!("{name}={v} must be finite")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_path_never_accepts_an_infeasible_design() {
        let mut state = 7u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let specials = [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0, -1e-3];
        let (mut accepted, mut refused) = (0, 0);
        for i in 0..400_000 {
            let mut p = Params::default();
            for f in 0..15 {
                let base = Params::default().to_array()[f];
                let v = if i % 97 == f { specials[i % specials.len()] } else { base * (0.3 + 1.4 * rnd()) };
                p.set_index(f, v);
            }
            for intermittent in [true, false] {
                let fast = p.plainly_feasible(intermittent);
                let full = p.check(intermittent, false).is_ok();
                assert_eq!(fast, full, "{p:?} intermittent={intermittent}");
                if full { accepted += 1 } else { refused += 1 }
            }
        }
        assert!(accepted > 1000 && refused > 1000, "{accepted} {refused}");
    }
}
