//! `waterrunner._core`: the thin pyo3 layer over env-core. Declares the module and its export
//! list; each function converts arguments and arrays, releases the GIL while env-core works,
//! and maps errors in one place (`errors.rs`).

mod errors;
mod planar;
mod stability;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(planar::default_params, m)?)?;
    m.add_function(wrap_pyfunction!(planar::leg_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(planar::planar_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(stability::floquet_planar, m)?)?;
    m.add_function(wrap_pyfunction!(stability::floquet_oscillator, m)?)?;
    m.add_function(wrap_pyfunction!(stability::stability_map, m)?)?;
    m.add_function(wrap_pyfunction!(stability::planar_paper_state, m)?)?;
    m.add("PLANAR_DEFAULT_DT", env_core::planar::PlanarConfig::DEFAULT_DT_S)?;
    m.add("FLOQUET_DEFAULT_DT", env_core::stability::FLOQUET_DT_S)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
