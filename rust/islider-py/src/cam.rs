//! The cam rise laws at an array of normalized angles.

use crate::convert::name_of_any;
use crate::errors::to_py;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The unit rise of the law `name` at each u of a 1-D array: {s, v, a, j}
/// (s and its first three u-derivatives).
#[pyfunction]
pub fn cam_law<'py>(
    py: Python<'py>,
    name: &Bound<'py, PyAny>,
    u: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let name = name_of_any(name);
    let u = u.as_slice()?;
    let t = py
        .allow_threads(|| islider_core::design::cam::rise_table(&name, u))
        .map_err(to_py)?;
    let d = PyDict::new(py);
    for (key, col) in [("s", t.s), ("v", t.v), ("a", t.a), ("j", t.j)] {
        d.set_item(key, col.into_pyarray(py))?;
    }
    Ok(d)
}
