"""The training options (``action_scale``, ``reward_normalization``, with road and speed) against
the wrappers they replace, bit for bit: single env, native vector env and SB3 adapter."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv
from stable_baselines3.common.vec_env import DummyVecEnv

from macpherson_gym.envs.config import EnvConfig
from macpherson_gym.roads import Bump
from macpherson_gym.vector.sb3 import make_vec_env
from macpherson_gym.wrappers import (
    ActionScale,
    PassiveRelativeReward,
    RoadDistribution,
    passive_episode_cost,
)
from tests.envs.test_vector_env import _assert_same

ROAD = {"type": "Mix", "classes": ["A", "D"], "event_probability": 0.5, "fft_size": "fast"}
SHORT = {"duration_s": 0.3}
OPTIONS = {"action_scale": 0.333, "reward_normalization": "passive", "passive_cost_floor": 0.02}


def _wrapped(env_id, **kwargs):
    env = RoadDistribution(gym.make(env_id, **kwargs), road=ROAD, speed=[5.0, 30.0])
    return ActionScale(PassiveRelativeReward(env, min_cost=0.02), scale=0.333)


def _configured(env_id, make=gym.make, **kwargs):
    return make(env_id, road=ROAD, speed=[5.0, 30.0], **OPTIONS, **kwargs)


def _same(a, b, where):
    """:func:`_assert_same`, with the single env's road objects compared by value."""
    if isinstance(b, (tuple, dict, np.ndarray, float, int, bool, np.generic)):
        if isinstance(b, tuple) or isinstance(b, dict):
            assert type(a) is type(b) and len(a) == len(b), where
            keys = b if isinstance(b, dict) else range(len(b))
            for key in keys:
                _same(a[key], b[key], f"{where}[{key!r}]")
        else:
            _assert_same(a, b, where)
    else:
        assert a == b, where


def _play(env, actions, seed):
    """Every return of ``env`` over ``actions``, resetting after each episode's end."""
    out = [env.reset(seed=seed)]
    for a in actions:
        out.append(env.step(a))
        if out[-1][2] or out[-1][3]:
            out.append(env.reset())
    return out


def test_single_env_equals_the_wrappers_bit_for_bit(env_id):
    actions = np.random.default_rng(1).uniform(-2.0, 2.0, (200, 1)).astype(np.float32)
    got = _play(_configured(env_id, **SHORT), actions, 5)
    want = _play(_wrapped(env_id, **SHORT), actions, 5)
    assert sum(len(r) == 2 for r in want) > 5  # several episodes
    for j, (a, b) in enumerate(zip(got, want, strict=True)):
        _same(a, b, f"return {j}")


def test_failing_episodes_equal_the_wrappers(env_id):
    # an absurdly stiff bump stop with one RK4 step per period diverges on a big bump: the
    # passive car's cost then includes its failure step, the agent's failure is divided too
    params = gym.make(env_id).unwrapped.nominal_params.replace(bump_stop_stiffness=5e9)
    kwargs = {"params": params, "road": Bump(0.2, 0.5), "speed": (20.0, 30.0), "substeps": 1,
              "duration_s": 0.4}  # fmt: skip
    env = gym.make(env_id, **kwargs, reward_normalization="passive")
    ref = PassiveRelativeReward(gym.make(env_id, **kwargs))
    ones = np.ones((60, 1), np.float32)
    got, want = _play(env, ones, 2), _play(ref, ones, 2)
    assert any("failure" in r[-1] for r in want if len(r) == 5)
    for j, (a, b) in enumerate(zip(got, want, strict=True)):
        _same(a, b, f"return {j}")


@pytest.mark.parametrize("parallel", [False, True])
def test_vector_env_equals_wrapped_single_envs_bit_for_bit(env_id, parallel):
    n = 4
    vec = _configured(env_id, gym.make_vec, num_envs=n, parallel=parallel, **SHORT)
    sync = SyncVectorEnv([lambda: _wrapped(env_id, **SHORT) for _ in range(n)])
    _assert_same(vec.reset(seed=7), sync.reset(seed=7), "reset")
    rng, ends = np.random.default_rng(2), 0
    for t in range(80):
        actions = rng.uniform(-2.0, 2.0, (n, 1)).astype(np.float32)
        got, want = vec.step(actions), sync.step(actions)
        _assert_same(got, want, f"step {t}")
        ends += int(np.sum(want[2] | want[3]))
    assert ends >= 2 * n


def test_sb3_adapter_equals_dummy_vec_env_of_wrapped_envs(env_id):
    n = 3
    native = _configured(env_id, make_vec_env, n_envs=n, **SHORT)
    dummy = DummyVecEnv([lambda: _wrapped(env_id, **SHORT) for _ in range(n)])
    native.seed(11)
    dummy.seed(11)
    assert np.array_equal(native.reset(), dummy.reset())
    rng = np.random.default_rng(4)
    for t in range(70):
        actions = rng.uniform(-2.0, 2.0, (n, 1)).astype(np.float32)
        obs, rewards, dones, infos = native.step(actions)
        obs_d, rewards_d, dones_d, infos_d = dummy.step(actions)
        assert np.array_equal(obs, obs_d) and np.array_equal(rewards, rewards_d), t
        assert np.array_equal(dones, dones_d), t
        for i in np.flatnonzero(dones):
            want = infos_d[i]["terminal_observation"]
            assert np.array_equal(infos[i]["terminal_observation"], want)


def test_passive_kernel_equals_stepping_a_copy_with_zero_actions(env_id):
    env = gym.make(env_id, reward_normalization="passive", road=ROAD, randomize={"ms": (0.8, 1.2)})
    plain = gym.make(env_id, road=ROAD, randomize={"ms": (0.8, 1.2)})
    for seed in range(3):
        _, info = env.reset(seed=seed)
        plain.reset(seed=seed)
        assert info["passive_cost"] == max(passive_episode_cost(plain), 0.01)


def test_floor_and_divisor_in_info(env_id):
    env = gym.make(env_id, reward_normalization="passive", passive_cost_floor=500.0)
    _, info = env.reset(seed=0)
    assert info["passive_cost"] == 500.0
    _, reward, _, _, info = env.step(np.zeros(1, np.float32))
    raw = gym.make(env_id)
    raw.reset(seed=0)
    assert reward == raw.step(np.zeros(1, np.float32))[1] / 500.0 and info["passive_cost"] == 500.0


@pytest.mark.parametrize(
    "options, field",
    [
        ({"action_scale": 0.0}, "action_scale"),
        ({"action_scale": 1.5}, "action_scale"),
        ({"reward_normalization": "return"}, "reward_normalization"),
        ({"reward_normalization": "passive", "passive_cost_floor": 0.0}, "passive_cost_floor"),
        ({"passive_cost_floor": 0.5}, "passive_cost_floor"),  # would be ignored
    ],
)
def test_invalid_options_raise_naming_the_field(options, field):
    with pytest.raises(ValueError, match=field):
        EnvConfig("quarter_car", **options)


def test_defaults_leave_the_config_and_its_stored_form_unchanged():
    config = EnvConfig("mcpherson", env_version=1)
    data = config.to_dict()
    for key in OPTIONS:
        del data[key]  # a config stored before these options existed still loads, the same
    assert EnvConfig.from_dict(data) == config
