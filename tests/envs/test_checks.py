"""Everything checkable is checked at construction, with a ValueError naming the field."""

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401  (registers the envs)
from macpherson_gym.roads import ISO8608, Bump, Pothole, Step
from macpherson_gym.wrappers import RoadDistribution

QC, MP = "macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"


@pytest.mark.parametrize(
    ("env_id", "options", "match"),
    [
        # ranges that could draw invalid parameters, caught from the corners of their box
        (MP, {"randomize": {"travel_limit_m": (1.0, 1.7)}}, r"travel_limit_m.*1\.7"),
        (QC, {"randomize": {"ms": (0.5,)}}, r"randomize\['ms'\].*\(low, high\)"),
        (QC, {"road": {"type": "Mix", "event_height_m": [0.05, 2.0]}}, "event_height_m"),
        (QC, {"road": {"type": "Mix", "event_length_m": [1.0, 500.0]}}, "event_length_m"),
        # wrong types: numbers must be numbers
        (QC, {"reward_weights": {"failure": "100"}}, "failure must be a real number"),
        (QC, {"speed": True}, "speed must be a real number"),
        (QC, {"speed": "20"}, "speed must be a speed"),
        (QC, {"speed": (10, 20, 30)}, "speed must be a speed"),
        (QC, {"dt": 1 + 1j}, "dt must be a real number"),
        # a reversed range says so
        (QC, {"speed": (30, 10)}, "speed range is reversed"),
        # sizes: a road grid or FFT beyond the caps, before anything is allocated
        (QC, {"dt": 1e-9}, "road grid of 80000000001 points"),
        (QC, {"road": ISO8608("C", n_min=1e-7)}, "n_min = 1e-07.*FFT"),
        # options that would be ignored
        (QC, {"sensor_noise": 0.1}, "sensor_noise needs observation='sensors'"),
    ],
)
def test_bad_options_raise_at_construction(env_id, options, match):
    with pytest.raises(ValueError, match=match):
        gym.make(env_id, **options)


def test_randomize_ranges_that_stay_valid_are_accepted_and_draw_within_them():
    env = gym.make(MP, randomize={"travel_limit_m": (0.5, 1.2), "ms": (0.9, 1.1)})
    nominal = env.unwrapped.nominal_params
    for seed in range(5):
        env.reset(seed=seed)
        assert 0.9 * nominal.ms <= env.unwrapped.params.ms <= 1.1 * nominal.ms


def test_the_vector_env_refuses_what_it_would_ignore_and_oversized_batches():
    with pytest.raises(ValueError, match="info_loads is available in the single env only"):
        gym.make_vec(MP, num_envs=2, info_loads=True)
    with pytest.raises(ValueError, match=r"num_envs = 200000 .* GiB"):
        gym.make_vec(QC, num_envs=200_000, duration_s=100.0)


def test_road_events_take_numbers_only():
    for make in (lambda: Bump(height="0.05"), lambda: Pothole(0.05, length=None),
                 lambda: Step(height=True)):  # fmt: skip
        with pytest.raises(ValueError, match="must be a real number"):
            make()


def test_road_distribution_checks_its_ranges_when_made():
    env = gym.make(QC)
    with pytest.raises(ValueError, match="speed range is reversed"):
        RoadDistribution(env, speed=(30, 5))
    with pytest.raises(ValueError, match="event_height_m"):
        RoadDistribution(env, road={"type": "Mix", "event_height_m": [0.1, 3.0]})


@pytest.mark.parametrize(
    "action",
    [np.array([1 + 2j]), "0.5", np.array(["0.5"]), np.array([object()]), np.array([True]), None],
    ids=["complex", "str", "str-array", "object", "bool", "none"],
)
def test_actions_must_be_real_numbers(action):
    env = gym.make(QC)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be a real number"):
        env.step(action)
    venv = gym.make_vec(QC, num_envs=2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions must be real numbers"):
        venv.step(np.array([action, action]) if not isinstance(action, np.ndarray) else
                  np.repeat(action, 2)[:, None])  # fmt: skip


def test_real_actions_of_any_numeric_type_still_step():
    env = gym.make(QC)
    env.reset(seed=0)
    for action in (np.array([0.5], np.float32), np.array([1]), 0.25, 1, [0.1], np.float64(0.3)):
        env.step(action)
