//! Learned policies evaluated by code we own: a multilayer perceptron and the observation
//! normalisation it was trained with, in float64, in one fixed order of operations.
//!
//! A learned policy feeds a closed loop over stick/slip contacts in which a last-bit change of an
//! action becomes another episode within seconds. torch's CPU kernels (float32, blocked and
//! vectorised by the CPU they find) round differently from one machine to the next; this
//! forward pass does not: every sum runs left to right over the inputs in float64 (Rust never
//! reassociates or contracts floating-point arithmetic), `tanh` is [`crate::math::tanh`], and each
//! row of a batch is computed alone, so an action depends only on its observation — not on the
//! CPU, the batch size or the thread count.
//!
//! The network is what stable-baselines3's `MlpPolicy` evaluates deterministically: the
//! observation normalised as `VecNormalize` does, `clip((o − mean) / √(var + ε), −c, c)`; hidden
//! layers `h ← act(W h + b)`; a linear output layer; for a squashed policy (SAC) `tanh` of it
//! mapped onto the action bounds; last, the action clipped to its bounds.

use crate::error::ModelError;
use crate::math::{self, Real};

/// The activation between hidden layers (torch's `nn.Tanh`, `nn.ReLU`, `nn.ELU`, `nn.LeakyReLU`
/// with their default parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    /// tanh x.
    Tanh,
    /// max(0, x).
    Relu,
    /// x for x > 0, eˣ − 1 otherwise (α = 1).
    Elu,
    /// x for x ≥ 0, 0.01 x otherwise.
    LeakyRelu,
}

impl Activation {
    /// The names the policy file uses.
    pub const NAMES: [&'static str; 4] = ["tanh", "relu", "elu", "leaky_relu"];

    /// The activation named `name` (one of [`Self::NAMES`]).
    pub fn from_name(name: &str) -> Result<Self, ModelError> {
        match name {
            "tanh" => Ok(Self::Tanh),
            "relu" => Ok(Self::Relu),
            "elu" => Ok(Self::Elu),
            "leaky_relu" => Ok(Self::LeakyRelu),
            _ => Err(ModelError::InvalidChoice {
                name: "activation".into(),
                value: name.into(),
                reason: format!("expected one of {}", Self::NAMES.join(", ")),
            }),
        }
    }

    #[inline]
    fn apply(self, x: Real) -> Real {
        match self {
            Self::Tanh => math::tanh(x),
            Self::Relu => x.max(0.0),
            Self::Elu => {
                if x > 0.0 {
                    x
                } else {
                    math::exp(x) - 1.0
                }
            }
            Self::LeakyRelu => {
                if x >= 0.0 {
                    x
                } else {
                    0.01 * x
                }
            }
        }
    }
}

/// One affine layer `y = W x + b`, `W` row-major `(outputs, inputs)` as torch stores it.
#[derive(Clone, Debug)]
pub struct Layer {
    weight: Vec<Real>,
    bias: Vec<Real>,
    inputs: usize,
}

impl Layer {
    /// A layer of `bias.len()` outputs; `weight` holds `outputs × inputs` numbers, row by row.
    pub fn new(weight: Vec<Real>, bias: Vec<Real>, inputs: usize) -> Result<Self, ModelError> {
        if inputs == 0 || bias.is_empty() || weight.len() != bias.len() * inputs {
            return Err(ModelError::InvalidChoice {
                name: "weight".into(),
                value: format!("{} numbers", weight.len()),
                reason: format!("expected {} outputs × {inputs} inputs", bias.len()),
            });
        }
        if let Some(bad) = weight.iter().chain(&bias).find(|w| !w.is_finite()) {
            return Err(ModelError::InvalidOption {
                name: "weight".into(),
                value: *bad,
                reason: "every weight and bias must be finite".into(),
            });
        }
        Ok(Self { weight, bias, inputs })
    }

    /// Its number of outputs.
    pub fn outputs(&self) -> usize {
        self.bias.len()
    }

    /// `out = W x + b`, each sum left to right over the inputs, the bias added last (as
    /// `x @ W.T + b`).
    #[inline]
    fn forward(&self, x: &[Real], out: &mut [Real]) {
        for ((o, row), b) in out.iter_mut().zip(self.weight.chunks_exact(self.inputs)).zip(&self.bias) {
            let mut acc = 0.0;
            for (w, xi) in row.iter().zip(x) {
                acc += w * xi;
            }
            *o = acc + b;
        }
    }
}

/// `VecNormalize`'s observation normalisation, frozen: `clip((o − mean) / √(var + ε), −c, c)`.
#[derive(Clone, Debug)]
pub struct ObsNormalization {
    mean: Vec<Real>,
    /// √(var + ε), per entry.
    scale: Vec<Real>,
    clip: Real,
}

impl ObsNormalization {
    /// From the running statistics `mean` and `var`, `epsilon` (ε) and `clip` (c).
    pub fn new(mean: Vec<Real>, var: Vec<Real>, epsilon: Real, clip: Real) -> Result<Self, ModelError> {
        if mean.len() != var.len() || mean.is_empty() {
            return Err(ModelError::InvalidChoice {
                name: "obs_var".into(),
                value: format!("{} numbers", var.len()),
                reason: format!("expected one per mean entry ({})", mean.len()),
            });
        }
        if let Some(bad) = mean.iter().find(|m| !m.is_finite()) {
            return Err(ModelError::InvalidOption {
                name: "obs_mean".into(),
                value: *bad,
                reason: "must be finite".into(),
            });
        }
        if let Some(bad) = var.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(ModelError::InvalidOption {
                name: "obs_var".into(),
                value: *bad,
                reason: "must be finite and ≥ 0".into(),
            });
        }
        if !(epsilon.is_finite() && epsilon > 0.0) {
            return Err(ModelError::InvalidOption {
                name: "epsilon".into(),
                value: epsilon,
                reason: "must be finite and > 0".into(),
            });
        }
        if clip.is_nan() || clip <= 0.0 {
            return Err(ModelError::InvalidOption {
                name: "clip_obs".into(),
                value: clip,
                reason: "must be > 0".into(),
            });
        }
        let scale = var.iter().map(|v| (v + epsilon).sqrt()).collect();
        Ok(Self { mean, scale, clip })
    }

    #[inline]
    fn apply(&self, obs: &[Real], out: &mut [Real]) {
        for (((o, x), m), s) in out.iter_mut().zip(obs).zip(&self.mean).zip(&self.scale) {
            *o = ((x - m) / s).clamp(-self.clip, self.clip);
        }
    }
}

/// A deterministic policy: normalisation, hidden layers, output layer, optional squashing and
/// the action bounds.
#[derive(Clone, Debug)]
pub struct MlpPolicy {
    normalization: Option<ObsNormalization>,
    layers: Vec<Layer>,
    activation: Activation,
    squash: bool,
    action_low: Vec<Real>,
    action_high: Vec<Real>,
    width: usize,
}

impl MlpPolicy {
    /// The policy of `layers` (the last one the output), `activation` between them, the
    /// observation `normalization` (None: raw observations), `squash` (tanh onto the bounds, as
    /// SAC) and the action bounds. Checks that the layers chain: each one's inputs the previous
    /// one's outputs, the first the observation's size, the last the action's.
    pub fn new(
        normalization: Option<ObsNormalization>,
        layers: Vec<Layer>,
        activation: Activation,
        squash: bool,
        action_low: Vec<Real>,
        action_high: Vec<Real>,
    ) -> Result<Self, ModelError> {
        let Some(last) = layers.last() else {
            return Err(ModelError::InvalidChoice {
                name: "layers".into(),
                value: "no layers".into(),
                reason: "a policy needs at least its output layer".into(),
            });
        };
        for (i, pair) in layers.windows(2).enumerate() {
            if pair[1].inputs != pair[0].outputs() {
                return Err(ModelError::InvalidChoice {
                    name: "layers".into(),
                    value: format!("layer {} takes {} inputs", i + 1, pair[1].inputs),
                    reason: format!("layer {i} gives {} outputs", pair[0].outputs()),
                });
            }
        }
        if let Some(n) = &normalization {
            if n.mean.len() != layers[0].inputs {
                return Err(ModelError::InvalidChoice {
                    name: "obs_mean".into(),
                    value: format!("{} entries", n.mean.len()),
                    reason: format!("the first layer takes {} inputs", layers[0].inputs),
                });
            }
        }
        let act = last.outputs();
        if action_low.len() != act || action_high.len() != act {
            return Err(ModelError::InvalidChoice {
                name: "action_low".into(),
                value: format!("{} / {} bounds", action_low.len(), action_high.len()),
                reason: format!("the output layer gives {act} actions"),
            });
        }
        for (lo, hi) in action_low.iter().zip(&action_high) {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(ModelError::InvalidChoice {
                    name: "action_low".into(),
                    value: format!("[{lo}, {hi}]"),
                    reason: "each action's bounds must be finite with low ≤ high".into(),
                });
            }
        }
        let width = layers.iter().map(|l| l.inputs.max(l.outputs())).max().unwrap_or(0);
        Ok(Self { normalization, layers, activation, squash, action_low, action_high, width })
    }

    /// The observation size.
    pub fn obs_dim(&self) -> usize {
        self.layers[0].inputs
    }

    /// The action size.
    pub fn action_dim(&self) -> usize {
        self.action_low.len()
    }

    /// The scratch one row needs (two buffers of [`Self::scratch_len`] / 2 numbers).
    pub fn scratch_len(&self) -> usize {
        2 * self.width
    }

    /// The action of one observation `obs` into `action`, using `scratch`
    /// ([`Self::scratch_len`] numbers; nothing is allocated).
    ///
    /// # Panics
    /// If a slice has the wrong length.
    pub fn act(&self, obs: &[Real], action: &mut [Real], scratch: &mut [Real]) {
        assert!(obs.len() == self.obs_dim() && action.len() == self.action_dim());
        let (a, b) = scratch.split_at_mut(self.width);
        let n_in = self.obs_dim();
        match &self.normalization {
            Some(n) => n.apply(obs, &mut a[..n_in]),
            None => a[..n_in].copy_from_slice(obs),
        }
        let (mut x, mut y) = (a, b);
        let last = self.layers.len() - 1;
        for (i, layer) in self.layers.iter().enumerate() {
            let (n_i, n_o) = (layer.inputs, layer.outputs());
            layer.forward(&x[..n_i], &mut y[..n_o]);
            if i < last {
                for v in &mut y[..n_o] {
                    *v = self.activation.apply(*v);
                }
            }
            std::mem::swap(&mut x, &mut y);
        }
        for (k, out) in action.iter_mut().enumerate() {
            let (lo, hi) = (self.action_low[k], self.action_high[k]);
            let mut v = x[k];
            if self.squash {
                v = lo + 0.5 * (math::tanh(v) + 1.0) * (hi - lo);
            }
            *out = v.clamp(lo, hi);
        }
    }

    /// The actions of a batch: `obs` holds `n` rows of [`Self::obs_dim`], `actions` `n` rows
    /// of [`Self::action_dim`]; each row is computed alone (the same as [`Self::act`] on it).
    pub fn act_batch(&self, obs: &[Real], actions: &mut [Real]) -> Result<(), ModelError> {
        let (d, a) = (self.obs_dim(), self.action_dim());
        if !obs.len().is_multiple_of(d) || actions.len() != obs.len() / d * a {
            return Err(ModelError::InvalidChoice {
                name: "obs".into(),
                value: format!("{} numbers", obs.len()),
                reason: format!("expected rows of {d} with {a} actions each"),
            });
        }
        let mut scratch = vec![0.0; self.scratch_len()];
        for (row, out) in obs.chunks_exact(d).zip(actions.chunks_exact_mut(a)) {
            self.act(row, out, &mut scratch);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny(squash: bool) -> MlpPolicy {
        // 2 inputs → 3 hidden (tanh) → 1 action in [-1, 1].
        let hidden = Layer::new(vec![0.5, -1.0, 2.0, 0.25, -0.75, 1.5], vec![0.1, -0.2, 0.0], 2).unwrap();
        let out = Layer::new(vec![1.0, -2.0, 0.5], vec![0.05], 3).unwrap();
        let norm = ObsNormalization::new(vec![1.0, -1.0], vec![4.0, 0.25], 1e-8, 10.0).unwrap();
        MlpPolicy::new(Some(norm), vec![hidden, out], Activation::Tanh, squash, vec![-1.0], vec![1.0])
            .unwrap()
    }

    /// The same network written out by hand.
    fn by_hand(o: [Real; 2], squash: bool) -> Real {
        let x = [(o[0] - 1.0) / (4.0f64 + 1e-8).sqrt(), (o[1] + 1.0) / (0.25f64 + 1e-8).sqrt()];
        let h = [
            math::tanh(0.5 * x[0] - 1.0 * x[1] + 0.1),
            math::tanh(2.0 * x[0] + 0.25 * x[1] - 0.2),
            math::tanh(-0.75 * x[0] + 1.5 * x[1]),
        ];
        let y = h[0] - 2.0 * h[1] + 0.5 * h[2] + 0.05;
        let y = if squash { math::tanh(y) } else { y };
        y.clamp(-1.0, 1.0)
    }

    #[test]
    fn the_forward_pass_is_the_network_written_out() {
        for squash in [false, true] {
            let p = tiny(squash);
            let mut scratch = vec![0.0; p.scratch_len()];
            for o in [[0.0, 0.0], [1.0, -1.0], [3.0, -0.5], [-2.0, 0.7]] {
                let mut a = [0.0];
                p.act(&o, &mut a, &mut scratch);
                assert!(
                    (a[0] - by_hand(o, squash)).abs() < 1e-15,
                    "{o:?}: {} vs {}",
                    a[0],
                    by_hand(o, squash)
                );
            }
        }
    }

    #[test]
    fn a_row_does_not_depend_on_its_batch() {
        let p = tiny(false);
        let obs: Vec<Real> = (0..40).map(|i| math::sin(i as Real * 0.37) * 3.0).collect();
        let mut all = vec![0.0; 20];
        p.act_batch(&obs, &mut all).unwrap();
        for (i, row) in obs.chunks(2).enumerate() {
            let mut one = vec![0.0; 1];
            p.act_batch(row, &mut one).unwrap();
            assert_eq!(one[0].to_bits(), all[i].to_bits());
        }
    }

    #[test]
    fn observations_are_clipped_and_actions_bounded() {
        let p = tiny(false);
        let mut scratch = vec![0.0; p.scratch_len()];
        let (mut a, mut b) = ([0.0], [0.0]);
        p.act(&[1e9, 0.0], &mut a, &mut scratch);
        p.act(&[1.0 + 10.0 * 2.0, 0.0], &mut b, &mut scratch);
        assert_eq!(a[0].to_bits(), b[0].to_bits(), "clipped at 10 standard deviations");
        assert!((-1.0..=1.0).contains(&a[0]));
    }

    #[test]
    fn mismatched_layers_are_refused() {
        let l1 = Layer::new(vec![0.0; 6], vec![0.0; 3], 2).unwrap();
        let l2 = Layer::new(vec![0.0; 4], vec![0.0; 1], 4).unwrap();
        let err =
            MlpPolicy::new(None, vec![l1, l2], Activation::Relu, false, vec![-1.0], vec![1.0]).unwrap_err();
        assert!(err.to_string().contains("layer 1 takes 4 inputs"), "{err}");
        assert!(Layer::new(vec![0.0; 5], vec![0.0; 3], 2).is_err());
        assert!(Layer::new(vec![Real::NAN; 6], vec![0.0; 3], 2).is_err());
        assert!(Activation::from_name("gelu").unwrap_err().to_string().contains("gelu"));
    }
}
