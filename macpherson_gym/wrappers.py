"""Gymnasium wrappers for training: the episode distribution and the benchmark's own measure.

:class:`RoadDistribution` sets the road and speed of every episode (as ``reset`` options), so a
training distribution can be named in an rl-zoo3 ``env_wrapper`` entry (rl-zoo3 takes env
options only on its command line).

:class:`PassiveRelativeReward` divides every reward by the passive car's mean cost on the same
episode, so that an episode's return is ``-T`` times its cost ratio to passive, the quantity the
comparison suite averages over scenarios (:func:`macpherson_gym.scoring.suite_summary`).
The env options ``road``, ``speed``, ``reward_normalization="passive"`` (with
``passive_cost_floor``) and ``action_scale`` do the same inside the env, bit for bit (the tests
compare them), and so in the native vector env too: the trainer's ``--vec native`` turns these
wrappers of a hyperparameter file into those options (:func:`train.envs.native_options`).
Without it, the per-step cost of an ISO 8608 road grows with its roughness (about fourfold per
class, and with speed), so a policy gradient is ruled by the roughest episodes and smooth roads
are learnt last; with it, every episode counts by its relative improvement. For the linear
quarter car the optimum is unchanged (LQR is optimal on every road scale at once).

Examples
--------
>>> import gymnasium as gym
>>> import macpherson_gym
>>> env = gym.make("macpherson_gym/QuarterCar-v0")
>>> env = RoadDistribution(env, road={"type": "ISO8608", "road_class": "D"}, speed=[5, 30])
>>> env = PassiveRelativeReward(env)
>>> _, info = env.reset(seed=0)
>>> info["road"], 5 <= info["speed_mps"] <= 30
(ISO8608(road_class='D', n_min=0.01, n_max=10.0, max_frequency_hz=50.0, length_m=inf, fft_size='even'), True)
>>> total = 0.0
>>> while True:
...     _, r, terminated, truncated, _ = env.step(env.action_space.sample() * 0.0)
...     total += r
...     if terminated or truncated:
...         break
>>> round(-total / 1000, 6)  # the passive car's own cost ratio
1.0
"""  # noqa: E501

from __future__ import annotations

import copy
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from ._validation import check_range
from .envs.checks import PASSIVE_COST_FLOOR, check_speed
from .road_spec import road_from_spec

__all__ = [
    "RoadDistribution",
    "PassiveRelativeReward",
    "ActionScale",
    "passive_episode_cost",
    "PASSIVE_COST_FLOOR",
]


class RoadDistribution(gym.Wrapper):
    """Every episode on ``road`` at a speed from ``speed``, unless ``reset`` options say otherwise.

    Parameters
    ----------
    env : gymnasium.Env
        A macpherson-gym env (or a wrapper of one).
    road : Road or dict, optional
        A road or a spec (:func:`~macpherson_gym.road_spec.road_from_spec`); None: the env's.
    speed : float or (float, float), optional
        Speed [m/s] or a uniform range; None: the env's.

    Raises
    ------
    ValueError
        On an invalid road spec or speed (checked here, not at the first reset).
    """

    def __init__(self, env: gym.Env, road: Any = None, speed: Any = None) -> None:
        super().__init__(env)
        self.options: dict[str, Any] = {}
        if road is not None:
            self.options["road"] = road_from_spec(road)
        if speed is not None:
            self.options["speed"] = check_speed(speed, "speed")

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        return self.env.reset(seed=seed, options={**self.options, **(options or {})})


def passive_episode_cost(env: gym.Env) -> float:
    """Mean cost (``-reward`` per step) of the passive car on the episode ``env`` has just reset.

    The episode is played on a copy of the unwrapped env (zero actuator command to its end), so
    ``env`` itself, its random generator included, is untouched.
    """
    sim = copy.deepcopy(env.unwrapped)
    space = sim.action_space
    assert isinstance(space, gym.spaces.Box)  # the suspension envs' action space
    zero = np.zeros(space.shape, space.dtype)
    total, n = 0.0, 0
    while True:
        _, reward, terminated, truncated, _ = sim.step(zero)
        total, n = total - float(reward), n + 1
        if terminated or truncated:
            return total / n


class PassiveRelativeReward(gym.Wrapper):
    """Reward divided by the passive car's mean cost on the same episode.

    At each reset the passive car drives the episode's road first (on a copy of the env,
    :func:`passive_episode_cost`, about 1 % of a PPO step's time); each step's reward is then
    ``reward / max(passive cost, min_cost)``. ``info["passive_cost"]`` holds the divisor.

    Parameters
    ----------
    env : gymnasium.Env
        A macpherson-gym env (or a wrapper of one).
    min_cost : float
        Floor of the divisor [cost per step], for roads where the passive car costs almost
        nothing (a flat road); in (0, 1e3], default 0.01.

    Raises
    ------
    ValueError
        If ``min_cost`` is out of range.
    """

    def __init__(self, env: gym.Env, min_cost: float = PASSIVE_COST_FLOOR) -> None:
        super().__init__(env)
        check_range("min_cost", min_cost, 0.0, 1e3, low_open=True)
        self.min_cost = float(min_cost)
        self.passive_cost = 1.0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.passive_cost = max(passive_episode_cost(self.env), self.min_cost)
        info["passive_cost"] = self.passive_cost
        return obs, info

    def step(self, action: Any):
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["passive_cost"] = self.passive_cost
        scaled: SupportsFloat = float(reward) / self.passive_cost
        return obs, scaled, terminated, truncated, info


class ActionScale(gym.ActionWrapper):
    """The agent's action in [-1, 1] is ``scale`` times the env's (a policy limited to
    ``scale`` times the force limit, with ``1 / scale`` times the resolution near zero).

    Suspension commands are small most of the time (LQR's RMS command is 2-8 % of the 3 kN
    limit), so an agent that explores a fixed fraction of its action range (SAC's entropy
    target) explores mostly forces it should never use. The env and its actuator are unchanged;
    an exported policy stores ``scale`` (``action_scale`` in :mod:`macpherson_gym.agents.policy`).

    Parameters
    ----------
    env : gymnasium.Env
    scale : float
        In (0, 1].

    Raises
    ------
    ValueError
        If ``scale`` is out of range.
    """

    def __init__(self, env: gym.Env, scale: float = 1.0) -> None:
        super().__init__(env)
        check_range("scale", scale, 0.0, 1.0, low_open=True)
        self.scale = float(scale)

    def action(self, action: Any) -> np.ndarray:
        return np.asarray(action, dtype=np.float32) * np.float32(self.scale)
