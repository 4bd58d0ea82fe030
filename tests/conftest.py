"""Shared fixtures."""

import pathlib

import gymnasium as gym
import pytest

import macpherson_gym  # noqa: F401  (registers the envs)

#: the repository root (agents/, benchmarks/ and tests/ live there, uninstalled)
ROOT = pathlib.Path(__file__).resolve().parents[1]
ENV_IDS = ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"]


@pytest.fixture(params=ENV_IDS)
def env_id(request):
    return request.param


def rollout(env, seed, actions, options=None):
    """Observations, rewards and infos of a rollout with a fixed action sequence."""
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, info))
        if term or trunc:
            break
    return out


def make(env_id, **kwargs):
    return gym.make(env_id, **kwargs)
