//! Motor sizing: the limits of a motor, the utilisations of designs against
//! them, and the load inertia reflected to the motor shaft.

use crate::convert::{float_of, mechanism_of, metric_column, name_of, params_of, shown};
use crate::errors::{to_py, wrong_type};
use islider_core::design::motor::{to_shaft, utilisation_column, MotorLimits, ENVELOPE, LIMITS};
use islider_core::model::kinematics::{check_angles, kinematics_at};
use islider_core::vocab::lookup;
use islider_core::{Cylinder, Error, Model, Rule};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Motor limits from a dict {name: value or None, "envelope": [(speed, torque), ...]}.
pub fn motor_limits_of(d: &Bound<'_, PyDict>) -> PyResult<MotorLimits> {
    let mut names: Vec<&str> = LIMITS.iter().map(|e| e.name).collect();
    names.push(ENVELOPE);
    let mut lim = MotorLimits::default();
    for (k, v) in d.iter() {
        let key = name_of("motor limit name", &k)?;
        let i = lookup("motor limit", "", &key, &names).map_err(to_py)?;
        if v.is_none() {
            continue;
        }
        if i < LIMITS.len() {
            lim.scalars[i] = Some(float_of(&key, &v)?);
        } else {
            let pts: Vec<Bound<'_, PyAny>> = v
                .try_iter()
                .map_err(|_| {
                    wrong_type(
                        ENVELOPE,
                        format!(
                            "envelope={} must be a sequence of (speed, torque) pairs",
                            shown(&v)
                        ),
                    )
                })?
                .collect::<PyResult<_>>()?;
            for (j, pt) in pts.iter().enumerate() {
                let pair: Vec<Bound<'_, PyAny>> = pt
                    .try_iter()
                    .map_err(|_| not_pair(j))?
                    .collect::<PyResult<_>>()?;
                if pair.len() != 2 {
                    return Err(not_pair(j));
                }
                lim.envelope
                    .push((float_of(ENVELOPE, &pair[0])?, float_of(ENVELOPE, &pair[1])?));
            }
        }
    }
    lim.validate().map_err(to_py)?;
    Ok(lim)
}

fn not_pair(j: usize) -> PyErr {
    wrong_type(
        ENVELOPE,
        format!("envelope point {j} must be a (speed, torque) pair"),
    )
}

/// Check motor limits given as a dict (raises DesignError naming the limit).
#[pyfunction]
pub fn validate_motor_limits(limits: &Bound<'_, PyDict>) -> PyResult<()> {
    motor_limits_of(limits).map(|_| ())
}

/// Utilisations of N designs (value / limit): {"utilisation_<limit>": (N,),
/// "utilisation_envelope": (N,),
/// "ok": (N,) bool}, for the limits given. `metrics` maps metric names to
/// (N,) arrays (crank side), `gr` is (N,); `points`: (speed, torque) arrays
/// at the crank of one design's run for the envelope (else the corner
/// (speed_peak, torque_peak_run) of each design: conservative).
#[pyfunction]
#[pyo3(signature = (metrics, limits, gr, points = None))]
pub fn check_motor<'py>(
    py: Python<'py>,
    metrics: &Bound<'py, PyDict>,
    limits: &Bound<'py, PyDict>,
    gr: PyReadonlyArray1<'py, f64>,
    points: Option<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let lim = motor_limits_of(limits)?;
    let gr = gr.as_slice()?;
    let n = gr.len();
    let column = |name: &str| metric_column(metrics, name, n, "check_motor", "", "gear ratios");
    let out = PyDict::new(py);
    let mut ok = vec![true; n];
    for (e, limit) in LIMITS.iter().zip(lim.scalars.iter()) {
        let Some(limit) = limit else { continue };
        let m = column(e.metric)?;
        let used: Vec<f64> = (0..n).map(|i| to_shaft(e, m[i], gr[i]) / limit).collect();
        for (o, v) in ok.iter_mut().zip(&used) {
            *o &= *v <= 1.0;
        }
        out.set_item(utilisation_column(e.name), used.into_pyarray(py))?;
    }
    if !lim.envelope.is_empty() {
        let used: Vec<f64> = match &points {
            Some((s, t)) => {
                let (s, t) = (s.as_slice()?, t.as_slice()?);
                if n != 1 || s.len() != t.len() {
                    return Err(to_py(Error::new(
                        ENVELOPE,
                        Rule::BadOption,
                        "points are (speed, torque) arrays of equal length of one design".into(),
                    )));
                }
                let pts = s.iter().zip(t).map(|(s, t)| (s * gr[0], t / gr[0]));
                vec![lim.envelope_utilisation(pts)]
            }
            None => {
                let (s, t) = (column("speed_peak")?, column("torque_peak_run")?);
                (0..n)
                    .map(|i| {
                        lim.envelope_utilisation(std::iter::once((s[i] * gr[i], t[i] / gr[i])))
                    })
                    .collect()
            }
        };
        for (o, v) in ok.iter_mut().zip(&used) {
            *o &= *v <= 1.0;
        }
        out.set_item(utilisation_column(ENVELOPE), used.into_pyarray(py))?;
    }
    out.set_item("ok", ok.into_pyarray(py))?;
    Ok(out)
}

/// J_load(θ) = (M̂(θ) − jm gr²)/gr² [kg m²] at each angle, the stage by θ.
#[pyfunction]
pub fn load_inertia<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    theta: PyReadonlyArray1<'py, f64>,
    jm: &Bound<'py, PyAny>,
    mechanism: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let p = params_of(params)?;
    let jm = float_of("jm", jm)?;
    let mech = mechanism_of(mechanism)?;
    let model = Model::new(&p, jm, Cylinder::Pneumatic, mech).map_err(to_py)?;
    let th = theta.as_slice()?;
    check_angles(th).map_err(to_py)?;
    let out: Vec<f64> = th
        .iter()
        .map(|&t| {
            let (stage, _) = kinematics_at(&model.geom, t);
            islider_core::model::inertia::j_load(&model, jm, stage, t)
        })
        .collect();
    Ok(out.into_pyarray(py))
}
