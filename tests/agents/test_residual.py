"""ResidualAction: a zero correction is the baseline's episode; the correction adds, scaled."""

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401
from macpherson_gym import agents
from macpherson_gym.agents.residual import ResidualAction

RESIDUAL_CASES = [("macpherson_gym/McPherson-v1", "lqr"),
                  ("macpherson_gym/McPhersonPreview-v1", "lqr_preview")]  # fmt: skip


@pytest.mark.parametrize(("env_id", "baseline"), RESIDUAL_CASES)
def test_zero_correction_is_the_baseline(env_id, baseline):
    plain, wrapped = gym.make(env_id, duration_s=1.0), gym.make(env_id, duration_s=1.0)
    wrapped = ResidualAction(wrapped, baseline=baseline, scale=0.5)
    agent = agents.make(baseline, plain)
    obs, _ = plain.reset(seed=3)
    assert np.array_equal(obs, wrapped.reset(seed=3)[0])
    zero = np.zeros(1, np.float32)
    while True:  # the baseline's own episode, bit for bit
        expected = plain.step(agent.predict(obs)[0])
        got = wrapped.step(zero)
        assert all(np.array_equal(a, b) for a, b in zip(expected[:3], got[:3], strict=True))
        obs = expected[0]
        if expected[2] or expected[3]:
            break


def test_residual_adds_the_scaled_correction_and_clips():
    env = ResidualAction(gym.make("macpherson_gym/McPherson-v1"), baseline="lqr", scale=0.5)
    obs, _ = env.reset(seed=0)
    base = float(obs.astype(float) @ env.gain[0])
    assert env.action(np.array([0.2]))[0] == pytest.approx(np.clip(base + 0.1, -1, 1), abs=1e-7)
    assert env.action(np.array([1.0]))[0] <= 1.0 and env.action(np.array([-4.0]))[0] == -1.0


def test_residual_refuses_bad_options():
    env = gym.make("macpherson_gym/McPherson-v1")
    with pytest.raises(ValueError, match="scale"):
        ResidualAction(env, scale=0.0)
    with pytest.raises(ValueError, match="baseline must be one of"):
        ResidualAction(env, baseline="mpc")
    with pytest.raises(ValueError, match="preview"):
        ResidualAction(env, baseline="lqr_preview")
    with pytest.raises(RuntimeError, match="reset"):
        ResidualAction(env).step(np.zeros(1, np.float32))
