"""Residual policies: a linear baseline's action plus a learnt correction, as an env wrapper.

It lives with the baselines (the core, :mod:`macpherson_gym.wrappers` included, never imports
them); a hyperparameter file names it as ``macpherson_gym.agents.residual.ResidualAction``
(:data:`train.config.WRAPPER_MODULES`), the last of its ``env_wrapper`` entries.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from .._validation import check_range
from .lqr import baseline_gain

__all__ = ["ResidualAction", "residual_action"]


def residual_action(
    gain: np.ndarray, scale: float, obs: np.ndarray, action: np.ndarray
) -> np.ndarray:
    """``clip(obs @ gain.T + scale * action, -1, 1)`` for a batch ``obs`` (n, obs_dim) and
    ``action`` (n, act_dim), as float32; each row's products are summed on their own (the same
    bits whatever the batch size, so a vector env and single envs act alike)."""
    obs = np.asarray(obs, dtype=np.float64)
    base = (obs[:, None, :] * gain[None, :, :]).sum(axis=-1)
    out = base + float(scale) * np.asarray(action, dtype=np.float64)
    return np.clip(out, -1.0, 1.0).astype(np.float32)


class ResidualAction(gym.ActionWrapper):
    """The env's action is a linear baseline's plus ``scale`` times the agent's correction:
    ``clip(G @ obs + scale * action, -1, 1)``, ``obs`` the env's last observation.

    The baseline (``"lqr"`` or ``"lqr_preview"``, :data:`~.lqr.LINEAR_BASELINES`) is a linear
    map ``G`` of the observation (:func:`~.lqr.baseline_gain`), so an exported policy stores ``G``
    (``baseline_gain`` in :mod:`macpherson_gym.agents.policy`) and acts torch-free; a zero
    correction is the baseline itself.

    Parameters
    ----------
    env : gymnasium.Env
        A macpherson-gym env with the full-state observation (wrappers that keep the
        observation, such as :class:`RoadDistribution`, may sit below).
    baseline : str
        ``"lqr"`` or ``"lqr_preview"`` (the latter needs ``preview=K``).
    scale : float
        Of the correction, in (0, 2] (2 spans the action range from any baseline action).

    Raises
    ------
    ValueError
        If ``baseline`` or ``scale`` is out of range, or the env does not suit the baseline.
    """

    def __init__(self, env: gym.Env, baseline: str = "lqr", scale: float = 1.0) -> None:
        super().__init__(env)
        check_range("scale", scale, 0.0, 2.0, low_open=True)
        if env.observation_space.shape != env.unwrapped.observation_space.shape:
            raise ValueError("ResidualAction needs the env's own observation below it")
        self.baseline, self.scale = str(baseline), float(scale)
        self.gain = baseline_gain(env, self.baseline)
        self.last_obs: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.last_obs = np.asarray(obs)
        return obs, info

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = super().step(action)
        self.last_obs = np.asarray(obs)
        return obs, reward, terminated, truncated, info

    def action(self, action: Any) -> np.ndarray:
        if self.last_obs is None:
            raise RuntimeError("ResidualAction: reset the env before stepping it")
        correction = np.asarray(action, dtype=np.float64).reshape(1, -1)
        return residual_action(self.gain, self.scale, self.last_obs[None, :], correction)[0]
