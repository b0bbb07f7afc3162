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
