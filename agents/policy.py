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
from typing import Any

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
ACTIVATIONS = {"tanh": np.tanh, "relu": lambda x: np.maximum(x, 0.0)}
#: env options that describe how a policy was trained (its episodes and its reward), not the
#: env it needs to run; an evaluation sets them itself
TRAINING_KEYS = ("road", "speed", "duration_s", "randomize", "reward_weights")
REQUIRED = ("format", "env_id", "env_kwargs", "activation", "n_layers", "squash",
            "action_low", "action_high")  # fmt: skip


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
        self.env_options = {k: v for k, v in self.env_kwargs.items()
                            if k not in TRAINING_KEYS}  # fmt: skip
        self.env_id = str(self.meta["env_id"])
        n_layers = int(_scalar(arrays["n_layers"]))
        self.weights = [np.asarray(arrays[f"w{i}"], float) for i in range(n_layers)]
        self.biases = [np.asarray(arrays[f"b{i}"], float) for i in range(n_layers)]
        self.low = np.asarray(arrays["action_low"], float)
        self.high = np.asarray(arrays["action_high"], float)
        self.activation = ACTIVATIONS[str(self.meta["activation"])]
        self.squash = str(self.meta["squash"])
        self.mean_clip = float(_scalar(arrays["mean_clip"])) if "mean_clip" in arrays else None
        self.action_scale = float(_scalar(arrays["action_scale"])) if "action_scale" in arrays \
            else 1.0  # fmt: skip
        self.norm = None
        if "obs_mean" in arrays:
            self.norm = tuple(np.asarray(arrays[k], float) for k in ("obs_mean", "obs_var"))
            self.norm += (float(_scalar(arrays["obs_epsilon"])), float(_scalar(arrays["obs_clip"])))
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
    np.savez(path, **data)
    return path


def load_policy(path: str | pathlib.Path) -> NumpyPolicy:
    """Load a policy file; raise ``FileNotFoundError`` or :class:`PolicyFileError` clearly."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no policy file at {path}")
    try:
        with np.load(path, allow_pickle=False) as f:
            data = {k: f[k] for k in f.files}
    except Exception as exc:  # zip, pickle or header errors: all mean a corrupt file
        raise PolicyFileError(f"{path} is not a readable .npz policy file: {exc}") from exc
    _validate(data, str(path))
    return NumpyPolicy(data, str(path))


def _validate(data: dict[str, np.ndarray], source: str) -> None:
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise PolicyFileError(f"{source}: missing keys {missing} of the policy schema")
    if str(_scalar(data["format"])) != FORMAT:
        raise PolicyFileError(
            f"{source}: format must be {FORMAT!r}, got {_scalar(data['format'])!r}"
        )
    n = int(_scalar(data["n_layers"]))
    layers = [f"{p}{i}" for i in range(n) for p in "wb"]
    if n < 1 or any(k not in data for k in layers):
        raise PolicyFileError(f"{source}: needs w0..w{n - 1} and b0..b{n - 1}")
    if str(_scalar(data["activation"])) not in ACTIVATIONS:
        raise PolicyFileError(f"{source}: activation must be one of {sorted(ACTIVATIONS)}")
    if str(_scalar(data["squash"])) not in ("clip", "tanh"):
        raise PolicyFileError(f"{source}: squash must be 'clip' or 'tanh'")
    for i in range(1, n):
        if data[f"w{i}"].shape[1] != data[f"w{i - 1}"].shape[0]:
            raise PolicyFileError(f"{source}: w{i} does not fit the output of w{i - 1}")
    try:
        json.loads(str(_scalar(data["env_kwargs"])))
    except json.JSONDecodeError as exc:
        raise PolicyFileError(f"{source}: env_kwargs is not JSON: {exc}") from exc
