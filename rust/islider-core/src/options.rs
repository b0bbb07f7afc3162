//! The run options: one struct, [`RunOptions`], for `simulate`,
//! `simulate_batch`, sweeps and inverse design, validated in one place; and
//! the option choices (cylinder model, impact law, mechanism, what a batch
//! does with invalid designs), each an enum with its table of names.

use crate::error::{check_finite, check_not_nan_or_inf, check_positive, val, Error, Result, Rule};
use crate::vocab::lookup;

macro_rules! choice {
    ($(#[$doc:meta])* $enum:ident, $option:literal, { $( $(#[$vdoc:meta])* $variant:ident = $name:literal, )* }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $enum { $( $(#[$vdoc])* $variant, )* }

        impl $enum {
            /// The option's name (`cylinder`, `impact`, ...).
            pub const OPTION: &'static str = $option;
            /// The names of the choices, in order.
            pub const NAMES: &'static [&'static str] = &[ $( $name, )* ];
            const ALL: &'static [$enum] = &[ $( $enum::$variant, )* ];

            /// The choice called `s`, or an error naming the option.
            pub fn parse(s: &str) -> Result<Self> {
                lookup("choice", $option, s, Self::NAMES)
                    .map(|i| Self::ALL[i])
                    .map_err(|e| Error::new($option, Rule::UnknownName, e.message))
            }

            /// The choice's name.
            pub fn name(self) -> &'static str {
                match self { $( $enum::$variant => $name, )* }
            }
        }
    };
}

pub(crate) use choice;

choice!(
    /// The cylinder models (docs/model.md §4).
    Cylinder, "cylinder", {
        /// Constant pressure through the regulating valve: no elastic force.
        Pneumatic = "pneumatic",
        /// The paper's law, eq. (39): V = ½k(ls² − x²) in stage 1, ½k(x² − ls²) in stage 2.
        Spring = "spring",
        /// Hooke's law (beyond the paper): V = ½k(x − ls)² in stages 1 and 2.
        Hooke = "hooke",
    }
);

choice!(
    /// The velocity map applied at a stage change (docs/model.md §6).
    Impact, "impact", {
        /// Perfectly inelastic impact of the 1-DOF system (never adds energy).
        Plastic = "plastic",
        /// θ̇⁺ = θ̇⁻: what a naive switch of equations does.
        Continuous = "continuous",
    }
);

choice!(
    /// Which mechanism: the paper's intermittent one, or the plain
    /// slider–crank it is compared with (stage 3's equations for every θ,
    /// no stops).
    Mechanism, "mechanism", {
        Intermittent = "intermittent",
        Conventional = "conventional",
    }
);

choice!(
    /// What a batch does with designs that break a rule.
    Invalid, "invalid", {
        /// Raise an error naming the first invalid design.
        Raise = "raise",
        /// NaN metrics and the rule's code as status.
        Nan = "nan",
    }
);

choice!(
    /// When a run stops (docs/model.md §6, settled motion).
    Until, "until", {
        /// At t_end; the metrics are the last complete revolution's.
        TEnd = "t_end",
        /// At the first revolution whose start state is within settle_tol
        /// of the periodic orbit (t_end is then a time limit).
        Settled = "settled",
    }
);

/// The option choices: (option name, choice names).
pub const CHOICES: &[(&str, &[&str])] = &[
    (Cylinder::OPTION, Cylinder::NAMES),
    (Impact::OPTION, Impact::NAMES),
    (Mechanism::OPTION, Mechanism::NAMES),
    (Invalid::OPTION, Invalid::NAMES),
    (Until::OPTION, Until::NAMES),
    ("drive", crate::drives::DRIVE_KINDS),
];

/// Most stage changes located inside one step before the run is declared
/// Zeno-like and stopped.
pub const MAX_EVENTS_PER_STEP: usize = 16;
/// Most steps in one run (guards memory and time against absurd t_end/dt).
pub const MAX_STEPS: f64 = 2.0e9;
/// Most grid steps of a run that keeps its full time series (~4 GB).
pub const MAX_SERIES: usize = 20_000_000;

/// How to run a design: the time grid, the model options and the initial
/// state. The drive is given beside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOptions {
    /// End time [s].
    pub t_end: f64,
    /// Fixed RK4 step [s].
    pub dt: f64,
    pub cylinder: Cylinder,
    pub impact: Impact,
    pub mechanism: Mechanism,
    /// Initial crank angle [rad].
    pub theta0: f64,
    /// Initial crank speed [rad/s] (ignored at constant speed).
    pub omega0: f64,
    /// Locate each stage change (true, the default). false switches the
    /// stage at the end of the step that crossed it, without landing on θb:
    /// only for showing what that costs (RK4 falls to first order).
    pub locate_events: bool,
    /// Stop at t_end, or as soon as the motion has settled.
    pub until: Until,
    /// Relative tolerance of "settled": the estimated distance of a
    /// revolution's start state (θ̇ and the drive's state) from the periodic
    /// orbit [1].
    pub settle_tol: f64,
    /// Relative accuracy target [1]: `Some(tol)` chooses each design's step
    /// for it ([`crate::accuracy`], docs/accuracy.md) and `dt` is not used;
    /// `None` (the default) runs the fixed step `dt`.
    pub tol: Option<f64>,
}

/// Largest |theta0| [rad]: the unwrapped angle keeps ~1e-12 rad of
/// precision up to there (docs/reliability.md).
pub const THETA0_MAX: f64 = 1e4;
/// Default of [`RunOptions::dt`] [s].
pub const DT: f64 = 1e-4;
/// Smallest accuracy target `tol` (rounding: the metrics carry ~1e-14).
pub const TOL_MIN: f64 = 1e-12;
/// Largest accuracy target `tol` (beyond it the pilot runs are far from
/// the h⁴ regime the step choice relies on).
pub const TOL_MAX: f64 = 1e-2;

/// Default of [`RunOptions::settle_tol`].
pub const SETTLE_TOL: f64 = 1e-9;
/// Rounding floor of the change of a revolution's start state: the state
/// at the crossing carries ~1e-14 of rounding, so successive starts of a
/// periodic motion differ by up to that; a change below this counts as
/// none (and settle_tol may not be smaller).
pub const SETTLE_NOISE: f64 = 4e-13;
/// Band of the settling time: the one-revolution mean crank speed stays
/// within ±2 % of its final value from `t_settle` on.
pub const SETTLE_BAND: f64 = 0.02;

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            t_end: 1.0,
            dt: DT,
            cylinder: Cylinder::Pneumatic,
            impact: Impact::Plastic,
            mechanism: Mechanism::Intermittent,
            theta0: 0.0,
            omega0: 0.0,
            locate_events: true,
            until: Until::TEnd,
            settle_tol: SETTLE_TOL,
            tol: None,
        }
    }
}

/// What kind of value an option takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptionKind {
    /// A real number, with its unit.
    Number(&'static str),
    /// One of the names of a choice.
    Choice(&'static [&'static str]),
    /// true or false.
    Flag,
}

/// The run options: (name, kind, what it is).
pub const RUN_OPTIONS: &[(&str, OptionKind, &str)] = &[
    ("t_end", OptionKind::Number("s"), "end time of the run"),
    ("dt", OptionKind::Number("s"), "fixed RK4 step"),
    (
        "cylinder",
        OptionKind::Choice(Cylinder::NAMES),
        "cylinder model",
    ),
    (
        "impact",
        OptionKind::Choice(Impact::NAMES),
        "velocity map at a stage change",
    ),
    (
        "mechanism",
        OptionKind::Choice(Mechanism::NAMES),
        "intermittent or conventional slider-crank",
    ),
    ("theta0", OptionKind::Number("rad"), "initial crank angle"),
    (
        "omega0",
        OptionKind::Number("rad/s"),
        "initial crank speed, ignored at constant speed",
    ),
    (
        "locate_events",
        OptionKind::Flag,
        "land each step on every stage change (false: step across, 1st order)",
    ),
    (
        "until",
        OptionKind::Choice(Until::NAMES),
        "stop at t_end, or once the motion has settled (t_end is then a time limit)",
    ),
    (
        "settle_tol",
        OptionKind::Number("1"),
        "relative distance from the periodic orbit that counts as settled",
    ),
    (
        "tol",
        OptionKind::Number("1"),
        "relative accuracy target: each design's step is chosen for it (dt unused; off by default)",
    ),
];

impl RunOptions {
    /// The names of the run options, in the order of [`RUN_OPTIONS`].
    pub fn names() -> Vec<&'static str> {
        RUN_OPTIONS.iter().map(|o| o.0).collect()
    }

    /// Set a numeric option by name.
    pub fn set_number(&mut self, name: &str, v: f64) -> Result<()> {
        match name {
            "t_end" => self.t_end = v,
            "dt" => self.dt = v,
            "theta0" => self.theta0 = v,
            "omega0" => self.omega0 = v,
            "settle_tol" => self.settle_tol = v,
            "tol" => self.tol = Some(v),
            _ => return Err(self.kind_error(name, "a number")),
        }
        Ok(())
    }

    /// Switch an option that may be off back to off (`tol=None`); the
    /// other options always have a value.
    pub fn clear(&mut self, name: &str) -> Result<()> {
        match name {
            "tol" => self.tol = None,
            _ => return Err(self.kind_error(name, "None")),
        }
        Ok(())
    }

    /// Set a choice option by name.
    pub fn set_choice(&mut self, name: &str, s: &str) -> Result<()> {
        match name {
            "cylinder" => self.cylinder = Cylinder::parse(s)?,
            "impact" => self.impact = Impact::parse(s)?,
            "mechanism" => self.mechanism = Mechanism::parse(s)?,
            "until" => self.until = Until::parse(s)?,
            _ => return Err(self.kind_error(name, "a name")),
        }
        Ok(())
    }

    /// Set a flag option by name.
    pub fn set_flag(&mut self, name: &str, b: bool) -> Result<()> {
        match name {
            "locate_events" => self.locate_events = b,
            _ => return Err(self.kind_error(name, "true or false")),
        }
        Ok(())
    }

    fn kind_error(&self, name: &str, what: &str) -> Error {
        match lookup("run option", "", name, &Self::names()) {
            Err(e) => e,
            Ok(_) => Error::new(
                name,
                Rule::WrongType,
                format!("{name} does not take {what}"),
            ),
        }
    }

    /// Check every option (the one place they are checked).
    pub fn validate(&self) -> Result<()> {
        check_positive("t_end", self.t_end)?;
        check_positive("dt", self.dt)?;
        if let Some(tol) = self.tol {
            return self.validate_tol(tol);
        }
        self.validate_common()?;
        self.validate_dt()
    }

    /// The options that do not depend on how the step is chosen.
    fn validate_common(&self) -> Result<()> {
        check_finite("theta0", self.theta0)?;
        if self.theta0.abs() > THETA0_MAX {
            return Err(Error::new(
                "theta0",
                Rule::OutOfRange,
                format!(
                    "theta0={} must be within ±{THETA0_MAX:e} rad: an angle that large loses its \
                     precision in f64 (give it modulo 2π)",
                    val(self.theta0)
                ),
            ));
        }
        check_finite("omega0", self.omega0)?;
        if !(self.settle_tol >= SETTLE_NOISE && self.settle_tol < 1.0) {
            return Err(Error::new(
                "settle_tol",
                Rule::BadOption,
                format!(
                    "settle_tol={} must be >= {SETTLE_NOISE:e} (the rounding floor) and < 1",
                    val(self.settle_tol)
                ),
            ));
        }
        Ok(())
    }

    /// The fixed step against the run's length.
    fn validate_dt(&self) -> Result<()> {
        if self.dt > self.t_end {
            return Err(Error::new(
                "dt",
                Rule::BadOption,
                format!(
                    "dt={} must be <= t_end={}: a step longer than the run",
                    val(self.dt),
                    val(self.t_end)
                ),
            ));
        }
        if self.t_end / self.dt > MAX_STEPS {
            return Err(Error::new(
                "dt",
                Rule::BadOption,
                format!(
                    "dt={} gives {:.3e} steps for t_end={}: at most {MAX_STEPS:e}",
                    val(self.dt),
                    self.t_end / self.dt,
                    val(self.t_end)
                ),
            ));
        }
        Ok(())
    }

    /// The accuracy target and what it needs (docs/accuracy.md). The step
    /// is then chosen per design, so dt is not checked against t_end.
    fn validate_tol(&self, tol: f64) -> Result<()> {
        // its own range below, not the model's magnitudes
        check_not_nan_or_inf("tol", tol)?;
        if tol <= 0.0 {
            return Err(Error::new(
                "tol",
                Rule::NotPositive,
                format!("tol={} must be > 0", val(tol)),
            ));
        }
        let bad = |message: String| Err(Error::new("tol", Rule::BadOption, message));
        if !(TOL_MIN..=TOL_MAX).contains(&tol) {
            return bad(format!(
                "tol={} must be in [{TOL_MIN:e}, {TOL_MAX:e}]: a relative accuracy target \
                 (below {TOL_MIN:e} rounding dominates, above {TOL_MAX:e} the runs are too coarse \
                 to estimate their error)",
                val(tol)
            ));
        }
        if self.dt != DT {
            return bad(format!(
                "tol={} chooses each design's step itself (the metric dt reports it): \
                 give tol or dt, not both (dt={})",
                val(tol),
                val(self.dt)
            ));
        }
        if !self.locate_events {
            return bad(format!(
                "tol={} needs locate_events=True: stepping across the stage changes is first \
                 order, and the error estimate assumes RK4's fourth",
                val(tol)
            ));
        }
        self.validate_common()?;
        if self.until == Until::Settled && self.settle_tol > tol {
            return bad(format!(
                "tol={} must be >= settle_tol={} with until=\"settled\": the settled metrics are \
                 only that close to the periodic orbit (lower settle_tol)",
                val(tol),
                val(self.settle_tol)
            ));
        }
        Ok(())
    }

    /// Number of steps of the grid; the last step ends exactly at t_end.
    pub fn n_steps(&self) -> usize {
        let r = self.t_end / self.dt;
        let n = r.round();
        if (r - n).abs() <= 1e-9 * r.max(1.0) {
            (n as usize).max(1)
        } else {
            r.ceil() as usize
        }
    }

    /// Grid time k (k = n_steps gives t_end exactly).
    #[inline]
    pub fn grid_time(&self, k: usize, n_steps: usize) -> f64 {
        if k >= n_steps {
            self.t_end
        } else {
            k as f64 * self.dt
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_parse_and_name() {
        assert_eq!(Cylinder::parse("spring"), Ok(Cylinder::Spring));
        assert_eq!(Impact::Continuous.name(), "continuous");
        let e = Mechanism::parse("intermitent").unwrap_err();
        assert_eq!(e.param, "mechanism");
        assert_eq!(e.rule, Rule::UnknownName);
        assert!(
            e.message.contains("did you mean 'intermittent'"),
            "{}",
            e.message
        );
    }

    #[test]
    fn options_set_by_name() {
        let mut o = RunOptions::default();
        o.set_number("dt", 2e-4).unwrap();
        o.set_choice("impact", "continuous").unwrap();
        assert_eq!((o.dt, o.impact), (2e-4, Impact::Continuous));
        assert_eq!(
            o.set_number("dtt", 1.0).unwrap_err().rule,
            Rule::UnknownName
        );
        assert_eq!(
            o.set_number("cylinder", 1.0).unwrap_err().rule,
            Rule::WrongType
        );
        assert_eq!(
            RunOptions { dt: 0.0, ..o }.validate().unwrap_err().param,
            "dt"
        );
    }
}
