//! The one place where core errors become Python exceptions: every rule
//! but two is a `DesignError` (a `ValueError`) with `.param` and `.rule`;
//! an unknown name is an `UnknownNameError` (a `DesignError` and a
//! `TypeError`, so it is caught as either); a value of the wrong type is a
//! `TypeError`.

use islider_core::{Error, Rule};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::GILOnceCell;
use pyo3::types::{PyDict, PyTuple, PyType};

create_exception!(
    islider_rs,
    DesignError,
    PyValueError,
    "A design or option breaks a rule of docs/model.md §3 (a ValueError). \
     Attributes: param (the parameter's name), rule (the rule's status code)."
);

static UNKNOWN_NAME: GILOnceCell<Py<PyType>> = GILOnceCell::new();

/// `UnknownNameError(DesignError, TypeError)`, made once.
fn unknown_name_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    UNKNOWN_NAME
        .get_or_try_init(py, || {
            let bases = PyTuple::new(py, [py.get_type::<DesignError>(), py.get_type::<PyTypeError>()])?;
            let ns = PyDict::new(py);
            ns.set_item(
                "__doc__",
                "A name (parameter, option, metric, channel, choice) that is not known: \
                 a DesignError (ValueError) and a TypeError. The message suggests the closest name.",
            )?;
            ns.set_item("__module__", "islider_rs")?;
            let t = py.get_type::<PyType>().call1(("UnknownNameError", bases, ns))?;
            Ok::<_, PyErr>(t.downcast_into::<PyType>()?.unbind())
        })
        .map(|t| t.bind(py))
}

/// Map a core error to the Python exception, carrying `param` and `rule`.
pub fn to_py(e: Error) -> PyErr {
    Python::with_gil(|py| {
        let err = match e.rule {
            Rule::WrongType => PyTypeError::new_err(e.message.clone()),
            Rule::UnknownName => match unknown_name_type(py) {
                Ok(t) => PyErr::from_type(t.clone(), e.message.clone()),
                Err(err) => err,
            },
            _ => DesignError::new_err(e.message.clone()),
        };
        let value = err.value(py);
        let _ = value.setattr("param", e.param.as_str());
        let _ = value.setattr("rule", e.rule.code());
        err
    })
}

/// A core error for a value of the wrong type.
pub fn wrong_type(param: &str, message: String) -> PyErr {
    to_py(Error::new(param, Rule::WrongType, message))
}

/// Register the exception types on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DesignError", m.py().get_type::<DesignError>())?;
    m.add("UnknownNameError", unknown_name_type(m.py())?)
}
