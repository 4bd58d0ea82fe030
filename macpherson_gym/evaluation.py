"""Running and scoring policies exactly as the benchmarks do.

A *policy* is ``None`` (passive: zero force), a callable ``obs -> action``, or an object with an
SB3-style ``predict(obs, state=None, episode_start=None, deterministic=True)``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["rollout", "policy_action"]


def policy_action(policy: Any, obs: np.ndarray, state: Any = None, episode_start: bool = False):
    """One action (and recurrent state) of a policy; see the module docstring."""
    if policy is None:
        return np.zeros(1, np.float32), None
    if hasattr(policy, "predict"):
        return policy.predict(obs, state=state, episode_start=episode_start, deterministic=True)
    return np.asarray(policy(obs), np.float32), None


def rollout(
    env: gym.Env,
    policy: Any = None,
    *,
    seed: int | None = None,
    options: dict[str, Any] | None = None,
    callback: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, np.ndarray]:
    """Run one episode and return every scalar ``info`` entry as an array over the steps.

    Returns
    -------
    dict
        The env's scalar info keys (shape ``(n_steps,)``, values after each step), plus
        ``reward``, ``action`` (clipped to [-1, 1]), ``time_s`` (end of each step), the reward
        terms as ``term_<name>`` and ``failure`` (the reason, or ``""``) and ``dt``.
    """
    obs, info = env.reset(seed=seed, options=options)
    rows: dict[str, list] = {}
    state, start, done = None, True, False
    failure = ""
    while not done:
        action, state = policy_action(policy, obs, state, start)
        obs, reward, term, trunc, info = env.step(action)
        start, done = False, term or trunc
        if callback is not None:
            callback(info)
        if "failure" in info:
            failure = info["failure"]
            break
        row = {k: v for k, v in info.items() if isinstance(v, float)}
        row.update({f"term_{k}": v for k, v in info["reward_terms"].items()})
        row["reward"] = reward
        row["action"] = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0], -1, 1))
        for k, v in row.items():
            rows.setdefault(k, []).append(v)
    out = {k: np.asarray(v) for k, v in rows.items()}
    dt = env.unwrapped.integrator.dt
    out["time_s"] = dt * np.arange(1, len(out.get("reward", [])) + 1)
    out["dt"] = np.asarray(dt)
    out["failure"] = np.asarray(failure)
    return out
