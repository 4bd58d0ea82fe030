"""train.envs: the wrappers of a hyperparameter file as env options for the native vector env."""

import gymnasium as gym
import pytest

from macpherson_gym.wrappers import ActionScale, PassiveRelativeReward, RoadDistribution
from train.envs import native_options

ROAD = {"type": "ISO8608", "road_class": "D"}


def test_each_wrapper_becomes_its_env_options():
    wrappers = [(RoadDistribution, {"road": ROAD, "speed": [5.0, 30.0]}),
                (PassiveRelativeReward, {}), (ActionScale, {"scale": 0.5})]  # fmt: skip
    assert native_options(wrappers) == {
        "road": ROAD,
        "speed": [5.0, 30.0],
        "reward_normalization": "passive",
        "passive_cost_floor": 0.01,
        "action_scale": 0.5,
    }
    floor = native_options([(PassiveRelativeReward, {"min_cost": 0.2})])
    assert floor["passive_cost_floor"] == 0.2
    assert native_options([(RoadDistribution, {"speed": 10.0})]) == {"speed": 10.0}


def test_a_wrapper_without_env_options_is_refused():
    with pytest.raises(ValueError, match="ClipAction has none"):
        native_options([(gym.wrappers.ClipAction, {})])
