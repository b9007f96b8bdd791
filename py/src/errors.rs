//! The one place where env-core errors become Python exceptions. The exception classes live in
//! `waterrunner/errors.py` (so that the bad-input one can subclass both `WaterrunnerError` and
//! `ValueError`); they are looked up once per error. A bad-input error carries the name of the
//! field it is about as data (`InvalidParameterError.name`), so that callers such as the command
//! line map it to their own argument without reading the message.

use env_core::dynamics::contact::FrictionMode;
use env_core::ModelError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("waterrunner.errors")?.getattr(name)
}

/// Convert a core error to the matching `waterrunner.errors` exception.
pub fn to_py(err: ModelError) -> PyErr {
    Python::attach(|py| {
        let name = match &err {
            ModelError::InvalidParam { .. } | ModelError::UnknownParam(_) => "InvalidParameterError",
            ModelError::InvalidOption { .. } | ModelError::InvalidChoice { .. } => "InvalidParameterError",
            ModelError::Linkage(_) | ModelError::Terrain(_) => "InvalidParameterError",
            ModelError::BufferLength { .. } | ModelError::NonFiniteAction { .. } => "InvalidParameterError",
            ModelError::Unsupported(_) => "InvalidParameterError",
            ModelError::Diverged { .. } => "SimulationDivergedError",
        };
        let made = class(py, name).and_then(|cls| {
            let kwargs = PyDict::new(py);
            if name == "InvalidParameterError" {
                kwargs.set_item("name", err.field_name())?;
            }
            cls.call((err.to_string(),), Some(&kwargs))
        });
        match made {
            Ok(v) => PyErr::from_value(v),
            Err(e) => PyRuntimeError::new_err(format!("{err} (and waterrunner.errors failed: {e})")),
        }
    })
}

/// An `InvalidParameterError` for a value of `name` outside its choices.
pub fn bad_choice(name: &str, value: impl Into<String>, reason: &str) -> PyErr {
    to_py(ModelError::InvalidChoice { name: name.to_owned(), value: value.into(), reason: reason.to_owned() })
}

/// The friction mode called `text` (`paper` or `regularized`), or an error naming `friction`.
pub fn friction_mode(text: &str) -> PyResult<FrictionMode> {
    text.parse().map_err(|reason: String| bad_choice("friction", text, &reason))
}

/// A panic caught at the boundary: a `WaterrunnerError` saying it is a bug in env-core.
pub fn internal(py: Python<'_>, what: &str) -> PyErr {
    match class(py, "WaterrunnerError")
        .and_then(|cls| cls.call1((format!("internal error in env-core (a bug): {what}"),)))
    {
        Ok(v) => PyErr::from_value(v),
        Err(e) => e,
    }
}

/// Extension to turn `Result<T, ModelError>` into `PyResult<T>`.
pub trait IntoPyResult<T> {
    /// Map the error with [`to_py`].
    fn py_err(self) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for Result<T, ModelError> {
    fn py_err(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
