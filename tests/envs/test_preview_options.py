"""The preview's opt-in options: ``preview_signal`` (heights or segment velocities) and
``preview_spacing`` (control steps between preview points), checked against the road itself."""

import gymnasium as gym
import numpy as np
import pytest

from macpherson_gym.envs.config import EnvConfig
from macpherson_gym.roads import ISO8608, Profile, Step

QC, MP = "macpherson_gym/QuarterCar-v1", "macpherson_gym/McPherson-v1"
ROAD = Step(height=0.05, start_m=1.5, rise_m=0.6)  # a smooth ramp: every preview entry moves
SPEED, DT = 10.0, 0.01


def _heights(x_m):
    return ROAD.realize(np.asarray(x_m, dtype=float), SPEED, np.random.default_rng(), 0.0)[0]


@pytest.mark.parametrize("env_id", [QC, MP])
@pytest.mark.parametrize("spacing", [1, 3])
def test_preview_heights_at_the_spacing(env_id, spacing):
    env = gym.make(env_id, road=ROAD, speed=SPEED, preview=8, preview_spacing=spacing)
    names = env.unwrapped.observation_names[-8:]
    assert names == tuple(f"preview_{k * spacing}" for k in range(1, 9))
    obs, _ = env.reset(seed=0)
    for step in range(40):  # the tyre at x = v dt step; entry k: x + k s v dt
        x = SPEED * DT * step
        ahead = x + SPEED * DT * spacing * np.arange(1, 9)
        expected = (_heights(ahead) - _heights([x])) / 0.05
        np.testing.assert_allclose(obs[-8:], expected, atol=2e-5)
        obs, *_ = env.step(np.zeros(1, np.float32))


@pytest.mark.parametrize("env_id", [QC, MP])
@pytest.mark.parametrize("spacing", [1, 2])
def test_preview_velocities_are_segment_means(env_id, spacing):
    env = gym.make(
        env_id, road=ROAD, speed=SPEED, preview=6, preview_spacing=spacing,
        preview_signal="velocity",
    )  # fmt: skip
    names = env.unwrapped.observation_names[-6:]
    assert names == tuple(
        f"preview_velocity_{(k - 1) * spacing}_{k * spacing}" for k in range(1, 7)
    )
    obs, _ = env.reset(seed=0)
    for step in range(40):
        x = SPEED * DT * (step + spacing * np.arange(0, 7))  # the segments' ends
        expected = np.diff(_heights(x)) / (spacing * DT) / 1.0  # [m/s] over 1 m/s
        np.testing.assert_allclose(obs[-6:], expected, atol=1e-5)
        obs, *_ = env.step(np.zeros(1, np.float32))


def test_defaults_unchanged_and_config_round_trip():
    config = EnvConfig("quarter_car", preview=4, env_version=1)
    assert (config.preview_signal, config.preview_spacing, config.preview_steps) == ("height", 1, 4)
    assert config.observation_names[-1] == "preview_4"
    changed = EnvConfig("quarter_car", preview=4, preview_signal="velocity", preview_spacing=5)
    assert changed.preview_steps == 20
    assert EnvConfig.from_dict(changed.to_dict()) == changed
    old = config.to_dict()  # a config stored before the options existed still loads
    del old["preview_signal"], old["preview_spacing"]
    assert EnvConfig.from_dict(old) == config


@pytest.mark.parametrize(
    "options, match",
    [
        ({"preview": 3, "preview_signal": "slope"}, "preview_signal"),
        ({"preview": 3, "preview_spacing": 0}, "preview_spacing"),
        ({"preview": 3, "preview_spacing": 1.5}, "preview_spacing"),
        ({"preview": 3, "preview_spacing": True}, "preview_spacing"),
        ({"preview_spacing": 2}, "preview=K"),  # would be ignored
        ({"preview_signal": "velocity"}, "preview=K"),
    ],
)
def test_bad_preview_options_raise(options, match):
    with pytest.raises(ValueError, match=match):
        EnvConfig("quarter_car", **options)


def test_road_grid_covers_the_horizon_and_a_finite_road_truncates_before_it():
    # 10 m of road at 10 m/s: 100 control steps of road, less the horizon of 4 x 5 steps
    road = Profile(np.array([0.0, 5.0, 10.0]), np.array([0.0, 0.03, 0.0]))
    env = gym.make(QC, road=road, speed=SPEED, preview=4, preview_spacing=5)
    obs, _ = env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        obs, _, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
        assert not terminated and np.all(np.isfinite(obs))
        steps += 1
    assert steps == 100 - 20
    # the last observation's farthest point is the road's end: height 0 less the tyre's
    x_end = SPEED * DT * steps
    assert obs[-1] == pytest.approx((0.0 - np.interp(x_end, road.x, road.z)) / 0.05, abs=1e-5)


def test_vector_env_equals_single_envs_with_the_options():
    kwargs = {"road": ISO8608("C"), "duration_s": 0.2, "preview": 5, "preview_spacing": 3,
              "preview_signal": "velocity"}  # fmt: skip
    venv = gym.make_vec(MP, num_envs=3, **kwargs)
    singles = [gym.make(MP, **kwargs) for _ in range(3)]
    obs, _ = venv.reset(seed=[1, 2, 3])
    ref = np.stack([env.reset(seed=s)[0] for env, s in zip(singles, [1, 2, 3], strict=True)])
    np.testing.assert_array_equal(obs, ref)
    for k in range(19):  # the episode (20 steps) but its last
        action = np.full((3, 1), 0.2 * np.sin(0.3 * k), np.float32)
        obs, *_ = venv.step(action)
        ref = [env.step(a)[0] for env, a in zip(singles, action, strict=True)]
        np.testing.assert_array_equal(obs, np.stack(ref))
