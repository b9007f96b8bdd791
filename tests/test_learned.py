"""Learned policies in files that cannot run code (:mod:`waterrunner.learned`): the core's
float64 forward pass agrees with torch's on random observations (to 1e-6 against torch's float32
kernels, to 1e-12 in float64), for the shipped policy rebuilt in torch from its files and for
fresh PPO and SAC networks; a row's action does not depend on its batch; a broken file is
named; and a pickle is read only with the explicit opt-in — a hostile one never runs without it.
"""

from __future__ import annotations

import json
import pickle
import shutil

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium  # noqa: E402
import torch  # noqa: E402
from gymnasium import spaces  # noqa: E402
from safetensors.numpy import load_file  # noqa: E402
from stable_baselines3 import PPO, SAC  # noqa: E402

from waterrunner import _core, learned, runs  # noqa: E402
from waterrunner.errors import InvalidParameterError  # noqa: E402
from waterrunner.evaluation import PRETRAINED_DIR, load_learned_policy  # noqa: E402


class _Spaces(gymnasium.Env):
    """An env with the env's spaces (SB3 reads only them), the action bounds given."""

    def __init__(self, low: float = -1.0, high: float = 1.0) -> None:
        self.observation_space = spaces.Box(-np.inf, np.inf, (_core.OBS_DIM,), np.float32)
        self.action_space = spaces.Box(low, high, (_core.ACTION_DIM,), np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        return np.zeros(self.observation_space.shape, np.float32), {}

    def step(self, action):
        return np.zeros(self.observation_space.shape, np.float32), 0.0, True, False, {}


def _observations(n: int = 2000, seed: int = 0) -> np.ndarray:
    """Random observations, some far outside the statistics (clipped at 10 sigma)."""
    rng = np.random.default_rng(seed)
    return (rng.normal(size=(n, _core.OBS_DIM)) * rng.choice([0.3, 3.0, 30.0], (n, 1))).astype(
        np.float32
    )


def _torch_actions(policy, x: np.ndarray, dtype) -> np.ndarray:
    """torch's deterministic action of normalised observations ``x``, as ``predict`` takes it
    (before clipping to the bounds)."""
    with torch.no_grad():
        if dtype == torch.float64:
            policy = policy.double()
        t = torch.as_tensor(x, dtype=dtype)
        if hasattr(policy, "actor"):  # SAC: tanh(mu), then onto the bounds (as predict does)
            a = torch.tanh(policy.actor.mu(policy.actor.latent_pi(t))).numpy()
            return policy.unscale_action(a)
        return policy.action_net(policy.mlp_extractor.forward_actor(t)).numpy()


def _normalised(spec: dict, obs: np.ndarray, dtype) -> np.ndarray:
    norm = spec["observation"]["normalization"]
    if norm is None:
        return obs.astype(dtype)
    mean, var = np.asarray(norm["mean"]), np.asarray(norm["var"])
    x = np.clip((obs - mean) / np.sqrt(var + norm["epsilon"]), -norm["clip"], norm["clip"])
    return x.astype(dtype)


def _agree(policy: learned.MlpPolicy, torch_policy, low=-1.0, high=1.0) -> tuple[float, float]:
    obs = _observations()
    ours = policy.core.act(obs.astype(np.float64))
    out = []
    for np_dtype, dtype in ((np.float32, torch.float32), (np.float64, torch.float64)):
        theirs = _torch_actions(torch_policy, _normalised(policy.spec, obs, np_dtype), dtype)
        out.append(float(np.abs(ours - np.clip(theirs, low, high)).max()))
    return out[0], out[1]


def _pretrained_in_torch() -> tuple[learned.MlpPolicy, PPO]:
    """The shipped policy, and a torch network of its architecture (from config.yml) with the
    weights of its policy.safetensors: torch's own forward pass of the same numbers."""
    policy = learned.load(PRETRAINED_DIR)
    config = runs.read_config(PRETRAINED_DIR / "config.yml")
    kwargs = dict(config["algo_kwargs"]["policy_kwargs"])
    kwargs["activation_fn"] = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[
        kwargs["activation_fn"]
    ]
    model = PPO("MlpPolicy", _Spaces(), policy_kwargs=kwargs, n_steps=8, batch_size=8, device="cpu")
    weights = load_file(str(PRETRAINED_DIR / "policy.safetensors"))
    linears = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    for i, layer in enumerate([*linears, model.policy.action_net]):
        layer.weight.data = torch.as_tensor(weights[f"layer.{i}.weight"])
        layer.bias.data = torch.as_tensor(weights[f"layer.{i}.bias"])
    return policy, model


def test_the_shipped_policy_agrees_with_torch():
    policy, model = _pretrained_in_torch()
    f32, f64 = _agree(policy, model.policy)
    assert f32 < 1e-6, f32
    assert f64 < 1e-12, f64


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_fresh_network_agrees_with_torch_and_round_trips(tmp_path, algo):
    torch.manual_seed(3)
    if algo == "ppo":
        kwargs = {"net_arch": {"pi": [32, 16], "vf": [8]}, "activation_fn": torch.nn.ReLU}
        model = PPO("MlpPolicy", _Spaces(), policy_kwargs=kwargs, n_steps=8, batch_size=8)
        low, high = -1.0, 1.0
    else:
        model = SAC("MlpPolicy", _Spaces(-2.0, 3.0), policy_kwargs={"net_arch": [24, 24]})
        low, high = -2.0, 3.0
    for p in model.policy.parameters():  # weights of a trained size, not the init's small ones
        p.data.normal_(0.0, 0.5)

    class _Stats:  # VecNormalize's attributes that the export reads
        norm_obs, epsilon, clip_obs = True, 1e-8, 10.0

        class obs_rms:  # noqa: N801
            mean = np.linspace(-1.0, 1.0, _core.OBS_DIM)
            var = np.linspace(0.1, 4.0, _core.OBS_DIM)

    live = learned.from_sb3(model, _Stats, {"terrain": "water"})
    f32, f64 = _agree(live, model.policy, low, high)
    # Weights ten times a trained policy's make pre-activations of ~20: float32 rounding
    # reaches 1e-5 there, float64 agrees to the last bits.
    assert f32 < 1e-4 and f64 < 1e-12, (f32, f64)
    saved = learned.export_sb3(model, _Stats, tmp_path, {"terrain": "water"})
    loaded = learned.load(tmp_path)
    obs = _observations(300).astype(np.float64)
    np.testing.assert_array_equal(loaded.core.act(obs), live.core.act(obs))
    np.testing.assert_array_equal(saved.core.act(obs), live.core.act(obs))
    assert loaded.env_kwargs == {"terrain": "water"} and loaded.algo == algo
    assert set(p.name for p in tmp_path.iterdir()) == set(learned.POLICY_FILES)


def test_an_action_does_not_depend_on_the_rows_beside_it():
    policy = load_learned_policy("pretrained").policy
    obs = _observations(300)
    batched = policy(obs)
    alone = np.concatenate([policy(obs[i : i + 1]) for i in range(0, 300, 37)])
    assert batched.dtype == np.float32 and batched.shape == (300, 4)
    np.testing.assert_array_equal(batched[::37], alone)
    np.testing.assert_array_equal(policy(obs[5:40]), batched[5:40])
    np.testing.assert_array_equal(policy(obs[7]), batched[7])


def _copy(tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(PRETRAINED_DIR, folder)
    return folder


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda f: (f / "policy.json").write_text("{not"), "policy.json' is not readable JSON"),
        (lambda f: (f / "policy.safetensors").write_bytes(b"\x00" * 20), "not a readable"),
        (lambda f: (f / "policy.safetensors").unlink(), "policy.safetensors' does not exist"),
        (lambda f: _set(f, ["format"], "other"), "is no policy file"),
        (lambda f: _set(f, ["version"], 99), "has version 99"),
        (lambda f: _set(f, ["network", "layers"], 4), "has no tensor 'layer.3.weight'"),
        (lambda f: _set(f, ["network", "activation"], "gelu"), "gelu"),
        (lambda f: _set(f, ["observation", "normalization", "mean"], [1.0]), "normalization.mean"),
        (lambda f: _set(f, ["action_space", "low"], [0.0, "x"]), "action_space.low"),
    ],
)
def test_a_broken_policy_file_is_named(tmp_path, edit, message):
    folder = _copy(tmp_path)
    edit(folder)
    with pytest.raises(InvalidParameterError, match="policy: ") as exc:
        load_learned_policy(str(folder))
    assert message in str(exc.value) and exc.value.name == "policy"


def _set(folder, keys, value):
    spec = json.loads((folder / "policy.json").read_text())
    node = spec
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    (folder / "policy.json").write_text(json.dumps(spec))


class _Hostile:
    """Unpickled, writes ``path``: what any pickle may do."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return (self.path.write_text, ("ran",))


def test_a_pickle_is_never_read_without_the_opt_in(tmp_path):
    marker = tmp_path / "ran.txt"
    old = tmp_path / "old"  # a run folder of an older waterrunner: pickles only
    old.mkdir()
    shutil.copy(PRETRAINED_DIR / "config.yml", old)
    (old / "model.zip").write_bytes(pickle.dumps(_Hostile(marker)))
    (old / "vecnormalize.pkl").write_bytes(pickle.dumps(_Hostile(marker)))
    for spec, kwargs in (
        (old, {}),
        (old / "model.zip", {}),
        (old / "model.zip", {"vecnormalize": old / "vecnormalize.pkl"}),
    ):
        with pytest.raises(InvalidParameterError, match="--trust-pickle") as exc:
            load_learned_policy(str(spec), **kwargs)
        assert "can run any code" in str(exc.value) and exc.value.name == "policy"
    assert not marker.exists()
    # A run folder with the policy files reads only them, whatever pickles lie beside them.
    folder = _copy(tmp_path)
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Hostile(marker)))
    load_learned_policy(str(folder))
    assert not marker.exists()


def test_an_sb3_model_is_read_with_the_opt_in_and_evaluated_deterministically(tmp_path):
    policy, model = _pretrained_in_torch()
    model.save(tmp_path / "model.zip")
    loaded = load_learned_policy(str(tmp_path / "model.zip"), trust_pickle=True)
    assert isinstance(loaded.policy, learned.MlpPolicy) and loaded.kind == "model"
    obs = _observations(50).astype(np.float64)
    # No normalisation given: the same network on raw observations.
    raw = learned.MlpPolicy(
        {**policy.spec, "observation": {"dim": 47, "normalization": None}},
        load_file(str(PRETRAINED_DIR / "policy.safetensors")),
        "raw",
    )
    np.testing.assert_array_equal(loaded.policy.core.act(obs), raw.core.act(obs))


def test_the_cli_names_the_flag(tmp_path, capsys):
    from waterrunner.cli import main

    (tmp_path / "model.zip").write_bytes(b"PK")
    for command in (["evaluate", "--episodes", "1"], ["record", "--out", str(tmp_path / "x.rrd")]):
        assert main([*command, "--policy", str(tmp_path / "model.zip")]) == 2
        err = capsys.readouterr().err
        assert "--trust-pickle" in err and "model.zip" in err, err
