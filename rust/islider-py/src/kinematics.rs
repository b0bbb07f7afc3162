//! Kinematics and reduced dynamics at arrays of crank angles.

use crate::convert::{choice_of, float_of, mechanism_of, params_of};
use crate::errors::{to_py, wrong_type};
use islider_core::model::kinematics::{self, check_angles, check_stage, Geometry};
use islider_core::{Cylinder, Model};
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Kinematics at each angle of a 1-D array: {stage, x, x_p, x_pp, x_ppp, ...}.
#[pyfunction(name = "kinematics")]
pub fn kinematics_py<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    theta: PyReadonlyArray1<'py, f64>,
    mechanism: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let g = Geometry::new(&p, mechanism_of(mechanism)?).map_err(to_py)?;
    let th = theta.as_slice()?;
    check_angles(th).map_err(to_py)?;
    let t = py.allow_threads(|| kinematics::kinematics_table(&g, th));
    let d = PyDict::new(py);
    d.set_item("stage", t.stage.into_pyarray(py))?;
    for (name, col) in [
        ("x", t.x),
        ("x_p", t.x_p),
        ("x_pp", t.x_pp),
        ("phi", t.phi),
        ("phi_p", t.phi_p),
        ("phi_pp", t.phi_pp),
        ("xd", t.xd),
        ("xd_p", t.xd_p),
        ("xd_pp", t.xd_pp),
        ("x_ppp", t.x_ppp),
        ("phi_ppp", t.phi_ppp),
        ("xd_ppp", t.xd_ppp),
    ] {
        d.set_item(name, col.into_pyarray(py))?;
    }
    Ok(d)
}

/// Reduced mass M̂, M̂', V', V at each angle (for plots and tests).
#[pyfunction]
#[pyo3(signature = (params, theta, jm, cylinder, mechanism, stage = None))]
pub fn reduced_dynamics<'py>(
    py: Python<'py>,
    params: &Bound<'py, PyDict>,
    theta: PyReadonlyArray1<'py, f64>,
    jm: &Bound<'py, PyAny>,
    cylinder: &Bound<'py, PyAny>,
    mechanism: &Bound<'py, PyAny>,
    stage: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = params_of(params)?;
    let jm = float_of("jm", jm)?;
    let cyl = Cylinder::parse(&choice_of("cylinder", cylinder, Cylinder::NAMES)?).map_err(to_py)?;
    let mech = mechanism_of(mechanism)?;
    let model = Model::new(&p, jm, cyl, mech).map_err(to_py)?;
    let stage = match stage {
        None => None,
        Some(s) if s.is_none() => None,
        Some(s) => {
            if s.is_instance_of::<pyo3::types::PyBool>() {
                return Err(wrong_type(
                    "stage",
                    "stage must be 1, 2, 3 or None, not bool".into(),
                ));
            }
            let v: i64 = s
                .extract()
                .map_err(|_| wrong_type("stage", "stage must be 1, 2, 3 or None".into()))?;
            Some(check_stage(v).map_err(to_py)?)
        }
    };
    let th = theta.as_slice()?;
    check_angles(th).map_err(to_py)?;
    let n = th.len();
    let (mut m, mut mp, mut vp, mut v) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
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
    for (name, col) in [("m", m), ("m_p", mp), ("v_p", vp), ("v", v)] {
        d.set_item(name, col.into_pyarray(py))?;
    }
    Ok(d)
}
