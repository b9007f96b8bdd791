//! `waterrunner._core.MlpPolicy`: env-core's deterministic forward pass of a learned policy
//! ([`MlpPolicy`]), built from arrays that `waterrunner.learned` reads from a policy file; the
//! actions of a batch are computed with the GIL released.

use crate::errors::{guard, to_py};
use env_core::env::policy::{Activation, Layer, MlpPolicy, ObsNormalization};
use numpy::{
    IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// A learned policy evaluated in float64 in one fixed order of operations (the same actions on
/// every machine).
#[pyclass(module = "waterrunner._core", name = "MlpPolicy", frozen)]
pub struct PyMlpPolicy {
    policy: MlpPolicy,
}

fn contiguous<'a>(name: &str, array: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
    array
        .as_slice()
        .map_err(|_| crate::errors::bad_choice(name, "a non-contiguous array", "must be C-contiguous"))
}

#[pymethods]
impl PyMlpPolicy {
    /// `weights[i]` (outputs × inputs) and `biases[i]` of each layer, the last one the output;
    /// `activation` between layers; `squash`: tanh onto the action bounds (SAC);
    /// `obs_mean`/`obs_var` with `epsilon` and `clip_obs`: VecNormalize's frozen statistics
    /// (None: raw observations).
    #[new]
    #[pyo3(signature = (weights, biases, activation, squash, action_low, action_high, obs_mean=None, obs_var=None, epsilon=1e-8, clip_obs=10.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        weights: Vec<PyReadonlyArray2<'_, f64>>,
        biases: Vec<PyReadonlyArray1<'_, f64>>,
        activation: &str,
        squash: bool,
        action_low: Vec<f64>,
        action_high: Vec<f64>,
        obs_mean: Option<Vec<f64>>,
        obs_var: Option<Vec<f64>>,
        epsilon: f64,
        clip_obs: f64,
    ) -> PyResult<Self> {
        if weights.len() != biases.len() {
            return Err(crate::errors::bad_choice(
                "biases",
                format!("{} arrays", biases.len()),
                &format!("expected one per weight matrix ({})", weights.len()),
            ));
        }
        let mut layers = Vec::with_capacity(weights.len());
        for (w, b) in weights.iter().zip(&biases) {
            let shape = w.shape();
            let w = w.as_array().iter().copied().collect::<Vec<f64>>();
            let b = contiguous("biases", b)?.to_vec();
            layers.push(Layer::new(w, b, shape[1]).map_err(to_py)?);
        }
        let normalization = match (obs_mean, obs_var) {
            (Some(mean), Some(var)) => {
                Some(ObsNormalization::new(mean, var, epsilon, clip_obs).map_err(to_py)?)
            }
            (None, None) => None,
            _ => {
                return Err(crate::errors::bad_choice(
                    "obs_var",
                    "one of obs_mean and obs_var",
                    "give both or neither",
                ))
            }
        };
        let activation = Activation::from_name(activation).map_err(to_py)?;
        let policy = MlpPolicy::new(normalization, layers, activation, squash, action_low, action_high)
            .map_err(to_py)?;
        Ok(Self { policy })
    }

    /// The observation size.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.policy.obs_dim()
    }

    /// The action size.
    #[getter]
    fn action_dim(&self) -> usize {
        self.policy.action_dim()
    }

    /// The actions `(N, action_dim)` (float64) of the observations `obs` `(N, obs_dim)`, each row
    /// computed alone.
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let shape = obs.shape();
        if shape[1] != self.policy.obs_dim() {
            return Err(crate::errors::bad_choice(
                "obs",
                format!("array of shape {shape:?}"),
                &format!("expected shape (N, {})", self.policy.obs_dim()),
            ));
        }
        let rows = shape[0];
        let x: Vec<f64> = match obs.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => obs.as_array().iter().copied().collect(),
        };
        let a = self.policy.action_dim();
        let policy = &self.policy;
        let out = guard(py, || {
            py.detach(|| {
                let mut out = vec![0.0; rows * a];
                policy.act_batch(&x, &mut out).map(|()| out)
            })
            .map_err(to_py)
        })?;
        out.into_pyarray(py).reshape([rows, a])
    }
}
