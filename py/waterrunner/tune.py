"""Hyperparameter search for gait learning on Ray Tune (``waterrunner tune``).

Each trial is one training run (:func:`waterrunner.train.train`) with hyperparameters drawn
from a search space over the entries of ``training/hyperparams/<algo>.yml``; the rest of the
run is the file's and the flags' (:class:`~waterrunner.runs.TrainConfig`). A trial reports
every evaluation of its run — on the **validation** seeds
(:data:`~waterrunner.runs.VALIDATION_SEED` + i), so that the held-out seeds a chosen
configuration is later reported on play no part in the choice — to an ASHA scheduler
(asynchronous successive halving), which stops the trials that trail at each rung (after
``grace_period`` steps, then ``reduction_factor`` times as many, up to the run's steps) and
starts new ones in their place.

The objective, maximised, is :func:`score`: the success rate, then the cost of transport —
``success − COT / 100``, so that 1 % more success is worth as much as 1 less COT (about 15 %
of the shipped policy's).

What a search writes under ``out/tune__<algo>__<time>/``:

- ``best.yml``: the hyperparameter file with the best trial's values in its env's entry (a
  ``--hyperparams`` file: ``waterrunner train --hyperparams .../best.yml`` trains it);
- ``trials.csv``: every trial's values, the steps it reached, its last and best score (and
  their success and COT), and whether ASHA stopped it;
- ``ray/``: Ray Tune's own experiment folder; every trial's run folder under ``runs/`` (on the
  node that ran it).

Needs the ``cluster`` extra (Ray Tune) and the ``rl`` extra. The trials run on the Ray
instance :func:`waterrunner.execution.connect` finds (``--ray ADDRESS``, ``$RAY_ADDRESS``, or
a local one), ``cpus_per_trial`` CPUs each (the env batch's threads; torch keeps
``torch_threads``).
"""

from __future__ import annotations

import csv
import dataclasses
import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from waterrunner import _yaml, runs
from waterrunner.errors import InvalidParameterError

__all__ = ["DEFAULT_SPACE", "SPACE_KINDS", "TuneResult", "score", "tune"]

#: The search space by default: PPO's entries of ``ppo.yml`` around its values, each
#: ``{kind: arguments}`` (:data:`SPACE_KINDS`). Batch sizes divide every rollout size the
#: choices of ``n_steps`` give with the file's 16 envs.
DEFAULT_SPACE: dict[str, dict[str, list[Any]]] = {
    "learning_rate": {"loguniform": [1.0e-4, 1.0e-3]},
    "n_steps": {"choice": [128, 256, 512]},
    "batch_size": {"choice": [512, 1024, 2048]},
    "n_epochs": {"choice": [2, 4, 8]},
    "gamma": {"choice": [0.98, 0.99, 0.995]},
    "gae_lambda": {"choice": [0.9, 0.95, 0.98]},
    "clip_range": {"choice": [0.1, 0.2, 0.3]},
    "ent_coef": {"choice": [0.0, 1.0e-3, 1.0e-2]},
}
#: Kinds of a search-space entry and the Ray Tune sampler each is.
SPACE_KINDS = ("choice", "uniform", "loguniform", "randint")


def score(success_rate: float, cot: float) -> float:
    """The objective: ``success − COT / 100`` (a COT that is not finite, as when nothing
    crossed, counts as 100)."""
    return float(success_rate) - (float(cot) if math.isfinite(cot) else 100.0) / 100.0


def _check_space(space: Mapping[str, Any]) -> dict[str, tuple[str, list[Any]]]:
    """``space`` as ``name → (kind, arguments)``, or an error naming ``space``."""
    out: dict[str, tuple[str, list[Any]]] = {}
    if not space:
        raise InvalidParameterError("space: the search space is empty", "space")
    for name, spec in space.items():
        if not isinstance(spec, Mapping) or len(spec) != 1:
            raise InvalidParameterError(
                f"space: {name} must be one {{kind: arguments}}, e.g. "
                f'{{"choice": [2, 4]}}, got {spec!r}',
                "space",
            )
        ((kind, args),) = spec.items()
        if kind not in SPACE_KINDS:
            raise InvalidParameterError(
                f"space: {name}: kind must be one of {SPACE_KINDS}, got {kind!r}", "space"
            )
        if not isinstance(args, list) or not args:
            raise InvalidParameterError(
                f"space: {name}: {kind} takes a non-empty list, got {args!r}", "space"
            )
        if kind != "choice":
            ok = len(args) == 2 and all(
                isinstance(a, int | float) and not isinstance(a, bool) and math.isfinite(a)
                for a in args
            )
            if not ok or args[0] >= args[1] or (kind == "loguniform" and args[0] <= 0):
                raise InvalidParameterError(
                    f"space: {name}: {kind} takes [low, high] with low < high"
                    f"{' and low > 0' if kind == 'loguniform' else ''}, got {args!r}",
                    "space",
                )
        out[str(name)] = (kind, list(args))
    return out


def _sampler(kind: str, args: list[Any]) -> Any:
    from ray import tune as ray_tune

    if kind == "choice":
        return ray_tune.choice(args)
    if kind == "randint":
        return ray_tune.randint(int(args[0]), int(args[1]))
    return getattr(ray_tune, kind)(float(args[0]), float(args[1]))


@dataclasses.dataclass(frozen=True)
class TuneResult:
    """What a search found."""

    folder: Path
    best_file: Path
    """``best.yml``: the hyperparameter file with the best trial's values."""
    best: dict[str, Any]
    """The best trial's values."""
    best_score: float
    trials: list[dict[str, Any]]
    """Every trial: its values, steps reached, last and best score, success, COT, stopped."""


def _trainable(trial: dict[str, Any], base: dict[str, Any], hp_file: str) -> None:
    """One trial (Ray Tune's function trainable): train, reporting every evaluation."""
    from ray import tune as ray_tune

    from waterrunner.train import train

    context = ray_tune.get_context()
    folder = Path(base["out"]) / "runs" / context.get_trial_id()
    fields = {**base, "out": str(folder), "hyperparams": hp_file}
    fields["hyperparam"] = {**base["hyperparam"], **trial}

    def report(row: dict[str, Any]) -> None:
        metrics = {
            "timesteps": int(row["timesteps"]),
            "score": score(row["eval_success_rate"], row["eval_cot"]),
            "success_rate": float(row["eval_success_rate"]),
            "cot": float(row["eval_cot"]),
        }
        ray_tune.report(metrics)

    train(
        runs.TrainConfig(**fields),
        command=f"waterrunner tune (trial {context.get_trial_id()})",
        on_evaluation=report,
        progress_lines=True,
    )


def _best_file(
    hp_file: Path, cfg: runs.TrainConfig, timesteps: int, best: Mapping[str, Any], note: str
) -> str:
    """The hyperparameter file ``hp_file`` with the best trial's run in ``cfg.env``'s entry —
    ``best``, and what the flags changed: ``--hyperparam``, ``--num-envs``, ``--timesteps``,
    ``--env-kwarg`` — as YAML: trained with ``--hyperparams`` alone, it is that trial."""
    data = _yaml.loads(hp_file.read_text(encoding="utf-8"), str(hp_file))
    entry = dict(data[cfg.env])
    entry.update(cfg.hyperparam)
    entry.update(best)
    entry["n_timesteps"] = timesteps
    if cfg.num_envs is not None:
        entry["n_envs"] = cfg.num_envs
    if cfg.env_kwargs:
        entry["env_kwargs"] = {**(entry.get("env_kwargs") or {}), **cfg.env_kwargs}
    data[cfg.env] = entry
    header = "".join(f"# {line}\n" for line in note.splitlines())
    return header + _yaml.dump(data)


def tune(
    cfg: runs.TrainConfig,
    *,
    samples: int = 8,
    space: Mapping[str, Any] | None = None,
    grace_period: int | None = None,
    reduction_factor: int = 3,
    cpus_per_trial: int = 1,
    address: str | None = None,
    search_seed: int = 0,
    command: str = "",
    progress: bool = True,
) -> TuneResult:
    """Search the hyperparameters of ``cfg``'s run on Ray Tune (see the module docs).

    Args:
        cfg: The run every trial starts from: its ``timesteps`` are a trial's most steps (ASHA's
            ``max_t``), its evaluations (``eval_freq``, ``eval_episodes``) what a trial reports;
            ``eval_seed`` is set to the validation seeds if left at the held-out ones.
        samples: Trials in all.
        space: ``name → {kind: arguments}`` over entries of the hyperparameter file; default
            :data:`DEFAULT_SPACE`. Entries not in it keep the file's value (or ``cfg``'s
            ``hyperparam`` override).
        grace_period: Steps a trial runs before ASHA may stop it (default an eighth of the
            steps, at least one evaluation).
        reduction_factor: ASHA keeps 1 in this many trials at each rung.
        cpus_per_trial: CPUs of each trial (its env batch's threads).
        address: The Ray cluster (see :func:`waterrunner.execution.connect`).
        search_seed: Seed of the search's sampling (the trials' training seed is ``cfg.seed``).
        command: The command line, written into ``best.yml``.
        progress: Ray Tune's status table on stdout now and then (the trials' own output goes
            to their log files in ``ray/``).

    Raises:
        InvalidParameterError: naming a bad argument, before anything runs.
        ClusterError: Ray or Ray Tune is missing or the cluster cannot be reached.
    """
    from waterrunner.execution import ClusterError, connect

    for name, value, low in (
        ("samples", samples, 1),
        ("reduction_factor", reduction_factor, 2),
        ("cpus_per_trial", cpus_per_trial, 1),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise InvalidParameterError(f"{name} must be an integer >= {low}, got {value!r}", name)
    checked = _check_space(DEFAULT_SPACE if space is None else space)
    hp_file = cfg.hyperparams_file().resolve()
    hp = cfg.load_hyperparams()
    unknown = [k for k in checked if k in ("n_envs", "n_timesteps", "normalize", "env_kwargs")]
    if unknown:
        raise InvalidParameterError(
            f"space: {unknown[0]} belongs to the run, not to the algorithm: set it with "
            "--hyperparam or the file",
            "space",
        )
    timesteps = cfg.timesteps or hp.n_timesteps
    grace = grace_period if grace_period is not None else max(cfg.eval_freq, timesteps // 8)
    if isinstance(grace, bool) or not isinstance(grace, int) or not 1 <= grace <= timesteps:
        raise InvalidParameterError(
            f"grace_period must be an integer in [1, {timesteps}] (the steps), got {grace!r}",
            "grace_period",
        )
    try:
        from ray import tune as ray_tune
        from ray.tune.schedulers import ASHAScheduler
        from ray.tune.search.basic_variant import BasicVariantGenerator
    except ImportError as err:
        raise ClusterError(
            f"waterrunner tune needs Ray Tune: pip install 'waterrunner[cluster]' ({err})"
        ) from None

    out = Path(cfg.out).resolve()
    folder = out / f"tune__{cfg.algo}__{time.strftime('%Y%m%d-%H%M%S')}"
    folder.mkdir(parents=True, exist_ok=False)
    eval_seed = runs.VALIDATION_SEED if cfg.eval_seed == runs.EVAL_SEED else cfg.eval_seed
    base = {f.name: getattr(cfg, f.name) for f in dataclasses.fields(cfg)}
    base.update(
        out=str(folder), timesteps=timesteps, eval_seed=eval_seed, num_threads=cpus_per_trial
    )
    base["hyperparam"] = dict(cfg.hyperparam)

    connect(address)
    trainable = ray_tune.with_resources(
        ray_tune.with_parameters(_trainable, base=base, hp_file=str(hp_file)),
        {"cpu": cpus_per_trial},
    )
    scheduler = ASHAScheduler(
        time_attr="timesteps",
        max_t=timesteps,
        grace_period=grace,
        reduction_factor=reduction_factor,
    )
    tuner = ray_tune.Tuner(
        trainable,
        param_space={k: _sampler(kind, args) for k, (kind, args) in checked.items()},
        tune_config=ray_tune.TuneConfig(
            metric="score",
            mode="max",
            scheduler=scheduler,
            num_samples=samples,
            search_alg=BasicVariantGenerator(random_state=search_seed),
        ),
        run_config=ray_tune.RunConfig(
            name="ray", storage_path=str(folder), verbose=1 if progress else 0, log_to_file=True
        ),
    )
    grid = tuner.fit()

    trials: list[dict[str, Any]] = []
    for result in grid:
        frame = result.metrics_dataframe
        rows = [] if frame is None else frame.to_dict("records")
        last = rows[-1] if rows else {}
        top = max(rows, key=lambda r: r["score"]) if rows else {}
        trials.append(
            {
                "trial": (result.metrics or {}).get("trial_id", ""),
                **{k: result.config.get(k) for k in checked},
                "timesteps": int(last.get("timesteps", 0)),
                "score": last.get("score", float("nan")),
                "success_rate": last.get("success_rate", float("nan")),
                "cot": last.get("cot", float("nan")),
                "best_score": top.get("score", float("nan")),
                "stopped_early": int(last.get("timesteps", 0)) < timesteps,
                "error": "" if result.error is None else type(result.error).__name__,
            }
        )
    finished = [t for t in trials if math.isfinite(t["score"]) and not t["error"]]
    if not finished:
        raise ClusterError(f"no trial of the search finished: see {folder / 'ray'}")
    # The best is judged on the last evaluation of the trials that ran to the end (ASHA's
    # survivors), so that a trial's lucky early evaluation does not win.
    pool = [t for t in finished if not t["stopped_early"]] or finished
    winner = max(pool, key=lambda t: t["score"])
    best = {k: winner[k] for k in checked}
    with (folder / "trials.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(trials[0]))
        writer.writeheader()
        writer.writerows(trials)
    note = (
        f"Hyperparameters found by waterrunner tune: {len(trials)} trials, ASHA (grace "
        f"{grace} steps, reduction factor {reduction_factor}, at most {timesteps} steps); the "
        f"best scored {winner['score']:.4f} (success {winner['success_rate']:.3f}, COT "
        f"{winner['cot']:.3f}) on {cfg.eval_episodes} validation seeds from {eval_seed}.\n"
        f"Search: {command}\nFrom: {hp_file}\nTrain it: waterrunner train --hyperparams "
        f"{folder / 'best.yml'}"
    )
    best_file = folder / "best.yml"
    best_file.write_text(_best_file(hp_file, cfg, timesteps, best, note), encoding="utf-8")
    return TuneResult(folder, best_file, best, float(winner["score"]), trials)
