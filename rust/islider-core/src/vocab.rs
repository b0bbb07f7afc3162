//! The shape of the vocabularies (parameters, metrics, channels, option
//! choices) and the one lookup of a name in any of them. Each table lives
//! with what it describes (`model::params::PARAMS`,
//! `metrics::table::columns`, `series::time_series::CHANNELS`, `options`'
//! choice enums, `error::RULES`); the
//! binding exports them to Python, where every label, unit, help text and
//! "unknown name" message is read from them.

use crate::error::{Error, Result, Rule};

/// One named quantity: a parameter, a metric column or a series channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The name as users spell it (`d`, `dwell_right`, `omega`).
    pub name: &'static str,
    /// SI unit (`m`, `rad/s`, `N m`; `1` for dimensionless).
    pub unit: &'static str,
    /// A few words saying what it is (`right stop`).
    pub long_name: &'static str,
    /// Its definition in one sentence (empty where the long name says all).
    pub definition: &'static str,
}

/// The magnitudes a value of one kind can have for this mechanism, as it
/// is typed: outside them a bare number is probably in another unit (a
/// length of 65 m meant as 65 mm, a crank speed of 600 rad/s meant as 600
/// rpm). The binding exports the table; the package warns of such a bare
/// number (Python API) or refuses such typed text, naming the first of
/// `meant` that brings the value inside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plausible {
    /// What the values are ("length", "crank speed", ...), for the message.
    pub kind: &'static str,
    /// Their SI unit.
    pub unit: &'static str,
    /// The keys of this kind: `*` every key of SI unit `unit`, `dwell_*`
    /// every key that starts so, else the name itself.
    pub names: &'static [&'static str],
    /// Smallest and largest plausible |value| [unit] (0 is always plausible).
    pub lo: f64,
    pub hi: f64,
    /// The units a designer may have meant instead, tried in order.
    pub meant: &'static [&'static str],
}

/// The plausible magnitudes ([`Plausible`]). Lengths: the paper's are 50 to
/// 160 mm; masses up to 10 t; dwell times 0.1 ms to 10 s; the crank turns at
/// 4 to 70 rad/s in the paper (200 rad/s is about 1900 rpm); a geared
/// motor's shaft up to about 9500 rpm.
pub const PLAUSIBLE: &[Plausible] = &[
    Plausible {
        kind: "length",
        unit: "m",
        names: &["*"],
        lo: 1e-4,
        hi: 5.0,
        meant: &["mm", "cm", "m", "in"],
    },
    Plausible {
        kind: "mass",
        unit: "kg",
        names: &["*"],
        lo: 0.0,
        hi: 1e4,
        meant: &["g", "kg"],
    },
    Plausible {
        kind: "dwell",
        unit: "s",
        names: &["dwell_*"],
        lo: 1e-4,
        hi: 10.0,
        meant: &["ms", "s"],
    },
    Plausible {
        kind: "speed",
        unit: "rad/s",
        names: &["omega", "speed_ref"],
        lo: 0.0,
        hi: 200.0,
        meant: &["rpm", "rad/s", "deg/s"],
    },
    Plausible {
        kind: "motor speed",
        unit: "rad/s",
        names: &["speed_max"],
        lo: 0.0,
        hi: 1000.0,
        meant: &["rpm", "rad/s", "deg/s"],
    },
];

/// The names of a table, for lookups.
pub fn names(entries: &[Entry]) -> Vec<&'static str> {
    entries.iter().map(|e| e.name).collect()
}

/// The closest known name, if one is close enough to be a likely typo.
pub fn did_you_mean<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let mut best: Option<(&str, f64)> = None;
    for k in known {
        let s = strsim::jaro_winkler(&name.to_lowercase(), &k.to_lowercase());
        if s >= 0.75 && best.is_none_or(|(_, b)| s > b) {
            best = Some((k, s));
        }
    }
    best.map(|(k, _)| k)
}

/// Index of `name` in `known`, or the one error for an unknown name:
/// `what` says what kind of name it is ("parameter", "option", "metric",
/// "channel", "drive option"), `context` where it was given (e.g.
/// "designs"); the message has a did-you-mean and lists the known names.
pub fn lookup(what: &str, context: &str, name: &str, known: &[&str]) -> Result<usize> {
    if let Some(i) = known.iter().position(|k| *k == name) {
        return Ok(i);
    }
    let hint =
        did_you_mean(name, known).map_or(String::new(), |k| format!(" (did you mean '{k}'?)"));
    let ctx = if context.is_empty() {
        String::new()
    } else {
        format!("{context}: ")
    };
    Err(Error::new(
        name,
        Rule::UnknownName,
        format!(
            "{ctx}unknown {what} '{name}'{hint}; the {what}s are {}",
            known.join(", ")
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_suggest_the_closest() {
        let known = ["dwell_right", "dwell_left", "omega_mean"];
        let e = lookup("metric", "", "dwel_right", &known).unwrap_err();
        assert_eq!(e.rule, Rule::UnknownName);
        assert!(
            e.message.contains("did you mean 'dwell_right'"),
            "{}",
            e.message
        );
        assert_eq!(lookup("metric", "", "omega_mean", &known), Ok(2));
        let e = lookup("metric", "x", "zzz", &known).unwrap_err();
        assert!(!e.message.contains("did you mean"), "{}", e.message);
        assert!(
            e.message.starts_with("x: unknown metric 'zzz'"),
            "{}",
            e.message
        );
    }
}
