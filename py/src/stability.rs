//! Bindings of the stability analysis: Floquet multipliers of the planar robot and of the
//! reference oscillator, the stability map, and the paper's state X along a trajectory. Each
//! returns a dict of NumPy arrays and numbers; options arrive as a dict and are checked by name.

use crate::errors::{to_py, IntoPyResult};
use env_core::analysis::floquet::ShootingOptions;
use env_core::prelude::*;
use numpy::{Complex64, IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};

fn params_from(overrides: HashMap<String, f64>) -> PyResult<Params> {
    let mut p = Params::default();
    for (name, value) in overrides {
        p.set(&name, value).py_err()?;
    }
    p.validate().py_err()?;
    Ok(p)
}

fn bad(name: &str, value: f64, reason: &str) -> PyErr {
    to_py(ModelError::InvalidOption { name: name.to_owned(), value, reason: reason.to_owned() })
}

fn parse<T: std::str::FromStr<Err = String>>(name: &str, text: &str) -> PyResult<T> {
    text.parse().map_err(|e: String| {
        to_py(ModelError::InvalidChoice { name: name.to_owned(), value: text.to_owned(), reason: e })
    })
}

fn count(name: &str, v: f64) -> PyResult<usize> {
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 1e9 {
        Ok(v as usize)
    } else {
        Err(bad(name, v, "must be a whole number >= 0"))
    }
}

/// [`FloquetOptions`] from `method`, `coords`, `samples` and a dict of numeric options named as
/// the struct fields (`fd_step`, `tol`, `max_iter`, `max_step`, `check_factor` (0 = no check)
/// for the shooting).
fn options_from(
    method: &str,
    coords: &str,
    samples: &str,
    numbers: HashMap<String, f64>,
) -> PyResult<FloquetOptions> {
    let mut o = FloquetOptions {
        method: parse("method", method)?,
        coords: parse("coords", coords)?,
        samples: parse("samples", samples)?,
        ..FloquetOptions::default()
    };
    let mut s = ShootingOptions::default();
    for (name, v) in numbers {
        match name.as_str() {
            "transient_periods" => o.transient_periods = count(&name, v)?,
            "skip_periods" => o.skip_periods = count(&name, v)?,
            "perturbation" => o.perturbation = v,
            "perturbed_runs" => o.perturbed_runs = count(&name, v)?,
            "perturbed_periods" => o.perturbed_periods = count(&name, v)?,
            "seed" => o.seed = count(&name, v)? as u64,
            "rcond" => o.rcond = v,
            "fd_step" => s.fd_step = v,
            "tol" => s.tol = v,
            "max_iter" => s.max_iter = count(&name, v)?,
            "max_step" => s.max_step = v,
            "check_factor" => s.check_factor = if v == 0.0 { None } else { Some(v) },
            _ => return Err(bad(&name, v, "unknown Floquet option")),
        }
    }
    o.shooting = s;
    Ok(o)
}

fn rows<'py>(py: Python<'py>, data: &[Vec<f64>], width: usize) -> Bound<'py, numpy::PyArray2<f64>> {
    let flat: Vec<f64> = data.iter().flat_map(|r| r.iter().copied()).collect();
    numpy::ndarray::Array2::from_shape_vec((data.len(), width), flat)
        .expect("rows of one width")
        .into_pyarray(py)
}

fn complex(lambda: &[env_core::math::Complex]) -> Vec<Complex64> {
    lambda.iter().map(|c| Complex64::new(c.re, c.im)).collect()
}

fn analysis_dict<'py>(py: Python<'py>, a: &FloquetAnalysis) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let width = a.names.len();
    d.set_item("classification", a.classification.name())?;
    d.set_item("names", a.names.clone())?;
    d.set_item("period", a.period)?;
    d.set_item("multipliers", PyArray1::from_vec(py, complex(&a.multipliers)))?;
    d.set_item("max_abs", a.max_abs)?;
    d.set_item("fixed_point", a.fixed_point.clone().map(|v| v.into_pyarray(py)))?;
    d.set_item(
        "jacobian",
        a.jacobian.as_ref().map(|j| {
            let r: Vec<Vec<f64>> = j.row_iter().map(|row| row.iter().copied().collect()).collect();
            rows(py, &r, j.ncols())
        }),
    )?;
    d.set_item("settling_time", a.settling_time_s)?;
    d.set_item("measured_settling_time", a.measured_settling_s)?;
    d.set_item("perturbed_settling_time", a.perturbed_settling_s)?;
    d.set_item("condition", a.condition)?;
    d.set_item("rank", a.rank)?;
    d.set_item("relative_residual", a.relative_residual)?;
    d.set_item("iterations", a.iterations)?;
    d.set_item("residual", a.residual)?;
    d.set_item("fd_sensitivity", a.fd_sensitivity)?;
    d.set_item("fd_max_abs_change", a.fd_max_abs_change)?;
    d.set_item("tail_period", a.tail_period)?;
    d.set_item("sections", rows(py, &a.sections, width))?;
    d.set_item("diverged", a.diverged.clone())?;
    Ok(d)
}

/// Floquet analysis of the planar robot (`params` overrides, friction mode, frequency, step,
/// pair 0's crank angle at the sections and at the start).
#[pyfunction]
#[pyo3(signature = (params, friction, freq_hz, dt_s, crank_phase0, method, coords, samples, options))]
#[allow(clippy::too_many_arguments)]
pub fn floquet_planar<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    friction: &str,
    freq_hz: f64,
    dt_s: f64,
    crank_phase0: f64,
    method: &str,
    coords: &str,
    samples: &str,
    options: HashMap<String, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        let p = params_from(params)?;
        let mode: FrictionMode = crate::errors::friction_mode(friction)?;
        let o = options_from(method, coords, samples, options)?;
        let config = PlanarConfig { running_freq_hz: freq_hz, dt_s, crank_phase0, ..PlanarConfig::default() };
        let used = p.clone();
        let (a, dt, spp) = py
            .detach(move || {
                let (dt, spp) = PlanarModel::step_size(&config);
                let system = PlanarPoincare::new(PlanarModel::new(p, mode)?, config)?;
                Ok::<_, ModelError>((analyse(&system, &o)?, dt, spp))
            })
            .py_err()?;
        let d = analysis_dict(py, &a)?;
        d.set_item("dt", dt)?;
        d.set_item("steps_per_period", spp)?;
        d.set_item("params", used.to_pairs().into_iter().collect::<HashMap<_, _>>())?;
        Ok(d)
    })
}

/// Floquet analysis of the forced Duffing oscillator ẍ + c ẋ + k x + β x³ = F cos(2π f t).
#[pyfunction]
#[pyo3(signature = (damping, stiffness, cubic, force, freq_hz, steps_per_period, z0, method, coords, samples, options))]
#[allow(clippy::too_many_arguments)]
pub fn floquet_oscillator<'py>(
    py: Python<'py>,
    damping: f64,
    stiffness: f64,
    cubic: f64,
    force: f64,
    freq_hz: f64,
    steps_per_period: usize,
    z0: [f64; 2],
    method: &str,
    coords: &str,
    samples: &str,
    options: HashMap<String, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        let o = options_from(method, coords, samples, options)?;
        let osc = ForcedOscillator { damping, stiffness, cubic, force, freq_hz, steps_per_period, z0 };
        let a = py.detach(move || analyse(&osc, &o)).py_err()?;
        analysis_dict(py, &a)
    })
}

/// The stability map over `ei` × `k_d` × `freq_hz`; per-cell arrays are flat in the order EI
/// (outer), K_d, frequency (inner). Missing values are NaN (settling times) or 0 (tail period).
///
/// The cells run on rayon in a worker thread while the calling thread waits without the GIL;
/// every 0.1 s and when the map ends it takes the GIL to check for signals (Ctrl-C) and to call
/// `progress(done, total)` once per cell finished since (first with 0). A signal or an
/// exception from `progress` stops the map: the cells not yet started are skipped, and the
/// error is raised once the running ones have finished.
#[pyfunction]
#[pyo3(signature = (params, friction, ei, k_d, freq_hz, dt_s, method, coords, samples, options, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn stability_map<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    friction: &str,
    ei: Vec<f64>,
    k_d: Vec<f64>,
    freq_hz: Vec<f64>,
    dt_s: f64,
    method: &str,
    coords: &str,
    samples: &str,
    options: HashMap<String, f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        use env_core::analysis::stability_map::{stability_map_watched, MapProgress};
        let base = params_from(params)?;
        let friction: FrictionMode = crate::errors::friction_mode(friction)?;
        let options = options_from(method, coords, samples, options)?;
        let spec = MapSpec { base, friction, ei, k_d, freq_hz, dt_s, options };
        let total = spec.ei.len() * spec.k_d.len() * spec.freq_hz.len();
        let watch = MapProgress::default();
        let (map, raised) = py.detach(|| {
            let caller = std::thread::current();
            let ended = AtomicBool::new(false);
            std::thread::scope(|s| {
                let worker = s.spawn(|| {
                    let map = stability_map_watched(&spec, &watch);
                    ended.store(true, Ordering::Release);
                    caller.unpark();
                    map
                });
                let mut next = 0; // the next count to report
                let mut raised: Option<PyErr> = None;
                loop {
                    let finished = ended.load(Ordering::Acquire) || worker.is_finished();
                    if raised.is_none() {
                        let done = watch.done();
                        let call = Python::attach(|py| -> PyResult<()> {
                            py.check_signals()?;
                            if let Some(f) = &progress {
                                for n in next..=done {
                                    f.bind(py).call1((n, total))?;
                                }
                            }
                            Ok(())
                        });
                        next = done + 1;
                        if let Err(e) = call {
                            watch.stop();
                            raised = Some(e);
                        }
                    }
                    if finished {
                        break;
                    }
                    std::thread::park_timeout(std::time::Duration::from_millis(100));
                }
                (worker.join().unwrap_or_else(|e| std::panic::resume_unwind(e)), raised)
            })
        });
        if let Some(e) = raised {
            return Err(e);
        }
        let map = map.py_err()?.expect("only an error stops the map");
        let width = map.cells.iter().map(|c| c.multipliers.len()).max().unwrap_or(0);
        let nan = Complex64::new(f64::NAN, f64::NAN);
        let mut lambda = Vec::with_capacity(map.cells.len() * width);
        for c in &map.cells {
            let mut l = complex(&c.multipliers);
            l.resize(width, nan);
            lambda.extend(l);
        }
        let opt = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let d = PyDict::new(py);
        d.set_item("ei", map.ei.clone())?;
        d.set_item("k_d", map.k_d.clone())?;
        d.set_item("freq_hz", map.freq_hz.clone())?;
        d.set_item("classification", map.cells.iter().map(|c| c.classification.name()).collect::<Vec<_>>())?;
        d.set_item("max_abs", map.cells.iter().map(|c| c.max_abs).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item(
            "multipliers",
            numpy::ndarray::Array2::from_shape_vec((map.cells.len(), width), lambda)
                .expect("padded rows")
                .into_pyarray(py),
        )?;
        d.set_item(
            "settling_time",
            map.cells.iter().map(|c| opt(c.settling_time_s)).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "measured_settling_time",
            map.cells.iter().map(|c| opt(c.measured_settling_s)).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "perturbed_settling_time",
            map.cells.iter().map(|c| opt(c.perturbed_settling_s)).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "tail_period",
            map.cells.iter().map(|c| c.tail_period.unwrap_or(0) as i64).collect::<Vec<_>>().into_pyarray(py),
        )?;
        Ok(d)
    })
}

/// Refuse a stability map of `ei` × `k_d` × `freq_hz` values too large to hold (env-core's
/// `check_grid`, which counts the Python map's rows too) before any cell runs.
#[pyfunction]
#[pyo3(signature = (ei, k_d, freq_hz))]
pub fn stability_map_check(py: Python<'_>, ei: usize, k_d: usize, freq_hz: usize) -> PyResult<()> {
    crate::errors::run(py, None, || env_core::analysis::stability_map::check_grid(ei, k_d, freq_hz))
}

/// The paper's X = [y, ẏ, y_i, ẏ_i, θ_t, θ̇_t] of full planar states (n×8) with pair 0's crank at
/// `crank_angle` (n), for a robot running at `freq_hz`.
#[pyfunction]
#[pyo3(signature = (params, freq_hz, state, crank_angle))]
pub fn planar_paper_state<'py>(
    py: Python<'py>,
    params: HashMap<String, f64>,
    freq_hz: f64,
    state: PyReadonlyArray2<'py, f64>,
    crank_angle: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    crate::errors::guard(py, || {
        let p = params_from(params)?;
        let state = state.as_array();
        let angle = crank_angle.as_array();
        if state.ncols() != 8 || state.nrows() != angle.len() {
            return Err(bad("state", state.ncols() as f64, "must be n×8 with one crank angle per row"));
        }
        let config = PlanarConfig { running_freq_hz: freq_hz, ..PlanarConfig::default() };
        let system =
            PlanarPoincare::new(PlanarModel::new(p, FrictionMode::Regularized).py_err()?, config).py_err()?;
        let mut out = Vec::with_capacity(angle.len());
        for (row, &th) in state.rows().into_iter().zip(angle.iter()) {
            let full: [f64; 8] = std::array::from_fn(|i| row[i]);
            out.push(system.paper_state_at(&full, th).py_err()?.to_vec());
        }
        Ok(rows(py, &out, 6))
    })
}

/// The closed-loop and held-command Floquet analysis of a gait (`env_core::analysis::gait`):
/// one episode of the env `config` (ground or water, no randomisation) reset with `seed`, whose
/// action each control step is `policy(observation)` (a float32 array of 45 → 4 numbers), for
/// `control_steps` steps; the least squares on its sections after `settle_s` seconds; and the
/// shooting and the perturbed least squares of the robot under the command it settled on (the
/// mean over the control steps after `settle_s`), integrated with the largest step ≤ `dt_s`
/// dividing the period, from the closed loop's last section.
#[pyfunction]
#[pyo3(signature = (config, seed, policy, control_steps, settle_s, dt_s))]
pub fn floquet_gait<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyDict>>,
    seed: u64,
    policy: Bound<'py, PyAny>,
    control_steps: usize,
    settle_s: f64,
    dt_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::guard(py, || {
        use env_core::analysis::gait::{
            closed_loop_sections, fit_closed_loop, gait_options, loop_names, settled_command, GaitPoincare,
            GAIT_DIM,
        };
        use env_core::env::ACTION_DIM;
        let c = crate::config::from_dict(config)?;
        let choice = |name: &str, value: &str, reason: &str| {
            to_py(ModelError::InvalidChoice { name: name.into(), value: value.into(), reason: reason.into() })
        };
        let surface = match c.terrain {
            TerrainPreset::Ground => Surface::Ground,
            TerrainPreset::Water => Surface::Water,
            _ => return Err(choice("terrain", "a track", "the gait analysis runs on 'ground' or 'water'")),
        };
        if c.randomization.is_enabled() {
            return Err(choice(
                "randomization",
                "on",
                "the gait analysis runs the configured robot: turn it off",
            ));
        }
        if !(settle_s.is_finite() && settle_s >= 0.0) {
            return Err(bad("settle_s", settle_s, "must be finite and >= 0"));
        }
        if !policy.is_callable() {
            return Err(choice("policy", "not callable", "must map an observation to an action"));
        }
        let env = RobotEnv::new(c).py_err()?;
        let policy = policy.unbind();
        let mut raised: Option<PyErr> = None;
        let result = py.detach(|| {
            let run = closed_loop_sections(&env, seed, control_steps, |obs, out| {
                Python::attach(|py| -> PyResult<()> {
                    let a = policy.bind(py).call1((numpy::PyArray1::from_slice(py, obs),))?;
                    let a =
                        py.import("numpy")?.call_method1("asarray", (a, "float32"))?.call_method0("ravel")?;
                    let a = a.extract::<numpy::PyReadonlyArray1<'_, f32>>()?;
                    let a = a.as_slice()?;
                    if a.len() != ACTION_DIM {
                        return Err(crate::errors::to_py(ModelError::BufferLength {
                            name: "action".into(),
                            expected: ACTION_DIM,
                            got: a.len(),
                        }));
                    }
                    out.copy_from_slice(a);
                    Ok(())
                })
                .map_err(|e| {
                    raised = Some(e);
                    ModelError::Unsupported("the policy raised".into())
                })
            })?;
            let skip = run.times.iter().take_while(|&&t| t < settle_s).count();
            let settle_steps = (settle_s / env.config().control_dt).ceil() as usize;
            let fit = fit_closed_loop(&run, skip, 1e-9)?;
            // A loop that tipped over or sank within the transient has no settled command: its
            // verdict is `diverged` (fit_closed_loop), and the held command is the run's mean.
            let settled = run.commands.get(settle_steps..).filter(|c| !c.is_empty()).unwrap_or(&run.commands);
            let command = settled_command(settled).ok_or_else(|| ModelError::InvalidOption {
                name: "control_steps".into(),
                value: control_steps as f64,
                reason: "the closed loop ran no control step".into(),
            })?;
            // The held command starts from the loop's last section, unless the loop left its gait
            // (tipped over, sank): then from the upright start.
            let start = (fit.classification != Classification::Diverged)
                .then(|| run.sections.last().map(|z| (&z[..GAIT_DIM], run.last_cavities)))
                .flatten();
            let system = GaitPoincare::new(env.base_model().clone(), surface, command, dt_s, start)?;
            let shooting = analyse(&system, &gait_options(Method::Shooting))?;
            let lstsq = analyse(&system, &gait_options(Method::Lstsq))?;
            Ok::<_, ModelError>((run, fit, command, shooting, lstsq, system.dt(), system.steps_per_period()))
        });
        if let Some(e) = raised {
            return Err(e);
        }
        let (run, fit, command, shooting, lstsq, dt, spp) = result.py_err()?;
        let d = PyDict::new(py);
        let closed = PyDict::new(py);
        let names = loop_names();
        let width = names.len();
        closed.set_item("names", names)?;
        closed.set_item("sections", rows(py, &run.sections, width))?;
        closed.set_item("times", run.times.clone().into_pyarray(py))?;
        let commands: Vec<Vec<f64>> =
            run.commands.iter().map(|k| vec![k.freq_hz, k.offsets[0], k.offsets[1], k.offsets[2]]).collect();
        closed.set_item("commands", rows(py, &commands, 4))?;
        closed.set_item("end", run.end.map(|e| format!("{e:?}").to_lowercase()))?;
        closed.set_item("distance", run.distance)?;
        closed.set_item("energy", run.energy)?;
        closed.set_item("classification", fit.classification.name())?;
        closed.set_item("multipliers", PyArray1::from_vec(py, complex(&fit.multipliers)))?;
        closed.set_item("max_abs", fit.max_abs)?;
        closed.set_item("fixed_point", fit.fixed_point.clone().into_pyarray(py))?;
        closed.set_item("condition", fit.condition)?;
        closed.set_item("rank", fit.rank)?;
        closed.set_item("relative_residual", fit.relative_residual)?;
        closed.set_item("pairs", fit.pairs)?;
        closed.set_item("growth", fit.growth)?;
        closed.set_item("drift_sigmas", fit.drift_sigmas)?;
        closed.set_item("stride", fit.stride)?;
        closed.set_item("control_dt", run.control_dt)?;
        d.set_item("closed_loop", closed)?;
        d.set_item(
            "command",
            vec![command.freq_hz, command.offsets[0], command.offsets[1], command.offsets[2]],
        )?;
        let held = PyDict::new(py);
        held.set_item("shooting", analysis_dict(py, &shooting)?)?;
        held.set_item("lstsq", analysis_dict(py, &lstsq)?)?;
        held.set_item("dt", dt)?;
        held.set_item("steps_per_period", spp)?;
        d.set_item("held", held)?;
        Ok(d)
    })
}
