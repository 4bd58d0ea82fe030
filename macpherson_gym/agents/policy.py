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
``linear_w``           (act, obs)      optional: a linear path beside the MLP, added to the
                                       last layer's output before squashing:
                                       ``y = mlp(x) + linear_w @ x`` (``x`` normalised)
``baseline_gain``      (act, obs)      optional: a residual policy on a linear baseline
``residual_scale``     float           (:class:`~macpherson_gym.agents.residual.ResidualAction`):
``baseline``           str             the action is ``clip(baseline_gain @ obs +
                                       residual_scale * out, action_low, action_high)``,
                                       ``obs`` raw, ``out`` the squashed (and scaled)
                                       output; ``baseline`` names it (information)
=====================  ==============  ===================================================
"""

from __future__ import annotations

import json
import pathlib
from typing import Any, cast

import numpy as np

from .base import Agent
from .policy_schema import (
    ACTIVATIONS,
    FORMAT,
    MAX_MEMBER_BYTES,
    TRAINING_KEYS,
    PolicyFileError,
    check_keys,
    validate,
)
from .policy_schema import scalar as _scalar

__all__ = [
    "FORMAT",
    "TRAINING_KEYS",
    "PolicyFileError",
    "NumpyPolicy",
    "save_policy",
    "load_policy",
]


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
        #: the linear path beside the MLP (act_dim, obs_dim), on the normalised observation
        self.linear_w = np.asarray(arrays["linear_w"], float) if "linear_w" in arrays else None
        #: a residual policy's baseline ``(gain (act_dim, obs_dim), scale)``, or None
        self.residual: tuple[np.ndarray, float] | None = None
        if "baseline_gain" in arrays:
            gain = np.asarray(arrays["baseline_gain"], float)
            self.residual = (gain, float(_scalar(arrays["residual_scale"])))
        super().__init__(self.weights[0].shape[1])

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = features = obs
        if self.norm is not None:
            mean, var, eps, clip = self.norm
            x = features = np.clip((x - mean) / np.sqrt(var + eps), -clip, clip)
        for w, b in zip(self.weights[:-1], self.biases[:-1], strict=False):
            x = self.activation(x @ w.T + b)
        y = x @ self.weights[-1].T + self.biases[-1]
        if self.linear_w is not None:
            y = y + features @ self.linear_w.T
        if self.mean_clip is not None:
            y = np.clip(y, -self.mean_clip, self.mean_clip)
        if self.squash == "tanh":
            out = self.low + 0.5 * (np.tanh(y) + 1.0) * (self.high - self.low)
        else:
            out = np.clip(y, self.low, self.high)
        out = out * self.action_scale if self.action_scale != 1.0 else out
        if self.residual is not None:
            gain, scale = self.residual
            out = np.clip(obs @ gain.T + scale * out, self.low, self.high)
        return out


def save_policy(path: str | pathlib.Path, **arrays: Any) -> pathlib.Path:
    """Write a policy file (validated by loading it back) and return its path."""
    path = pathlib.Path(path)
    data = {k: np.asarray(v) for k, v in arrays.items()}
    data.setdefault("format", np.asarray(FORMAT))
    validate(data, str(path))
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
    validate(data, str(path))
    return NumpyPolicy(data, str(path))


def _read_members(f: Any, source: str) -> dict[str, np.ndarray]:
    """Read the members of an open ``NpzFile`` after checking names and declared sizes."""
    check_keys(f.files, source)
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
