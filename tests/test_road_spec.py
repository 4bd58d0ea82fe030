"""Roads from plain data: every road type round-trips, bad specs name the field."""

import json

import numpy as np
import pytest

from macpherson_gym import roads
from macpherson_gym.road_spec import ROAD_TYPES, road_from_spec


def test_specs_build_the_same_roads_as_the_classes():
    spec = json.loads(json.dumps({
        "type": "Sum",
        "parts": [
            {"type": "Mix", "classes": ["A", "D"], "event_height_m": [0.02, 0.1]},
            {"type": "Bump", "height": 0.05, "length": 1.0, "start_m": 3.0},
            {"type": "Profile", "x": [0.0, 1.0, 2.0], "z": [0.0, 0.01, 0.0]},
        ],
    }))  # fmt: skip
    road = road_from_spec(spec)
    assert road.parts[0] == roads.Mix(classes=("A", "D"), event_height_m=(0.02, 0.1))
    assert road.parts[1] == roads.Bump(0.05, 1.0, start_m=3.0)
    x = np.linspace(0.0, 2.0, 9)
    z, _ = road.parts[2].realize(x, 10.0, np.random.default_rng(0), 0.005)
    assert z.max() == pytest.approx(0.01)
    assert set(ROAD_TYPES) <= set(roads.__all__)


def test_a_road_passes_through():
    road = roads.ISO8608("C")
    assert road_from_spec(road) is road


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"type": "Hill"}, r"road\['type'\] must be one of"),
        ({"type": "Bump", "height": 0.05, "lenght": 1.0}, "no field 'lenght'"),
        ({"type": "Mix", "event_probability": 2.0}, "event_probability"),
        ({"type": "Sum", "parts": {"type": "Flat"}}, "list of road specs"),
        ({"type": "Sum", "parts": [{"type": "Flat"}, "bumpy"]}, r"road\['parts'\]\[1\]"),
        ({"type": "Profile", "x": [0.0, 1.0]}, "Profile"),
        ("ISO-C", "a spec dict"),
    ],
)
def test_bad_specs_raise_value_error_naming_the_field(spec, match):
    with pytest.raises(ValueError, match=match):
        road_from_spec(spec)


def test_envs_accept_specs_in_make_and_reset():
    import gymnasium as gym

    import macpherson_gym  # noqa: F401

    spec = {"type": "Sum", "parts": [{"type": "ISO8608", "road_class": "B"}]}
    env = gym.make("macpherson_gym/QuarterCar-v0", road=spec)
    a = env.reset(seed=4)[0]
    ref = gym.make("macpherson_gym/QuarterCar-v0", road=roads.Sum((roads.ISO8608("B"),)))
    assert np.array_equal(a, ref.reset(seed=4)[0])
    _, info = env.reset(seed=1, options={"road": {"type": "Flat"}})
    assert info["road"] == roads.Flat()
    with pytest.raises(ValueError, match=r"options\['road'\]\['type'\]"):
        env.reset(options={"road": {"type": "Hill"}})
