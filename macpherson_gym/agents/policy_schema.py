"""Validation of the ``.npz`` policy schema (:mod:`macpherson_gym.agents.policy` documents it):
every key, shape, dtype and bound checked, with errors that name the key."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["FORMAT", "ACTIVATIONS", "PolicyFileError", "validate", "check_keys", "scalar"]

FORMAT = "macpherson_gym.policy/1"
ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
}
#: env options that describe how a policy was trained (its episodes and its reward), not the
#: env it needs to run; an evaluation sets them itself
TRAINING_KEYS = ("road", "speed", "duration_s", "randomize", "reward_weights")
REQUIRED = (
    "format",
    "env_id",
    "env_kwargs",
    "activation",
    "n_layers",
    "squash",
    "action_low",
    "action_high",
)
STRINGS = (
    "format", "env_id", "env_kwargs", "algo", "activation", "squash", "command", "baseline"
)  # fmt: skip
NORMALISATION = ("obs_mean", "obs_var", "obs_epsilon", "obs_clip")
SCALARS = (*STRINGS, "n_layers", "mean_clip", "action_scale", "obs_epsilon", "obs_clip",
           "residual_scale")  # fmt: skip
VECTORS = ("action_low", "action_high", "obs_mean", "obs_var")
#: optional matrices of shape (act_dim, obs_dim): the linear path, the baseline's gain
MATRICES = ("linear_w", "baseline_gain")
#: caps checked before anything is allocated: a policy has at most this many affine layers,
#: and no member may declare more bytes than this (a 2048 x 2048 float64 layer)
MAX_LAYERS = 64
MAX_MEMBER_BYTES = 32 * 2**20


class PolicyFileError(ValueError):
    """A policy file that is not a readable ``macpherson_gym.policy/1`` file."""


def scalar(a: Any) -> Any:
    """The Python value of a 0-d array; other arrays unchanged."""
    return np.asarray(a).item() if np.ndim(a) == 0 else a


def check_keys(keys: Any, source: str) -> None:
    known = (*SCALARS, *VECTORS, *MATRICES)
    unknown = [k for k in keys if k not in known and not _is_layer_key(k)]
    if unknown:
        raise PolicyFileError(f"{source}: unknown keys {sorted(unknown)[:8]} in the policy file")


def _is_layer_key(key: str) -> bool:
    return key[:1] in ("w", "b") and key[1:].isdigit() and int(key[1:]) < MAX_LAYERS


def validate(data: dict[str, np.ndarray], source: str) -> None:
    """Check every member of a policy file against the schema; raise naming the field."""
    check_keys(data, source)
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise PolicyFileError(f"{source}: missing keys {missing} of the policy schema")
    strings = {k: _string(data, k, source) for k in STRINGS if k in data}
    if strings["format"] != FORMAT:
        raise PolicyFileError(f"{source}: format must be {FORMAT!r}, got {strings['format']!r}")
    n = _number(data, "n_layers", source, integer=True)
    if not 1 <= n <= MAX_LAYERS:
        raise PolicyFileError(f"{source}: n_layers must be in [1, {MAX_LAYERS}], got {n}")
    layers = [f"{p}{i}" for i in range(n) for p in "wb"]
    extra = sorted(k for k in data if _is_layer_key(k) and k not in layers)
    if any(k not in data for k in layers) or extra:
        raise PolicyFileError(
            f"{source}: needs exactly w0..w{n - 1} and b0..b{n - 1}"
            + (f", not {extra}" if extra else "")
        )
    if strings["activation"] not in ACTIVATIONS:
        raise PolicyFileError(f"{source}: activation must be one of {sorted(ACTIVATIONS)}")
    if strings["squash"] not in ("clip", "tanh"):
        raise PolicyFileError(f"{source}: squash must be 'clip' or 'tanh'")
    width = None
    for i in range(n):
        w, b = _finite(data, f"w{i}", source, ndim=2), _finite(data, f"b{i}", source, ndim=1)
        if width is not None and w.shape[1] != width:
            raise PolicyFileError(
                f"{source}: w{i} takes {w.shape[1]} inputs, but w{i - 1} gives {width}"
            )
        if b.shape[0] != w.shape[0]:
            raise PolicyFileError(
                f"{source}: b{i} has {b.shape[0]} entries, w{i} has {w.shape[0]} outputs"
            )
        width = w.shape[0]
    low = _finite(data, "action_low", source, ndim=1)
    high = _finite(data, "action_high", source, ndim=1)
    if low.shape != (width,) or high.shape != (width,):
        raise PolicyFileError(
            f"{source}: action_low and action_high must have shape ({width},) "
            f"(the last layer's outputs), got {low.shape}, {high.shape}"
        )
    if np.any(low > high):
        raise PolicyFileError(
            f"{source}: action_low must not exceed action_high ({low.tolist()} > {high.tolist()})"
        )
    for key in ("mean_clip", "action_scale"):
        if key in data and not _number(data, key, source) > 0.0:
            raise PolicyFileError(f"{source}: {key} must be > 0, got {scalar(data[key])}")
    _validate_normalisation(data, source, obs_dim=data["w0"].shape[1])
    _validate_paths(data, source, obs_dim=data["w0"].shape[1], act_dim=width)
    try:
        kwargs = json.loads(strings["env_kwargs"])
    except json.JSONDecodeError as exc:
        raise PolicyFileError(f"{source}: env_kwargs is not JSON: {exc}") from exc
    if not isinstance(kwargs, dict):
        raise PolicyFileError(f"{source}: env_kwargs must be a JSON object, got {kwargs!r:.60}")


def _validate_paths(data: dict[str, np.ndarray], source: str, obs_dim: int, act_dim: Any) -> None:
    """The optional linear path and residual baseline: shapes (act_dim, obs_dim), a scale."""
    for key in MATRICES:
        if key in data and _finite(data, key, source, ndim=2).shape != (act_dim, obs_dim):
            raise PolicyFileError(
                f"{source}: {key} must have shape ({act_dim}, {obs_dim}) (actions, "
                f"observations), got {data[key].shape}"
            )
    if ("baseline_gain" in data) != ("residual_scale" in data):
        raise PolicyFileError(f"{source}: baseline_gain and residual_scale go together")
    if "residual_scale" in data and not _number(data, "residual_scale", source) > 0.0:
        raise PolicyFileError(f"{source}: residual_scale must be > 0")


def _validate_normalisation(data: dict[str, np.ndarray], source: str, obs_dim: int) -> None:
    present = [k for k in NORMALISATION if k in data]
    if not present:
        return
    if len(present) != len(NORMALISATION):
        raise PolicyFileError(
            f"{source}: observation normalisation needs all of "
            f"{list(NORMALISATION)}, got only {present}"
        )
    for key in ("obs_mean", "obs_var"):
        if _finite(data, key, source, ndim=1).shape != (obs_dim,):
            raise PolicyFileError(
                f"{source}: {key} must have shape ({obs_dim},) (w0's inputs), got {data[key].shape}"
            )
    if np.any(data["obs_var"] < 0.0):
        raise PolicyFileError(f"{source}: obs_var must be >= 0")
    for key in ("obs_epsilon", "obs_clip"):
        if not _number(data, key, source) > 0.0:
            raise PolicyFileError(f"{source}: {key} must be > 0, got {scalar(data[key])}")


def _string(data: dict[str, np.ndarray], key: str, source: str) -> str:
    a = np.asarray(data[key])
    if a.ndim != 0 or a.dtype.kind != "U":
        raise PolicyFileError(f"{source}: {key} must be a string, got {a.dtype} of shape {a.shape}")
    return str(a.item())


def _number(data: dict[str, np.ndarray], key: str, source: str, integer: bool = False) -> Any:
    a = np.asarray(data[key])
    kinds = "iu" if integer else "iuf"
    if a.ndim != 0 or a.dtype.kind not in kinds or not np.isfinite(a):
        kind = "an integer" if integer else "a finite real number"
        raise PolicyFileError(f"{source}: {key} must be {kind}, got {a.dtype} {a!r:.60}")
    return a.item()


def _finite(data: dict[str, np.ndarray], key: str, source: str, ndim: int) -> np.ndarray:
    a = np.asarray(data[key])
    if a.ndim != ndim or a.dtype.kind not in "iuf" or 0 in a.shape:
        raise PolicyFileError(
            f"{source}: {key} must be a non-empty {ndim}-d real array, got "
            f"{a.dtype} of shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise PolicyFileError(f"{source}: {key} holds non-finite values")
    return a
