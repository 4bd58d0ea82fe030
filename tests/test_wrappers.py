"""PassiveRelativeReward: the return is minus the cost ratio to passive; the env is untouched."""

import copy

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401
from macpherson_gym import agents
from macpherson_gym.evaluation import rollout
from macpherson_gym.wrappers import ActionScale, PassiveRelativeReward, RoadDistribution

ENV_IDS = ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"]


def _cost(env_id, name, seed):
    env = gym.make(env_id)
    return -float(np.mean(rollout(env, agents.make(name, env), seed=seed)["reward"]))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_return_is_minus_the_cost_ratio_to_passive(env_id):
    passive, lqr = _cost(env_id, "passive", 7), _cost(env_id, "lqr", 7)
    env = PassiveRelativeReward(gym.make(env_id))
    obs, info = env.reset(seed=7)
    assert info["passive_cost"] == pytest.approx(passive, rel=1e-12)
    agent, total, n = agents.make("lqr", env), 0.0, 0
    while True:
        obs, r, terminated, truncated, info = env.step(agent.predict(obs)[0])
        total, n = total + r, n + 1
        if terminated or truncated:
            break
    assert -total / n == pytest.approx(lqr / passive, rel=1e-9)
    assert lqr / passive < 0.95  # LQR beats passive: the ratio is informative


def test_the_wrapped_episode_is_the_unwrapped_one():
    plain = gym.make("macpherson_gym/McPherson-v0", duration_s=1.0)
    wrapped = PassiveRelativeReward(gym.make("macpherson_gym/McPherson-v0", duration_s=1.0))
    a, b = plain.reset(seed=3)[0], wrapped.reset(seed=3)[0]
    for _ in range(100):
        assert np.array_equal(a, b)
        action = np.full(1, 0.2, np.float32)
        a, ra, *_ = plain.step(action)
        b, rb, *_ = wrapped.step(action)
        assert rb == pytest.approx(ra / wrapped.passive_cost, rel=1e-12)


def test_floor_and_validation():
    env = PassiveRelativeReward(gym.make("macpherson_gym/QuarterCar-v0", road={"type": "Flat"},
                                         duration_s=0.5), min_cost=0.5)  # fmt: skip
    assert env.reset(seed=0)[1]["passive_cost"] == 0.5  # a flat road costs passive nothing
    with pytest.raises(ValueError, match="min_cost"):
        PassiveRelativeReward(gym.make("macpherson_gym/QuarterCar-v0"), min_cost=0.0)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_deepcopy_of_a_running_env_continues_identically(env_id):
    env = gym.make(env_id, duration_s=1.0)
    env.reset(seed=5)
    for _ in range(10):
        env.step(np.full(1, 0.3, np.float32))
    twin = copy.deepcopy(env.unwrapped)
    for _ in range(90):
        a, b = env.step(np.full(1, -0.1, np.float32)), twin.step(np.full(1, -0.1, np.float32))
        assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]
    assert a[3] and b[3]  # both truncate at the end of the episode


def test_road_distribution_equals_the_env_options():
    spec = {"type": "Mix", "classes": ["D"], "event_probability": 1.0}
    plain = gym.make("macpherson_gym/QuarterCar-v0", road=spec, speed=(5.0, 30.0))
    wrapped = RoadDistribution(gym.make("macpherson_gym/QuarterCar-v0"), road=spec, speed=[5, 30])
    for seed in (0, 1):
        a, ia = plain.reset(seed=seed)
        b, ib = wrapped.reset(seed=seed)
        assert np.array_equal(a, b) and ia["road"] == ib["road"]
        assert ia["speed_mps"] == ib["speed_mps"]
    _, info = wrapped.reset(seed=0, options={"speed": 7.0})  # the caller's options win
    assert info["speed_mps"] == 7.0
    with pytest.raises(ValueError, match="speed"):
        RoadDistribution(gym.make("macpherson_gym/QuarterCar-v0"), speed=[30, 5])
    with pytest.raises(ValueError, match="type"):
        RoadDistribution(gym.make("macpherson_gym/QuarterCar-v0"), road={"type": "Hill"})


def test_action_scale_maps_the_agents_range_onto_a_part_of_the_envs():
    plain = gym.make("macpherson_gym/QuarterCar-v0", duration_s=0.5)
    scaled = ActionScale(gym.make("macpherson_gym/QuarterCar-v0", duration_s=0.5), scale=0.25)
    assert scaled.action_space == plain.action_space
    a, b = plain.reset(seed=2)[0], scaled.reset(seed=2)[0]
    for _ in range(20):
        a = plain.step(np.full(1, 0.1, np.float32))[0]
        b = scaled.step(np.full(1, 0.4, np.float32))[0]
    assert np.array_equal(a, b)
    with pytest.raises(ValueError, match="non-finite|NaN|finite"):
        scaled.step(np.full(1, np.nan, np.float32))
    with pytest.raises(ValueError, match="scale"):
        ActionScale(plain, scale=1.5)


def test_deepcopy_of_the_vector_env_continues_identically():
    vec = gym.make_vec("macpherson_gym/QuarterCar-v0", num_envs=3,
                       vectorization_mode="vector_entry_point", duration_s=0.2)  # fmt: skip
    vec.reset(seed=0)
    twin = copy.deepcopy(vec)
    zero = np.zeros((3, 1), np.float32)
    for _ in range(25):  # past the 20-step episodes: autoresets included
        a, b = vec.step(zero), twin.step(zero)
        for x, y in zip(a[:4], b[:4], strict=True):
            assert np.array_equal(x, y)
