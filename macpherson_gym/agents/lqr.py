"""LQR on the env's published linear model (python-control), with and without road preview."""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import control
import gymnasium as gym
import numpy as np

from macpherson_gym.rewards import make_weights

from .base import Agent, core_env, obs_size
from .h2 import step_cost_matrices

if TYPE_CHECKING:
    from ..envs.suspension_env import SuspensionEnv

__all__ = [
    "LINEAR_BASELINES",
    "LQRAgent",
    "baseline_gain",
    "lqr_gain",
    "with_weights",
    "preview_lqr_gains",
    "preview_to_road_velocity",
]

#: the baselines that are a linear map of the observation (:meth:`LQRAgent.observation_gain`)
LINEAR_BASELINES = ("lqr", "lqr_preview")


def _state_env(env: gym.Env) -> SuspensionEnv:
    u = core_env(env)
    if u.observation_mode != "state":
        raise ValueError("lqr needs observation='state' (full state); got 'sensors'")
    return u


def with_weights(lm, weights: Any = None):
    """``lm`` with the stage cost of other reward weights (a ``RewardWeights`` or a dict of
    overrides of the env's), for designs such as frontiers; ``lm`` itself for None."""
    if weights is None:
        return lm
    return dataclasses.replace(lm, weights=make_weights(weights, lm.weights))


def lqr_gain(lm) -> np.ndarray:
    """Discrete LQR gain ``K`` (``u = -K x``) for the exact stage cost of the reward."""
    q, r, n = step_cost_matrices(lm)
    k, _, _ = control.dlqr(lm.ad, lm.bd, q, r, n)
    return np.asarray(k)


def preview_lqr_gains(lm, preview: int) -> tuple[np.ndarray, np.ndarray]:
    """LQR gains on the state and on ``preview`` known future road velocities.

    The road velocity over each coming period (``w[k], ..., w[k+K-1]``, the height differences of
    the preview divided by ``dt``) is a shift register appended to the state; the new entry is
    unknown white noise, so certainty equivalence makes the optimal law linear in the register.
    """
    n, p = lm.ad.shape[0], preview
    shift = np.eye(p, k=1)
    a = np.block([[lm.ad, lm.ed @ np.eye(1, p)], [np.zeros((p, n)), shift]])
    b = np.vstack([lm.bd, np.zeros((p, 1))])
    # the stage cost sees x[k+1] = Ad x + Bd u + Ed w[k]: expand it over the augmented state
    _, r, _ = step_cost_matrices(lm)
    q1, _, n1 = lm.cost_matrices()
    c_next = np.hstack([lm.ad, lm.ed @ np.eye(1, p)])  # x[k+1] from (x, w) with u = 0
    q_aug = c_next.T @ q1 @ c_next
    n_aug = c_next.T @ (q1 @ lm.bd + n1)
    k, _, _ = control.dlqr(a, b, 0.5 * (q_aug + q_aug.T), r, n_aug)
    return np.asarray(k[:, :n]), np.asarray(k[:, n:])


def preview_to_road_velocity(preview: int, signal: str, spacing: int, dt: float) -> np.ndarray:
    """Matrix ``T``, shape (preview * spacing, preview): the fine-grid road velocities [m/s]
    over the coming steps from a preview observation's entries, ``w_hat = T @ entries``.

    Each sample's segment (``spacing`` steps) gets its mean velocity, held: from heights the
    difference of consecutive heights over the segment's time, from velocities the entry
    itself. On white road velocity the held mean is the conditional mean of the steps' velocities
    given the segment's (exactly so for both signals, which both give segment means), so the
    fine-grid gains applied to it give the optimal law on the current observation.
    """
    from macpherson_gym.envs.observation import PREVIEW_SCALE_M, PREVIEW_VELOCITY_SCALE_MPS

    if signal == "velocity":
        means = PREVIEW_VELOCITY_SCALE_MPS * np.eye(preview)
    else:  # heights relative to the tyre's: difference them
        means = PREVIEW_SCALE_M / (spacing * dt) * (np.eye(preview) - np.eye(preview, k=-1))
    return np.kron(means, np.ones((spacing, 1)))


class LQRAgent(Agent):
    """``u = -K x`` with ``x`` recovered from the observation (least squares on ``c_obs``).

    With ``preview=True`` (the env must have ``preview=K``), the preview (heights or
    velocities, at the env's ``preview_spacing``) gives the coming road velocities
    (:func:`preview_to_road_velocity`) and the fine-grid preview gains act on them.
    ``weights`` (a ``RewardWeights`` or a dict of overrides) designs for another cost than the
    env's reward.
    """

    name = "lqr"

    def __init__(self, env: gym.Env, preview: bool = False, weights: Any = None) -> None:
        u = _state_env(env)
        super().__init__(obs_size(u))
        lm = with_weights(u.linear_model(), weights)
        self.n_obs_state = lm.c_obs.shape[0]
        self.obs_to_state = np.linalg.pinv(lm.c_obs)
        #: gains on the fine-grid road velocities of the coming ``preview * spacing`` steps
        self.k_preview: np.ndarray | None = None
        if preview:
            if u.preview < 1:
                raise ValueError("lqr_preview needs an env made with preview=K (K >= 1)")
            cfg = u.config
            self.name = "lqr_preview"
            self.k_state, self.k_preview = preview_lqr_gains(lm, cfg.preview_steps)
            to_w = preview_to_road_velocity(
                cfg.preview, cfg.preview_signal, cfg.preview_spacing, lm.dt
            )
            self.preview_to_velocity = to_w
        else:
            self.k_state = lqr_gain(lm)

    def act(self, obs: np.ndarray) -> np.ndarray:
        x = obs[:, : self.n_obs_state] @ self.obs_to_state.T
        action = -x @ self.k_state.T
        if self.k_preview is not None:
            w = obs[:, -self.preview_to_velocity.shape[1] :] @ self.preview_to_velocity.T
            action = action - w @ self.k_preview.T
        return action

    def observation_gain(self) -> np.ndarray:
        """Matrix ``G``, shape (1, obs_dim): the law as a linear map of the observation,
        ``act(obs) = obs @ G.T`` (before the clip to the action bounds), in action units.

        The state is a least-squares map of the state entries and the road velocities a
        linear map of the preview entries, so the whole law is linear (no offset).
        """
        gain = np.zeros((1, self.obs_dim))
        gain[:, : self.n_obs_state] = -self.k_state @ self.obs_to_state
        if self.k_preview is not None:
            n_preview = self.preview_to_velocity.shape[1]
            gain[:, -n_preview:] -= self.k_preview @ self.preview_to_velocity
        return gain


def baseline_gain(env: gym.Env, name: str) -> np.ndarray:
    """``G`` (1, obs_dim) of the linear baseline ``name`` (:data:`LINEAR_BASELINES`) on
    ``env``: its action is ``clip(obs @ G.T, -1, 1)``.

    Raises
    ------
    ValueError
        If ``name`` is not a linear baseline, or the env does not suit it.
    """
    if name not in LINEAR_BASELINES:
        raise ValueError(f"baseline must be one of {LINEAR_BASELINES}, got {name!r}")
    return LQRAgent(env, preview=name == "lqr_preview").observation_gain()
