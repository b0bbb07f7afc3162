//! Load limits: the ratings of a design's hardware and their utilisation
//! by the load metrics (islider_core::design::load_limits).

use crate::convert::{float_of, metric_column, name_of};
use crate::errors::to_py;
use islider_core::design::load_limits::{demand, utilisation, LoadLimits, LOAD_LIMITS};
use islider_core::vocab::lookup;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Load limits from a dict {name: value or None}.
pub fn load_limits_of(d: &Bound<'_, PyDict>) -> PyResult<LoadLimits> {
    let names: Vec<&str> = LOAD_LIMITS.iter().map(|e| e.name).collect();
    let mut lim = LoadLimits::default();
    for (k, v) in d.iter() {
        let key = name_of("load limit name", &k)?;
        let i = lookup("load limit", "", &key, &names).map_err(to_py)?;
        if !v.is_none() {
            lim.values[i] = Some(float_of(&key, &v)?);
        }
    }
    lim.validate().map_err(to_py)?;
    Ok(lim)
}

/// Check load limits given as a dict (raises DesignError naming the limit).
#[pyfunction]
pub fn validate_load_limits(limits: &Bound<'_, PyDict>) -> PyResult<()> {
    load_limits_of(limits).map(|_| ())
}

/// Utilisation of N designs' hardware: {"utilisation_<limit>": (N,),
/// "ok": (N,) bool}, for the limits given;
/// `metrics` maps metric names to (N,) arrays.
#[pyfunction]
pub fn check_loads<'py>(
    py: Python<'py>,
    metrics: &Bound<'py, PyDict>,
    limits: &Bound<'py, PyDict>,
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let lim = load_limits_of(limits)?;
    let column = |name: &str| {
        metric_column(
            metrics,
            name,
            n,
            "check_loads",
            " (simulate with loads=True)",
            "designs",
        )
    };
    let out = PyDict::new(py);
    let mut ok = vec![true; n];
    for (e, limit) in LOAD_LIMITS.iter().zip(lim.values) {
        let Some(limit) = limit else { continue };
        let cols = e
            .metrics
            .iter()
            .map(|m| column(m))
            .collect::<PyResult<Vec<_>>>()?;
        let mut util = Vec::with_capacity(n);
        for (i, o) in ok.iter_mut().enumerate() {
            let d: Vec<f64> = cols.iter().map(|c| c[i]).collect();
            let (u, pass) = utilisation(demand(&d), limit);
            util.push(u);
            *o &= pass;
        }
        out.set_item(format!("utilisation_{}", e.name), util.into_pyarray(py))?;
    }
    out.set_item("ok", ok.into_pyarray(py))?;
    Ok(out)
}
