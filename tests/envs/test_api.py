"""Gymnasium/SB3 conventions, determinism, bad input and bookkeeping of both envs."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from macpherson_gym.roads import ISO8608, Bump, Flat, Profile, Step
from tests.conftest import make, rollout


def test_gymnasium_check_env(env_id):
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


def test_sb3_check_env(env_id):
    sb3_env_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    sb3_env_checker.check_env(gym.make(env_id), warn=True)


def test_module_prefixed_id_works(env_id):
    env = gym.make(f"macpherson_gym:{env_id}")
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)


def test_same_seed_same_rollout_bit_for_bit(env_id):
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, size=(300, 1)).astype(np.float32)
    a = rollout(make(env_id), 123, actions)
    b = rollout(make(env_id), 123, actions)
    c = rollout(make(env_id), 124, actions)
    for (oa, ra, ia), (ob, rb, ib) in zip(a, b, strict=False):
        assert oa.tobytes() == ob.tobytes() and ra == rb
        assert ia["body_acc_mps2"] == ib["body_acc_mps2"]
    assert any(oa.tobytes() != oc.tobytes() for (oa, _, _), (oc, _, _) in zip(a, c, strict=False))


def test_reward_is_sum_of_terms_and_terms_are_reported(env_id):
    env = make(env_id)
    env.reset(seed=3)
    for a in np.linspace(-1, 1, 50):
        _, r, _, _, info = env.step(np.array([a], np.float32))
        terms = info["reward_terms"]
        assert set(terms) >= {"comfort", "handling", "travel", "effort", "bump_stop"}
        assert r == pytest.approx(sum(terms.values()), rel=1e-12, abs=1e-15)
        assert all(v <= 0.0 for v in terms.values())
        assert terms["effort"] == pytest.approx(-env.unwrapped.weights.effort * a**2)


def test_info_keys(env_id):
    env = make(env_id)
    _, info = env.reset(seed=0)
    keys = {"body_disp_m", "body_acc_mps2", "wheel_disp_m", "suspension_travel_m", "tyre_force_n",
            "dynamic_tyre_load_n", "actuator_force_n", "road_height_m"}
    assert keys <= set(info)
    _, _, _, _, info = env.step(np.zeros(1, np.float32))
    assert keys | {"reward_terms"} <= set(info)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises(env_id, bad):
    env = make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([bad], np.float32))


def test_wrong_action_shape_raises(env_id):
    env = make(env_id)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros(2))


def test_out_of_range_action_is_clipped(env_id):
    env_a, env_b = make(env_id, road=Flat(), speed=20.0), make(env_id, road=Flat(), speed=20.0)
    env_a.reset(seed=0), env_b.reset(seed=0)
    for _ in range(20):
        oa, ra, *_, ia = env_a.step(np.array([7.5]))
        ob, rb, *_, ib = env_b.step(np.array([1.0]))
    assert np.array_equal(oa, ob) and ra == rb
    assert ia["reward_terms"]["effort"] == -env_a.unwrapped.weights.effort


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"bogus_option": 1}, "bogus_option"),
        ({"dt": -0.01}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"speed": -3.0}, "speed"),
        ({"preview": -1}, "preview"),
        ({"observation": "pixels"}, "observation"),
        ({"actuator": {"force_limit_n": -5.0}}, "force_limit_n"),
        ({"actuator": {"time_constant": 0.01}}, "time_constant"),
        ({"actuator": "magic"}, "actuator"),
        ({"reward_weights": {"comfort": -1.0}}, "comfort"),
        ({"reward_weights": {"comfrt": 1.0}}, "comfrt"),
        ({"randomize": {"mass": (0.9, 1.1)}}, "mass"),
        ({"randomize": {"ms": (1.2, 1.1)}}, "ms"),
        ({"preset": "nope"}, "preset"),
        ({"road": "bumpy"}, "road"),
        ({"duration_s": 0.0}, "duration_s"),
    ],
)
def test_bad_config_raises_naming_the_field(env_id, kwargs, field):
    with pytest.raises(ValueError, match=field):
        make(env_id, **kwargs)


def test_bad_reset_options_raise(env_id):
    env = make(env_id)
    with pytest.raises(ValueError, match="roadd"):
        env.reset(seed=0, options={"roadd": Flat()})
    with pytest.raises(ValueError, match="speed"):
        env.reset(seed=0, options={"speed": 0.0})


def test_reset_options_override_for_one_episode(env_id):
    env = make(env_id, speed=(10.0, 30.0))
    _, info = env.reset(seed=0, options={"road": Bump(0.05, 1.0), "speed": 12.0})
    assert info["speed_mps"] == 12.0 and isinstance(info["road"], Bump)
    _, info = env.reset(seed=0)
    assert info["speed_mps"] != 12.0 and not isinstance(info["road"], Bump)


def test_episode_length_and_truncation(env_id):
    env = make(env_id, duration_s=0.5)
    env.reset(seed=0)
    for k in range(50):
        _, _, term, trunc, _ = env.step(np.zeros(1))
        assert not term and trunc == (k == 49)


def test_finite_profile_truncates_at_its_end(env_id):
    env = make(env_id, road=Profile(np.array([0.0, 10.0]), np.zeros(2)), speed=10.0)
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        if env.step(np.zeros(1))[3]:
            break
    assert steps == 100


def test_get_set_state_replays_exactly(env_id):
    env = make(env_id, road=ISO8608("C"), speed=20.0)
    env.reset(seed=7)
    for _ in range(30):
        env.step(np.array([0.3]))
    state = env.unwrapped.get_state()
    first = [env.step(np.array([-0.5]))[0] for _ in range(10)]
    env.unwrapped.set_state(state)
    second = [env.step(np.array([-0.5]))[0] for _ in range(10)]
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=False))
    with pytest.raises(ValueError, match="x"):
        env.unwrapped.set_state({**state, "x": np.full_like(state["x"], np.nan)})


def test_preview_observation_holds_road_ahead(env_id):
    road = Step(height=0.05, start_m=2.0, rise_m=0.2)
    env = make(env_id, road=road, speed=10.0, preview=30)
    obs, _ = env.reset(seed=0)
    preview = obs[-30:] * 0.05
    x_ahead = 10.0 * 0.01 * np.arange(1, 31)
    expected, _ = road.realize(x_ahead, 10.0, np.random.default_rng(), 0.0)
    np.testing.assert_allclose(preview, expected, atol=1e-6)


def test_delay_buffer_is_observed_and_delays_the_force(env_id):
    env = make(env_id, road=Flat(), actuator={"delay_steps": 3, "time_constant_s": 0.0})
    obs, _ = env.reset(seed=0)
    assert obs.shape == (env.observation_space.shape[0],)
    forces = []
    for a in [0.5, 0.0, 0.0, 0.0, 0.0]:
        obs, *_, info = env.step(np.array([a]))
        forces.append(info["actuator_force_n"])
    assert forces == [0.0, 0.0, 0.0, 1500.0, 0.0]


def test_semi_active_force_only_dissipates(env_id):
    env = make(env_id, road=ISO8608("C"), speed=20.0, actuator="semi_active")
    env.reset(seed=2)
    model, p = env.unwrapped.model, env.unwrapped.params
    for a in np.sin(np.arange(300) * 0.37):
        env.step(np.array([a]))
        x = env.unwrapped.get_state()["x"]
        force = env.unwrapped.outputs(x, env.unwrapped.get_state()["step"])["actuator_force_n"]
        assert force * model.strut_rate(x[:-1], p) <= 1e-12


def test_diverging_simulation_terminates_with_failure(env_id):
    # an absurdly stiff bump stop with one RK4 step per period makes the integration unstable
    env = make(env_id, road=Bump(0.2, 0.5), speed=30.0, substeps=1)
    params = env.unwrapped.nominal_params.replace(bump_stop_stiffness=5e9)
    env = make(env_id, params=params, road=Bump(0.2, 0.5), speed=30.0, substeps=1)
    obs, _ = env.reset(seed=0)
    for _ in range(200):
        obs, r, term, trunc, info = env.step(np.ones(1))
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        if term:
            break
    assert term and info["failure"]
    assert r == -env.unwrapped.weights.failure
    with pytest.raises(RuntimeError):
        env.step(np.zeros(1))


def test_randomize_draws_parameters_per_episode(env_id):
    env = make(env_id, randomize={"ms": (0.8, 1.2)})
    ms = set()
    for seed in range(3):
        env.reset(seed=seed)
        ms.add(env.unwrapped.params.ms)
    nominal = env.unwrapped.nominal_params.ms
    assert len(ms) == 3 and all(0.8 * nominal <= m <= 1.2 * nominal for m in ms)


def test_zero_action_on_flat_road_stays_at_equilibrium(env_id):
    env = make(env_id, road=Flat())
    obs, _ = env.reset(seed=0)
    for _ in range(100):
        obs, r, *_ = env.step(np.zeros(1))
    np.testing.assert_allclose(obs, 0.0, atol=1e-9)
    assert r == pytest.approx(0.0, abs=1e-12)


def test_render_rgb_array_draws_the_mechanism(env_id):
    env = make(env_id, render_mode="rgb_array", road=Bump(0.05, 1.0, start_m=0.2), speed=5.0)
    env.reset(seed=0)
    first = env.render()
    for _ in range(10):
        env.step(np.zeros(1))
    later = env.render()
    assert first.shape == later.shape and first.dtype == np.uint8 and first.shape[2] == 3
    assert not np.array_equal(first, later)  # the drawing follows the state
    with pytest.raises(ValueError, match="render_mode"):
        make(env_id, render_mode="pixels")


def test_info_loads_only_when_asked():
    from macpherson_gym.models.mcpherson_loads import LOAD_NAMES, component_loads

    env = make("macpherson_gym/McPherson-v0", info_loads=True, road=Flat())
    env.reset(seed=0)
    info = env.step(np.zeros(1))[4]
    p = env.unwrapped.params
    static = component_loads(np.zeros(4), 0.0, 0.0, 0.0, p)
    for name in LOAD_NAMES:
        assert info[name] == pytest.approx(float(static[name]), rel=1e-6, abs=1e-6)
    plain = make("macpherson_gym/McPherson-v0", road=Flat())
    plain.reset(seed=0)
    assert not set(LOAD_NAMES) & set(plain.step(np.zeros(1))[4])
    with pytest.raises(ValueError, match="info_loads"):
        make("macpherson_gym/QuarterCar-v0", info_loads=True)
