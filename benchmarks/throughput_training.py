"""Throughput of training: whole episodes with autoresets, the training distribution, SB3 PPO.

The measurements of :mod:`benchmarks.throughput` that concern training on the batched env:

- :func:`episode_rate`: env-steps/s of the native vector env over whole episodes, every env
  starting its next one (new road, realised by FFT; with ``reward_normalization="passive"`` the
  passive car's pass over it) when its episode ends: ``N T`` transitions over the ``T + 1``
  batch steps of an episode (the last one starts the next episodes), best of ``repeats``;
- :func:`ppo_rates`: SB3 PPO frames/s on the same envs, hyperparameters and network
  (:data:`PPO_SETTINGS`, those of ``train/hyperparams/ppo.yml``) through the native vector env
  (the SB3 adapter, the wrappers as env options) and through SB3's ``DummyVecEnv`` of wrapped
  single envs (:data:`TRAINING_WRAPPERS`), which give the same rollouts.
"""

from __future__ import annotations

import time
from typing import Any

import gymnasium as gym
import numpy as np

import macpherson_gym  # noqa: F401  (registers the envs)

__all__ = [
    "TRAINING_WRAPPERS",
    "PPO_SETTINGS",
    "training_options",
    "episode_rate",
    "passive_pass_times",
    "ppo_rates",
]

#: The training distribution of ``train/hyperparams/ppo.yml`` (ISO classes A-D, events of
#: 2-10 cm in 30 % of the episodes, 5-30 m/s, the passive-relative reward) on the v1 envs'
#: road synthesis (fast FFT lengths, the five event kinds)
_ROAD = {
    "type": "Mix",
    "classes": ["A", "B", "C", "D"],
    "event_height_m": [0.02, 0.10],
    "fft_size": "fast",
    "event_kinds": ["bump", "pothole", "step_up", "step_down", "hump"],
}
TRAINING_WRAPPERS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("RoadDistribution", {"road": _ROAD, "speed": [5.0, 30.0]}),
    ("PassiveRelativeReward", {}),
)  # fmt: skip
#: PPO settings of ``train/hyperparams/ppo.yml`` (the env-step side: 8 envs x 1024 steps)
PPO_SETTINGS = {"n_steps": 1024, "batch_size": 256, "n_epochs": 10, "gamma": 0.99,
                "gae_lambda": 0.99, "learning_rate": 1e-4}  # fmt: skip


def _wrappers() -> list[tuple[type, dict[str, Any]]]:
    from macpherson_gym import wrappers

    return [(getattr(wrappers, name), kwargs) for name, kwargs in TRAINING_WRAPPERS]


def _wrapped(env_id: str) -> gym.Env:
    env = gym.make(env_id)
    for cls, kwargs in _wrappers():
        env = cls(env, **kwargs)
    return env


def training_options() -> dict[str, Any]:
    """The env options of the training distribution (``train.envs.native_options``)."""
    from train.envs import native_options

    return native_options(_wrappers())


def episode_rate(env_id: str, n_envs: int, options: dict[str, Any], repeats: int = 3) -> float:
    """Env-steps/s of the native vector env over whole episodes with their autoresets [1/s]."""
    venv = gym.make_vec(env_id, num_envs=n_envs, **options).unwrapped
    venv.reset(seed=0)
    actions = np.zeros((n_envs, 1), np.float32)
    steps = venv.config.max_steps
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps + 1):  # the episodes' steps, then the step that restarts them all
            venv.step(actions)
        best = min(best, time.perf_counter() - start)
    venv.close()
    return n_envs * steps / best


def passive_pass_times(env_id: str, repeats: int = 3) -> dict[str, float]:
    """Wall time [s] of the passive normaliser per episode: the compiled pass
    (``reward_normalization="passive"``) and the wrapper's (a copy of the env stepped with zero
    actions from Python, :func:`~macpherson_gym.wrappers.passive_episode_cost`), best of
    ``repeats`` after one unmeasured call (``throughput_cases.best_time``); both give the same
    number."""
    from macpherson_gym.wrappers import passive_episode_cost

    from .throughput_cases import best_time

    env = gym.make(env_id, reward_normalization="passive")
    env.reset(seed=0)
    plain = gym.make(env_id)
    plain.reset(seed=0)
    batch = env.unwrapped.batch
    times = {"compiled pass": lambda: batch.run_passive([0]),
             "wrapper (copy, Python steps)": lambda: passive_episode_cost(plain)}  # fmt: skip
    return {name: best_time(run, 1, repeats) for name, run in times.items()}


def ppo_rates(env_id: str, n_envs: int, timesteps: int) -> dict[str, float]:
    """SB3 PPO frames/s through the native vector env and through ``DummyVecEnv`` [1/s]."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    from macpherson_gym.vector.sb3 import make_vec_env

    torch.set_num_threads(1)
    kwargs = {"activation_fn": torch.nn.Tanh, "net_arch": {"pi": [64, 64], "vf": [64, 64]}}
    venvs = {
        "native": lambda: make_vec_env(env_id, n_envs, **training_options()),
        "DummyVecEnv": lambda: DummyVecEnv([lambda: _wrapped(env_id)] * n_envs),
    }
    out = {}
    for name, make in venvs.items():
        model = PPO("MlpPolicy", make(), seed=0, device="cpu", policy_kwargs=kwargs,
                    **PPO_SETTINGS)  # fmt: skip
        start = time.perf_counter()
        model.learn(total_timesteps=timesteps)
        out[name] = timesteps / (time.perf_counter() - start)
        model.get_env().close()
    return out
