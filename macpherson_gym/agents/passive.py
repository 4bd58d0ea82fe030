"""The passive car: no actuator force."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from .base import Agent, obs_size

__all__ = ["PassiveAgent"]


class PassiveAgent(Agent):
    """Zero force command, whatever the observation."""

    name = "passive"

    def __init__(self, env: gym.Env) -> None:
        super().__init__(obs_size(env))

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros((obs.shape[0], 1))
