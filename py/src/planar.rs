//! Bindings of the planar model: parameters, leg kinematics, and a planar run returned as a
//! dict of NumPy arrays and summaries.

use crate::errors::IntoPyResult;
use env_core::prelude::*;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;

/// Table I and docs/model.md defaults as `{name: value}`.
#[pyfunction]
pub fn default_params(py: Python<'_>) -> PyResult<HashMap<&'static str, f64>> {
    crate::errors::guard(py, || Ok(Params::default().to_pairs().into_iter().collect()))
}

pub fn params_from(overrides: Option<HashMap<String, f64>>) -> PyResult<Params> {
    let mut p = Params::default();
    for (name, value) in overrides.unwrap_or_default() {
        p.set(&name, value).py_err()?;
    }
    p.validate().py_err()?;
    Ok(p)
}

fn rows<'py, T: numpy::Element + Copy, const N: usize>(
    py: Python<'py>,
    data: &[[T; N]],
) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = data.iter().flatten().copied().collect();
    numpy::ndarray::Array2::from_shape_vec((data.len(), N), flat)
        .expect("rows have N columns")
        .into_pyarray(py)
}

/// A terrain from `[(kind, length_m), ...]`; one segment of infinite length is a uniform
/// surface; `None` is ground everywhere.
pub fn terrain_from(parts: Option<Vec<(String, f64)>>) -> PyResult<Terrain> {
    let Some(parts) = parts else { return Ok(Terrain::default()) };
    let mut segs = Vec::with_capacity(parts.len());
    for (kind, length) in &parts {
        segs.push((kind.parse::<Surface>().py_err()?, *length));
    }
    match segs[..] {
        [(surface, length)] if length == f64::INFINITY => Ok(Terrain::uniform(surface)),
        _ => Terrain::from_segments(&segs).py_err(),
    }
}

/// Leg kinematics at each crank angle θ2 (rad): P, dP/dθ2, d²P/dθ2² (n×2), φ and its
/// derivatives (n), crank pin A and rocker pin B (n×2), in the leg frame.
#[pyfunction]
#[pyo3(signature = (crank_angle, params=None))]
pub fn leg_kinematics<'py>(
    py: Python<'py>,
    crank_angle: PyReadonlyArray1<'py, f64>,
    params: Option<HashMap<String, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        let p = params_from(params)?;
        let leg = Linkage::new(&p);
        let angles = crank_angle.as_array();
        let mut ks = Vec::with_capacity(angles.len());
        for (i, &th) in angles.iter().enumerate() {
            if !th.is_finite() {
                return Err(crate::errors::to_py(env_core::ModelError::InvalidOption {
                    name: format!("crank_angle[{i}]"),
                    value: th,
                    reason: "must be finite".into(),
                }));
            }
            ks.push(leg.eval(th).py_err()?);
        }
        let v2 = |f: &dyn Fn(&LegKinematics) -> [f64; 2]| rows(py, &ks.iter().map(f).collect::<Vec<_>>());
        let v1 = |f: &dyn Fn(&LegKinematics) -> f64| ks.iter().map(f).collect::<Vec<_>>().into_pyarray(py);
        let d = PyDict::new(py);
        d.set_item("p", v2(&|k| [k.p.x, k.p.y]))?;
        d.set_item("dp", v2(&|k| [k.dp.x, k.dp.y]))?;
        d.set_item("ddp", v2(&|k| [k.ddp.x, k.ddp.y]))?;
        d.set_item("a", v2(&|k| [k.a.x, k.a.y]))?;
        d.set_item("b", v2(&|k| [k.b.x, k.b.y]))?;
        d.set_item("phi", v1(&|k| k.phi))?;
        d.set_item("dphi", v1(&|k| k.dphi))?;
        d.set_item("ddphi", v1(&|k| k.ddphi))?;
        Ok(d)
    })
}

/// Run the planar model; returns arrays (`t`, `state` n×8, per-pair n×2 `crank_angle`,
/// `leg_orientation`, `theta_ct`, `fx`, `fy`, `contact`, and `energy`) plus summaries.
#[pyfunction]
#[pyo3(signature = (params, friction, running_freq_hz, duration_s, dt_s, crank_phase0, initial_clearance_m, record_every, terrain=None))]
#[allow(clippy::too_many_arguments)]
pub fn planar_simulate<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    friction: &str,
    running_freq_hz: f64,
    duration_s: f64,
    dt_s: f64,
    crank_phase0: f64,
    initial_clearance_m: f64,
    record_every: usize,
    terrain: Option<Vec<(String, f64)>>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        let p = params_from(Some(params))?;
        let terrain = terrain_from(terrain)?;
        let mode: FrictionMode = crate::errors::friction_mode(friction)?;
        let config = PlanarConfig {
            running_freq_hz,
            duration_s,
            dt_s,
            crank_phase0,
            initial_clearance_m,
            record_every,
            ..PlanarConfig::default()
        };
        let used = p.clone();
        let run =
            py.detach(move || PlanarModel::new(p, mode)?.with_terrain(terrain).run(&config)).py_err()?;
        let s = &run.summary;
        let d = PyDict::new(py);
        d.set_item("dt", run.dt_s)?;
        d.set_item("steps_per_period", run.steps_per_period)?;
        d.set_item("t", run.t.clone().into_pyarray(py))?;
        d.set_item("state", rows(py, &run.state))?;
        d.set_item("crank_angle", rows(py, &run.crank_angle))?;
        d.set_item("leg_orientation", rows(py, &run.leg_orientation))?;
        d.set_item("theta_ct", rows(py, &run.theta_ct))?;
        d.set_item("fx", rows(py, &run.fx))?;
        d.set_item("fy", rows(py, &run.fy))?;
        d.set_item("contact", rows(py, &run.contact))?;
        d.set_item("energy", PyArray1::from_vec(py, run.energy))?;
        d.set_item("distance_per_step", s.distance_per_step_m)?;
        d.set_item("mean_speed", s.mean_speed_m_s)?;
        d.set_item("contact_fraction", s.contact_fraction)?;
        d.set_item("double_support_fraction", s.double_support_fraction)?;
        d.set_item("steady_state_time", s.steady_state_time_s)?;
        d.set_item("window_start", s.window_start_s)?;
        d.set_item("window_end", s.window_end_s)?;
        d.set_item("max_abs_theta_t", s.max_abs_theta_t)?;
        d.set_item("prbm_exceeded_fraction", s.prbm_exceeded_fraction)?;
        d.set_item("mean_lift", s.mean_lift_n)?;
        d.set_item("peak_pressure", s.peak_pressure_pa)?;
        d.set_item("sank_time", s.sank_time_s)?;
        d.set_item("pressure", rows(py, &run.pressure))?;
        d.set_item("lift", PyArray1::from_vec(py, run.lift))?;
        d.set_item("params", used.to_pairs().into_iter().collect::<HashMap<_, _>>())?;
        Ok(d)
    })
}
