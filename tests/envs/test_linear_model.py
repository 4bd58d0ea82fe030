"""The published linear model against the simulation it describes."""

import numpy as np
import pytest

from macpherson_gym.roads import Profile
from tests.conftest import make

# constant slope: ZOH of the road velocity is exact; small, so the McPherson linkage stays linear
RAMP = Profile(np.array([0.0, 2000.0]), np.array([0.0, 0.2]))
ROAD_VELOCITY = 0.001  # [m/s] at 10 m/s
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
    scale = np.concatenate(
        [np.full(n_q, 1e-3), np.full(n_q, 1e-2), [10.0], np.full(x.size - 2 * n_q - 1, 1e-3)]
    )
    # the quarter car is linear (RK4 error only); McPherson's linkage adds second-order terms,
    # whose share of the response scales with its amplitude (checked: 4x per doubling)
    tol = 1e-8 if "QuarterCar" in env_id else 1e-4
    for _ in range(60):
        u = rng.uniform(-0.0005, 0.0005)
        obs, *_ = env.step(np.array([u]))
        x_pred = lm.ad @ x + lm.bd[:, 0] * u + lm.ed[:, 0] * ROAD_VELOCITY
        x = _discrete_state(env)
        np.testing.assert_allclose(x / scale, x_pred / scale, rtol=0, atol=tol)
        # camber's curvature (~3 per metre of travel, relative) is the largest second-order term
        np.testing.assert_allclose(obs, lm.c_obs @ x, rtol=1e-3 if tol > 1e-8 else 1e-5, atol=1e-7)


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_cost_matrices_reproduce_the_reward(env_id, actuator):
    env = make(env_id, road=RAMP, speed=10.0, actuator=actuator)
    env.reset(seed=0)
    lm = env.unwrapped.linear_model()
    q, r, n = lm.cost_matrices()
    rng = np.random.default_rng(1)
    rtol = (
        1e-9 if "QuarterCar" in env_id else 3e-3
    )  # McPherson: second-order terms (checked: error halves with the amplitude)
    for _ in range(40):
        u = np.array([rng.uniform(-0.01, 0.01)])
        _, reward, *_ = env.step(u)
        x = _discrete_state(env)
        cost = x @ q @ x + u @ r @ u + 2 * x @ n @ u
        # the road velocity's feedthrough (tyre damping reaching the body) is not in (Q, R, N)
        for name, (c, d_u, d_w) in lm.terms.items():
            base, extra = c @ x + d_u @ u, d_w * ROAD_VELOCITY
            cost += getattr(lm.weights, name) * (2 * base * extra + extra**2)
        assert -reward == pytest.approx(cost, rel=rtol, abs=1e-14)


def test_continuous_model_is_stable_and_matches_discrete(env_id):
    from scipy.linalg import expm

    lm = make(env_id).unwrapped.linear_model()
    assert np.all(np.linalg.eigvals(lm.a).real < 0)
    np.testing.assert_allclose(lm.ad, expm(lm.a * lm.dt), atol=1e-12)
