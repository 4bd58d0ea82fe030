"""Optimised passive suspension: the spring rate and damping that minimise the passive cost.

``optimise_passive(env_id)`` runs ``scipy.optimize.minimize`` (Nelder-Mead on the logarithms of
scale factors of ``ks`` and ``cs``) on the env's default road distribution, with common random
numbers (the same road seeds for every candidate, seeds ``0..episodes-1``, apart from the
evaluation suite's) and returns the env's parameter dataclass with the optimal ``ks`` and
``cs``. The benchmark evaluates the passive agent on the env built with these ``params``. For
McPherson the static equilibrium (the strut's free length) is recomputed for the new spring.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from scipy.optimize import minimize

from macpherson_gym.evaluation import rollout

from .base import core_env

__all__ = ["PassiveOptimum", "passive_cost", "optimise_passive"]

FACTOR_BOUNDS = (0.25, 4.0)  # [-] allowed scale of ks and cs


@dataclass(frozen=True)
class PassiveOptimum:
    """Result of :func:`optimise_passive`."""

    params: Any  # the env's parameter dataclass with optimal ks, cs
    ks_factor: float
    cs_factor: float
    cost: float  # mean passive cost at the optimum on the optimisation roads
    nominal_cost: float  # the same for the nominal parameters
    evaluations: int


def passive_cost(
    env_id: str, params: Any, episodes: int, duration_s: float, env_kwargs: dict | None = None
) -> float:
    """Mean episode cost of the passive car with ``params`` over road seeds ``0..episodes-1``."""
    env = gym.make(env_id, params=params, duration_s=duration_s, **(env_kwargs or {}))
    return float(np.mean([-rollout(env, None, seed=s)["reward"].mean() for s in range(episodes)]))


def optimise_passive(
    env_id: str,
    *,
    episodes: int = 8,
    duration_s: float = 10.0,
    max_evaluations: int = 40,
    env_kwargs: dict | None = None,
) -> PassiveOptimum:
    """Optimise ``ks`` and ``cs`` of the env's default preset for the passive cost."""
    nominal = core_env(gym.make(env_id, **(env_kwargs or {}))).nominal_params
    lo, hi = np.log(FACTOR_BOUNDS)
    cache: dict[tuple[float, float], float] = {}

    def candidate(z: np.ndarray):
        fk, fc = np.exp(np.clip(z, lo, hi))
        return nominal.replace(ks=nominal.ks * fk, cs=nominal.cs * fc), fk, fc

    def objective(z: np.ndarray) -> float:
        key = tuple(np.round(np.clip(z, lo, hi), 6))
        if key not in cache:
            params, _, _ = candidate(np.asarray(key))
            cache[key] = passive_cost(env_id, params, episodes, duration_s, env_kwargs)
        return cache[key]

    res = minimize(
        objective,
        np.zeros(2),
        method="Nelder-Mead",
        options={
            "maxfev": max_evaluations,
            "xatol": 0.02,
            "fatol": 1e-4,
            "initial_simplex": [[0, 0], [0.4, 0], [0, 0.4]],
        },
    )
    params, fk, fc = candidate(res.x)
    return PassiveOptimum(
        params, float(fk), float(fc), float(res.fun), cache[(0.0, 0.0)], len(cache)
    )
