"""A run folder read as data: nothing in it is imported, evaluated or unpickled.

:mod:`train.curves` and :mod:`train.export` read a run folder only through this module:
``config.yml`` (a safe YAML load, its env id one of this package's registered ids),
``eval/evaluations.npz`` (numeric arrays), the normalisation statistics ``*vecnormalize*.npz``
written beside every ``*vecnormalize*.pkl`` (see :func:`save_normalization`) and the weights of
an SB3 model zip (its ``policy.pth`` state dict, loaded with ``torch.load(weights_only=True)``;
its ``data`` member only as JSON, never its cloudpickled entries). Only ``--resume`` of
:mod:`train.train` unpickles (SB3's models, statistics and replay buffers need it).

Errors are :class:`RunError` with a one-line message; :func:`fail` prints it as a CLI does.
"""

from __future__ import annotations

import io
import json
import pathlib
import sys
import zipfile
from typing import Any, NoReturn

import numpy as np
import yaml

import macpherson_gym  # noqa: F401  (registers the envs)

__all__ = [
    "RunError",
    "fail",
    "check_env_id",
    "find_run_dir",
    "read_config",
    "read_run",
    "load_evaluations",
    "zip_data",
    "read_policy_state",
    "normalization_arrays",
    "save_normalization",
    "read_normalization",
    "spaces_of",
    "check_env_config",
]

#: ``config.yml`` keys every run has, and their types
CONFIG_KEYS = {
    "env_id": str,
    "algo": str,
    "seed": int,
    "env_kwargs": dict,
    "eval_seeds": list,
    "hyperparams": dict,
}
ALGOS = ("ppo", "sac")
NORMALIZATION = ("obs_mean", "obs_var", "obs_epsilon", "obs_clip")
LOG_KEYS = ("timesteps", "results", "ep_lengths")


class RunError(ValueError):
    """A run folder (or a file in it) that cannot be used; the message is one line."""


def fail(error: BaseException | str) -> NoReturn:
    """Print ``error: <message>`` as one line on stderr and exit with status 2 (as argparse).

    Parameters
    ----------
    error : exception or str

    Raises
    ------
    SystemExit
        Always, with code 2.
    """
    print("error: " + " ".join(str(error).split()), file=sys.stderr)
    raise SystemExit(2)


def json_object(text: str) -> dict[str, Any]:
    """``--env-kwargs``: a JSON object (an argparse type: anything else is its error)."""
    import argparse

    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"not valid JSON ({exc})") from exc
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"must be a JSON object of env options, got {text}")
    return value


def check_env_id(env_id: Any) -> str:
    """``env_id`` if it is one of this package's registered ids (a ``macpherson_gym:`` module
    prefix is dropped); anything else would make ``gym.make`` import the module it names.

    >>> check_env_id("macpherson_gym:macpherson_gym/QuarterCar-v0")
    'macpherson_gym/QuarterCar-v0'
    >>> check_env_id("runs.evil:macpherson_gym/QuarterCar-v0")
    Traceback (most recent call last):
    ...
    train.runs.RunError: env id 'runs.evil:macpherson_gym/QuarterCar-v0' is not a registered \
macpherson_gym id (macpherson_gym.versions.ENV_IDS: McPherson-v0, McPherson-v1, ...)
    """
    from macpherson_gym.versions import ENV_IDS

    name = env_id.removeprefix("macpherson_gym:") if isinstance(env_id, str) else env_id
    if name not in ENV_IDS:
        raise RunError(
            f"env id {env_id!r} is not a registered macpherson_gym id "
            "(macpherson_gym.versions.ENV_IDS: McPherson-v0, McPherson-v1, ...)"
        )
    return str(name)


def find_run_dir(path: pathlib.Path) -> pathlib.Path:
    """The run folder (holding ``config.yml``) that is ``path`` or contains it."""
    for folder in (path, *path.parents):
        if (folder / "config.yml").is_file():
            return folder
    raise RunError(f"no run folder (with config.yml) at or above {path}")


def read_config(run_dir: pathlib.Path) -> dict[str, Any]:
    """``config.yml`` of a run folder, read with a safe YAML loader and checked.

    Raises
    ------
    RunError
        If it is not plain YAML data (e.g. a ``!!python/object`` tag), lacks a key of
        :data:`CONFIG_KEYS` or has one of another type, names another algorithm than PPO or
        SAC, or an env id that :func:`check_env_id` refuses.
    """
    path = run_dir / "config.yml"
    try:
        config = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise RunError(f"{path} is not plain YAML data: {exc}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise RunError(f"{path} cannot be read: {exc}") from exc
    if not isinstance(config, dict):
        raise RunError(f"{path} is not a mapping")
    for key, kind in CONFIG_KEYS.items():
        if not isinstance(config.get(key), kind) or isinstance(config.get(key), bool):
            raise RunError(f"{path}: {key!r} must be a {kind.__name__}, got {config.get(key)!r}")
    if config["algo"] not in ALGOS:
        raise RunError(f"{path}: algo must be one of {ALGOS}, got {config['algo']!r}")
    if not all(isinstance(s, int) for s in config["eval_seeds"]):
        raise RunError(f"{path}: eval_seeds must be integers")
    config["env_id"] = check_env_id(config["env_id"])
    return config


def check_env_config(config: dict[str, Any], env_config: dict[str, Any], run_dir: pathlib.Path):
    """Raise `RunError` if the run's recorded env config (``config.yml``'s ``env_config``,
    written by runs of 0.1 on) is invalid or differs from ``env_config``, the config its
    ``env_kwargs`` make today (a changed library default would change the env it resumes)."""
    from macpherson_gym.envs.config import EnvConfig

    recorded = config.get("env_config")
    if recorded is None:
        return
    path = run_dir / "config.yml"
    try:
        EnvConfig.from_dict(recorded)
    except (ValueError, TypeError) as exc:
        raise RunError(f"{path}: env_config is not a valid env config: {exc}") from exc
    changed = sorted(
        k for k in set(recorded) | set(env_config) if recorded.get(k) != env_config.get(k)
    )
    if changed:
        raise RunError(
            f"{path}: the env its env_kwargs make today differs from the recorded env_config "
            f"in {changed} (resume needs the env the run was trained on)"
        )


def read_run(run_dir: pathlib.Path) -> tuple[dict[str, Any], str]:
    """:func:`read_config` and the command lines (``command.txt``) of a run folder."""
    config = read_config(run_dir)
    command_file = run_dir / "command.txt"
    command = command_file.read_text().strip() if command_file.is_file() else ""
    return config, command


def load_evaluations(log: pathlib.Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``timesteps`` ``(n,)``, ``results`` and ``ep_lengths`` ``(n, episodes)`` of SB3's
    evaluation log ``evaluations.npz`` (no pickles).

    Raises
    ------
    RunError
        If the file is unreadable (e.g. truncated) or its arrays do not fit together.
    """
    try:
        with np.load(log, allow_pickle=False) as f:
            steps, results, lengths = (np.asarray(f[k]) for k in LOG_KEYS)
    except Exception as exc:  # zip, header or pickle errors: all mean an unusable log
        raise RunError(f"{log} is not a readable evaluation log: {exc!r}") from exc
    if results.ndim != 2 or results.shape != lengths.shape or results.shape[:1] != steps.shape:
        raise RunError(f"{log}: timesteps, results and ep_lengths do not fit together")
    return steps.astype(np.int64), results.astype(float), lengths.astype(float)


def zip_data(path: pathlib.Path) -> dict[str, Any]:
    """The ``data`` member of an SB3 model zip, parsed as JSON only (its cloudpickled entries
    stay base64 text); the zip's members are checked against their CRCs first.

    Raises
    ------
    RunError
        If the file is not an intact SB3 model zip.
    """
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
            if bad is not None:
                raise RunError(f"{path} is corrupt (member {bad})")
            if "policy.pth" not in z.namelist():
                raise RunError(f"{path} holds no policy.pth")
            data = json.loads(z.read("data"))
    except RunError:
        raise
    except Exception as exc:  # zip, member or JSON errors: all mean an unreadable model
        raise RunError(f"{path} is not a readable SB3 model: {exc!r}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("num_timesteps"), int):
        raise RunError(f"{path}: its data holds no num_timesteps")
    return data


def read_policy_state(path: pathlib.Path) -> dict[str, Any]:
    """The policy's state dict (``policy.pth``) of an SB3 model zip, as tensors.

    ``torch.load(..., weights_only=True)`` restores only tensors and plain containers; any
    other pickled object is refused, not executed.
    """
    import torch

    zip_data(path)
    try:
        with zipfile.ZipFile(path) as z:
            raw = z.read("policy.pth")
        state = torch.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except Exception as exc:  # unpickling refused, or a corrupt member
        raise RunError(f"{path}: policy.pth is not a plain state dict: {exc!r}") from exc
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise RunError(f"{path}: policy.pth is not a state dict of tensors")
    return state


def normalization_arrays(vec_normalize: Any) -> dict[str, np.ndarray]:
    """A VecNormalize's observation statistics as the policy schema's ``obs_mean``, ``obs_var``
    (float64), ``obs_epsilon`` and ``obs_clip`` (:mod:`macpherson_gym.agents.policy`); empty
    without observation scaling (or without a VecNormalize)."""
    if vec_normalize is None or not vec_normalize.norm_obs:
        return {}
    rms = vec_normalize.obs_rms
    return {
        "obs_mean": np.asarray(rms.mean, np.float64),
        "obs_var": np.asarray(rms.var, np.float64),
        "obs_epsilon": np.asarray(float(vec_normalize.epsilon)),
        "obs_clip": np.asarray(float(vec_normalize.clip_obs)),
    }


def save_normalization(vec_normalize: Any, path: pathlib.Path) -> None:
    """Write ``vec_normalize``'s observation statistics to ``path`` (``.npz``, plain arrays):
    ``norm_obs`` (bool) and, with it, the arrays of :func:`normalization_arrays`."""
    norm_obs = np.asarray(bool(vec_normalize.norm_obs))
    np.savez(path, norm_obs=norm_obs, **normalization_arrays(vec_normalize))


def read_normalization(path: pathlib.Path) -> dict[str, np.ndarray]:
    """The statistics :func:`save_normalization` wrote (empty without ``norm_obs``).

    Raises
    ------
    RunError
        If the file is missing, unreadable or incomplete.
    """
    if not path.is_file():
        raise RunError(f"{path} is missing")
    try:
        with np.load(path, allow_pickle=False) as f:
            arrays = {k: np.asarray(f[k]) for k in f.files}
    except Exception as exc:  # zip, header or pickle errors
        raise RunError(f"{path} is not readable normalisation statistics: {exc!r}") from exc
    if "norm_obs" not in arrays:
        raise RunError(f"{path} has no norm_obs")
    if not bool(arrays["norm_obs"]):
        return {}
    missing = [k for k in NORMALIZATION if k not in arrays]
    if missing:
        raise RunError(f"{path} lacks {missing}")
    return {k: arrays[k].astype(np.float64) for k in NORMALIZATION}


def spaces_of(env: Any) -> dict[str, Any]:
    """The observation and action spaces of an env (or vector env) as plain data for
    ``config.yml``: shapes, dtypes and the action bounds."""
    obs, act = env.observation_space, env.action_space
    return {
        "observation": {"shape": list(obs.shape), "dtype": str(obs.dtype)},
        "action": {
            "shape": list(act.shape),
            "dtype": str(act.dtype),
            "low": np.asarray(act.low, np.float64).ravel().tolist(),
            "high": np.asarray(act.high, np.float64).ravel().tolist(),
        },
    }
