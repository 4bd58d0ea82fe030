"""Export a trained SB3 policy and its VecNormalize statistics to the numpy ``.npz`` schema.

``python -m train.export RUN_DIR_OR_MODEL [--best] [--out PATH]`` writes the schema
``macpherson_gym.policy/1`` of :mod:`agents.policy` (default: ``policy.npz`` in the run
folder), after checking that it gives SB3's deterministic actions to 1e-5.
``python -m train.export POLICY.npz`` checks a policy file and prints what it holds.

- PPO (``MlpPolicy``): ``mlp_extractor.policy_net`` then ``action_net``; the deterministic action
  is the mean, clipped to the action bounds (``squash="clip"``).
- SAC: ``actor.latent_pi`` then ``actor.mu``; ``tanh``, scaled to the bounds (``squash="tanh"``).
  With gSDE, ``actor.mu`` ends in a ``Hardtanh(-c, c)`` on the mean: stored as ``mean_clip``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import pickle
import sys
from typing import Any

import numpy as np
import yaml

from agents.policy import PolicyFileError, load_policy, save_policy
from train.callbacks import companions
from train.envs import run_wrappers

__all__ = [
    "ExportError",
    "policy_arrays",
    "export_policy",
    "export_run",
    "action_scale_of",
    "find_run_dir",
    "main",
]

ACTIVATION_NAMES = {"Tanh": "tanh", "ReLU": "relu"}
TOLERANCE = 1e-5


class ExportError(ValueError):
    """A model or run folder that cannot be exported."""


def policy_arrays(model: Any) -> dict[str, np.ndarray | str | int]:
    """Layers, activation, squashing and action bounds of a PPO or SAC MLP policy."""
    import torch.nn as nn
    from stable_baselines3.common.torch_layers import FlattenExtractor

    name = type(model).__name__
    mean_clip = None
    if name == "PPO":
        policy = model.policy
        if policy.squash_output:
            raise ExportError("PPO with squash_output (gSDE) is not supported by the schema")
        extractor, hidden, head, squash = (
            policy.pi_features_extractor,
            policy.mlp_extractor.policy_net,
            policy.action_net,
            "clip",
        )
    elif name == "SAC":
        actor = model.actor
        extractor, hidden, head, squash = (
            actor.features_extractor,
            actor.latent_pi,
            actor.mu,
            "tanh",
        )
        if isinstance(head, nn.Sequential):  # gSDE: Linear, then Hardtanh on the mean
            parts = list(head)
            if not (len(parts) == 2 and isinstance(parts[0], nn.Linear)
                    and isinstance(parts[1], nn.Hardtanh)
                    and parts[1].min_val == -parts[1].max_val):  # fmt: skip
                raise ExportError(f"SAC actor head {head} is not Linear + symmetric Hardtanh")
            head, mean_clip = parts[0], float(parts[1].max_val)
    else:
        raise ExportError(f"only PPO and SAC can be exported, not {name}")
    if not isinstance(extractor, FlattenExtractor):
        raise ExportError(
            f"only the flat MlpPolicy can be exported, not {type(extractor).__name__}"
        )
    linears = [m for m in hidden if isinstance(m, nn.Linear)] + [head]
    kinds = {type(m).__name__ for m in hidden if not isinstance(m, nn.Linear)}
    if len(kinds) > 1 or not kinds <= set(ACTIVATION_NAMES):
        raise ExportError(
            f"hidden activations must be one of {sorted(ACTIVATION_NAMES)}, got {kinds}"
        )
    out: dict[str, Any] = {
        "activation": ACTIVATION_NAMES[kinds.pop()] if kinds else "tanh",
        "n_layers": len(linears),
        "squash": squash,
        "action_low": np.asarray(model.action_space.low, np.float64),
        "action_high": np.asarray(model.action_space.high, np.float64),
    }
    if mean_clip is not None:
        out["mean_clip"] = np.asarray(mean_clip)
    for i, layer in enumerate(linears):
        out[f"w{i}"] = layer.weight.detach().cpu().numpy()
        out[f"b{i}"] = layer.bias.detach().cpu().numpy()
    return out


def _normalization_arrays(vec_normalize: Any) -> dict[str, np.ndarray]:
    if vec_normalize is None or not vec_normalize.norm_obs:
        return {}
    rms = vec_normalize.obs_rms
    return {
        "obs_mean": np.asarray(rms.mean, np.float64),
        "obs_var": np.asarray(rms.var, np.float64),
        "obs_epsilon": np.asarray(float(vec_normalize.epsilon)),
        "obs_clip": np.asarray(float(vec_normalize.clip_obs)),
    }


def export_policy(
    model: Any,
    vec_normalize: Any,
    out: str | pathlib.Path,
    *,
    env_id: str,
    env_kwargs: dict[str, Any],
    command: str = "",
    n_check: int = 256,
    action_scale: float = 1.0,
) -> pathlib.Path:
    """Write ``model``'s deterministic policy (and ``vec_normalize``'s statistics) to ``out``.

    Parameters
    ----------
    model : PPO or SAC
    vec_normalize : VecNormalize or None
        Its observation statistics are stored (reward scaling plays no part in acting).
    out : path
    env_id, env_kwargs, command
        Stored for :func:`agents.make` and :mod:`benchmarks.compare` (``env_kwargs`` as JSON).
    n_check : int
        Random observations on which the file must reproduce SB3's actions to 1e-5 (0: none).
    action_scale : float
        The scale of an :class:`~macpherson_gym.wrappers.ActionScale` the model was trained
        behind (see :func:`action_scale_of`): the file's actions are the env's.

    Raises
    ------
    ExportError
        If the policy cannot be expressed in the schema, or the check fails.
    """
    algo = type(model).__name__.lower()
    path = save_policy(
        out,
        env_id=env_id,
        env_kwargs=json.dumps(env_kwargs, sort_keys=True),
        algo=algo,
        command=command,
        **policy_arrays(model),
        **_normalization_arrays(vec_normalize),
        **({"action_scale": np.asarray(float(action_scale))} if action_scale != 1.0 else {}),
    )
    if n_check:
        error = max_action_error(model, vec_normalize, path, n_check, action_scale)
        if error > TOLERANCE:
            raise ExportError(f"{path}: exported actions differ from SB3's by {error:.2e}")
    return path


def action_scale_of(wrappers: list[tuple[type, dict[str, Any]]]) -> float:
    """The product of the ``ActionScale`` scales among a run's env wrappers (1: none)."""
    from macpherson_gym.wrappers import ActionScale

    scale = 1.0
    for cls, kwargs in wrappers:
        if issubclass(cls, ActionScale):
            scale *= float(kwargs.get("scale", 1.0))
    return scale


def max_action_error(
    model: Any, vec_normalize: Any, path: pathlib.Path, n: int, action_scale: float = 1.0
) -> float:
    """Largest difference between SB3's deterministic actions (times ``action_scale``) and the
    file's, on ``n`` samples."""
    rng = np.random.default_rng(0)
    dim = model.observation_space.shape[0]
    obs = rng.standard_normal((n, dim)) * 2.0
    if vec_normalize is not None and vec_normalize.norm_obs:
        obs = vec_normalize.obs_rms.mean + np.sqrt(vec_normalize.obs_rms.var) * obs
    obs = obs.astype(np.float32)
    seen = vec_normalize.normalize_obs(obs) if vec_normalize is not None else obs
    expected, _ = model.predict(seen, deterministic=True)
    expected = np.asarray(expected, float) * action_scale
    actual, _ = load_policy(path).predict(obs)
    return float(np.max(np.abs(np.asarray(actual, float) - np.asarray(expected, float))))


def find_run_dir(path: pathlib.Path) -> pathlib.Path:
    """The run folder (holding ``config.yml``) that is ``path`` or contains it."""
    for folder in (path, *path.parents):
        if (folder / "config.yml").is_file():
            return folder
    raise ExportError(f"no run folder (with config.yml) at or above {path}")


def read_run(run_dir: pathlib.Path) -> tuple[dict[str, Any], str]:
    """``config.yml`` and the command lines (``command.txt``) of a run folder."""
    with open(run_dir / "config.yml") as f:
        config = yaml.safe_load(f)
    command_file = run_dir / "command.txt"
    command = command_file.read_text().strip() if command_file.is_file() else ""
    return config, command


def export_run(
    source: str | pathlib.Path, out: str | pathlib.Path | None = None, best: bool = False
) -> pathlib.Path:
    """Export a run folder's final (or ``best``) model, or a given model file of a run."""
    source = pathlib.Path(source)
    if not source.exists():
        raise FileNotFoundError(f"no run folder or model at {source}")
    run_dir = find_run_dir(source)
    config, command = read_run(run_dir)
    if source.is_file():
        model_path = source
    else:
        model_path = run_dir / ("eval/best_model.zip" if best else "model.zip")
    stats_path = companions(model_path)[0]
    model = _load_model(config["algo"], model_path)
    vec_normalize = None
    if stats_path.is_file():
        with open(stats_path, "rb") as f:
            vec_normalize = pickle.load(f)
    elif config["hyperparams"].get("normalize"):
        raise ExportError(f"{model_path} was trained with VecNormalize but {stats_path} is missing")
    out = pathlib.Path(out) if out is not None else run_dir / "policy.npz"
    return export_policy(
        model,
        vec_normalize,
        out,
        env_id=config["env_id"],
        env_kwargs=config["env_kwargs"],
        command=command,
        action_scale=action_scale_of(run_wrappers(config)),
    )


def _load_model(algo: str, path: pathlib.Path) -> Any:
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.base_class import BaseAlgorithm

    algos: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC}
    if not path.is_file():
        raise FileNotFoundError(f"no model file at {path}")
    try:
        return algos[algo].load(str(path), device="cpu")
    except Exception as exc:  # zip, pickle or torch errors: all mean an unreadable model
        raise ExportError(f"{path} is not a readable SB3 {algo.upper()} model: {exc}") from exc


def describe(path: pathlib.Path) -> str:
    """One line about a policy file (raises clearly if it is missing or corrupt)."""
    p = load_policy(path)
    sizes = [w.shape[0] for w in p.weights[:-1]]
    norm = "with" if p.norm is not None else "without"
    return (
        f"{path}: {p.algo} policy for {p.env_id} {p.env_kwargs}, {p.obs_dim} observations, "
        f"hidden {sizes} {p.meta['activation']}, {norm} observation normalisation; "
        f"trained by: {p.command or '(not recorded)'}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=pathlib.Path, help="run folder, model .zip or policy .npz")
    parser.add_argument(
        "--best", action="store_true", help="the best evaluated model, not the final"
    )
    parser.add_argument("--out", type=pathlib.Path, help="output .npz (default RUN_DIR/policy.npz)")
    args = parser.parse_args(argv)
    try:
        if args.source.suffix == ".npz":
            print(describe(args.source))
        else:
            print(f"wrote {export_run(args.source, args.out, args.best)}")
    except (FileNotFoundError, PolicyFileError, ExportError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
