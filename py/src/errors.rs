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
use std::panic::{catch_unwind, AssertUnwindSafe};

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
            ModelError::Unsupported(_) | ModelError::TooLarge { .. } => "InvalidParameterError",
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

/// The text of a caught panic's payload (`panic!` gives a `&str` or a `String`).
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// `work()` with any panic in it caught and raised as a `WaterrunnerError` ([`internal`]), not
/// as pyo3's `PanicException` (a `BaseException`, which `except Exception` misses): the body of
/// every binding that calls into env-core runs inside it. `work` may release the GIL itself
/// (`py.detach`); pyo3 takes it back while a panic unwinds.
pub fn guard<T>(py: Python<'_>, work: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(result) => result,
        Err(payload) => Err(internal(py, &panic_text(payload.as_ref()))),
    }
}

/// Run `work` without the GIL, on `pool` if any, with its error converted ([`to_py`]) and its
/// panic caught ([`guard`]).
pub fn run<T: Send>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    work: impl FnOnce() -> Result<T, ModelError> + Send,
) -> PyResult<T> {
    guard(py, || {
        py.detach(|| match pool {
            Some(pool) => pool.install(work),
            None => work(),
        })
        .map_err(to_py)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The package's own `errors.py`, loaded by path as `waterrunner.errors` (the rest of the
    /// package needs the built module; the error classes do not).
    fn load_errors(py: Python<'_>) -> PyResult<()> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/waterrunner/errors.py");
        let code = format!(
            "import importlib.util, sys, types\n\
             sys.modules.setdefault('waterrunner', types.ModuleType('waterrunner'))\n\
             spec = importlib.util.spec_from_file_location('waterrunner.errors', {path:?})\n\
             errors = importlib.util.module_from_spec(spec)\n\
             spec.loader.exec_module(errors)\n\
             sys.modules['waterrunner.errors'] = errors\n"
        );
        py.run(&std::ffi::CString::new(code).expect("no NUL"), None, None)
    }

    #[test]
    fn a_panic_in_a_binding_is_a_waterrunner_error_not_a_panic_exception() {
        Python::initialize();
        Python::attach(|py| {
            load_errors(py).unwrap();
            let is = |err: &PyErr, name: &str| {
                let cls = class(py, name).unwrap();
                err.value(py).is_instance(&cls).unwrap()
            };
            // In the core without the GIL, on a pool, and in a binding's own code.
            let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
            let caught = [
                run(py, None, || -> Result<(), ModelError> { panic!("boom") }).unwrap_err(),
                run(py, Some(&pool), || -> Result<(), ModelError> { panic!("boom {}", 2) }).unwrap_err(),
                guard(py, || -> PyResult<()> { panic!("boom") }).unwrap_err(),
            ];
            for err in &caught {
                assert!(
                    is(err, "WaterrunnerError") && err.is_instance_of::<pyo3::exceptions::PyException>(py)
                );
                assert!(!err.is_instance_of::<pyo3::panic::PanicException>(py));
                assert!(err.to_string().contains("internal error in env-core (a bug): boom"), "{err}");
            }
            // Errors and results pass through unchanged.
            let bad =
                ModelError::InvalidOption { name: "dt".into(), value: -1.0, reason: "must be > 0".into() };
            let e = run(py, None, || Err::<(), _>(bad)).unwrap_err();
            assert!(is(&e, "InvalidParameterError"));
            assert_eq!(run(py, Some(&pool), || Ok(7)).unwrap(), 7);
        });
    }
}
