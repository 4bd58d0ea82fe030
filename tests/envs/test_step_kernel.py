"""The single env's use of the compiled step kernel: its guard at the end of an episode."""

import gymnasium as gym
import numpy as np
import pytest


def test_single_env_refuses_to_step_past_the_end_of_its_episode(env_id):
    """The kernel never reads past the road: stepping on after truncation raises, clearly."""
    env = gym.make(env_id, duration_s=0.05)
    env.reset(seed=0)
    for _ in range(5):
        *_, trunc, _ = env.step(np.zeros(1))
    assert trunc
    state = env.unwrapped.get_state()  # the final state is still there to read
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))
    assert env.unwrapped.get_state()["step"] == state["step"] == 5
