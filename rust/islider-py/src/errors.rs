//! The one place where core errors become Python exceptions.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    _core,
    DesignError,
    PyValueError,
    "A design or option breaks a rule of MODEL.md section 3 (a ValueError). \
     Attributes: param (the parameter's name), rule (the rule's status code)."
);

/// Map a core error to `DesignError` (a `ValueError`) carrying `param`, `rule`.
pub fn to_py(e: islider_core::Error) -> PyErr {
    Python::with_gil(|py| {
        let err = DesignError::new_err(e.message.clone());
        let value = err.value(py);
        let _ = value.setattr("param", e.param.as_str());
        let _ = value.setattr("rule", e.rule.code());
        err
    })
}

/// Register the exception types on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DesignError", m.py().get_type::<DesignError>())
}
