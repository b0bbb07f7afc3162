//! One run: time series, events, energy ledger and metrics.

use crate::convert::{drive_of, params_of, run_options_of};
use crate::errors::to_py;
use crate::interrupt::run_interruptible;
use islider_core::{Metrics, RunSpec};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Metrics as a dict {column name: value}, in the core's column order.
pub fn metrics_dict<'py>(py: Python<'py>, m: &Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (c, v) in islider_core::metrics::table::columns()
        .iter()
        .zip(m.to_array())
    {
        d.set_item(c.name.as_str(), v)?;
    }
    Ok(d)
}

/// One run of a design: {"series", "energy", "events", "metrics", "status",
/// "warning"} (status 0, or no_revolution's code with its message).
#[pyfunction]
pub fn simulate<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    drive: &Bound<'py, PyDict>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let spec = RunSpec {
        drive: drive_of(drive)?,
        opts: run_options_of(options)?,
    };
    spec.validate().map_err(to_py)?;
    let model = spec.model(&p).map_err(to_py)?;
    let mut result = None;
    run_interruptible(py, None, |cancel| {
        // the run polls `cancel` every few thousand steps: Ctrl-C stops it
        result = Some(islider_core::cancel::scoped(cancel, || {
            islider_core::run::simulate::simulate(&model, &spec.drive, &spec.opts)
        }));
    })?;
    let r = match result {
        Some(r) => r.map_err(to_py)?,
        None => unreachable!("the run stores its result before returning"),
    };
    // a run that completed no revolution: its status (rule no_revolution)
    // and the warning the wrapper gives, both the core's
    let th = &r.series.channels.theta;
    let turned = th.last().zip(th.first()).map(|(b, a)| b - a);
    let warning = islider_core::run::simulate::run_warning(&r.metrics, &spec.opts, turned);
    let closure = r.series.closure();
    let ts = r.series;
    let out = PyDict::new(py);
    let series = PyDict::new(py);
    for (name, col) in ts.channels.into_columns() {
        series.set_item(name, col.into_pyarray(py))?;
    }
    out.set_item("series", series)?;
    let energy = PyDict::new(py);
    for (name, col) in [
        ("kinetic", ts.kinetic),
        ("potential", ts.potential),
        ("w_motor", ts.w_motor),
        ("w_damping", ts.w_damping),
        ("w_friction", ts.w_friction),
        ("impact_loss", ts.impact_loss),
    ] {
        energy.set_item(name, col.into_pyarray(py))?;
    }
    energy.set_item("closure", closure)?;
    out.set_item("energy", energy)?;
    let ev = &ts.events;
    let events = PyDict::new(py);
    let col = |f: &dyn Fn(&islider_core::Event) -> f64| ev.iter().map(f).collect::<Vec<f64>>();
    events.set_item("t", col(&|e| e.t).into_pyarray(py))?;
    events.set_item("theta", col(&|e| e.theta).into_pyarray(py))?;
    events.set_item(
        "from_stage",
        ev.iter()
            .map(|e| e.from_stage)
            .collect::<Vec<u8>>()
            .into_pyarray(py),
    )?;
    events.set_item(
        "to_stage",
        ev.iter()
            .map(|e| e.to_stage)
            .collect::<Vec<u8>>()
            .into_pyarray(py),
    )?;
    events.set_item("omega_before", col(&|e| e.omega_before).into_pyarray(py))?;
    events.set_item("omega_after", col(&|e| e.omega_after).into_pyarray(py))?;
    events.set_item("energy_lost", col(&|e| e.energy_lost).into_pyarray(py))?;
    events.set_item("impulse", col(&|e| e.impulse).into_pyarray(py))?;
    events.set_item(
        "constraint",
        ev.iter()
            .map(|e| e.constraint.name())
            .collect::<Vec<&str>>(),
    )?;
    events.set_item(
        "revolution_start",
        ev.iter()
            .map(|e| e.revolution_start)
            .collect::<Vec<bool>>()
            .into_pyarray(py),
    )?;
    events.set_item(
        "slider_speed_before",
        col(&|e| e.slider_speed_before).into_pyarray(py),
    )?;
    events.set_item(
        "slider_speed_after",
        col(&|e| e.slider_speed_after).into_pyarray(py),
    )?;
    events.set_item(
        "constraint_impulse",
        col(&|e| e.constraint_impulse).into_pyarray(py),
    )?;
    out.set_item("events", events)?;
    out.set_item("metrics", metrics_dict(py, &r.metrics)?)?;
    out.set_item("status", warning.as_ref().map_or(0, |e| e.rule.code()))?;
    out.set_item("warning", warning.map(|e| e.message))?;
    Ok(out)
}
