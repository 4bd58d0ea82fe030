"""Export a trained SB3 policy and its VecNormalize statistics to the numpy ``.npz`` schema.

``python -m train.export RUN_DIR_OR_MODEL [--best] [--out PATH]`` writes the schema
``macpherson_gym.policy/1`` of :mod:`macpherson_gym.agents.policy` (default: ``policy.npz`` in
the run folder), after checking that it gives SB3's deterministic actions to 1e-5.
``python -m train.export POLICY.npz`` checks a policy file and prints what it holds.

A run folder is read as data (:mod:`train.runs`): the weights from the model zip's
``policy.pth`` (``torch.load(weights_only=True)``) into a policy built from ``config.yml``,
the normalisation statistics from the ``.npz`` beside the VecNormalize pickle; nothing is
unpickled, so exporting a run folder someone else made runs none of its code.

- PPO (``MlpPolicy``): ``mlp_extractor.policy_net`` then ``action_net``; the deterministic action
  is the mean, clipped to the action bounds (``squash="clip"``).
- SAC: ``actor.latent_pi`` then ``actor.mu``; ``tanh``, scaled to the bounds (``squash="tanh"``).
  With gSDE, ``actor.mu`` ends in a ``Hardtanh(-c, c)`` on the mean: stored as ``mean_clip``.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys
from collections.abc import Mapping
from typing import Any

import numpy as np

from macpherson_gym.agents.policy import PolicyFileError, load_policy, save_policy
from macpherson_gym.agents.residual import residual_action
from train import runs
from train.callbacks import companions
from train.envs import make_env, run_wrappers
from train.policies import policy_class, split_linear_path
from train.residual import residual_arrays

__all__ = [
    "ExportError",
    "policy_arrays",
    "export_policy",
    "export_run",
    "action_scale_of",
    "main",
]

ACTIVATION_NAMES = {"Tanh": "tanh", "ReLU": "relu"}
TOLERANCE = 1e-5


class ExportError(runs.RunError):
    """A model or run folder that cannot be exported."""


def _algo_of(model: Any) -> str:
    """``"PPO"`` or ``"SAC"``: of an SB3 algorithm, or of its policy (ActorCritic or SAC)."""
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy

    if isinstance(model, BaseAlgorithm):
        return type(model).__name__
    kinds = {ActorCriticPolicy: "PPO", SACPolicy: "SAC"}
    return next((v for k, v in kinds.items() if isinstance(model, k)), type(model).__name__)


def policy_arrays(model: Any) -> dict[str, np.ndarray | str | int]:
    """Layers, activation, squashing and action bounds of a PPO or SAC MLP policy.

    ``model`` is the SB3 algorithm or its policy (``model.policy``).
    """
    import torch.nn as nn
    from stable_baselines3.common.torch_layers import FlattenExtractor

    name = _algo_of(model)
    model_policy = getattr(model, "policy", model)
    mean_clip = None
    if name == "PPO":
        policy = model_policy
        if policy.squash_output:
            raise ExportError("PPO with squash_output (gSDE) is not supported by the schema")
        extractor, hidden, head, squash = (
            policy.pi_features_extractor,
            policy.mlp_extractor.policy_net,
            policy.action_net,
            "clip",
        )
    elif name == "SAC":
        actor = model_policy.actor
        extractor, hidden, head, squash = (
            actor.features_extractor,
            actor.latent_pi,
            actor.mu,
            "tanh",
        )
        if isinstance(head, nn.Sequential):  # gSDE: Linear, then Hardtanh on the mean
            parts = list(head)
            if not (
                len(parts) == 2
                and isinstance(parts[0], nn.Linear)
                and isinstance(parts[1], nn.Hardtanh)
                and parts[1].min_val == -parts[1].max_val
            ):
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
    return split_linear_path(model_policy, out)  # a linear path beside the MLP: linear_w


def _normalization_arrays(vec_normalize: Any) -> dict[str, np.ndarray]:
    """The schema's ``obs_*`` arrays of a VecNormalize (or those arrays themselves, as
    :func:`train.runs.read_normalization` reads them); empty without observation scaling."""
    if isinstance(vec_normalize, Mapping):
        return dict(vec_normalize)
    return runs.normalization_arrays(vec_normalize)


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
    residual: Mapping[str, np.ndarray] | None = None,
) -> pathlib.Path:
    """Write ``model``'s deterministic policy (and ``vec_normalize``'s statistics) to ``out``.

    Parameters
    ----------
    model : PPO or SAC, or its policy
    vec_normalize : VecNormalize, dict of the ``obs_*`` arrays, or None
        Its observation statistics are stored (reward scaling plays no part in acting).
    out : path
    env_id, env_kwargs, command
        Stored for :func:`macpherson_gym.agents.make` and :mod:`benchmarks.compare`
        (``env_kwargs`` as JSON).
    n_check : int
        Random observations on which the file must reproduce SB3's actions to 1e-5 (0: none).
    action_scale : float
        The scale of an :class:`~macpherson_gym.wrappers.ActionScale` the model was trained
        behind (see :func:`action_scale_of`): the file's actions are the env's.
    residual : dict, optional
        A residual policy's ``baseline_gain``, ``residual_scale`` and ``baseline``
        (:func:`train.residual.residual_arrays`): the check compares the env's actions.

    Raises
    ------
    ExportError
        If the policy cannot be expressed in the schema, or the check fails.
    """
    algo = _algo_of(model).lower()
    path = save_policy(
        out,
        env_id=env_id,
        env_kwargs=json.dumps(env_kwargs, sort_keys=True),
        algo=algo,
        command=command,
        **policy_arrays(model),
        **_normalization_arrays(vec_normalize),
        **({"action_scale": np.asarray(float(action_scale))} if action_scale != 1.0 else {}),
        **(residual or {}),
    )
    if n_check:
        error = max_action_error(model, vec_normalize, path, n_check, action_scale, residual)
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
    model: Any,
    vec_normalize: Any,
    path: pathlib.Path,
    n: int,
    action_scale: float = 1.0,
    residual: Mapping[str, np.ndarray] | None = None,
) -> float:
    """Largest difference between SB3's deterministic actions (times ``action_scale``; with
    ``residual``, added to its baseline's as the env does) and the file's, on ``n`` samples
    (``model`` and ``vec_normalize`` as in :func:`export_policy`)."""
    rng = np.random.default_rng(0)
    dim = model.observation_space.shape[0]
    obs = rng.standard_normal((n, dim)) * 2.0
    norm = _normalization_arrays(vec_normalize)
    if norm:
        obs = norm["obs_mean"] + np.sqrt(norm["obs_var"]) * obs
    obs = obs.astype(np.float32)
    seen = obs
    if norm:  # as VecNormalize.normalize_obs
        scale = np.sqrt(norm["obs_var"] + norm["obs_epsilon"])
        clip = float(norm["obs_clip"])
        seen = np.clip((obs - norm["obs_mean"]) / scale, -clip, clip).astype(np.float32)
    expected, _ = model.predict(seen, deterministic=True)
    expected = np.asarray(expected, float) * action_scale
    if residual:
        gain, scale = residual["baseline_gain"], float(residual["residual_scale"])
        expected = residual_action(gain, scale, obs, expected)
    actual, _ = load_policy(path).predict(obs)
    return float(np.max(np.abs(np.asarray(actual, float) - np.asarray(expected, float))))


def load_policy_weights(
    config: dict[str, Any], model_path: pathlib.Path, observation_space: Any, action_space: Any
) -> Any:
    """The SB3 policy of a run's model zip, built from ``config.yml``'s hyperparameters and
    the zip's weights only (:func:`train.runs.read_policy_state`), in evaluation mode."""
    from stable_baselines3 import PPO, SAC

    from train.config import resolve

    state = runs.read_policy_state(model_path)
    algo: Any = {"ppo": PPO, "sac": SAC}[config["algo"]]
    hp = resolve(algo, config["hyperparams"])
    cls = policy_class(config["algo"], hp.policy)
    kwargs = dict(hp.algo_kwargs.get("policy_kwargs") or {})
    kwargs["use_sde"] = bool(hp.algo_kwargs.get("use_sde", False))
    policy = (algo.policy_aliases[cls] if isinstance(cls, str) else cls)(
        observation_space, action_space, lambda _: 0.0, **kwargs
    )
    try:
        policy.load_state_dict(state)
    except RuntimeError as exc:  # missing, unexpected or misshapen tensors
        raise ExportError(f"{model_path} does not fit the run's policy: {exc}") from exc
    policy.set_training_mode(False)
    return policy


def export_run(
    source: str | pathlib.Path, out: str | pathlib.Path | None = None, best: bool = False
) -> pathlib.Path:
    """Export a run folder's final (or ``best``) model, or a given model file of a run.

    Only data is read (see the module's docstring); the policy is built for the spaces of the
    run's env (checked against ``config.yml``'s ``spaces`` where it records them).
    """
    source = pathlib.Path(source)
    if not source.exists():
        raise FileNotFoundError(f"no run folder or model at {source}")
    run_dir = runs.find_run_dir(source)
    config, command = runs.read_run(run_dir)
    if source.is_file():
        model_path = source
    else:
        model_path = run_dir / ("eval/best_model.zip" if best else "model.zip")
    if not model_path.is_file():
        hint = (
            " (the run has no evaluations: train with --eval-freq N, or export without --best)"
            if best and not (run_dir / "eval" / "evaluations.npz").is_file()
            else ""
        )
        raise FileNotFoundError(f"no model file at {model_path}{hint}")
    wrappers = run_wrappers(config)
    env = make_env(config["env_id"], config["env_kwargs"], wrappers)
    spaces = runs.spaces_of(env)
    env.close()
    if config.get("spaces") not in (None, spaces):
        raise ExportError(f"the env of {run_dir} no longer has the spaces its config.yml records")
    policy = load_policy_weights(config, model_path, env.observation_space, env.action_space)
    norm: dict[str, np.ndarray] = {}
    stats = companions(model_path)[0].with_suffix(".npz")
    if config["hyperparams"].get("normalize"):
        if not stats.is_file():
            raise ExportError(
                f"{stats} is missing (a run trained before export read only data has just its "
                f".pkl: `python -m train.train --resume {run_dir} --timesteps 0` writes it, "
                "unpickling the run: only for a run you made)"
            )
        norm = runs.read_normalization(stats)
    out = pathlib.Path(out) if out is not None else run_dir / "policy.npz"
    return export_policy(
        policy,
        norm,
        out,
        env_id=config["env_id"],
        env_kwargs=config["env_kwargs"],
        command=command,
        action_scale=action_scale_of(wrappers),
        residual=residual_arrays(config["env_id"], config["env_kwargs"], wrappers),
    )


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
    """Entry point of ``python -m train.export``; an error is one ``error:`` line, exit 2."""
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
    except (OSError, PolicyFileError, runs.RunError) as exc:
        runs.fail(exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
