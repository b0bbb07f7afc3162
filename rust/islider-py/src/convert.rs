//! Conversions from Python values to core types, with errors that name the
//! parameter. No physics here.

use islider_core::{Cylinder, Drive, Impact, Mechanism, Params, PmControl};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A float from a Python value, or TypeError naming the parameter.
pub fn float_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a real number, not bool"
        )));
    }
    v.extract::<f64>().map_err(|_| {
        let tn = v
            .get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!("{name} must be a real number, not {tn}"))
    })
}

/// Params from a dict of field -> float (missing fields take the paper defaults).
pub fn params_of(d: &Bound<'_, PyDict>) -> PyResult<Params> {
    let mut p = Params::default();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err("parameter names must be str"))?;
        let i = Params::field_index(&key).ok_or_else(|| {
            PyValueError::new_err(format!(
                "unknown parameter '{key}': the fields are {}",
                islider_core::params::FIELDS.join(", ")
            ))
        })?;
        p.set_index(i, float_of(&key, &v)?);
    }
    Ok(p)
}

pub fn cylinder_of(s: &str) -> PyResult<Cylinder> {
    match s {
        "pneumatic" => Ok(Cylinder::Pneumatic),
        "spring" => Ok(Cylinder::Spring),
        "hooke" => Ok(Cylinder::Hooke),
        _ => Err(PyValueError::new_err(format!(
            "cylinder='{s}' must be one of 'pneumatic', 'spring', 'hooke'"
        ))),
    }
}

pub fn impact_of(s: &str) -> PyResult<Impact> {
    match s {
        "plastic" => Ok(Impact::Plastic),
        "continuous" => Ok(Impact::Continuous),
        _ => Err(PyValueError::new_err(format!(
            "impact='{s}' must be one of 'plastic', 'continuous'"
        ))),
    }
}

pub fn mechanism_of(s: &str) -> PyResult<Mechanism> {
    match s {
        "intermittent" => Ok(Mechanism::Intermittent),
        "conventional" => Ok(Mechanism::Conventional),
        _ => Err(PyValueError::new_err(format!(
            "mechanism='{s}' must be one of 'intermittent', 'conventional'"
        ))),
    }
}

fn get(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => float_of(key, &v).map(Some),
    }
}

fn req(d: &Bound<'_, PyDict>, key: &str, kind: &str) -> PyResult<f64> {
    get(d, key)?.ok_or_else(|| PyValueError::new_err(format!("{kind} needs {key}")))
}

/// A drive from its spec dict {"kind": "constant_speed" | "dc" | "pm", ...}.
pub fn drive_of(d: &Bound<'_, PyDict>) -> PyResult<Drive> {
    let kind: String = d
        .get_item("kind")?
        .ok_or_else(|| PyValueError::new_err("drive spec needs 'kind'"))?
        .extract()?;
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
        "pm" => {
            let iq = get(d, "iq")?;
            let speed_ref = get(d, "speed_ref")?;
            let control = match (iq, speed_ref) {
                (Some(iq), None) => PmControl::Current { iq },
                (None, Some(speed_ref)) => PmControl::Speed {
                    speed_ref,
                    kp: req(d, "kp", "PmServo with speed_ref")?,
                    ki: get(d, "ki")?.unwrap_or(0.0),
                    iq_max: get(d, "iq_max")?.unwrap_or(f64::INFINITY),
                },
                (Some(_), Some(_)) => {
                    return Err(PyValueError::new_err(
                        "PmServo takes either iq (constant current) or speed_ref (speed loop), not both",
                    ))
                }
                (None, None) => {
                    return Err(PyValueError::new_err(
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
        other => {
            return Err(PyValueError::new_err(format!(
                "drive kind '{other}' must be 'constant_speed', 'dc' or 'pm'"
            )))
        }
    };
    drive.validate().map_err(crate::errors::to_py)?;
    Ok(drive)
}
