"""The IRI of the roads the comparison's episodes drove (``scenarios.csv`` and the tables).

Each episode's road is the one the env realised at reset (its height grid, half a substep of
travel apart), so the IRI is that of exactly what the car met, band limit included.
"""

from __future__ import annotations

from collections.abc import Iterable

import gymnasium as gym
import numpy as np

from macpherson_gym import metrics
from macpherson_gym.evaluation import SUITE, Scenario
from macpherson_gym.scoring import mean_ci

__all__ = ["episode_road", "road_iri", "add_road_iri"]

SCENARIOS = {s.name: s for s in SUITE}


def episode_road(env: gym.Env, seed: int) -> tuple[np.ndarray, float]:
    """Reset ``env`` with ``seed``; its episode's road heights [m] and their spacing [m]."""
    env.reset(seed=seed)
    core = env.unwrapped
    integ, batch = core.integrator, core.batch  # type: ignore[attr-defined]
    n_points = int(batch.counters[0, 1]) * integ.points_per_step + 1
    spacing = 0.5 * float(batch.speeds[0]) * integ.h
    return np.asarray(batch.road_z[0, :n_points], dtype=float), spacing


def road_iri(env_id: str, episodes: Iterable[tuple[str, int]]) -> dict[str, list[float]]:
    """IRI [m/km] of each (scenario name, seed) episode's road, by scenario, seeds in order."""
    out: dict[str, list[float]] = {}
    envs: dict[str, gym.Env] = {}
    for name, seed in episodes:
        sc: Scenario = SCENARIOS[name]
        if name not in envs:
            kwargs = {"road": sc.road, "speed": sc.speed_mps, "duration_s": sc.duration_s}
            envs[name] = gym.make(env_id, **kwargs)
        z, dx = episode_road(envs[name], seed)
        out.setdefault(name, []).append(float(metrics.iri(z, dx)))
    for env in envs.values():
        env.close()
    return out


def add_road_iri(rows: list[dict], env_id: str, records: list[dict]) -> dict[str, float]:
    """Set ``road_iri`` and ``road_iri_ci`` [m/km] (mean and 95 % interval over the road seeds
    of ``records``, a controller's episodes) on the scenario rows; return the means."""
    values = road_iri(env_id, [(r["scenario"], int(r["seed"])) for r in records])
    means = {}
    for row in rows:
        v = values.get(row["scenario"])
        if v is not None:
            row["road_iri"], row["road_iri_ci"] = mean_ci(v) if len(v) > 1 else (v[0], 0.0)
            means[row["scenario"]] = row["road_iri"]
    return means
