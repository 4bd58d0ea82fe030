"""LQR and preview LQR against python-control and the H2 value of the linear model."""

import control
import numpy as np
import pytest

from macpherson_gym import agents
from macpherson_gym.agents.h2 import expected_cost, road_velocity_psd, step_cost_matrices
from macpherson_gym.agents.lqr import lqr_gain
from macpherson_gym.evaluation import rollout
from macpherson_gym.roads import ISO8608
from tests.conftest import make

QC = "macpherson_gym/QuarterCar-v0"


@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}, {"delay_steps": 2}])
def test_gain_equals_dlqr_and_closed_loop_is_stable(env_id, actuator):
    env = make(env_id, actuator=actuator)
    lm = env.unwrapped.linear_model()
    agent = agents.make("lqr", env)
    q, r, n = step_cost_matrices(lm)
    k_ref, _, _ = control.dlqr(control.ss(lm.ad, lm.bd, np.eye(lm.ad.shape[0]), 0, lm.dt), q, r, n)
    np.testing.assert_allclose(agent.k_state, k_ref, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(np.linalg.eigvals(lm.ad - lm.bd @ agent.k_state))) < 1.0


def test_lqr_minimises_the_expected_cost_among_nearby_gains():
    lm = make(QC).unwrapped.linear_model()
    k = lqr_gain(lm)
    best = expected_cost(lm, k, 1.0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        assert expected_cost(lm, k * (1 + 0.05 * rng.standard_normal(k.shape)), 1.0) > best


def _continuous_gain(lm):
    """``control.lqr`` on the same cost (ideal actuator: its force term is a cross term)."""
    n_c = lm.a.shape[0]
    q, r, n = np.zeros((n_c, n_c)), np.zeros((1, 1)), np.zeros((n_c, 1))
    for name, (c, d_u, _) in lm.terms.items():
        w = getattr(lm.weights, name)
        c_c, d_c = c[:n_c], c[n_c] * lm.force_limit_n + d_u  # F[k+1] = force_limit * u[k]
        q, r, n = q + w * np.outer(c_c, c_c), r + w * np.outer(d_c, d_c), n + w * np.outer(c_c, d_c)
    k_c, _, _ = control.lqr(lm.a, lm.b, q, r, n)
    return np.hstack([k_c, [[0.0]]])


def test_continuous_lqr_cross_check():
    """The discrete design tends to continuous LQR as dt -> 0, and beats it at 100 Hz."""
    env = make(QC, actuator={"time_constant_s": 0.0}, dt=0.0005, substeps=1)
    lm = env.unwrapped.linear_model()
    k_c, k_d = _continuous_gain(lm), agents.make("lqr", env).k_state
    np.testing.assert_allclose(k_d[0, [0, 2]], k_c[0, [0, 2]], rtol=0.02)
    assert expected_cost(lm, k_c, 1.0) == pytest.approx(expected_cost(lm, k_d, 1.0), rel=1e-3)
    env = make(QC, actuator={"time_constant_s": 0.0})
    lm = env.unwrapped.linear_model()
    k_c, k_d = _continuous_gain(lm), agents.make("lqr", env).k_state
    assert (
        expected_cost(lm, k_d, 1.0)
        < expected_cost(lm, k_c, 1.0)
        < 1.05 * expected_cost(lm, k_d, 1.0)
    )


@pytest.mark.slow
@pytest.mark.parametrize("road_class", ["A", "B", "C"])
def test_lqr_cost_on_long_roads_equals_discrete_h2_value(road_class):
    """No saturation, no lag, tyre on the ground: simulated cost = Lyapunov H2 value."""
    road = ISO8608(road_class, n_min=0.002, max_frequency_hz=200.0)  # white road velocity
    env = make(QC, road=road, speed=20.0, duration_s=60.0, substeps=10,
               actuator={"time_constant_s": 0.0, "force_limit_n": 1e6})  # fmt: skip
    agent = agents.make("lqr", env)
    lm = env.unwrapped.linear_model()
    predicted = expected_cost(lm, agent.k_state, road_velocity_psd(road_class, 20.0))
    out = rollout(env, agent, seed=11)
    assert np.abs(out["action"]).max() < 1.0 and out["tyre_force_n"].min() > 0.0
    assert -out["reward"].mean() == pytest.approx(predicted, rel=0.03)


def test_preview_lqr_needs_preview_and_beats_lqr():
    env = make(QC, road=ISO8608("B"), speed=20.0, duration_s=5.0)
    with pytest.raises(ValueError, match="preview"):
        agents.make("lqr_preview", env)
    env_p = make(QC, road=ISO8608("B"), speed=20.0, duration_s=5.0, preview=40)
    cost_lqr = -rollout(env, agents.make("lqr", env), seed=3)["reward"].mean()
    cost_prev = -rollout(env_p, agents.make("lqr_preview", env_p), seed=3)["reward"].mean()
    assert cost_prev < 0.8 * cost_lqr


def test_lqr_needs_full_state_observation():
    with pytest.raises(ValueError, match="observation"):
        agents.make("lqr", make(QC, observation="sensors"))


def test_lqr_weights_option_changes_the_design():
    env = make(QC)
    k0 = agents.make("lqr", env).k_state
    k1 = agents.make("lqr", env, weights={"handling": 400.0}).k_state
    assert not np.allclose(k0, k1)


@pytest.mark.parametrize(
    ("env_id", "name", "kwargs"),
    [("macpherson_gym/McPherson-v1", "lqr", {}),
     ("macpherson_gym/McPhersonPreview-v1", "lqr_preview", {}),
     ("macpherson_gym/QuarterCar-v1", "lqr_preview",
      {"preview": 4, "preview_signal": "velocity", "preview_spacing": 3})],
)  # fmt: skip
def test_linear_baselines_are_their_observation_gain(env_id, name, kwargs):
    """``act(obs) = obs @ G.T`` on any observation (the law is linear, with no offset)."""
    from macpherson_gym.agents.lqr import baseline_gain

    env = make(env_id, **kwargs)
    gain = baseline_gain(env, name)
    obs = np.random.default_rng(0).standard_normal((200, env.observation_space.shape[0]))
    expected = agents.make(name, env).act(obs)
    assert gain.shape == (1, obs.shape[1])
    np.testing.assert_allclose(obs @ gain.T, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
