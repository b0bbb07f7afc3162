//! Validation of designs, drives and run options, and the functions of a
//! design alone (critical angles, dwell angles, inverse design).

use crate::convert::{drive_of, float_of, mechanism_of, options_dict, params_of, run_options_of};
use crate::errors::to_py;
use islider_core::model::kinematics;
use islider_core::Mechanism;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Validate a params dict: the mechanism-independent rules when
/// `mechanism` is None, else every rule of that mechanism (DesignError).
#[pyfunction]
#[pyo3(signature = (params, mechanism = None))]
pub fn validate_params(
    params: &Bound<'_, PyDict>,
    mechanism: Option<Bound<'_, PyAny>>,
) -> PyResult<()> {
    let p = params_of(params)?;
    match mechanism {
        None => p.validate_common(),
        Some(m) => p.validate(mechanism_of(&m)? == Mechanism::Intermittent),
    }
    .map_err(to_py)
}

/// Validate a drive spec dict.
#[pyfunction]
pub fn validate_drive(drive: &Bound<'_, PyDict>) -> PyResult<()> {
    drive_of(drive).map(|_| ())
}

/// θ1..θ4 [rad].
#[pyfunction]
pub fn critical_angles<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = params_of(params)?;
    let t = kinematics::critical_angles(&p).map_err(to_py)?;
    Ok(t.to_vec().into_pyarray(py))
}

/// (2 θ1, θ3 − θ2) [rad].
#[pyfunction]
pub fn dwell_angles(params: &Bound<'_, PyDict>) -> PyResult<(f64, f64)> {
    let p = params_of(params)?;
    kinematics::dwell_angles(&p).map_err(to_py)
}

/// (d, e) [m] giving the wanted dwell angles [rad], from lengths that
/// break no rule of every mechanism.
#[pyfunction]
pub fn design_stops(
    dwell_angle_right: &Bound<'_, PyAny>,
    dwell_angle_left: &Bound<'_, PyAny>,
    params: &Bound<'_, PyDict>,
) -> PyResult<(f64, f64)> {
    let right = float_of("dwell_angle_right", dwell_angle_right)?;
    let left = float_of("dwell_angle_left", dwell_angle_left)?;
    let p = params_of(params)?;
    p.validate_common().map_err(to_py)?;
    islider_core::design::inverse::design_stops(right, left, &p).map_err(to_py)
}

/// Validate a run-options dict (every option checked by the core) and
/// return every option as the core read it (floats, names, bools, None for
/// off; the defaults for those not given): the one conversion of the
/// options' values, which `RunOptions` keeps.
#[pyfunction]
pub fn validate_run_options<'py>(
    py: Python<'py>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    options_dict(py, &run_options_of(options)?)
}
