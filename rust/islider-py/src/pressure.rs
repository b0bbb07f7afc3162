//! The pressure cylinder's force p·A and the pressure for a force, from
//! the core (`islider_core::model::pressure`).

use crate::convert::params_of;
use crate::errors::to_py;
use islider_core::model::pressure;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The force p·A = pc π bore²/4 [N] of a design's pressure cylinder.
#[pyfunction]
pub fn cylinder_force(params: &Bound<'_, PyDict>) -> PyResult<f64> {
    let p = params_of(params)?;
    Ok(pressure::cylinder_force(p.pc, p.bore))
}

/// The supply pressures pc = force / (π bore²/4) [Pa] at which the design's
/// bore exerts each force [N] (DesignError naming `bore` unless it is > 0,
/// `force` unless each is finite and ≥ 0).
#[pyfunction]
pub fn pressure_for_force<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    force: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let p = params_of(params)?;
    let out = force
        .as_slice()?
        .iter()
        .map(|&f| pressure::pressure_for_force(f, p.bore))
        .collect::<islider_core::Result<Vec<f64>>>()
        .map_err(to_py)?;
    Ok(out.into_pyarray(py))
}
