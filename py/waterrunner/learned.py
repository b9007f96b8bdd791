"""Learned policies in files that cannot run code, evaluated bit for bit the same on every
machine.

A **policy file** is a folder's pair :data:`POLICY_FILES`:

- ``policy.safetensors``: the network's weights and biases (as trained, float32), one tensor
  pair per layer: ``layer.0.weight`` / ``layer.0.bias`` … the last one the output layer;
- ``policy.json``: what evaluation needs besides them — the activation between layers, whether
  the output is squashed (SAC), the action bounds, the observation normalisation (VecNormalize's
  frozen ``mean`` and ``var`` with its ``epsilon`` and ``clip``, or null), the algorithm and the
  task's env arguments (:func:`waterrunner.runs.task_kwargs`).

Neither format can execute anything when read (safetensors is a JSON header and raw numbers;
JSON is data), unlike SB3's ``model.zip`` and ``vecnormalize.pkl``, which unpickle. Floats in the
JSON are written by :mod:`json` (shortest round-trip repr), so they read back exactly.

:class:`MlpPolicy` evaluates one: ``waterrunner._core.MlpPolicy``, the core's float64 forward
pass in one fixed order of operations (no CPU-dispatched kernel), so a policy's actions — and
the closed loop they drive — are the same on every machine. :func:`from_sb3` builds one from a
live SB3 model (training's evaluations use it), :func:`export_sb3` writes the files,
:func:`load` reads them.

Only the network that SB3's ``MlpPolicy`` evaluates deterministically is supported: PPO/A2C
(the policy branch of ``mlp_extractor`` then ``action_net``, features flattened) and SAC/TD3
actors (``latent_pi`` then ``mu``, tanh-squashed).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from waterrunner import _core
from waterrunner.errors import InvalidParameterError

__all__ = [
    "FORMAT",
    "POLICY_FILES",
    "MlpPolicy",
    "export_sb3",
    "from_sb3",
    "has_policy_files",
    "load",
]

#: The files of a policy (in a run folder, or the shipped ``pretrained``).
POLICY_FILES = ("policy.json", "policy.safetensors")
#: ``policy.json``'s ``format``; ``version`` is :data:`VERSION`.
FORMAT = "waterrunner-mlp-policy"
VERSION = 1
#: torch's activation modules by the names of the file (and of ``_core.MlpPolicy``).
ACTIVATIONS = {"Tanh": "tanh", "ReLU": "relu", "ELU": "elu", "LeakyReLU": "leaky_relu"}


class MlpPolicy:
    """A learned policy as a batch policy of :func:`waterrunner.baselines.evaluate`: observations
    ``(N, obs_dim)`` (or one) to actions ``(N, action_dim)`` float32, computed by the core in
    float64 row by row (a row's action does not depend on the rows beside it)."""

    def __init__(self, spec: Mapping[str, Any], weights: Mapping[str, np.ndarray], name: str):
        net = spec["network"]
        norm = spec["observation"]["normalization"]
        layers = [
            np.asarray(weights[f"layer.{i}.weight"], np.float64) for i in range(net["layers"])
        ]
        biases = [np.asarray(weights[f"layer.{i}.bias"], np.float64) for i in range(net["layers"])]
        space = spec["action_space"]
        self.spec = dict(spec)
        self.core = _core.MlpPolicy(
            layers,
            biases,
            net["activation"],
            bool(net["squash"]),
            [float(v) for v in space["low"]],
            [float(v) for v in space["high"]],
            None if norm is None else [float(v) for v in norm["mean"]],
            None if norm is None else [float(v) for v in norm["var"]],
            1e-8 if norm is None else float(norm["epsilon"]),
            10.0 if norm is None else float(norm["clip"]),
        )
        self.algo: str = str(spec.get("algo", "model"))
        self.env_kwargs: dict[str, Any] = dict(spec.get("env_kwargs") or {})
        self.__name__ = name

    @property
    def obs_dim(self) -> int:
        return int(self.core.obs_dim)

    @property
    def action_dim(self) -> int:
        return int(self.core.action_dim)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64)
        if x.ndim == 1:
            return self(x[None])[0]
        return self.core.act(np.ascontiguousarray(x)).astype(np.float32)


def _linears(seq: Any) -> tuple[list[Any], str | None]:
    """The ``nn.Linear`` layers of an ``nn.Sequential`` and its one activation's name."""
    import torch.nn as nn

    linears, acts = [], set()
    for module in seq:
        if isinstance(module, nn.Linear):
            linears.append(module)
        elif type(module).__name__ in ACTIVATIONS:
            acts.add(ACTIVATIONS[type(module).__name__])
        else:
            raise InvalidParameterError(
                f"policy: a {type(module).__name__} layer has no deterministic evaluation here "
                f"(supported: Linear and {', '.join(ACTIVATIONS)})",
                "policy",
            )
    if len(acts) > 1:
        raise InvalidParameterError(f"policy: mixed activations {sorted(acts)}", "policy")
    return linears, next(iter(acts), None)


def _network(model: Any) -> tuple[list[Any], str, bool]:
    """The layers (the output last), the activation and whether the output is squashed, of an
    SB3 model's deterministic action."""
    from stable_baselines3.common.torch_layers import FlattenExtractor

    policy = model.policy
    actor = getattr(policy, "actor", None)
    if actor is not None and hasattr(actor, "latent_pi") and hasattr(actor, "mu"):  # SAC, TD3
        owner, hidden, output, squash = actor, actor.latent_pi, actor.mu, True
    elif hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):  # PPO, A2C
        owner, hidden, output = policy, policy.mlp_extractor.policy_net, policy.action_net
        squash = bool(getattr(policy, "squash_output", False))
    else:
        raise InvalidParameterError(
            f"policy: a {type(policy).__name__} has no deterministic evaluation here "
            "(supported: SB3's MlpPolicy of PPO, A2C, SAC and TD3)",
            "policy",
        )
    extractor = getattr(owner, "features_extractor", None)
    if extractor is not None and not isinstance(extractor, FlattenExtractor):
        raise InvalidParameterError(
            f"policy: its features extractor {type(extractor).__name__} is not supported "
            "(only FlattenExtractor)",
            "policy",
        )
    linears, activation = _linears(hidden)
    import torch.nn as nn

    outputs, _ = _linears(output if isinstance(output, nn.Sequential) else [output])
    name = activation or ACTIVATIONS.get(getattr(policy, "activation_fn", nn.Tanh).__name__)
    return linears + outputs, name or "tanh", squash


def _spec(
    model: Any, normalizer: Any | None, env_kwargs: Mapping[str, Any]
) -> tuple[dict[str, Any], list[Any]]:
    layers, activation, squash = _network(model)
    space = model.action_space
    norm = None
    if normalizer is not None and getattr(normalizer, "norm_obs", False):
        rms = normalizer.obs_rms
        norm = {
            "mean": [float(v) for v in np.asarray(rms.mean, np.float64)],
            "var": [float(v) for v in np.asarray(rms.var, np.float64)],
            "epsilon": float(normalizer.epsilon),
            "clip": float(normalizer.clip_obs),
        }
    return {
        "format": FORMAT,
        "version": VERSION,
        "algo": type(model).__name__.lower(),
        "network": {"layers": len(layers), "activation": activation, "squash": squash},
        "observation": {"dim": int(np.prod(model.observation_space.shape)), "normalization": norm},
        "action_space": {
            "low": [float(v) for v in np.asarray(space.low, np.float64)],
            "high": [float(v) for v in np.asarray(space.high, np.float64)],
        },
        "env_kwargs": dict(env_kwargs),
    }, layers


def _weights(layers: list[Any]) -> dict[str, np.ndarray]:
    out = {}
    for i, layer in enumerate(layers):
        out[f"layer.{i}.weight"] = layer.weight.detach().cpu().numpy().copy()
        out[f"layer.{i}.bias"] = layer.bias.detach().cpu().numpy().copy()
    return out


def from_sb3(
    model: Any,
    normalizer: Any | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    name: str = "model",
) -> MlpPolicy:
    """The deterministic evaluation of an SB3 ``model`` with the ``VecNormalize`` statistics of
    ``normalizer`` as they are now (copied: later updates do not reach it).

    Raises:
        InvalidParameterError: (name ``"policy"``) for a network it cannot evaluate.
    """
    spec, layers = _spec(model, normalizer, env_kwargs or {})
    return MlpPolicy(spec, _weights(layers), name)


def export_sb3(
    model: Any, normalizer: Any | None, folder: str | Path, env_kwargs: Mapping[str, Any]
) -> MlpPolicy:
    """Write ``model`` (with ``normalizer``'s observation statistics and the task's
    ``env_kwargs``) as :data:`POLICY_FILES` in ``folder``; returns the policy they load as."""
    from safetensors.numpy import save

    folder = Path(folder)
    spec, layers = _spec(model, normalizer, env_kwargs)
    weights = _weights(layers)
    (folder / "policy.safetensors").write_bytes(save(weights, metadata={"format": FORMAT}))
    (folder / "policy.json").write_text(json.dumps(spec, indent=1, allow_nan=False) + "\n")
    return MlpPolicy(spec, weights, f"{spec['algo']}:{folder.name}")


def has_policy_files(folder: str | Path) -> bool:
    """Whether ``folder`` holds both :data:`POLICY_FILES`."""
    return all((Path(folder) / f).is_file() for f in POLICY_FILES)


def _bad(path: Path, what: str) -> InvalidParameterError:
    return InvalidParameterError(f"policy: {str(path)!r} {what}", "policy")


def _finite_list(value: Any, n: int | None, path: Path, key: str) -> None:
    ok = isinstance(value, list) and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) for v in value
    )
    if not ok or (n is not None and len(value) != n):
        size = f" of {n}" if n is not None else ""
        raise _bad(path, f"has no valid {key} (a list{size} of finite numbers)")


def _check_spec(spec: Any, path: Path) -> None:
    if not isinstance(spec, dict) or spec.get("format") != FORMAT:
        raise _bad(path, f"is no policy file (its format is not {FORMAT!r})")
    if spec.get("version") != VERSION:
        raise _bad(path, f"has version {spec.get('version')!r}; this waterrunner reads {VERSION}")
    try:
        net, obs, space = spec["network"], spec["observation"], spec["action_space"]
        layers, dim = net["layers"], obs["dim"]
        norm = obs["normalization"]
        low, high = space["low"], space["high"]
        net["activation"], net["squash"]
    except (KeyError, TypeError) as err:
        raise _bad(path, f"lacks the entry {err}") from None
    if not (isinstance(layers, int) and 1 <= layers <= 64 and isinstance(dim, int) and dim > 0):
        raise _bad(path, "has an invalid network size")
    _finite_list(low, None, path, "action_space.low")
    _finite_list(high, len(low), path, "action_space.high")
    if norm is not None:
        if not isinstance(norm, dict):
            raise _bad(path, "has an invalid observation.normalization")
        _finite_list(norm.get("mean"), dim, path, "observation.normalization.mean")
        _finite_list(norm.get("var"), dim, path, "observation.normalization.var")
        _finite_list([norm.get("epsilon"), norm.get("clip")], 2, path, "epsilon and clip")
    if not isinstance(spec.get("env_kwargs", {}), dict):
        raise _bad(path, "has env_kwargs that are not a mapping")


def load(folder: str | Path, name: str | None = None) -> MlpPolicy:
    """The policy of ``folder``'s :data:`POLICY_FILES`.

    Raises:
        InvalidParameterError: (name ``"policy"``) naming the file for a missing, unreadable or
            inconsistent one.
    """
    from safetensors import SafetensorError
    from safetensors.numpy import load_file

    folder = Path(folder)
    spec_path, weights_path = (folder / f for f in POLICY_FILES)
    for path in (spec_path, weights_path):
        if not path.is_file():
            raise _bad(path, "does not exist")
    try:
        spec = json.loads(spec_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise _bad(spec_path, f"is not readable JSON ({err})") from None
    _check_spec(spec, spec_path)
    try:
        weights = load_file(str(weights_path))
    except (OSError, SafetensorError, ValueError) as err:
        raise _bad(weights_path, f"is not a readable safetensors file ({err})") from None
    for i in range(spec["network"]["layers"]):
        for part in ("weight", "bias"):
            key = f"layer.{i}.{part}"
            if key not in weights:
                raise _bad(weights_path, f"has no tensor {key!r}")
            array, ndim = weights[key], 2 if part == "weight" else 1
            if not np.issubdtype(array.dtype, np.floating) or array.ndim != ndim:
                raise _bad(
                    weights_path,
                    f"holds {key!r} as {array.dtype} {array.shape}, not floats of {ndim} axes",
                )
    try:
        return MlpPolicy(spec, weights, name or f"{spec.get('algo', 'model')}:{folder.name}")
    except InvalidParameterError as err:
        raise _bad(folder, f"does not hold a consistent policy ({err})") from None
