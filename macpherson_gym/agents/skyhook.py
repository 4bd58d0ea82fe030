"""Skyhook, groundhook and hybrid damping laws, tuned on the env's linear model.

With ``v_s`` the body and ``v_u`` the wheel velocity (observed, ``observation="state"``), the
force is ``F = c (-alpha v_s + (1 - alpha) v_u)``: ``alpha = 1`` is skyhook (a damper to the
sky on the body), ``alpha = 0`` groundhook (on the wheel), in between the hybrid law. Unless
given, the gain ``c`` (and ``alpha`` for the hybrid) minimise the env's expected cost on the
linear model under white road velocity (:mod:`macpherson_gym.agents.h2`), which is exact for
the quarter car on ISO 8608 roads without saturation; the force limit is applied at run time
(clipping).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from scipy.optimize import minimize_scalar

from .base import Agent, core_env, obs_size
from .h2 import expected_cost

__all__ = ["SkyhookAgent", "tune_gain"]

ALPHA = {"skyhook": 1.0, "groundhook": 0.0}
GAIN_RANGE = (10.0, 100_000.0)  # [N s/m] searched on a log scale
HYBRID_ALPHAS = np.linspace(0.0, 1.0, 11)


def _velocity_rows(env: gym.Env) -> tuple[int, int]:
    u = core_env(env)
    if u.observation_mode != "state":
        raise ValueError("skyhook laws need observation='state' (body and wheel velocity)")
    names = u.observation_names
    return names.index("body_vel_mps"), names.index("wheel_vel_mps")


def _obs_gain(env: gym.Env, gain: float, alpha: float) -> np.ndarray:
    """Row ``g`` with action ``g @ obs`` (observations of velocity are in m/s)."""
    i_s, i_u = _velocity_rows(env)
    g = np.zeros(obs_size(env))
    f_lim = core_env(env).actuator.force_limit_n
    g[i_s], g[i_u] = -alpha * gain / f_lim, (1.0 - alpha) * gain / f_lim
    return g


def _cost(env: gym.Env, gain: float, alpha: float) -> float:
    lm = core_env(env).linear_model()
    g = _obs_gain(env, gain, alpha)[: lm.c_obs.shape[0]]
    return expected_cost(lm, -(g @ lm.c_obs)[None, :], intensity=1.0)


def tune_gain(env: gym.Env, alpha: float) -> tuple[float, float]:
    """Gain [N s/m] minimising the expected linear-model cost at ``alpha``, and that cost."""
    res = minimize_scalar(
        lambda log_c: _cost(env, float(np.exp(log_c)), alpha),
        bounds=tuple(np.log(GAIN_RANGE)),
        method="bounded",
        options={"xatol": 1e-4},
    )
    return float(np.exp(res.x)), float(res.fun)


class SkyhookAgent(Agent):
    """``F = c (-alpha v_s + (1 - alpha) v_u)``; ``law`` is skyhook, groundhook or hybrid."""

    def __init__(
        self,
        env: gym.Env,
        law: str = "skyhook",
        gain: float | None = None,
        alpha: float | None = None,
    ) -> None:
        if law not in ("skyhook", "groundhook", "hybrid"):
            raise ValueError(f"law must be skyhook, groundhook or hybrid, got {law!r}")
        super().__init__(obs_size(env))
        self.name = law
        if alpha is None:
            if law == "hybrid":
                costs = [tune_gain(env, a)[1] for a in HYBRID_ALPHAS]
                alpha = float(HYBRID_ALPHAS[int(np.argmin(costs))])
            else:
                alpha = ALPHA[law]
        if not 0.0 <= alpha <= 1.0:
            raise ValueError(f"alpha must be in [0, 1], got {alpha!r}")
        if gain is None:
            gain, _ = tune_gain(env, alpha)
        if not gain >= 0.0:
            raise ValueError(f"gain must be >= 0 N s/m, got {gain!r}")
        self.gain, self.alpha = float(gain), float(alpha)
        self._g = _obs_gain(env, self.gain, self.alpha)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return (obs @ self._g)[:, None]
