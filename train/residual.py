"""Residual policies in training: a linear baseline plus a learnt correction.

A YAML's ``env_wrapper`` list may end in :class:`~macpherson_gym.agents.residual.ResidualAction`
(``{baseline: lqr_preview, scale: 1.0}``): the env's action is then the baseline's plus
``scale`` times the agent's. The native batched env has no per-env wrappers, so for every
``--vec`` kind (and the evaluation env, whose wrappers SB3's normalisation sync needs alike)
:func:`wrap_vec` puts the same map around the vector env (:class:`VecResidualAction`, the same
bits as the wrapper: each row's products are summed on their own,
:func:`~macpherson_gym.agents.residual.residual_action`), the envs inside built without it
(:func:`inner_wrappers`). The exported policy stores the baseline's gain
(:func:`residual_arrays`), so it acts torch-free in env units.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from macpherson_gym.agents.residual import ResidualAction, residual_action
from macpherson_gym.wrappers import ActionScale

__all__ = [
    "VecResidualAction",
    "residual_wrapper",
    "residual_arrays",
    "inner_wrappers",
    "wrap_vec",
]


def residual_wrapper(wrappers: Sequence[tuple[type, dict]]) -> dict[str, Any] | None:
    """The options of a run's :class:`ResidualAction` (None: a plain policy).

    Raises
    ------
    ValueError
        If it is not the last wrapper, appears twice, or comes with an ``ActionScale`` (its
        own ``scale`` does that).
    """
    found = [i for i, (cls, _) in enumerate(wrappers) if issubclass(cls, ResidualAction)]
    if not found:
        return None
    if len(found) > 1 or found[0] != len(wrappers) - 1:
        raise ValueError("env_wrapper: ResidualAction must be the last wrapper, and only once")
    if any(issubclass(cls, ActionScale) for cls, _ in wrappers):
        raise ValueError("env_wrapper: ResidualAction has its own scale; drop the ActionScale")
    return dict(wrappers[-1][1])


class VecResidualAction(VecEnvWrapper):
    """:class:`ResidualAction` around a vector env: ``clip(G @ obs + scale * action, -1, 1)``
    with ``obs`` each env's last observation (after an autoreset, the new episode's)."""

    def __init__(self, venv: VecEnv, gain: np.ndarray, scale: float) -> None:
        super().__init__(venv)
        self.gain, self.scale = np.asarray(gain, float), float(scale)
        self.last_obs: np.ndarray | None = None

    def reset(self) -> Any:
        obs = self.venv.reset()
        self.last_obs = np.asarray(obs)
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        if self.last_obs is None:
            raise RuntimeError("VecResidualAction: reset the env before stepping it")
        correction = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        self.venv.step_async(residual_action(self.gain, self.scale, self.last_obs, correction))

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self.last_obs = np.asarray(obs)
        return obs, rewards, dones, infos


def _gain(env_id: str, env_kwargs: dict[str, Any], options: dict[str, Any]) -> ResidualAction:
    from train.envs import make_env

    return ResidualAction(make_env(env_id, env_kwargs), **options)


def inner_wrappers(wrappers: Sequence[tuple[type, dict]]) -> list[tuple[type, dict]]:
    """``wrappers`` without a :class:`ResidualAction` (:func:`wrap_vec` does its part)."""
    return [(cls, kw) for cls, kw in wrappers if not issubclass(cls, ResidualAction)]


def wrap_vec(
    venv: VecEnv, env_id: str, env_kwargs: dict[str, Any], wrappers: Sequence[tuple[type, dict]]
) -> VecEnv:
    """``venv`` (envs of ``env_id`` with :func:`inner_wrappers`) in :class:`VecResidualAction`
    if the run's wrappers end in :class:`ResidualAction`; else ``venv`` itself."""
    options = residual_wrapper(wrappers)
    if options is None:
        return venv
    wrapper = _gain(env_id, env_kwargs, options)
    return VecResidualAction(venv, wrapper.gain, wrapper.scale)


def residual_arrays(
    env_id: str, env_kwargs: dict[str, Any], wrappers: Sequence[tuple[type, dict]]
) -> dict[str, np.ndarray]:
    """The policy file's ``baseline_gain``, ``residual_scale`` and ``baseline`` of a residual
    run (:mod:`macpherson_gym.agents.policy`); empty for a plain one."""
    options = residual_wrapper(wrappers)
    if options is None:
        return {}
    wrapper = _gain(env_id, env_kwargs, options)
    return {
        "baseline_gain": wrapper.gain,
        "residual_scale": np.asarray(wrapper.scale),
        "baseline": np.asarray(wrapper.baseline),
    }
