"""RL policies exported to plain numpy: the ``.npz`` schema, loading, and a torch-free agent.

Schema ``macpherson_gym.policy/1`` (every entry a numpy array; strings as 0-d unicode arrays):

=====================  ==============  ===================================================
key                    shape / type    meaning
=====================  ==============  ===================================================
``format``             str             ``"macpherson_gym.policy/1"``
``env_id``             str             full env id the policy was trained on
``env_kwargs``         str (JSON)      the env options it was trained with (e.g. preview)
``algo``               str             ``"ppo"`` or ``"sac"`` (information)
``activation``         str             hidden activation: ``"tanh"`` or ``"relu"``
``n_layers``           int             number of affine layers L (hidden layers + output)
``w0`` .. ``w{L-1}``   (out, in)       layer weights; ``y = w @ x + b``
``b0`` .. ``b{L-1}``   (out,)          layer biases
``squash``             str             ``"clip"`` (PPO: the mean, clipped to the bounds) or
                                       ``"tanh"`` (SAC: ``tanh``, then scaled to the bounds)
``mean_clip``          float           optional: the last layer's output is clipped to
                                       ``[-mean_clip, mean_clip]`` before squashing (SAC
                                       with gSDE); absent: no clip
``action_scale``       float           optional: the env's action is this times the squashed
                                       output (training with ``ActionScale``); absent: 1
``action_low``         (act_dim,)      action bounds (of the squashed output)
``action_high``        (act_dim,)
``obs_mean``           (obs_dim,)      observation normalisation (VecNormalize):
``obs_var``            (obs_dim,)      ``clip((obs - mean) / sqrt(var + eps), -c, c)``;
``obs_epsilon``        float           absent: no normalisation
``obs_clip``           float
``command``            str             the command that trained it (information)
=====================  ==============  ===================================================
"""

from __future__ import annotations

import json
import pathlib
from collections.abc import Callable
from typing import Any, cast

import numpy as np

from .base import Agent

__all__ = [
    "FORMAT",
    "TRAINING_KEYS",
    "PolicyFileError",
    "NumpyPolicy",
    "save_policy",
    "load_policy",
]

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
STRINGS = ("format", "env_id", "env_kwargs", "algo", "activation", "squash", "command")
NORMALISATION = ("obs_mean", "obs_var", "obs_epsilon", "obs_clip")
SCALARS = (*STRINGS, "n_layers", "mean_clip", "action_scale", "obs_epsilon", "obs_clip")
VECTORS = ("action_low", "action_high", "obs_mean", "obs_var")
#: caps checked before anything is allocated: a policy has at most this many affine layers,
#: and no member may declare more bytes than this (a 2048 x 2048 float64 layer)
MAX_LAYERS = 64
MAX_MEMBER_BYTES = 32 * 2**20


class PolicyFileError(ValueError):
    """A policy file that is not a readable ``macpherson_gym.policy/1`` file."""


class NumpyPolicy(Agent):
    """A multilayer perceptron policy evaluated with numpy, batch-first."""

    name = "rl"

    def __init__(self, arrays: dict[str, np.ndarray], source: str = "<memory>") -> None:
        self.source = source
        self.meta = {k: _scalar(arrays[k]) for k in ("format", "env_id", "activation", "squash")}
        self.algo = str(_scalar(arrays["algo"])) if "algo" in arrays else "rl"
        self.name = self.algo
        self.env_kwargs: dict[str, Any] = json.loads(str(_scalar(arrays["env_kwargs"])))
        #: the options an env needs to run this policy: ``env_kwargs`` less
        #: :data:`TRAINING_KEYS` (e.g. ``{"preview": 50}``)
        self.env_options = {k: v for k, v in self.env_kwargs.items() if k not in TRAINING_KEYS}
        self.env_id = str(self.meta["env_id"])
        n_layers = int(_scalar(arrays["n_layers"]))
        self.weights = [np.asarray(arrays[f"w{i}"], float) for i in range(n_layers)]
        self.biases = [np.asarray(arrays[f"b{i}"], float) for i in range(n_layers)]
        self.low = np.asarray(arrays["action_low"], float)
        self.high = np.asarray(arrays["action_high"], float)
        self.activation = ACTIVATIONS[str(self.meta["activation"])]
        self.squash = str(self.meta["squash"])
        self.mean_clip = float(_scalar(arrays["mean_clip"])) if "mean_clip" in arrays else None
        self.action_scale = (
            float(_scalar(arrays["action_scale"])) if "action_scale" in arrays else 1.0
        )
        #: observation normalisation ``(mean, var, epsilon, clip)``, or None
        self.norm: tuple[np.ndarray, np.ndarray, float, float] | None = None
        if "obs_mean" in arrays:
            mean, var = (np.asarray(arrays[k], float) for k in ("obs_mean", "obs_var"))
            eps, clip = (float(_scalar(arrays[k])) for k in ("obs_epsilon", "obs_clip"))
            self.norm = (mean, var, eps, clip)
        self.command = str(_scalar(arrays["command"])) if "command" in arrays else ""
        super().__init__(self.weights[0].shape[1])

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = obs
        if self.norm is not None:
            mean, var, eps, clip = self.norm
            x = np.clip((x - mean) / np.sqrt(var + eps), -clip, clip)
        for w, b in zip(self.weights[:-1], self.biases[:-1], strict=False):
            x = self.activation(x @ w.T + b)
        y = x @ self.weights[-1].T + self.biases[-1]
        if self.mean_clip is not None:
            y = np.clip(y, -self.mean_clip, self.mean_clip)
        if self.squash == "tanh":
            out = self.low + 0.5 * (np.tanh(y) + 1.0) * (self.high - self.low)
        else:
            out = np.clip(y, self.low, self.high)
        return out * self.action_scale if self.action_scale != 1.0 else out


def _scalar(a: Any) -> Any:
    return np.asarray(a).item() if np.ndim(a) == 0 else a


def save_policy(path: str | pathlib.Path, **arrays: Any) -> pathlib.Path:
    """Write a policy file (validated by loading it back) and return its path."""
    path = pathlib.Path(path)
    data = {k: np.asarray(v) for k, v in arrays.items()}
    data.setdefault("format", np.asarray(FORMAT))
    _validate(data, str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **cast(dict[str, Any], data))
    return path


def load_policy(path: str | pathlib.Path) -> NumpyPolicy:
    """Load a policy file; raise ``FileNotFoundError`` or :class:`PolicyFileError` clearly.

    The file is data: nothing in it is unpickled, every member's declared size is checked
    against :data:`MAX_MEMBER_BYTES` before it is read, and the whole schema (keys, shapes,
    dtypes, finiteness, bounds) is validated before a policy is built.
    """
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no policy file at {path}")
    try:
        with np.load(path, allow_pickle=False) as f:
            data = _read_members(f, str(path))
    except PolicyFileError:
        raise
    except Exception as exc:  # zip, pickle or header errors: all mean a corrupt file
        raise PolicyFileError(f"{path} is not a readable .npz policy file: {exc}") from exc
    _validate(data, str(path))
    return NumpyPolicy(data, str(path))


def _read_members(f: Any, source: str) -> dict[str, np.ndarray]:
    """Read the members of an open ``NpzFile`` after checking names and declared sizes."""
    _check_keys(f.files, source)
    for key in f.files:
        member = key + ".npy"
        if member not in f.zip.namelist():
            raise PolicyFileError(f"{source}: member {key!r} is not a .npy array")
        with f.zip.open(member) as fp:
            version = np.lib.format.read_magic(fp)
            read_header = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, _, dtype = read_header(fp)
        size = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
        if size > MAX_MEMBER_BYTES:
            raise PolicyFileError(
                f"{source}: {key} declares {size} bytes, more than the {MAX_MEMBER_BYTES} a "
                "policy member may hold"
            )
    return {k: f[k] for k in f.files}


def _check_keys(keys: Any, source: str) -> None:
    unknown = [k for k in keys if k not in SCALARS and k not in VECTORS and not _is_layer_key(k)]
    if unknown:
        raise PolicyFileError(f"{source}: unknown keys {sorted(unknown)[:8]} in the policy file")


def _is_layer_key(key: str) -> bool:
    return key[:1] in ("w", "b") and key[1:].isdigit() and int(key[1:]) < MAX_LAYERS


def _validate(data: dict[str, np.ndarray], source: str) -> None:
    """Check every member of a policy file against the schema; raise naming the field."""
    _check_keys(data, source)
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
            raise PolicyFileError(f"{source}: {key} must be > 0, got {_scalar(data[key])}")
    _validate_normalisation(data, source, obs_dim=data["w0"].shape[1])
    try:
        kwargs = json.loads(strings["env_kwargs"])
    except json.JSONDecodeError as exc:
        raise PolicyFileError(f"{source}: env_kwargs is not JSON: {exc}") from exc
    if not isinstance(kwargs, dict):
        raise PolicyFileError(f"{source}: env_kwargs must be a JSON object, got {kwargs!r:.60}")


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
            raise PolicyFileError(f"{source}: {key} must be > 0, got {_scalar(data[key])}")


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
