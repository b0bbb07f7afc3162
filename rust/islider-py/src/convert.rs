//! Conversions from Python values to core types, with errors that name the
//! parameter (all through `errors::to_py`), and of the run options back
//! (`options_dict`). No physics, no rules: the core checks every value.

use crate::errors::{to_py, wrong_type};
use islider_core::batch::parallel::Designs;
use islider_core::drives::DRIVE_KINDS;
use islider_core::error::{MAG_MAX, MAG_MIN};
use islider_core::model::params::FIELDS;
use islider_core::options::{OptionKind, OptionValue, RUN_OPTIONS};
use islider_core::vocab::lookup;
use islider_core::{Drive, Error, Mechanism, Params, PmControl, Rule, RunOptions};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt, PyNone};

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Longest text of a value shown in a message (messages stay one short line).
const SHOWN_MAX: usize = 40;

/// A value as a message shows it: its repr, an int of many digits in
/// scientific notation with its digit count, anything longer than
/// [`SHOWN_MAX`] characters cut with "...".
pub fn shown(v: &Bound<'_, PyAny>) -> String {
    if v.is_exact_instance_of::<PyInt>() {
        if let Some(text) = big_int(v) {
            return text;
        }
    }
    let text = v
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| type_name(v));
    cut(&text)
}

/// An int of more than 24 digits in scientific notation with its digit
/// count (None for a shorter one), without its repr: an int of more than
/// 4300 digits has none (`sys.get_int_max_str_digits`).
fn big_int(v: &Bound<'_, PyAny>) -> Option<String> {
    let bits: u64 = v.call_method0("bit_length").ok()?.extract().ok()?;
    if bits <= 80 {
        return None;
    }
    let abs = v.call_method0("__abs__").ok()?;
    let e: f64 = v
        .py()
        .import("math")
        .ok()?
        .call_method1("log10", (abs,))
        .ok()?
        .extract()
        .ok()?;
    let sign = if v.lt(0).unwrap_or(false) { "-" } else { "" };
    let d = e.floor();
    Some(format!(
        "{sign}{:.3}e+{d} (an int of {} digits)",
        10f64.powf(e - d),
        d + 1.0
    ))
}

/// `text` cut to [`SHOWN_MAX`] characters ("..." at the end if it was longer).
fn cut(text: &str) -> String {
    match text.char_indices().nth(SHOWN_MAX) {
        None => text.to_string(),
        Some((i, _)) => format!("{}...", &text[..i]),
    }
}

/// Whether `v` is a bool: Python's, or numpy's (`np.True_`, `np.bool_`).
fn is_bool(v: &Bound<'_, PyAny>) -> bool {
    if v.is_instance_of::<PyBool>() {
        return true;
    }
    let t = v.get_type();
    let module = t.module().map(|m| m.to_string()).unwrap_or_default();
    module == "numpy" && matches!(type_name(v).as_str(), "bool" | "bool_")
}

/// The error of a count (threads, record_every) too large for this
/// machine, showing its value (the rule of a count out of its range).
fn too_large(name: &str, v: &Bound<'_, PyAny>, range: &str) -> PyErr {
    to_py(Error::new(
        name,
        Rule::BadOption,
        format!("{name}={} is too large: {range}", shown(v)),
    ))
}

/// A float from a Python value, or TypeError naming the parameter. Python
/// ints too large for a float are a DesignError (out_of_range), not an
/// OverflowError.
pub fn float_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if is_bool(v) {
        return Err(wrong_type(
            name,
            format!("{name} must be a real number, not bool"),
        ));
    }
    match v.extract::<f64>() {
        Ok(x) => Ok(x),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(v.py()) => {
            // the core's message of the rule, with the int as given
            Err(to_py(Error::new(
                name,
                Rule::OutOfRange,
                format!(
                    "{name}={} is outside the range the model represents: |{name}| must be 0 \
                     or in [{MAG_MIN:e}, {MAG_MAX:e}] (SI units)",
                    shown(v)
                ),
            )))
        }
        Err(_) => Err(wrong_type(
            name,
            format!("{name} must be a real number, not {}", type_name(v)),
        )),
    }
}

/// A str from a Python value, or TypeError naming the parameter.
pub fn str_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    v.extract::<String>()
        .map_err(|_| wrong_type(name, format!("{name} must be a str, not {}", type_name(v))))
}

/// A name (of a parameter, an option, ...) from a Python value: a str,
/// cut to a length no known name has (the message that refuses it stays
/// short), or TypeError naming `what`.
pub fn name_of(what: &str, v: &Bound<'_, PyAny>) -> PyResult<String> {
    str_of(what, v).map(|s| {
        if s.chars().count() > 2 * SHOWN_MAX {
            cut(&s)
        } else {
            s
        }
    })
}

/// A name to look up from any Python value: a str as [`name_of`] gives
/// it, anything else as a message shows it (it is then unknown).
pub fn name_of_any(v: &Bound<'_, PyAny>) -> String {
    name_of("name", v).unwrap_or_else(|_| shown(v))
}

/// One of the choices `names` of `name`, as a str (the core looks it up);
/// anything but a str is a TypeError naming the parameter and its choices.
pub fn choice_of(name: &str, v: &Bound<'_, PyAny>, names: &[&str]) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(if s.chars().count() > 2 * SHOWN_MAX {
            cut(&s)
        } else {
            s
        });
    }
    let choices: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    Err(wrong_type(
        name,
        format!(
            "{name}={} must be one of {} (a str), not {}",
            shown(v),
            choices.join(", "),
            type_name(v)
        ),
    ))
}

/// The mechanism named by a Python value (TypeError or UnknownNameError
/// naming `mechanism` otherwise).
pub fn mechanism_of(v: &Bound<'_, PyAny>) -> PyResult<Mechanism> {
    Mechanism::parse(&choice_of("mechanism", v, Mechanism::NAMES)?).map_err(to_py)
}

/// A flag from a Python value: a bool (numpy's too), or TypeError naming
/// the parameter.
pub fn flag_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    if !is_bool(v) {
        return Err(wrong_type(
            name,
            format!(
                "{name}={} must be True or False, not {}",
                shown(v),
                type_name(v)
            ),
        ));
    }
    v.is_truthy()
}

/// A positive count (record_every) from a Python int (numpy's too); an int
/// too large for this machine is an error showing its value.
pub fn count_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    count_in(name, v, &format!("must be in 1..={}", usize::MAX))
}

/// The number of threads: an int in 1..=max_threads() (the core's check).
pub fn threads_of(v: &Bound<'_, PyAny>) -> PyResult<usize> {
    use islider_core::batch::parallel::{check_threads, max_threads};
    let range = format!(
        "must be in 1..={} (isl.MAX_THREADS), or None for all cores",
        max_threads()
    );
    check_threads(count_in("threads", v, &range)?).map_err(to_py)
}

/// A count >= 1 from a Python int; one too large for a usize is an error
/// showing its value and the `range` wanted (the caller checks the rest).
fn count_in(name: &str, v: &Bound<'_, PyAny>, range: &str) -> PyResult<usize> {
    let not_int = || {
        wrong_type(
            name,
            format!("{name}={} must be an int, not {}", shown(v), type_name(v)),
        )
    };
    if is_bool(v) {
        return Err(not_int());
    }
    let n: i128 = match v.extract::<i128>() {
        Ok(n) => n,
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(v.py()) => {
            if v.lt(0).unwrap_or(false) {
                i128::MIN // below 1: refused next
            } else {
                return Err(too_large(name, v, range));
            }
        }
        Err(_) => return Err(not_int()),
    };
    if n < 1 {
        return Err(to_py(Error::new(
            name,
            Rule::NotPositive,
            format!("{name}={} must be >= 1", shown(v)),
        )));
    }
    usize::try_from(n).map_err(|_| too_large(name, v, range))
}

/// Params from a dict of field -> float (missing fields take the paper defaults).
pub fn params_of(d: &Bound<'_, PyDict>) -> PyResult<Params> {
    let mut p = Params::default();
    for (k, v) in d.iter() {
        let key = name_of("parameter name", &k)?;
        let i = lookup("parameter", "", &key, &FIELDS).map_err(to_py)?;
        p.set_index(i, float_of(&key, &v)?);
    }
    Ok(p)
}

/// Run options from a dict of option -> value (missing ones take the
/// defaults): a number is a real number, a choice a str, a flag a bool, and
/// None switches an option that may be off (tol) off.
pub fn run_options_of(d: &Bound<'_, PyDict>) -> PyResult<RunOptions> {
    let mut o = RunOptions::default();
    let names = RunOptions::names();
    for (k, v) in d.iter() {
        let key = name_of("option name", &k)?;
        let i = lookup("run option", "", &key, &names).map_err(to_py)?;
        // None: an option that may be off (tol) is off; the others say what they take
        if v.is_none() && o.set(&key, OptionValue::Off).is_ok() {
            continue;
        }
        let name;
        let value = match RUN_OPTIONS[i].kind {
            OptionKind::Number(_) => OptionValue::Number(float_of(&key, &v)?),
            OptionKind::Choice(names) => {
                name = choice_of(&key, &v, names)?;
                OptionValue::Name(&name)
            }
            OptionKind::Flag => OptionValue::Flag(flag_of(&key, &v)?),
        };
        o.set(&key, value).map_err(to_py)?;
    }
    o.validate().map_err(to_py)?;
    Ok(o)
}

/// An option's value as Python has it: a float, a str, a bool or None (off).
pub fn option_value<'py>(py: Python<'py>, v: OptionValue<'_>) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        OptionValue::Number(x) => x.into_pyobject(py)?.into_any(),
        OptionValue::Name(s) => s.into_pyobject(py)?.into_any(),
        OptionValue::Flag(b) => b.into_pyobject(py)?.to_owned().into_any(),
        OptionValue::Off => PyNone::get(py).to_owned().into_any(),
    })
}

/// Every run option of `o` as a dict name -> value, in the table's order.
pub fn options_dict<'py>(py: Python<'py>, o: &RunOptions) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in o.values() {
        d.set_item(name, option_value(py, v)?)?;
    }
    Ok(d)
}

fn get(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => float_of(key, &v).map(Some),
    }
}

fn req(d: &Bound<'_, PyDict>, key: &str, kind: &str) -> PyResult<f64> {
    get(d, key)?.ok_or_else(|| {
        to_py(Error::new(
            key,
            Rule::BadOption,
            format!("{kind} needs {key}"),
        ))
    })
}

fn bad(param: &str, message: &str) -> PyErr {
    to_py(Error::new(param, Rule::BadOption, message.to_string()))
}

/// A drive from its spec dict {"kind": "constant_speed" | "dc" | "pm", ...},
/// validated by the core.
pub fn drive_of(d: &Bound<'_, PyDict>) -> PyResult<Drive> {
    let kind = match d.get_item("kind")? {
        Some(k) => choice_of("kind", &k, DRIVE_KINDS)?,
        None => return Err(bad("kind", "drive spec needs 'kind'")),
    };
    lookup("drive kind", "drive", &kind, DRIVE_KINDS).map_err(to_py)?;
    let drive = match kind.as_str() {
        "constant_speed" => Drive::ConstantSpeed {
            omega: req(d, "omega", "ConstantSpeed")?,
            kt: req(d, "kt", "ConstantSpeed")?,
            bm: req(d, "bm", "ConstantSpeed")?,
        },
        "dc" => Drive::DcMotor {
            kt: req(d, "kt", "DcMotor")?,
            kb: req(d, "kb", "DcMotor")?,
            ra: req(d, "ra", "DcMotor")?,
            la: req(d, "la", "DcMotor")?,
            jm: req(d, "jm", "DcMotor")?,
            bm: req(d, "bm", "DcMotor")?,
            vt: req(d, "vt", "DcMotor")?,
        },
        _ => {
            let iq = get(d, "iq")?;
            let speed_ref = get(d, "speed_ref")?;
            // the speed loop's fields, read (type-checked) whichever mode is used
            let (kp, ki, iq_max) = (get(d, "kp")?, get(d, "ki")?, get(d, "iq_max")?);
            if iq.is_some() {
                if let Some((name, v)) = [("kp", kp), ("ki", ki), ("iq_max", iq_max)]
                    .into_iter()
                    .find_map(|(n, v)| v.map(|v| (n, v)))
                {
                    return Err(bad(
                        name,
                        &format!(
                            "PmServo(iq=...) runs at constant current: {name}={} belongs to the \
                             speed loop (give speed_ref instead of iq)",
                            islider_core::error::val(v)
                        ),
                    ));
                }
            }
            let control = match (iq, speed_ref) {
                (Some(iq), None) => PmControl::Current { iq },
                (None, Some(speed_ref)) => PmControl::Speed {
                    speed_ref,
                    kp: req(d, "kp", "PmServo with speed_ref")?,
                    ki: ki.unwrap_or(0.0),
                    iq_max: iq_max.unwrap_or(f64::INFINITY),
                },
                (Some(_), Some(_)) => {
                    return Err(bad(
                        "iq",
                        "PmServo takes either iq (constant current) or speed_ref (speed loop), not both",
                    ))
                }
                (None, None) => {
                    return Err(bad(
                        "iq",
                        "PmServo needs iq (constant current) or speed_ref with kp, ki (speed loop)",
                    ))
                }
            };
            Drive::PmServo {
                kt: req(d, "kt", "PmServo")?,
                bm: req(d, "bm", "PmServo")?,
                jm: req(d, "jm", "PmServo")?,
                control,
            }
        }
    };
    drive.validate().map_err(to_py)?;
    Ok(drive)
}

/// The designs of a batch: `base` with columns of overrides by field name
/// (lengths checked to broadcast, the core's rule).
pub fn designs_of<'a>(
    base: Params,
    names: &[String],
    columns: &'a [PyReadonlyArray1<'_, f64>],
) -> PyResult<Designs<'a>> {
    if names.len() != columns.len() {
        return Err(bad("designs", "names and columns differ in length"));
    }
    let mut cols = Vec::with_capacity(names.len());
    for (name, c) in names.iter().zip(columns) {
        let i = lookup("parameter", "designs", name, &FIELDS).map_err(to_py)?;
        cols.push((i, c.as_slice()?));
    }
    let len = islider_core::batch::parallel::check_lengths(&cols).map_err(to_py)?;
    Ok(Designs {
        base,
        columns: cols,
        len,
    })
}

/// A limit check's metric column: `metrics[name]` as n values, else an
/// error naming the metric (`check`: the check that needs it, `hint`: how
/// to get it; `per`: what the n values are of).
pub fn metric_column(
    metrics: &Bound<'_, PyDict>,
    name: &str,
    n: usize,
    check: &str,
    hint: &str,
    per: &str,
) -> PyResult<Vec<f64>> {
    let v = metrics.get_item(name)?.ok_or_else(|| {
        to_py(Error::new(
            name,
            Rule::BadOption,
            format!("{check} needs the metric '{name}'{hint}"),
        ))
    })?;
    let a: PyReadonlyArray1<'_, f64> = v.extract()?;
    let a = a.as_slice()?.to_vec();
    if a.len() != n {
        return Err(to_py(Error::new(
            name,
            Rule::BadOption,
            format!("metric '{name}' has {} values for {n} {per}", a.len()),
        )));
    }
    Ok(a)
}
