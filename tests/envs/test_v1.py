"""The v1 envs (macpherson_gym.versions): their defaults, the tyre load as the tyre carries it,
the contact-loss term, and v0 left as it was."""

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401
from macpherson_gym.envs.config import EnvConfig
from macpherson_gym.roads import Bump, Flat, Mix
from macpherson_gym.versions import ENV_IDS, TRACK_OPTIONS, track_id

MODELS = {"QuarterCar": "quarter_car", "McPherson": "mcpherson"}


@pytest.mark.parametrize("model", list(MODELS))
def test_every_registered_id_builds_and_passes_gymnasiums_checker(model):
    from gymnasium.utils.env_checker import check_env

    for track in TRACK_OPTIONS:
        env = gym.make(track_id(model, track))
        assert env.unwrapped.config.env_version == 1
        check_env(env.unwrapped, skip_render_check=True)
    assert f"macpherson_gym/{model}-v0" in ENV_IDS


@pytest.mark.parametrize("model", list(MODELS))
def test_v1_defaults(model):
    config = gym.make(f"macpherson_gym/{model}-v1").unwrapped.config
    assert config.tyre_load == "contact" and config.road.fft_size == "fast"
    assert config.road.classes == ("A", "B", "C", "D") and len(config.road.event_kinds) == 5
    w = config.reward_weights
    assert w.contact_loss == w.handling > 0.0
    # an override applies on top of the version's weights, not of v0's
    tweaked = gym.make(f"macpherson_gym/{model}-v1", reward_weights={"travel": 1.0})
    assert tweaked.unwrapped.config.reward_weights.contact_loss == w.contact_loss
    v0 = EnvConfig(MODELS[model])
    assert v0.tyre_load == "spring" and v0.reward_weights.contact_loss == 0.0
    assert v0.road == Mix()
    for bad in (2, True, 1.0, "1"):
        with pytest.raises(ValueError, match="env_version"):
            EnvConfig(MODELS[model], env_version=bad)


def _airborne_run(env_id, **options):
    """A 10 cm, 0.4 m bump at 20 m/s throws the wheel off the road."""
    env = gym.make(env_id, road=Bump(0.10, 0.4, 1.0), speed=20.0, duration_s=0.6, **options)
    env.reset(seed=0)
    rows = []
    for _ in range(59):
        _, reward, _, _, info = env.step(np.zeros(1, np.float32))
        rows.append((info["tyre_force_n"], info["dynamic_tyre_load_n"], info["tyre_airborne"],
                     -info["reward_terms"]["contact_loss"], -info["reward_terms"]["handling"],
                     reward))  # fmt: skip
    return env.unwrapped, np.array(rows)


@pytest.mark.parametrize("model", list(MODELS))
def test_an_airborne_tyre_carries_no_load_and_pays_contact_loss(model):
    u, rows = _airborne_run(f"macpherson_gym/{model}-v1")
    force, load, airborne, contact, handling, _ = rows.T
    static = float(u.params.static_tyre_load_n)
    w = u.config.reward_weights
    assert np.any(force == 0.0)  # the wheel leaves the road
    np.testing.assert_array_equal(airborne, (force <= 0.0).astype(float))
    # the load is the force the tyre carries, minus the static load: >= -static, -static in air
    np.testing.assert_allclose(load, force - static, rtol=0, atol=1e-9 * static)
    assert np.all(load >= -static) and np.all(load[force == 0.0] == -static)
    np.testing.assert_array_equal(contact, w.contact_loss * airborne)
    np.testing.assert_allclose(handling, w.handling * (load / static) ** 2, rtol=1e-15)
    # v0 on the same road: the spring's change, which goes below -static in the air
    u0, rows0 = _airborne_run(f"macpherson_gym/{model}-v0")
    force0, load0, airborne0, contact0 = rows0.T[:4]
    np.testing.assert_array_equal(force0, force)  # the same motion (passive, same road)
    assert np.min(load0) < -static and np.all(contact0 == 0.0)
    np.testing.assert_array_equal(airborne0, airborne)


def _one_step_load(model, tyre_load, amplitude):
    """The simulated and the linear model's dynamic tyre load one step after a displaced start
    (body up, wheel or arm down, both moving; flat road, ideal actuator)."""
    env = gym.make(f"macpherson_gym/{model}-v0", road=Flat(), tyre_load=tyre_load,
                   actuator={"time_constant_s": 0.0})  # fmt: skip
    u = env.unwrapped
    env.reset(seed=0)
    lm = u.linear_model()
    x = u.get_state()["x"]  # the discrete state: the model's and the force (flat road)
    n_q = u.model.N_STATE // 2
    x[:n_q] += amplitude * np.array([0.002, -0.004])
    x[n_q : 2 * n_q] += amplitude * np.array([0.05, -0.1])
    u.set_state({"x": x, "delay_buffer": np.zeros(0), "step": 0})
    info = env.step(np.array([0.2 * amplitude], np.float32))[4]
    c, d_u, _ = lm.outputs["dynamic_tyre_load_n"]
    predicted = c @ (lm.ad @ x + lm.bd[:, 0] * 0.2 * amplitude) + d_u[0] * 0.2 * amplitude
    return info["dynamic_tyre_load_n"], predicted


@pytest.mark.parametrize("model", list(MODELS))
def test_the_linear_handling_row_is_the_tyre_forces_linear_part(model):
    """In contact the tyre force is kt x + ct dx/dt (x its deflection change): the contact
    version's linear row predicts the simulated load to first order, i.e. the residual is of
    second order in the amplitude (it quarters when the amplitude halves; the linear quarter
    car's is RK4's error alone, linear and far below), and it is not the spring version's row (whose
    prediction misses the damper's ct dx/dt)."""
    loads = {}
    for tyre_load in ("spring", "contact"):
        (sim1, lin1), (sim2, lin2) = (_one_step_load(model, tyre_load, a) for a in (1.0, 0.5))
        r1, r2 = abs(sim1 - lin1), abs(sim2 - lin2)
        # RK4's error is linear in the amplitude (ratio 2) and tiny; a model's nonlinearity
        # (the McPherson linkage) is of second order (ratio 4)
        rk4_only = 1.9 <= r1 / r2 <= 2.1 and r1 < 1e-5 * abs(sim1)
        assert rk4_only or 3.0 <= r1 / r2 <= 5.0, (tyre_load, r1, r2)
        assert r1 < 1e-2 * abs(sim1)
        loads[tyre_load] = (sim1, lin1, r1)
    (sim_s, lin_s, r_s), (sim_c, lin_c, r_c) = loads["spring"], loads["contact"]
    assert abs((sim_c - sim_s) - (lin_c - lin_s)) <= 2 * (r_s + r_c)  # the damper part agrees
    ct = gym.make(f"macpherson_gym/{model}-v0").unwrapped.params.ct
    if ct > 0.0:  # the McPherson tyre's damping (the quarter car's "swift" tyre has none)
        assert abs(sim_c - sim_s) > 5 * (r_s + r_c)  # and is well above the residuals here
