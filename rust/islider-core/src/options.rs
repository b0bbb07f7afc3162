//! The run options: one table (`options_table!` below) that makes the
//! struct [`RunOptions`] for `simulate`, `simulate_batch`, sweeps and
//! inverse design, its defaults, the exported list [`RUN_OPTIONS`] and the
//! by-name setter; the options validated in one place; and the option
//! choices (cylinder model, impact law, mechanism, what a batch does with
//! invalid designs, when a run stops), each an enum with its table of names.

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

        impl crate::options::OptionType for $enum {
            const KIND: crate::options::OptionKind = crate::options::OptionKind::Choice(Self::NAMES);
            fn from_value(v: crate::options::OptionValue<'_>) -> Option<Result<Self>> {
                match v {
                    crate::options::OptionValue::Name(s) => Some(Self::parse(s)),
                    _ => None,
                }
            }
            fn to_value(self) -> crate::options::OptionValue<'static> {
                crate::options::OptionValue::Name(self.name())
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
        /// A double-acting cylinder at the supply pressure pc with bore
        /// `bore`: its force p·A (A = π bore²/4) resists any change from ls,
        /// V = pA|x − ls| in stages 1 and 2; in the free slide it holds ls
        /// while the axial force it takes is within ±pA (docs/model.md §4, §10).
        Pressure = "pressure",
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

/// Largest |theta0| [rad]: the unwrapped angle keeps ~1e-12 rad of
/// precision up to there (docs/reliability.md).
pub const THETA0_MAX: f64 = 1e4;
/// Default of [`RunOptions::dt`] [s] (the table below uses it; `validate`
/// compares with it).
pub const DT: f64 = 1e-4;
/// Smallest accuracy target `tol` (rounding: the metrics carry ~1e-14).
pub const TOL_MIN: f64 = 1e-12;
/// Largest accuracy target `tol` (beyond it the pilot runs are far from
/// the h⁴ regime the step choice relies on).
pub const TOL_MAX: f64 = 1e-2;

/// Default of [`RunOptions::settle_tol`] (the table below uses it).
pub const SETTLE_TOL: f64 = 1e-9;
/// Rounding floor of the change of a revolution's start state: the state
/// at the crossing carries ~1e-14 of rounding, so successive starts of a
/// periodic motion differ by up to that; a change below this counts as
/// none (and settle_tol may not be smaller).
pub const SETTLE_NOISE: f64 = 4e-13;
/// Band of the settling time: the one-revolution mean crank speed stays
/// within ±2 % of its final value from `t_speed_2pct` on.
pub const SETTLE_BAND: f64 = 0.02;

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

/// A value given to a run option by name (the binding turns Python values
/// into these), or read back from [`RunOptions::values`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionValue<'a> {
    /// A number option's value.
    Number(f64),
    /// A choice option's name.
    Name(&'a str),
    /// A flag's value.
    Flag(bool),
    /// Off (`tol=None`): only an option that may be off takes it.
    Off,
}

impl OptionValue<'_> {
    /// What the value is, for "x does not take ...".
    fn what(&self) -> &'static str {
        match self {
            OptionValue::Number(_) => "a number",
            OptionValue::Name(_) => "a name",
            OptionValue::Flag(_) => "true or false",
            OptionValue::Off => "None",
        }
    }
}

/// A type a run option can have: its kind, and how it is set from and
/// read as an [`OptionValue`]. `f64` (a number), `Option<f64>` (a number
/// that may be off), `bool` (a flag) and every `choice!` enum.
pub trait OptionType: Copy {
    /// The kind of value (a number's unit comes from the table).
    const KIND: OptionKind;
    /// The option's value from `v`; None if `v` is of another kind.
    fn from_value(v: OptionValue<'_>) -> Option<Result<Self>>;
    /// The value as an [`OptionValue`].
    fn to_value(self) -> OptionValue<'static>;
}

impl OptionType for f64 {
    const KIND: OptionKind = OptionKind::Number("");
    fn from_value(v: OptionValue<'_>) -> Option<Result<Self>> {
        match v {
            OptionValue::Number(x) => Some(Ok(x)),
            _ => None,
        }
    }
    fn to_value(self) -> OptionValue<'static> {
        OptionValue::Number(self)
    }
}

impl OptionType for Option<f64> {
    const KIND: OptionKind = OptionKind::Number("");
    fn from_value(v: OptionValue<'_>) -> Option<Result<Self>> {
        match v {
            OptionValue::Number(x) => Some(Ok(Some(x))),
            OptionValue::Off => Some(Ok(None)),
            _ => None,
        }
    }
    fn to_value(self) -> OptionValue<'static> {
        self.map_or(OptionValue::Off, OptionValue::Number)
    }
}

impl OptionType for bool {
    const KIND: OptionKind = OptionKind::Flag;
    fn from_value(v: OptionValue<'_>) -> Option<Result<Self>> {
        match v {
            OptionValue::Flag(b) => Some(Ok(b)),
            _ => None,
        }
    }
    fn to_value(self) -> OptionValue<'static> {
        OptionValue::Flag(self)
    }
}

/// One line of [`RUN_OPTIONS`]: the option's name, the kind of value it
/// takes (a number with its unit) and what it is, in a few words.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OptionEntry {
    pub name: &'static str,
    pub kind: OptionKind,
    pub text: &'static str,
}

impl OptionEntry {
    /// The entry of a table line; a number must give its unit, nothing
    /// else may (checked when the table is compiled).
    const fn new(
        name: &'static str,
        kind: OptionKind,
        unit: &'static str,
        text: &'static str,
    ) -> Self {
        let kind = match kind {
            OptionKind::Number(_) => {
                assert!(
                    !unit.is_empty(),
                    "a number run option needs its unit: name [\"unit\"]"
                );
                OptionKind::Number(unit)
            }
            other => {
                assert!(unit.is_empty(), "only a number run option has a unit");
                other
            }
        };
        OptionEntry { name, kind, text }
    }
}

/// The one table of the run options: each line gives the field's doc, its
/// name, a number's unit in brackets, its Rust type (the kind follows from
/// it: [`OptionType`]), its default and what it is in a few words (the
/// text Python and the command line show). The struct [`RunOptions`], its
/// `Default`, [`RUN_OPTIONS`], [`RunOptions::set`] and
/// [`RunOptions::values`] all come from it; `validate` (the rules) is
/// written out below.
macro_rules! options_table {
    ($( $(#[$doc:meta])* $field:ident $([$unit:literal])? : $ty:ty = $default:expr, $text:literal; )*) => {
        /// How to run a design: the time grid, the model options and the
        /// initial state. The drive is given beside it.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct RunOptions {
            $( $(#[$doc])* pub $field: $ty, )*
        }

        impl Default for RunOptions {
            fn default() -> Self {
                RunOptions { $( $field: $default, )* }
            }
        }

        /// Number of run options.
        pub const N_OPTIONS: usize = [$( stringify!($field), )*].len();

        /// The run options, in field order: name, kind (a number with its
        /// unit), what it is.
        pub const RUN_OPTIONS: &[OptionEntry] = &[
            $( OptionEntry::new(
                stringify!($field),
                <$ty as OptionType>::KIND,
                concat!("" $(, $unit)?),
                $text,
            ), )*
        ];

        impl RunOptions {
            /// Set the option `name` to `v`: an unknown name is an
            /// `UnknownName` error with a did-you-mean, a value of the
            /// wrong kind a `WrongType` error ("dt does not take None"), a
            /// choice that does not exist an `UnknownName` error naming
            /// the option. The values are checked by [`RunOptions::validate`].
            pub fn set(&mut self, name: &str, v: OptionValue<'_>) -> Result<()> {
                match name {
                    $( stringify!($field) => match <$ty as OptionType>::from_value(v) {
                        Some(x) => self.$field = x?,
                        None => return Err(Self::kind_error(name, v.what())),
                    }, )*
                    _ => return Err(Self::kind_error(name, v.what())),
                }
                Ok(())
            }

            /// Every option's name and value, in the order of [`RUN_OPTIONS`].
            pub fn values(&self) -> [(&'static str, OptionValue<'static>); N_OPTIONS] {
                [$( (stringify!($field), self.$field.to_value()), )*]
            }
        }
    };
}

options_table! {
    /// End time [s].
    t_end ["s"]: f64 = 1.0, "end time of the run";
    /// Fixed RK4 step [s].
    dt ["s"]: f64 = DT, "fixed RK4 step";
    /// The cylinder model (docs/model.md §4).
    cylinder: Cylinder = Cylinder::Pneumatic, "cylinder model";
    /// The velocity map at a stage change (docs/model.md §6).
    impact: Impact = Impact::Plastic, "velocity map at a stage change";
    /// The intermittent mechanism, or the plain slider–crank.
    mechanism: Mechanism = Mechanism::Intermittent, "intermittent or conventional slider-crank";
    /// Initial crank angle [rad].
    theta0 ["rad"]: f64 = 0.0, "initial crank angle";
    /// Initial crank speed [rad/s] (ignored at constant speed).
    omega0 ["rad/s"]: f64 = 0.0, "initial crank speed, ignored at constant speed";
    /// Locate each stage change (true, the default). false switches the
    /// stage at the end of the step that crossed it, without landing on θb:
    /// only for showing what that costs (RK4 falls to first order).
    locate_events: bool = true,
        "land each step on every stage change (false: step across, 1st order)";
    /// Stop at t_end, or as soon as the motion has settled.
    until: Until = Until::TEnd,
        "stop at t_end, or once the motion has settled (t_end is then a time limit)";
    /// Relative tolerance of "settled": the estimated distance of a
    /// revolution's start state (θ̇ and the drive's state) from the periodic
    /// orbit [1].
    settle_tol ["1"]: f64 = SETTLE_TOL,
        "relative distance from the periodic orbit that counts as settled";
    /// Compute the per-revolution load metrics (docs/metrics.md, "Loads"):
    /// off by default (NaN), as they cost a batch its SIMD kernel — with
    /// `loads` each design of a batch runs on the scalar path, which gives
    /// `simulate`'s bits. The load channels of `simulate` are always there.
    loads: bool = false,
        "compute the load metrics (bearing, cylinder, guide and stop forces; off by default: NaN)";
    /// Relative accuracy target [1]: `Some(tol)` chooses each design's step
    /// for it ([`crate::run::step_choice`], docs/accuracy.md) and `dt` is not used;
    /// `None` (the default) runs the fixed step `dt`.
    tol ["1"]: Option<f64> = None,
        "relative accuracy target: each design's step is chosen for it (dt unused; off by default)";
}

impl RunOptions {
    /// The names of the run options, in the order of [`RUN_OPTIONS`].
    pub fn names() -> Vec<&'static str> {
        RUN_OPTIONS.iter().map(|o| o.name).collect()
    }

    fn kind_error(name: &str, what: &str) -> Error {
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
        use OptionValue::{Flag, Name, Number, Off};
        let mut o = RunOptions::default();
        o.set("dt", Number(2e-4)).unwrap();
        o.set("impact", Name("continuous")).unwrap();
        assert_eq!((o.dt, o.impact), (2e-4, Impact::Continuous));
        o.set("tol", Number(1e-7)).unwrap();
        assert_eq!(o.tol, Some(1e-7));
        o.set("tol", Off).unwrap();
        assert_eq!(o.tol, None);
        o.set("locate_events", Flag(false)).unwrap();
        assert!(!o.locate_events);
        assert_eq!(
            o.set("dtt", Number(1.0)).unwrap_err().rule,
            Rule::UnknownName
        );
        let e = o.set("cylinder", Number(1.0)).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("cylinder", Rule::WrongType));
        assert_eq!(e.message, "cylinder does not take a number");
        assert_eq!(
            o.set("dt", Off).unwrap_err().message,
            "dt does not take None"
        );
        assert_eq!(
            o.set("until", Flag(true)).unwrap_err().message,
            "until does not take true or false"
        );
        assert_eq!(
            o.set("locate_events", Name("yes")).unwrap_err().message,
            "locate_events does not take a name"
        );
        let e = o.set("until", Name("setled")).unwrap_err();
        assert_eq!((e.param.as_str(), e.rule), ("until", Rule::UnknownName));
        assert_eq!(
            RunOptions { dt: 0.0, ..o }.validate().unwrap_err().param,
            "dt"
        );
    }

    #[test]
    fn the_table_makes_the_struct_its_defaults_and_the_list() {
        let d = RunOptions::default();
        assert_eq!(RUN_OPTIONS.len(), N_OPTIONS);
        let names: Vec<_> = d.values().iter().map(|(n, _)| *n).collect();
        assert_eq!(names, RunOptions::names());
        assert_eq!(
            names,
            [
                "t_end",
                "dt",
                "cylinder",
                "impact",
                "mechanism",
                "theta0",
                "omega0",
                "locate_events",
                "until",
                "settle_tol",
                "loads",
                "tol"
            ]
        );
        assert_eq!((d.dt, d.settle_tol, d.tol), (DT, SETTLE_TOL, None));
        assert_eq!((d.cylinder, d.until), (Cylinder::Pneumatic, Until::TEnd));
        assert!(d.locate_events && !d.loads);
        d.validate().unwrap();
        // each default set back by name gives the default again, and its
        // value is of the entry's kind
        for ((name, v), e) in d.values().into_iter().zip(RUN_OPTIONS) {
            assert_eq!(name, e.name);
            let mut o = RunOptions {
                t_end: 7.0,
                dt: 1e-3,
                cylinder: Cylinder::Hooke,
                impact: Impact::Continuous,
                mechanism: Mechanism::Conventional,
                theta0: 1.0,
                omega0: 2.0,
                locate_events: false,
                until: Until::Settled,
                settle_tol: 1e-6,
                loads: true,
                tol: Some(1e-5),
            };
            o.set(name, v).unwrap();
            assert_eq!(o.values().iter().find(|(n, _)| *n == name).unwrap().1, v);
            match (e.kind, v) {
                (OptionKind::Number(unit), OptionValue::Number(_) | OptionValue::Off) => {
                    assert!(!unit.is_empty(), "{name}")
                }
                (OptionKind::Choice(c), OptionValue::Name(s)) => assert!(c.contains(&s), "{name}"),
                (OptionKind::Flag, OptionValue::Flag(_)) => {}
                _ => panic!("{name}: {:?} is not a {:?}", v, e.kind),
            }
        }
        let unit = |n: &str| RUN_OPTIONS.iter().find(|e| e.name == n).unwrap().kind;
        assert_eq!(unit("omega0"), OptionKind::Number("rad/s"));
        assert_eq!(unit("until"), OptionKind::Choice(Until::NAMES));
    }
}
