"""benchmarks.throughput_training runs (its numbers are speeds: only their form is tested)."""

import gymnasium as gym
import numpy as np

from benchmarks import throughput_training as training

ENV = "macpherson_gym/QuarterCar-v1"


def test_the_training_distribution_is_the_wrappers_as_env_options():
    options = training.training_options()
    assert options["reward_normalization"] == "passive" and options["speed"] == [5.0, 30.0]
    env = gym.make(ENV, **options)  # valid options
    _, info = env.reset(seed=0)
    assert info["passive_cost"] > 0.0


def test_episode_rate_and_passive_times_are_positive():
    rate = training.episode_rate(ENV, 3, {"duration_s": 0.05}, repeats=1)
    times = training.passive_pass_times(ENV, repeats=1)
    assert rate > 0.0 and np.isfinite(rate)
    assert set(times) == {"compiled pass", "wrapper (copy, Python steps)"}
    assert all(t > 0.0 for t in times.values())
