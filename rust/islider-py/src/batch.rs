//! Many designs: simulate_batch (metrics, optionally recorded channels),
//! the analytic dwell map, and the record's output times.

use crate::convert::{
    choice_of, count_of, designs_of, drive_of, params_of, run_options_of, threads_of,
};
use crate::errors::to_py;
use crate::interrupt::{pool, run_interruptible};
use islider_core::batch::parallel;
use islider_core::metrics::table::N_METRICS;
use islider_core::series::record::Record;
use islider_core::{Error, Invalid, Params, Rule, RunOptions, RunSpec};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

type BatchOut<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<i32>>,
    Option<Bound<'py, PyArray3<f64>>>,
);
type DwellOut<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i32>>,
);

fn shape_error(e: impl std::fmt::Display) -> PyErr {
    to_py(Error::new("designs", Rule::BadOption, e.to_string()))
}

/// The base params and the run of a batch call, converted (not yet
/// validated as a whole: `RunSpec::validate`).
fn call_of(
    params: &Bound<'_, PyDict>,
    drive: &Bound<'_, PyDict>,
    options: &Bound<'_, PyDict>,
) -> PyResult<(Params, RunSpec)> {
    Ok((
        params_of(params)?,
        RunSpec {
            drive: drive_of(drive)?,
            opts: run_options_of(options)?,
        },
    ))
}

/// The cached pool of `threads` threads, or None (all cores) for None.
fn pool_of(threads: &Bound<'_, PyAny>) -> PyResult<Option<Arc<rayon::ThreadPool>>> {
    if threads.is_none() {
        return Ok(None);
    }
    Ok(Some(pool(threads_of(threads)?)?))
}

/// Many designs: columns of overrides by field name; returns (metrics
/// (N, n_metrics), status (N,), recorded (N, channels, n_out) or None).
/// Releases the GIL; Ctrl-C stops the designs not yet started and raises
/// KeyboardInterrupt. Every argument is given (by the Python wrapper): each
/// is converted here, with errors naming it.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn simulate_batch<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    drive: &Bound<'py, PyDict>,
    options: &Bound<'py, PyDict>,
    threads: Bound<'py, PyAny>,
    invalid: Bound<'py, PyAny>,
    record: Option<Vec<String>>,
    record_every: Bound<'py, PyAny>,
) -> PyResult<BatchOut<'py>> {
    let (base, spec) = call_of(params, drive, options)?;
    spec.validate().map_err(to_py)?;
    let invalid =
        Invalid::parse(&choice_of("invalid", &invalid, Invalid::NAMES)?).map_err(to_py)?;
    let pool = pool_of(&threads)?;
    let every = count_of("record_every", &record_every)?;
    let designs = designs_of(base, &names, &columns)?;
    let n = designs.len;
    if invalid == Invalid::Raise {
        let first = py.allow_threads(|| match &pool {
            Some(p) => p.install(|| parallel::first_invalid(&designs, &spec)),
            None => parallel::first_invalid(&designs, &spec),
        });
        if let Some((i, e, count)) = first {
            return Err(to_py(Error::new(
                &e.param,
                e.rule,
                format!("design {i} is invalid ({count} of {n} are): {}", e.message),
            )));
        }
    }
    let rec = match record {
        None => None,
        Some(names) => {
            let r = Record::new(&names, every).map_err(to_py)?;
            r.check_run(&spec.opts).map_err(to_py)?;
            Some(r)
        }
    };
    let n_steps = spec.opts.n_steps();
    let per = match &rec {
        Some(r) => r.check_size(n, n_steps).map_err(to_py)?,
        None => 0,
    };
    let mut rec_buf = vec![0.0; n * per];
    let mut out = vec![0.0; n * N_METRICS];
    let mut status = vec![0i32; n];
    let pool = if n <= 1 { None } else { pool };
    run_interruptible(py, pool, |cancel| {
        parallel::run_batch_recording(
            &designs,
            &spec,
            &mut out,
            &mut status,
            cancel,
            rec.as_ref().map(|r| (r, &mut rec_buf[..])),
        )
    })?;
    let metrics = Array2::from_shape_vec((n, N_METRICS), out).map_err(shape_error)?;
    let recorded = match &rec {
        None => None,
        Some(r) => Some(
            Array3::from_shape_vec((n, r.channels.len(), r.n_out(n_steps)), rec_buf)
                .map_err(shape_error)?
                .into_pyarray(py),
        ),
    };
    Ok((metrics.into_pyarray(py), status.into_pyarray(py), recorded))
}

/// The status each design would start `simulate_batch` with, without
/// integrating: (N,) int32, 0 or the code of the first design-level rule it
/// breaks. Raises for a bad call (options, drive, threads). Releases the
/// GIL; Ctrl-C raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (params, names, columns, drive, options, threads = None))]
pub fn check_batch<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    drive: &Bound<'py, PyDict>,
    options: &Bound<'py, PyDict>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    let (base, spec) = call_of(params, drive, options)?;
    let pool = match threads {
        Some(t) => pool_of(&t)?,
        None => None,
    };
    let designs = designs_of(base, &names, &columns)?;
    let mut status = vec![0i32; designs.len];
    let mut checked = Ok(());
    run_interruptible(py, pool, |cancel| {
        checked = parallel::check_batch(&designs, &spec, &mut status, cancel);
    })?;
    checked.map_err(to_py)?;
    Ok(status.into_pyarray(py))
}

/// Kinematic dwell angles of many designs: (right, left, status) arrays,
/// written into `out` when given (preallocated, reused across calls).
#[pyfunction]
#[pyo3(signature = (params, names, columns, out = None))]
pub fn dwell_map<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    out: Option<DwellOut<'py>>,
) -> PyResult<DwellOut<'py>> {
    let base = params_of(params)?;
    let designs = designs_of(base, &names, &columns)?;
    let n = designs.len;
    let (r, l, s) = match out {
        Some(o) => o,
        None => unsafe {
            // SAFETY: every element is written by dwell_batch before Python sees it
            (
                PyArray1::new(py, n, false),
                PyArray1::new(py, n, false),
                PyArray1::new(py, n, false),
            )
        },
    };
    {
        let mut rw = r.try_readwrite()?;
        let mut lw = l.try_readwrite()?;
        let mut sw = s.try_readwrite()?;
        let (rs, ls, ss) = (rw.as_slice_mut()?, lw.as_slice_mut()?, sw.as_slice_mut()?);
        if rs.len() != n || ls.len() != n || ss.len() != n {
            return Err(to_py(Error::new(
                "out",
                Rule::BadOption,
                format!(
                    "out arrays must have the designs' length {n} (got {}, {}, {})",
                    rs.len(),
                    ls.len(),
                    ss.len()
                ),
            )));
        }
        py.allow_threads(|| parallel::dwell_batch(&designs, rs, ls, ss));
    }
    Ok((r, l, s))
}

/// Output times [s] of `record` every `every` grid steps (and t_end).
#[pyfunction]
pub fn record_times<'py>(
    py: Python<'py>,
    options: &Bound<'py, PyDict>,
    every: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let o: RunOptions = run_options_of(options)?;
    let every = count_of("record_every", &every)?;
    let n = o.n_steps();
    let mut v: Vec<f64> = (0..n).step_by(every).map(|k| o.grid_time(k, n)).collect();
    v.push(o.grid_time(n, n));
    Ok(v.into_pyarray(py))
}
