//! pyo3 bindings of islider-core as the module `islider_rs._core`.
//! This layer converts and validates; the physics is in islider-core.

mod convert;
mod errors;

use convert::{cylinder_of, drive_of, impact_of, mechanism_of, params_of};
use errors::to_py;
use islider_core::batch::{self, BatchSpec, Designs};
use islider_core::lockstep::Record;
use islider_core::integrator::{self, Options};
use islider_core::kinematics::{self, Geometry};
use islider_core::metrics::{METRIC_NAMES, N_METRICS};
use islider_core::{Model, Params};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

type BatchOut<'py> = (
    Bound<'py, numpy::PyArray2<f64>>,
    Bound<'py, PyArray1<i32>>,
    Option<Bound<'py, numpy::PyArray3<f64>>>,
);

type DwellOut<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i32>>);

fn arr<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyArray1<T>> {
    v.into_pyarray(py)
}

/// Field names of Params, in order.
#[pyfunction]
fn param_fields() -> Vec<&'static str> {
    islider_core::params::FIELDS.to_vec()
}

/// Units of the Params fields, in order.
#[pyfunction]
fn param_units() -> Vec<&'static str> {
    islider_core::params::UNITS.to_vec()
}

/// The paper's section 5 parameters.
#[pyfunction]
fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let p = Params::default();
    for (k, v) in islider_core::params::FIELDS.iter().zip(p.to_array()) {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Validate a params dict for a mechanism; raises DesignError (ValueError).
#[pyfunction]
#[pyo3(signature = (params, mechanism = "intermittent"))]
fn validate_params(params: &Bound<'_, PyDict>, mechanism: &str) -> PyResult<()> {
    let p = params_of(params)?;
    let m = mechanism_of(mechanism)?;
    p.validate(m == islider_core::Mechanism::Intermittent).map_err(to_py)
}

/// Validate a drive spec dict; raises ValueError.
#[pyfunction]
fn validate_drive(drive: &Bound<'_, PyDict>) -> PyResult<()> {
    drive_of(drive).map(|_| ())
}

/// θ1..θ4 [rad].
#[pyfunction]
fn critical_angles<'py>(py: Python<'py>, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = params_of(params)?;
    let t = kinematics::critical_angles(&p).map_err(to_py)?;
    Ok(arr(py, t.to_vec()))
}

/// (2 θ1, θ3 − θ2) [rad].
#[pyfunction]
fn dwell_angles(params: &Bound<'_, PyDict>) -> PyResult<(f64, f64)> {
    let p = params_of(params)?;
    kinematics::dwell_angles(&p).map_err(to_py)
}

/// (d, e) [m] giving the wanted dwell angles [rad].
#[pyfunction]
fn design_stops(dwell_right: f64, dwell_left: f64, params: &Bound<'_, PyDict>) -> PyResult<(f64, f64)> {
    let p = params_of(params)?;
    kinematics::design_stops(dwell_right, dwell_left, &p).map_err(to_py)
}

/// Kinematics at each angle of a 1-D array.
#[pyfunction(name = "kinematics")]
#[pyo3(signature = (params, theta, mechanism = "intermittent"))]
fn kinematics_py<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    theta: PyReadonlyArray1<'py, f64>,
    mechanism: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let g = Geometry::new(&p, mechanism_of(mechanism)?).map_err(to_py)?;
    let th = theta.as_slice()?;
    if let Some(bad) = th.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("theta={bad} must be finite")));
    }
    let t = py.allow_threads(|| kinematics::kinematics_table(&g, th));
    let d = PyDict::new(py);
    d.set_item("stage", arr(py, t.stage))?;
    d.set_item("x", arr(py, t.x))?;
    d.set_item("x_p", arr(py, t.x_p))?;
    d.set_item("x_pp", arr(py, t.x_pp))?;
    d.set_item("phi", arr(py, t.phi))?;
    d.set_item("phi_p", arr(py, t.phi_p))?;
    d.set_item("phi_pp", arr(py, t.phi_pp))?;
    d.set_item("xd", arr(py, t.xd))?;
    d.set_item("xd_p", arr(py, t.xd_p))?;
    d.set_item("xd_pp", arr(py, t.xd_pp))?;
    Ok(d)
}

/// Reduced mass M̂, M̂', V', V at each angle (for plots and tests).
#[pyfunction]
#[pyo3(signature = (params, theta, jm = 0.0, cylinder = "pneumatic", mechanism = "intermittent", stage = None))]
fn reduced_dynamics<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    theta: PyReadonlyArray1<'py, f64>,
    jm: f64,
    cylinder: &str,
    mechanism: &str,
    stage: Option<u8>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let model = Model::new(&p, jm, cylinder_of(cylinder)?, mechanism_of(mechanism)?).map_err(to_py)?;
    if let Some(s) = stage {
        if !(1..=3).contains(&s) {
            return Err(PyValueError::new_err(format!("stage={s} must be 1, 2 or 3")));
        }
    }
    let th = theta.as_slice()?;
    let n = th.len();
    let (mut m, mut mp, mut vp, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for &t in th {
        let s = stage.unwrap_or_else(|| model.geom.stage_at(t));
        let (st, ct) = t.sin_cos();
        let r = model.reduced(s, st, ct);
        m.push(r.m);
        mp.push(r.m_p);
        vp.push(r.v_p);
        v.push(model.potential(s, st, &r.kin));
    }
    let d = PyDict::new(py);
    d.set_item("m", arr(py, m))?;
    d.set_item("m_p", arr(py, mp))?;
    d.set_item("v_p", arr(py, vp))?;
    d.set_item("v", arr(py, v))?;
    Ok(d)
}

fn options(t_end: f64, dt: f64, impact: &str, theta0: f64, omega0: f64, locate_events: bool) -> PyResult<Options> {
    let o = Options { t_end, dt, impact: impact_of(impact)?, theta0, omega0, locate_events };
    o.validate().map_err(to_py)?;
    Ok(o)
}

fn metrics_dict<'py>(py: Python<'py>, m: &islider_core::Metrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let a = m.to_array();
    for (i, name) in METRIC_NAMES.iter().enumerate() {
        d.set_item(*name, a[i])?;
    }
    for (i, name) in METRIC_NAMES.iter().enumerate() {
        d.set_item(format!("{name}_avg"), a[13 + i])?;
    }
    d.set_item("revolutions", a[26])?;
    Ok(d)
}

/// One run: time series, events, energy ledger and metrics.
#[pyfunction]
#[pyo3(signature = (params, drive, t_end, dt, cylinder, impact, mechanism, theta0, omega0, locate_events = true))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    drive: &Bound<'py, PyDict>,
    t_end: f64,
    dt: f64,
    cylinder: &str,
    impact: &str,
    mechanism: &str,
    theta0: f64,
    omega0: f64,
    locate_events: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let drive = drive_of(drive)?;
    let model = Model::new(&p, drive.jm(), cylinder_of(cylinder)?, mechanism_of(mechanism)?).map_err(to_py)?;
    let opts = options(t_end, dt, impact, theta0, omega0, locate_events)?;
    let r = py
        .allow_threads(|| integrator::simulate(&model, &drive, &opts))
        .map_err(to_py)?;
    let ts = r.series;
    let closure = ts.closure();
    let out = PyDict::new(py);
    let series = PyDict::new(py);
    series.set_item("t", arr(py, ts.t))?;
    series.set_item("theta", arr(py, ts.theta))?;
    series.set_item("omega", arr(py, ts.omega))?;
    series.set_item("alpha", arr(py, ts.alpha))?;
    series.set_item("stage", arr(py, ts.stage))?;
    series.set_item("x", arr(py, ts.x))?;
    series.set_item("x_dot", arr(py, ts.x_dot))?;
    series.set_item("x_ddot", arr(py, ts.x_ddot))?;
    series.set_item("phi", arr(py, ts.phi))?;
    series.set_item("phi_dot", arr(py, ts.phi_dot))?;
    series.set_item("phi_ddot", arr(py, ts.phi_ddot))?;
    series.set_item("xd", arr(py, ts.xd))?;
    series.set_item("xd_dot", arr(py, ts.xd_dot))?;
    series.set_item("xd_ddot", arr(py, ts.xd_ddot))?;
    series.set_item("torque", arr(py, ts.torque))?;
    series.set_item("current", arr(py, ts.current))?;
    out.set_item("series", series)?;
    let energy = PyDict::new(py);
    energy.set_item("kinetic", arr(py, ts.kinetic))?;
    energy.set_item("potential", arr(py, ts.potential))?;
    energy.set_item("w_motor", arr(py, ts.w_motor))?;
    energy.set_item("w_damping", arr(py, ts.w_damping))?;
    energy.set_item("w_friction", arr(py, ts.w_friction))?;
    energy.set_item("impact_loss", arr(py, ts.impact_loss))?;
    energy.set_item("closure", closure)?;
    out.set_item("energy", energy)?;
    let ev = &ts.events;
    let events = PyDict::new(py);
    events.set_item("t", arr(py, ev.iter().map(|e| e.t).collect()))?;
    events.set_item("theta", arr(py, ev.iter().map(|e| e.theta).collect()))?;
    events.set_item("from_stage", arr(py, ev.iter().map(|e| e.from_stage).collect()))?;
    events.set_item("to_stage", arr(py, ev.iter().map(|e| e.to_stage).collect()))?;
    events.set_item("omega_before", arr(py, ev.iter().map(|e| e.omega_before).collect()))?;
    events.set_item("omega_after", arr(py, ev.iter().map(|e| e.omega_after).collect()))?;
    events.set_item("energy_lost", arr(py, ev.iter().map(|e| e.energy_lost).collect()))?;
    events.set_item("impulse", arr(py, ev.iter().map(|e| e.impulse).collect()))?;
    out.set_item("events", events)?;
    out.set_item("metrics", metrics_dict(py, &r.metrics)?)?;
    Ok(out)
}

/// Names of the batch metric columns, in order.
#[pyfunction]
fn metric_names() -> Vec<String> {
    let mut v: Vec<String> = METRIC_NAMES.iter().map(|s| s.to_string()).collect();
    v.extend(METRIC_NAMES.iter().map(|s| format!("{s}_avg")));
    v.push("revolutions".into());
    v
}

/// Units of metric_names(), in order.
#[pyfunction]
fn metric_units() -> Vec<&'static str> {
    let mut v = islider_core::metrics::METRIC_UNITS.to_vec();
    v.extend(islider_core::metrics::METRIC_UNITS);
    v.push("1");
    v
}

fn pool(threads: usize) -> PyResult<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(|| Mutex::new(HashMap::new()));
    let mut map = pools
        .lock()
        .map_err(|_| PyValueError::new_err("thread pool registry poisoned"))?;
    if let Some(p) = map.get(&threads) {
        return Ok(p.clone());
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyValueError::new_err(format!("threads={threads}: {e}")))?,
    );
    map.insert(threads, p.clone());
    Ok(p)
}

/// Many designs: columns of overrides by field name; returns (metrics
/// (N, 27) array, status (N,) array). Releases the GIL; Ctrl-C stops the
/// designs not yet started and raises KeyboardInterrupt.
#[pyfunction]
#[pyo3(signature = (params, names, columns, drive, t_end, dt, cylinder, impact, mechanism, theta0, omega0, threads, invalid, record = None, record_every = 1))]
#[allow(clippy::too_many_arguments)]
fn simulate_batch<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    drive: &Bound<'py, PyDict>,
    t_end: f64,
    dt: f64,
    cylinder: &str,
    impact: &str,
    mechanism: &str,
    theta0: f64,
    omega0: f64,
    threads: Option<usize>,
    invalid: &str,
    record: Option<Vec<String>>,
    record_every: usize,
) -> PyResult<BatchOut<'py>> {
    let base = params_of(params)?;
    let drive = drive_of(drive)?;
    let spec = BatchSpec {
        drive,
        cylinder: cylinder_of(cylinder)?,
        mechanism: mechanism_of(mechanism)?,
        opts: options(t_end, dt, impact, theta0, omega0, true)?,
    };
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("names and columns differ in length"));
    }
    let raise = match invalid {
        "raise" => true,
        "nan" => false,
        _ => {
            return Err(PyValueError::new_err(format!(
                "invalid='{invalid}' must be 'raise' or 'nan'"
            )))
        }
    };
    if let Some(0) = threads {
        return Err(PyValueError::new_err("threads=0 must be >= 1 (or None for all cores)"));
    }
    let slices: Vec<&[f64]> = columns
        .iter()
        .map(|c| c.as_slice())
        .collect::<Result<_, _>>()?;
    let cols = design_columns(&names, slices)?;
    let n = batch::check_lengths(&cols).map_err(to_py)?;
    let designs = Designs { base, columns: cols, len: n };
    if raise {
        if let Some((i, e, count)) = py.allow_threads(|| batch::first_invalid(&designs, &spec)) {
            return Err(to_py(islider_core::Error::new(
                &e.param,
                e.rule,
                format!("design {i} is invalid ({count} of {n} are): {}", e.message),
            )));
        }
    }
    let rec = match record {
        None => None,
        Some(names) => {
            if record_every == 0 {
                return Err(PyValueError::new_err("record_every=0 must be >= 1"));
            }
            let mut channels = Vec::with_capacity(names.len());
            for name in &names {
                let j = integrator::CHANNELS.iter().position(|c| c == name).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "record has unknown channel '{name}': the channels are {}",
                        integrator::CHANNELS.join(", ")
                    ))
                })?;
                channels.push(j);
            }
            Some(Record { channels, every: record_every })
        }
    };
    let n_steps = spec.opts.n_steps();
    let per = rec.as_ref().map_or(0, |r| r.len(n_steps));
    if (n as f64) * (per as f64) > 5.0e8 {
        return Err(PyValueError::new_err(format!(
            "record would hold {:.3e} values: record fewer channels or raise record_every",
            n as f64 * per as f64
        )));
    }
    let mut rec_buf = vec![0.0; n * per];
    let mut out = vec![0.0; n * N_METRICS];
    let mut status = vec![0i32; n];
    let cancel = AtomicBool::new(false);
    let pool = match threads {
        Some(t) => Some(pool(t)?),
        None => None,
    };
    let mut interrupted: Option<PyErr> = None;
    py.allow_threads(|| {
        std::thread::scope(|s| {
            let handle = s.spawn(|| {
                let mut work = || {
                    batch::run_batch_recording(
                        &designs,
                        &spec,
                        &mut out,
                        &mut status,
                        &cancel,
                        rec.as_ref().map(|r| (r, &mut rec_buf[..])),
                    )
                };
                match (&pool, n) {
                    (_, 0..=1) => work(),
                    (Some(p), _) => p.install(work),
                    (None, _) => work(),
                }
            });
            while !handle.is_finished() {
                std::thread::sleep(std::time::Duration::from_millis(20));
                if let Err(e) = Python::with_gil(|py| py.check_signals()) {
                    cancel.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
            if handle.join().is_err() {
                interrupted = Some(PyValueError::new_err("a batch worker panicked"));
            }
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    let a = Array2::from_shape_vec((n, N_METRICS), out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let recorded = match &rec {
        None => None,
        Some(r) => Some(
            numpy::ndarray::Array3::from_shape_vec((n, r.channels.len(), r.n_out(n_steps)), rec_buf)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .into_pyarray(py),
        ),
    };
    Ok((a.into_pyarray(py), status.into_pyarray(py), recorded))
}

fn design_columns<'a>(
    names: &[String],
    slices: Vec<&'a [f64]>,
) -> PyResult<Vec<(usize, &'a [f64])>> {
    let mut cols = Vec::with_capacity(names.len());
    for (name, s) in names.iter().zip(slices) {
        let i = Params::field_index(name).ok_or_else(|| {
            PyValueError::new_err(format!(
                "designs has unknown parameter '{name}': the fields are {}",
                islider_core::params::FIELDS.join(", ")
            ))
        })?;
        cols.push((i, s));
    }
    Ok(cols)
}

/// Kinematic dwell angles of many designs: (right, left, status) arrays,
/// written into `out` when given (preallocated, reused across calls).
#[pyfunction]
#[pyo3(signature = (params, names, columns, out = None))]
fn dwell_map<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    out: Option<DwellOut<'py>>,
) -> PyResult<DwellOut<'py>> {
    let base = params_of(params)?;
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("names and columns differ in length"));
    }
    let slices: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect::<Result<_, _>>()?;
    let cols = design_columns(&names, slices)?;
    let n = batch::check_lengths(&cols).map_err(to_py)?;
    let designs = Designs { base, columns: cols, len: n };
    let (r, l, s) = match out {
        Some(o) => o,
        None => unsafe {
            // SAFETY: every element is written by dwell_batch before Python sees it
            (PyArray1::new(py, n, false), PyArray1::new(py, n, false), PyArray1::new(py, n, false))
        },
    };
    {
        let mut rw = r.try_readwrite()?;
        let mut lw = l.try_readwrite()?;
        let mut sw = s.try_readwrite()?;
        let (rs, ls, ss) = (rw.as_slice_mut()?, lw.as_slice_mut()?, sw.as_slice_mut()?);
        if rs.len() != n || ls.len() != n || ss.len() != n {
            return Err(PyValueError::new_err(format!(
                "out arrays must have the designs' length {n} (got {}, {}, {})",
                rs.len(),
                ls.len(),
                ss.len()
            )));
        }
        py.allow_threads(|| batch::dwell_batch(&designs, rs, ls, ss));
    }
    Ok((r, l, s))
}

/// Output times [s] of `record` every `every` grid steps (and t_end).
#[pyfunction]
fn record_times<'py>(py: Python<'py>, t_end: f64, dt: f64, every: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let o = options(t_end, dt, "plastic", 0.0, 0.0, true)?;
    let n = o.n_steps();
    let mut v: Vec<f64> = (0..n).step_by(every.max(1)).map(|k| o.grid_time(k, n)).collect();
    v.push(o.grid_time(n, n));
    Ok(arr(py, v))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(param_fields, m)?)?;
    m.add_function(wrap_pyfunction!(param_units, m)?)?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    m.add_function(wrap_pyfunction!(validate_params, m)?)?;
    m.add_function(wrap_pyfunction!(validate_drive, m)?)?;
    m.add_function(wrap_pyfunction!(critical_angles, m)?)?;
    m.add_function(wrap_pyfunction!(dwell_angles, m)?)?;
    m.add_function(wrap_pyfunction!(design_stops, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics_py, m)?)?;
    m.add_function(wrap_pyfunction!(reduced_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(metric_names, m)?)?;
    m.add_function(wrap_pyfunction!(dwell_map, m)?)?;
    m.add_function(wrap_pyfunction!(record_times, m)?)?;
    m.add("CHANNELS", integrator::CHANNELS.to_vec())?;
    m.add("KERNEL", islider_core::lockstep::kernel().0)?;
    m.add("LANES", islider_core::lockstep::kernel().1)?;
    m.add_function(wrap_pyfunction!(metric_units, m)?)?;
    Ok(())
}
