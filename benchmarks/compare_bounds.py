"""The bounds of the v1 tracks on their ISO cells (``TRACKS[name].bound``), beside the simulation.

- ``ride``: the H2 value of the LQR gain, :func:`macpherson_gym.agents.h2.expected_cost` on the
  env's linear model under white road velocity of the cell's intensity
  (:func:`~macpherson_gym.agents.h2.road_velocity_psd`). LQR minimises it over all causal
  laws on the linear model, so it is the ride track's bound. The simulated ISO road is
  band-limited (0.01 cycles/m to 50 Hz at the speed) and starts at rest, so the simulated
  LQR cost sits a few per cent below it (``tests/agents/test_h2_simulation.py``: the share of
  the white-road value outside the band, ~2.6 %, and the start, ~0.2 %).
- ``preview``: the infinite-preview H2 value once ``agents.h2`` provides it (a function named
  in :data:`PREVIEW_BOUND_HOOKS`); until then :func:`finite_preview_h2`, the H2 value of
  ``lqr_preview`` at the track's horizon (``agents.h2.preview_cost`` if it exists, which adds
  the road's variation within a step; else on the discrete preview model the design uses, the
  road velocity held over each step, the entry entering the horizon white).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from macpherson_gym.agents import h2
from macpherson_gym.agents.lqr import lqr_gain, preview_lqr_gains
from macpherson_gym.envs.linear_model import LinearModel
from macpherson_gym.tracks import TRACKS

__all__ = ["PREVIEW_BOUND_HOOKS", "finite_preview_h2", "track_bounds"]

#: names of an infinite-preview H2 function in ``agents.h2`` (``f(lm, intensity) -> float``),
#: tried in order; another engineer adds it there
PREVIEW_BOUND_HOOKS = ("preview_bound", "infinite_preview_cost", "infinite_preview_h2")


def finite_preview_h2(lm: LinearModel, preview: int, intensity: float) -> float:
    """Stationary expected stage cost of preview LQR with ``preview`` steps [-].

    The augmented state ``z = (x, w[k], ..., w[k+K-1])`` (the road velocities held over the
    coming periods) evolves as in :func:`~macpherson_gym.agents.lqr.preview_lqr_gains`; the
    entry entering the register is white with variance ``intensity / dt`` (the mean over one
    period of white road velocity of two-sided PSD ``intensity`` [m^2/s]).
    """
    n, p = lm.ad.shape[0], preview
    k_x, k_w = preview_lqr_gains(lm, p)
    k = np.hstack([k_x, k_w])
    a = np.block([[lm.ad, lm.ed @ np.eye(1, p)], [np.zeros((p, n)), np.eye(p, k=1)]])
    b = np.vstack([lm.bd, np.zeros((p, 1))])
    a_cl = a - b @ k
    qd = np.zeros((n + p, n + p))
    qd[-1, -1] = intensity / lm.dt
    s = h2.stationary_covariance(a_cl, qd)
    q1, r1, n1 = lm.cost_matrices()
    m = np.hstack([lm.ad, lm.ed @ np.eye(1, p)]) - lm.bd @ k  # x[k+1] from z
    w = m.T @ q1 @ m + k.T @ r1 @ k - m.T @ n1 @ k - k.T @ n1.T @ m
    return float(np.trace(w @ s))


def _preview_hook() -> Any:
    for name in PREVIEW_BOUND_HOOKS:
        if hasattr(h2, name):
            return name, getattr(h2, name)
    return None, None


def track_bounds(track: str, env_id: str) -> tuple[dict[str, float], str]:
    """``({ISO cell: bound}, how it was computed)`` of ``track`` on the v1 id ``env_id``."""
    spec = TRACKS[track]
    env = gym.make(env_id, **spec.env_options)
    lm = env.unwrapped.linear_model()
    preview = int(spec.env_options.get("preview", 0))
    out: dict[str, float] = {}
    if track == "ride":
        gain, how = lqr_gain(lm), "H2 value of LQR (agents.h2.expected_cost)"
    elif preview:
        hook_name, hook = _preview_hook()
        how = (f"infinite-preview H2 (agents.h2.{hook_name})" if hook else
               f"finite-preview H2 of lqr_preview at {preview} steps (no infinite-preview "
               "function in agents.h2 yet)")  # fmt: skip
    else:
        raise ValueError(f"no bound for track {track!r}")
    for sc in spec.of_kind("iso"):
        w = h2.road_velocity_psd(sc.road_class, sc.speed_mps)
        if track == "ride":
            out[sc.name] = h2.expected_cost(lm, gain, w)
        elif hook is not None:
            out[sc.name] = float(hook(lm, w))
        elif hasattr(h2, "preview_cost"):  # with the road's variation within a step
            out[sc.name] = float(h2.preview_cost(lm, preview_lqr_gains(lm, preview), w))
        else:
            out[sc.name] = finite_preview_h2(lm, preview, w)
    env.close()
    return out, how
