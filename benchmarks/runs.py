"""Running an env over one road and collecting what the validation and sweep benchmarks need.

One helper, :func:`run_env`, wraps :func:`macpherson_gym.evaluation.rollout` and adds, per
control step, the simulation state (from ``get_state``), the velocities and the wheel
acceleration, which ``info`` does not carry:

* velocities come from the state alone (the model's outputs at that state);
* the wheel (unsprung) vertical acceleration comes from the vertical momentum balance of the
  whole car, ``ms a_s + mu a_u = F_tyre - (ms + mu) g``, exact for both models: the chassis
  slides vertically, so the only external vertical forces are the tyre and gravity.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import gymnasium as gym
import numpy as np

import macpherson_gym  # noqa: F401  (registers the envs)
from macpherson_gym._validation import reject_unknown
from macpherson_gym.evaluation import rollout
from macpherson_gym.models.kernel_support import G
from macpherson_gym.roads import ISO8608, Bump, Chirp, Flat, Pothole, Sine, Step

__all__ = ["run_env", "full_env_id", "road_rate", "parse_road", "ROADS"]


def full_env_id(env_id: str) -> str:
    """Accept ``QuarterCar-v0`` as short for ``macpherson_gym/QuarterCar-v0``."""
    return env_id if "/" in env_id else f"macpherson_gym/{env_id}"


def run_env(
    env_id: str,
    road: Any,
    speed_mps: float,
    duration_s: float,
    *,
    dt: float = 0.01,
    substeps: int = 4,
    policy: Any = None,
    **env_options: Any,
) -> dict[str, np.ndarray]:
    """One episode of an env over ``road`` at ``speed_mps``, with per-step extras.

    Parameters
    ----------
    env_id : str
        Full or short env id.
    road : macpherson_gym.roads road
    speed_mps : float
        Speed [m/s].
    duration_s : float
        Episode length [s].
    dt : float
        Control (and sample) period [s].
    substeps : int
        RK4 steps per control period.
    policy : optional
        As for :func:`~macpherson_gym.evaluation.rollout` (None: passive).
    **env_options
        Further env options (``preset``, ``params``, ``actuator``, ...).

    Returns
    -------
    dict
        :func:`~macpherson_gym.evaluation.rollout`'s arrays plus ``state`` (n_steps, n + 1),
        ``body_vel_mps``, ``wheel_vel_mps`` [m/s] and ``wheel_acc_mps2`` [m/s^2], and
        ``params`` (the parameter dataclass used).
    """
    env = gym.make(
        full_env_id(env_id),
        road=road,
        speed=speed_mps,
        duration_s=duration_s,
        dt=dt,
        substeps=substeps,
        **env_options,
    )
    base = env.unwrapped
    states: list[np.ndarray] = []
    out = rollout(env, policy, seed=0, callback=lambda info: states.append(base.get_state()["x"]))
    env.close()
    p = base.params
    state = np.array(states)[: len(out["time_s"])]  # a failing last step is not in `out`
    q = state[:, :-1]
    zero = np.zeros(len(q))
    velocities = base.model.outputs(q, zero, zero, zero, p)  # velocities need no road input
    out["state"] = state
    out["body_vel_mps"] = np.asarray(velocities["body_vel_mps"], dtype=float)
    out["wheel_vel_mps"] = np.asarray(velocities["wheel_vel_mps"], dtype=float)
    out["wheel_acc_mps2"] = (
        out["tyre_force_n"] - (p.ms + p.mu) * G - p.ms * out["body_acc_mps2"]
    ) / p.mu
    out["params"] = p
    return out


def road_rate(road: Any, speed_mps: float, time_s: np.ndarray, resolution_s: float) -> np.ndarray:
    """Time rate of a deterministic road's height [m/s] at the times ``time_s`` [s]."""
    x_m = speed_mps * np.asarray(time_s, dtype=float)
    _, slope = road.realize(x_m, speed_mps, np.random.default_rng(0), resolution_s)
    return speed_mps * np.asarray(slope, dtype=float)


ROADS = {
    "bump": Bump,
    "pothole": Pothole,
    "step": Step,
    "sine": Sine,
    "chirp": Chirp,
    "iso": ISO8608,
    "flat": Flat,
}


def parse_road(spec: str) -> Any:
    """A road from a command-line spec: ``name`` or ``name:key=value,...``.

    Names: ``bump``, ``pothole``, ``step``, ``sine``, ``chirp``, ``iso``, ``flat``; the keys
    are the fields of the road's dataclass (``bump:height=0.08,length=1.5``); ``iso:C`` is
    short for ``iso:road_class=C``. Unknown names or keys raise `ValueError`.
    """
    name, _, rest = spec.partition(":")
    if name not in ROADS:
        raise ValueError(
            f"road must be one of {sorted(ROADS)!r} (optionally ':key=value,...'), got {spec!r}"
        )
    cls = ROADS[name]
    options: dict[str, Any] = {}
    for item in filter(None, rest.split(",")):
        key, sep, value = item.partition("=")
        if not sep and cls is ISO8608:
            key, value = "road_class", key
        elif not sep:
            raise ValueError(f"road option {item!r} must be key=value")
        options[key] = value if key == "road_class" else float(value)
    reject_unknown(f"{name} road option", options, (f.name for f in fields(cls)))
    return cls(**options)
