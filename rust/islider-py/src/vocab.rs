//! The core's tables, exported: `_core.vocabulary()` is where Python reads
//! every name, unit, long name, definition, choice and rule text.

use crate::convert::option_value;
use islider_core::design::cam::CamLaw;
use islider_core::error::RULES;
use islider_core::metrics::table::Accuracy;
use islider_core::model::kinematics::CONSTRAINTS;
use islider_core::model::params::PARAMS;
use islider_core::options::{OptionKind, CHOICES, RUN_OPTIONS};
use islider_core::series::time_series::CHANNELS;
use islider_core::Params;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The vocabularies: {"params": [(name, unit, long_name, default)],
/// "metrics": [(name, unit, long_name, definition, accuracy)], "accuracy":
/// [(class, what it means)], "channels": [(name,
/// unit, long_name)], "choices": {option or "cam_law": [names]}, "rules":
/// [(code, name, condition, text, lhs, op, rhs, fix)], "run_options": [(name,
/// kind, unit, choices, text, default)]} (a number's unit, a choice's
/// names; the default as Python has it, None for off).
#[pyfunction]
pub fn vocabulary(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let defaults = Params::default().to_array();
    let params = PyList::empty(py);
    for (e, v) in PARAMS.iter().zip(defaults) {
        params.append((e.name, e.unit, e.long_name, v))?;
    }
    d.set_item("params", params)?;
    let metrics = PyList::empty(py);
    for c in islider_core::metrics::table::columns() {
        metrics.append((c.name, c.unit, c.long_name, c.definition, c.accuracy.name()))?;
    }
    d.set_item("metrics", metrics)?;
    let accuracy = PyList::empty(py);
    for name in Accuracy::NAMES {
        let a = Accuracy::parse(name).map_err(crate::errors::to_py)?;
        accuracy.append((a.name(), a.text()))?;
    }
    d.set_item("accuracy", accuracy)?;
    let channels = PyList::empty(py);
    for e in CHANNELS {
        channels.append((e.name, e.unit, e.long_name))?;
    }
    d.set_item("channels", channels)?;
    let choices = PyDict::new(py);
    for (opt, names) in CHOICES {
        choices.set_item(*opt, names.to_vec())?;
    }
    choices.set_item("constraint", CONSTRAINTS.to_vec())?;
    // the cam laws, a choice of `cam_law()` (not a run option)
    choices.set_item(CamLaw::OPTION, CamLaw::NAMES.to_vec())?;
    d.set_item("choices", choices)?;
    let rules = PyList::empty(py);
    for r in RULES {
        let (lhs, op, rhs) = r.comparison();
        rules.append((
            r.code(),
            r.name(),
            r.condition(),
            r.text(),
            lhs,
            op,
            rhs,
            r.fix(),
        ))?;
    }
    d.set_item("rules", rules)?;
    let opts = PyList::empty(py);
    let defaults = islider_core::RunOptions::default().values();
    for (e, (_, default)) in RUN_OPTIONS.iter().zip(defaults) {
        let (kind, unit, choices): (_, _, &[&str]) = match e.kind {
            OptionKind::Number(unit) => ("number", unit, &[]),
            OptionKind::Choice(c) => ("choice", "", c),
            OptionKind::Flag => ("flag", "", &[]),
        };
        let default = option_value(py, default)?;
        opts.append((e.name, kind, unit, choices.to_vec(), e.text, default))?;
    }
    d.set_item("run_options", opts)?;
    let limits = PyList::empty(py);
    for e in islider_core::design::motor::LIMITS {
        limits.append((e.name, e.unit, e.metric, e.definition))?;
    }
    d.set_item("motor_limits", limits)?;
    // the magnitudes a typed value can plausibly have, by kind
    let plausible = PyList::empty(py);
    for e in islider_core::vocab::PLAUSIBLE {
        plausible.append((
            e.kind,
            e.unit,
            e.names.to_vec(),
            e.lo,
            e.hi,
            e.meant.to_vec(),
        ))?;
    }
    d.set_item("plausible", plausible)?;
    // names renamed to say what they are: (old, new), read for one release
    // with a deprecation warning (the metrics', and the motor check's columns)
    let renamed = PyList::empty(py);
    for (old, new) in islider_core::metrics::table::RENAMED {
        renamed.append((*old, *new))?;
    }
    let limit_names = islider_core::design::motor::LIMITS.iter().map(|e| e.name);
    for name in limit_names.chain([islider_core::design::motor::ENVELOPE]) {
        renamed.append((
            format!("{}{name}", islider_core::design::motor::FORMER_PREFIX),
            islider_core::design::motor::utilisation_column(name),
        ))?;
    }
    d.set_item("renamed", renamed)?;
    let loads = PyList::empty(py);
    for e in islider_core::design::load_limits::LOAD_LIMITS {
        loads.append((e.name, e.unit, e.metrics.to_vec(), e.definition))?;
    }
    d.set_item("load_limits", loads)?;
    Ok(d)
}

/// Index of `name` in `known`, or UnknownNameError with a did-you-mean
/// (the core's one lookup; `what`: "parameter", "metric", ...).
#[pyfunction]
#[pyo3(signature = (what, name, known, context = ""))]
pub fn lookup(
    what: &str,
    name: &Bound<'_, PyAny>,
    known: Vec<String>,
    context: &str,
) -> PyResult<usize> {
    let name = crate::convert::name_of_any(name);
    let known: Vec<&str> = known.iter().map(String::as_str).collect();
    islider_core::vocab::lookup(what, context, &name, &known).map_err(crate::errors::to_py)
}
