//! The one place where env-core errors become Python exceptions. The exception classes live in
//! `waterrunner/errors.py` (so that the bad-input one can subclass both `WaterrunnerError` and
//! `ValueError`); they are looked up once per error.

use env_core::ModelError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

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
        match class(py, name) {
            Ok(cls) => PyErr::from_value(match cls.call1((err.to_string(),)) {
                Ok(v) => v,
                Err(e) => return e,
            }),
            Err(e) => PyRuntimeError::new_err(format!("{err} (and waterrunner.errors failed: {e})")),
        }
    })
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
