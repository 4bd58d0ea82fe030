"""The env's configuration as a value (envs.config): one place builds, checks and stores it."""

import copy
import dataclasses
import json
import pickle

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401
from macpherson_gym.actuator import ActuatorConfig
from macpherson_gym.envs.config import CONFIG_VERSION, EnvConfig
from macpherson_gym.models import mcpherson
from macpherson_gym.roads import ISO8608, Bump, Profile, Sum

IDS = {"quarter_car": "macpherson_gym/QuarterCar-v0", "mcpherson": "macpherson_gym/McPherson-v0"}
# options of every kind: specs that normalise, ranges, dicts of overrides
RICH = {
    "road": {"type": "Sum", "parts": [{"type": "ISO8608", "road_class": "B"},
                                      {"type": "Bump", "height": 0.05, "length": 1.0}]},
    "speed": [12, 18],
    "dt": 0.005,
    "actuator": {"force_limit_n": 2500, "delay_steps": 2},
    "reward_weights": {"handling": 20},
    "randomize": {"ms": (0.9, 1.2), "kt": [0.8, 1.0]},
    "preview": 3,
}  # fmt: skip


@pytest.mark.parametrize("model", list(IDS))
def test_equal_kwargs_give_equal_configs_in_the_single_and_the_vector_env(model):
    single = gym.make(IDS[model], **RICH).unwrapped.config
    vector = gym.make_vec(IDS[model], num_envs=2, **RICH).unwrapped.config
    direct = EnvConfig(model, **RICH)
    assert single == vector == direct and hash(single) == hash(vector) == hash(direct)
    assert single.speed == (12.0, 18.0) and single.actuator.force_limit_n == 2500.0
    assert single.road == Sum((ISO8608("B"), Bump(0.05, 1.0)))
    assert single.randomize == (("kt", (0.8, 1.0)), ("ms", (0.9, 1.2)))  # sorted: the draw order
    assert single != dataclasses.replace(single, preview=4)


@pytest.mark.parametrize("model", list(IDS))
def test_to_dict_is_json_and_round_trips(model):
    for options in ({}, RICH, {"road": Profile(np.linspace(0, 50, 11), np.zeros(11)), "speed": 5}):
        config = EnvConfig(model, **options)
        data = json.loads(json.dumps(config.to_dict(), allow_nan=False))  # strict JSON
        assert data["version"] == CONFIG_VERSION
        back = EnvConfig.from_dict(data)
        assert back == config and hash(back) == hash(config)


def test_a_config_rebuilds_its_env_bit_for_bit():
    config = gym.make(IDS["mcpherson"], **RICH).unwrapped.config
    rebuilt = EnvConfig.from_dict(json.loads(json.dumps(config.to_dict())))
    envs = [gym.make(IDS["mcpherson"], **RICH), gym.make(IDS["mcpherson"], config=rebuilt)]
    runs = []
    for env in envs:
        obs, _ = env.reset(seed=3)
        rows = [obs]
        for k in range(50):
            obs, reward, *_ = env.step(np.array([0.3 * np.sin(0.2 * k)], np.float32))
            rows.append(np.append(obs, reward))
        runs.append(np.concatenate(rows))
    np.testing.assert_array_equal(runs[0], runs[1])
    vec = gym.make_vec(IDS["mcpherson"], num_envs=2, config=rebuilt)
    assert vec.unwrapped.config is rebuilt


def test_from_dict_refuses_what_to_dict_does_not_write():
    data = EnvConfig("quarter_car").to_dict()
    for change, word in (
        ({"version": 2}, "version"),
        ({"extra": 1}, "extra"),
        ({"model": "tricycle"}, "model"),
        ({"params": {"ms": -1.0}}, "ms"),
        ({"params": {"not_a_field": 1.0}}, "not_a_field"),
        ({"actuator": {"force_limit_n": 0.0}}, "force_limit_n"),
        ({"road": {"type": "Bump", "height": "0.05", "length": 1.0}}, "height"),
        ({"speed": [30, 10]}, "reversed"),
    ):
        with pytest.raises(ValueError, match=word):
            EnvConfig.from_dict({**data, **change})
    missing = dict(data)
    del missing["road"]
    with pytest.raises(ValueError, match="road"):
        EnvConfig.from_dict(missing)


def test_config_is_frozen_and_survives_copies():
    config = EnvConfig("mcpherson", **RICH)
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.preview = 2  # type: ignore[misc]
    assert config.observation_names  # a cached value in the instance
    for other in (copy.deepcopy(config), pickle.loads(pickle.dumps(config))):
        assert other == config and other.observation_names == config.observation_names
    assert dataclasses.replace(config, preview=5).observation_names[-1] == "preview_5"
    with pytest.raises(ValueError, match="preview"):
        dataclasses.replace(config, preview=-1)  # replace checks again


def test_env_refuses_a_config_of_another_model_or_with_options():
    config = EnvConfig("quarter_car")
    with pytest.raises(ValueError, match="config.model must be 'mcpherson'"):
        gym.make(IDS["mcpherson"], config=config)
    with pytest.raises(ValueError, match="not both"):
        gym.make(IDS["quarter_car"], config=config, dt=0.02)
    with pytest.raises(ValueError, match="EnvConfig"):
        gym.make(IDS["quarter_car"], config={"model": "quarter_car"})
    with pytest.raises(ValueError, match="unknown env option"):
        gym.make(IDS["quarter_car"], nonsense=1)


def test_params_must_be_scalars_and_preset_or_params():
    params = mcpherson.preset("ride").replace(ms=np.array([400.0, 500.0]))
    with pytest.raises(ValueError, match="params.ms must be a number"):
        EnvConfig("mcpherson", params=params)
    with pytest.raises(ValueError, match="either preset or params"):
        EnvConfig("mcpherson", preset="ride", params=mcpherson.preset("ride"))
    assert EnvConfig("mcpherson", preset="hurel2013").params == mcpherson.preset("hurel2013")
    assert EnvConfig("mcpherson", actuator=ActuatorConfig()) == EnvConfig("mcpherson")


def test_the_vector_env_refuses_what_it_would_ignore():
    with pytest.raises(ValueError, match="render"):
        gym.make_vec(IDS["quarter_car"], num_envs=2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="info_loads"):
        gym.make_vec(IDS["mcpherson"], num_envs=2, info_loads=True)
