"""Roads from plain data: every road type round-trips, bad specs name the field."""

import json

import numpy as np
import pytest

from macpherson_gym import roads
from macpherson_gym.road_spec import ROAD_TYPES, road_from_spec, road_to_spec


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


#: one road of every type, with fields away from their defaults (and some at them)
EVERY_ROAD = {
    "ISO8608": roads.ISO8608("D", n_min=0.02, n_max=5.0, max_frequency_hz=30.0, length_m=500.0),
    "Bump": roads.Bump(0.07, 0.4, 12.5),
    "Pothole": roads.Pothole(depth=0.03),
    "Step": roads.Step(-0.04, 2.0, 0.2),
    "Hump": roads.Hump(0.09, 3.2, 7.0),
    "Sine": roads.Sine(0.02, 3.5),
    "Chirp": roads.Chirp(0.01, 1.0, 15.0, 4.0),
    "Profile": roads.Profile(np.array([-1.0, 0.0, 2.5]), np.array([0.0, 0.1 / 3, -0.0])),
    "Flat": roads.Flat(),
    "Mix": roads.Mix(("A", "D"), 0.5, (0.01, 0.1), (0.3, 1.0)),
    "Sum": roads.Sum((
        roads.ISO8608("B"), roads.Mix(), roads.Profile([0.0, 1e-3, 3.0], [0.0, 1e-9, 0.25])
    )),
}  # fmt: skip


@pytest.mark.parametrize("kind", ROAD_TYPES)
def test_road_to_spec_is_the_inverse_of_road_from_spec(kind):
    road = EVERY_ROAD[kind]
    spec = road_to_spec(road)
    text = json.dumps(spec, allow_nan=False)  # strict JSON: no Infinity, no NaN
    back = road_from_spec(json.loads(text))
    assert back == road and hash(back) == hash(road) and repr(back) == repr(road)
    assert road_to_spec(back) == spec and spec["type"] == kind


def test_road_to_spec_leaves_out_defaults():
    assert road_to_spec(roads.Flat()) == {"type": "Flat"}
    assert road_to_spec(roads.Bump(length=2.0)) == {"type": "Bump", "length": 2.0}
    assert type(road_to_spec(roads.Bump(start_m=np.float32(2.5)))["start_m"]) is float
    assert road_to_spec(roads.Profile([0, 1], [0, 0])) == {
        "type": "Profile", "x": [0.0, 1.0], "z": [0.0, 0.0]
    }  # fmt: skip
    with pytest.raises(ValueError, match="Bump.length_m"):
        road_to_spec(roads.Bump(length_m=-np.inf))
    with pytest.raises(ValueError, match="must be one of"):
        road_to_spec("ISO-C")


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
