"""The published linear model against the simulation it describes."""

import numpy as np
import pytest

from macpherson_gym.roads import Profile
from tests.conftest import make

RAMP = Profile(np.array([0.0, 2000.0]), np.array([0.0, 20.0]))  # constant slope: ZOH is exact
ACTUATORS = [{}, {"time_constant_s": 0.0}, {"delay_steps": 2}]


def _discrete_state(env):
    u = env.unwrapped
    st = u.get_state()
    x = st["x"].copy()
    n_q = u.model.VERTICAL_SHIFT.size
    x[:n_q] -= u.model.VERTICAL_SHIFT * u._outputs(st["x"], st["step"])["road_height_m"]
    return np.concatenate([x, st["delay_buffer"]])


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_discrete_model_predicts_the_step_and_the_observation(env_id, actuator):
    # fine substeps, so that RK4's own error (~1e-5 relative at 4 substeps) stays below the check
    env = make(env_id, road=RAMP, speed=10.0, actuator=actuator, substeps=40)
    env.reset(seed=0)
    lm = env.unwrapped.linear_model()
    rng = np.random.default_rng(0)
    x = _discrete_state(env)
    n_q = env.unwrapped.model.VERTICAL_SHIFT.size
    scale = np.concatenate([np.full(n_q, 0.01), np.full(n_q, 0.1), [100.0], np.ones(x.size - 2 * n_q - 1)])
    for _ in range(60):
        u = rng.uniform(-0.05, 0.05)
        obs, *_ = env.step(np.array([u]))
        x_pred = lm.ad @ x + lm.bd[:, 0] * u + lm.ed[:, 0] * 0.1
        x = _discrete_state(env)
        np.testing.assert_allclose(x / scale, x_pred / scale, rtol=0, atol=1e-8)
        np.testing.assert_allclose(obs, lm.c_obs @ x, atol=2e-5)


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_cost_matrices_reproduce_the_reward(env_id, actuator):
    env = make(env_id, road=RAMP, speed=10.0, actuator=actuator)
    env.reset(seed=0)
    q, r, n = env.unwrapped.linear_model().cost_matrices()
    rng = np.random.default_rng(1)
    for _ in range(40):
        u = np.array([rng.uniform(-0.1, 0.1)])
        _, reward, *_ = env.step(u)
        x = _discrete_state(env)
        cost = x @ q @ x + u @ r @ u + 2 * x @ n @ u
        assert -reward == pytest.approx(cost, rel=1e-9, abs=1e-12)


def test_continuous_model_is_stable_and_matches_discrete(env_id):
    from scipy.linalg import expm

    lm = make(env_id).unwrapped.linear_model()
    assert np.all(np.linalg.eigvals(lm.a).real < 0)
    np.testing.assert_allclose(lm.ad, expm(lm.a * lm.dt), atol=1e-12)
