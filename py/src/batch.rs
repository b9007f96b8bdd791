//! `waterrunner._core.Batch`: env-core's [`Batch`] of N robots. Inputs are read in place (a
//! C-contiguous float32 `(N, 4)` action array is not copied) and outputs are written into the
//! caller's arrays; every call into the core runs with the GIL released, on a dedicated rayon
//! pool of `num_threads` threads when one was asked for (else rayon's global pool), and with
//! panics caught, so none crosses into Python.

use crate::config;
use crate::errors::{bad_choice, guard, run, to_py};
use env_core::batch::parallel::check_threads;
use env_core::batch::{Batch, BatchInfo, Column};
use env_core::env::{ACTION_DIM, OBS_DIM};
use env_core::spatial::LEGS;
use numpy::{
    PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn, PyReadwriteArray1, PyReadwriteArray2,
};
use numpy::{PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use std::time::Instant;

/// A batch of robots sharing one configuration.
#[pyclass(module = "waterrunner._core", name = "Batch")]
pub struct PyBatch {
    batch: Batch,
    pool: Option<Arc<rayon::ThreadPool>>,
    info: BatchInfo,
}

fn bad_value(name: &str, value: String, reason: &str) -> PyErr {
    bad_choice(name, value, reason)
}

fn check_shape(name: &str, shape: &[usize], expected: &[usize]) -> PyResult<()> {
    if shape == expected {
        Ok(())
    } else {
        Err(bad_value(name, format!("array of shape {shape:?}"), &format!("expected shape {expected:?}")))
    }
}

fn contiguous<T>(name: &str, r: Result<T, numpy::AsSliceError>) -> PyResult<T> {
    r.map_err(|_| bad_value(name, "a non-contiguous array".into(), "must be C-contiguous"))
}

impl PyBatch {
    fn n(&self) -> usize {
        self.batch.len()
    }
}

#[pymethods]
impl PyBatch {
    /// `num_envs` robots of `config` (a dict of overrides of `default_env_config()`), on
    /// `num_threads` dedicated threads (`None`: rayon's global pool), truncating episodes after
    /// `max_episode_steps` control steps (`None`: never; the rule of Gymnasium's `TimeLimit`).
    #[new]
    #[pyo3(signature = (num_envs, config=None, num_threads=None, max_episode_steps=None))]
    fn new(
        py: Python<'_>,
        num_envs: i64,
        config: Option<&Bound<'_, PyDict>>,
        num_threads: Option<i64>,
        max_episode_steps: Option<i64>,
    ) -> PyResult<Self> {
        guard(py, || {
            if num_envs < 1 {
                return Err(bad_value("num_envs", num_envs.to_string(), "must be >= 1"));
            }
            let pool = match num_threads {
                None => None,
                Some(k) => Some(Arc::new(
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(check_threads(k).map_err(to_py)?)
                        .thread_name(|i| format!("waterrunner-{i}"))
                        .build()
                        .map_err(|e| bad_value("num_threads", k.to_string(), &e.to_string()))?,
                )),
            };
            let mut cfg = config::from_dict(config)?;
            cfg.max_steps = match max_episode_steps {
                None => None,
                Some(k) if (1..=i64::from(u32::MAX)).contains(&k) => Some(k as u32),
                Some(k) => {
                    return Err(bad_value("max_episode_steps", k.to_string(), "must be an int >= 1 or None"))
                }
            };
            cfg.validate().map_err(to_py)?;
            let n = num_envs as usize;
            let batch = run(py, pool.as_deref(), move || Batch::new(cfg, n))?;
            Ok(Self { batch, pool, info: BatchInfo::new(n) })
        })
    }

    /// Number of robots.
    #[getter]
    fn num_envs(&self) -> usize {
        self.n()
    }

    /// Threads of the dedicated pool, or `None` for rayon's global pool.
    #[getter]
    fn num_threads(&self) -> Option<usize> {
        self.pool.as_ref().map(|p| p.current_num_threads())
    }

    /// Physics steps per control step.
    #[getter]
    fn substeps(&self) -> u32 {
        self.batch.env().substeps()
    }

    /// Bytes of one robot's state.
    #[getter]
    fn state_bytes_per_robot(&self) -> usize {
        self.batch.state_bytes_per_robot()
    }

    /// The full configuration in use, as a dict.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(py, || config::to_dict(py, self.batch.env().config()))
    }

    /// New episodes where `mask` (default: all) is true, robot i reseeded with `seeds[i]` when it
    /// is not None; writes those robots' rows of `obs_out` (N × OBS_DIM float32).
    #[pyo3(signature = (obs_out, mask=None, seeds=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        mut obs_out: PyReadwriteArray2<'_, f32>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
        seeds: Option<Vec<Option<u64>>>,
    ) -> PyResult<()> {
        let n = self.n();
        check_shape("obs_out", obs_out.shape(), &[n, OBS_DIM])?;
        let all = vec![true; n];
        let mask = match &mask {
            Some(m) => {
                check_shape("mask", m.shape(), &[n])?;
                contiguous("mask", m.as_slice())?
            }
            None => &all[..],
        };
        let seeds = seeds.unwrap_or_else(|| vec![None; n]);
        let obs = contiguous("obs_out", obs_out.as_slice_mut())?;
        let batch = &mut self.batch;
        run(py, self.pool.as_deref(), || batch.reset_seeded(mask, &seeds, obs))
    }

    /// Write every robot's current observation into `obs_out` (N × OBS_DIM float32).
    fn observe(&self, py: Python<'_>, mut obs_out: PyReadwriteArray2<'_, f32>) -> PyResult<()> {
        check_shape("obs_out", obs_out.shape(), &[self.n(), OBS_DIM])?;
        let obs = contiguous("obs_out", obs_out.as_slice_mut())?;
        let batch = &self.batch;
        run(py, None, || batch.observe(obs))
    }

    /// One control step of every robot under `actions` (N × 4 float32, clipped to [-1, 1];
    /// NaN/inf raise and nothing moves), writing observations, rewards and flags.
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f32>,
        mut obs_out: PyReadwriteArray2<'_, f32>,
        mut reward_out: PyReadwriteArray1<'_, f32>,
        mut terminated_out: PyReadwriteArray1<'_, bool>,
        mut truncated_out: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let n = self.n();
        check_shape("actions", actions.shape(), &[n, ACTION_DIM])?;
        check_shape("obs_out", obs_out.shape(), &[n, OBS_DIM])?;
        check_shape("reward_out", reward_out.shape(), &[n])?;
        check_shape("terminated_out", terminated_out.shape(), &[n])?;
        check_shape("truncated_out", truncated_out.shape(), &[n])?;
        let actions = contiguous("actions", actions.as_slice())?;
        let obs = contiguous("obs_out", obs_out.as_slice_mut())?;
        let reward = contiguous("reward_out", reward_out.as_slice_mut())?;
        let terminated = contiguous("terminated_out", terminated_out.as_slice_mut())?;
        let truncated = contiguous("truncated_out", truncated_out.as_slice_mut())?;
        let batch = &mut self.batch;
        run(py, self.pool.as_deref(), || batch.step(actions, obs, reward, terminated, truncated))
    }

    /// The last step's (or reset's) per-robot information: a dict of fresh arrays of length N
    /// (`reward_forward`, `reward_energy`, `reward_attitude`, `reward_alive`, `forward_speed`,
    /// `power`, `energy`, `distance` float32; `body_surface` uint8, 0 ground, 1 water;
    /// `is_success`, `flipped`, `sank`, `diverged` bool; `steps` uint32), and per motor N × 4
    /// float32 arrays (`motor_voltage`, `motor_current`, `motor_torque`, `motor_speed`,
    /// `motor_power`; FL, FR, HL, HR).
    fn info<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(py, || self.batch.write_info(&mut self.info).map_err(to_py))?;
        let d = PyDict::new(py);
        let n = self.info.energy.len();
        for (key, column) in self.info.columns() {
            match column {
                Column::Real(v) => d.set_item(key, PyArray1::from_slice(py, v))?,
                Column::PerMotor(v) => d.set_item(key, PyArray1::from_slice(py, v).reshape([n, LEGS])?)?,
                Column::Code(v) => d.set_item(key, PyArray1::from_slice(py, v))?,
                Column::Flag(v) => d.set_item(key, PyArray1::from_slice(py, v))?,
                Column::Count(v) => d.set_item(key, PyArray1::from_slice(py, v))?,
            }
        }
        Ok(d)
    }

    /// Benchmark helper: `steps` control steps under the fixed `actions` entirely in Rust,
    /// resetting finished robots (each continuing its stream) after every step; returns the
    /// wall time in seconds. The raw-batch reference of `benchmarks/env_speed.py`.
    fn bench(&mut self, py: Python<'_>, actions: PyReadonlyArray2<'_, f32>, steps: usize) -> PyResult<f64> {
        let n = self.n();
        check_shape("actions", actions.shape(), &[n, ACTION_DIM])?;
        let actions = contiguous("actions", actions.as_slice())?;
        let batch = &mut self.batch;
        run(py, self.pool.as_deref(), move || {
            let mut obs = vec![0.0f32; n * OBS_DIM];
            let (mut reward, mut term, mut trunc) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
            let mut done = vec![false; n];
            let start = Instant::now();
            for _ in 0..steps {
                batch.step(actions, &mut obs, &mut reward, &mut term, &mut trunc)?;
                for i in 0..n {
                    done[i] = term[i] || trunc[i];
                }
                if done.iter().any(|&d| d) {
                    batch.reset_mask(&done, &mut obs)?;
                }
            }
            Ok(start.elapsed().as_secs_f64())
        })
    }

    /// Robot `index`'s render state, computed now from its current state (a pure query): a dict
    /// of fresh NumPy arrays, world frame (see `waterrunner.viz`).
    fn render_state<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, PyDict>> {
        guard(py, || {
            let state = crate::render::robot(&self.batch, index)?.render_state().map_err(to_py)?;
            crate::render::to_dict(py, &state)
        })
    }

    /// Robot `index`'s render state without the raw force list, flattened into one float64
    /// array laid out by `RENDER_FIELDS` (what a recorder stacks, one row per step).
    fn render_record<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(py, || {
            let state = crate::render::robot(&self.batch, index)?.render_state().map_err(to_py)?;
            Ok(PyArray1::from_vec(py, crate::render::record(&state)))
        })
    }

    /// Robot `index`'s track: a list of `(surface, start_m, end_m)`.
    fn track<'py>(&self, py: Python<'py>, index: i64) -> PyResult<Bound<'py, pyo3::types::PyList>> {
        guard(py, || crate::render::track(py, crate::render::robot(&self.batch, index)?))
    }

    /// A copy with the same state (robots, random streams, pool).
    fn __copy__(&self) -> Self {
        Self { batch: self.batch.clone(), pool: self.pool.clone(), info: self.info.clone() }
    }

    /// Same as `__copy__`: the batch holds no Python objects.
    fn __deepcopy__(&self, memo: &Bound<'_, PyAny>) -> Self {
        let _ = memo;
        self.__copy__()
    }

    fn __repr__(&self) -> String {
        let threads = self.num_threads().map_or("global".to_string(), |k| k.to_string());
        format!("Batch(num_envs={}, num_threads={threads})", self.n())
    }
}
