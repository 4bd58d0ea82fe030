"""Skyhook tuning against a cost the project did not compute.

The closed loop of ``F = c (-alpha v_s + (1 - alpha) v_u)`` is built on the quarter car's matrices
written from its physics (``hand_model``), its stationary covariance solved by a Kronecker
(vectorised) linear solve instead of a Lyapunov solver, and the expected stage cost taken as
``E[z'Wz]`` with ``z = C x[k+1] + D u[k]`` expanded here. So a mistake in ``_obs_gain`` (a sign,
the wrong velocity row, the force scale), in ``c_obs`` or in ``agents.h2`` cannot pass.
"""

import numpy as np
import pytest

from macpherson_gym.agents.skyhook import GAIN_RANGE, _cost, tune_gain
from tests._quarter_car_reference import SCALE
from tests.agents.test_lqr_independent import INPUT_ERROR, hand_model
from tests.conftest import make

QC = "macpherson_gym/QuarterCar-v0"
EPS = np.finfo(float).eps


def law_gain(env, gain, alpha):
    """State feedback ``u = -K x`` of the damping law (state ``[.., v_s, v_u, F]``)."""
    f_max = env.unwrapped.actuator.force_limit_n
    return np.array([[0.0, 0.0, alpha * gain / f_max, -(1.0 - alpha) * gain / f_max, 0.0]])


def cost(ad, bd, qd, c, d, wdiag, k):
    """``E[z'Wz]`` under unit white road velocity; ``inf`` for an unstable loop."""
    a_cl = ad - bd @ k
    if np.max(np.abs(np.linalg.eigvals(a_cl))) >= 1.0:
        return np.inf
    # S = A S A' + Qd in scaled states, as (I - A (x) A) vec S = vec Qd
    a_s, q_s = a_cl / SCALE[:, None] * SCALE[None, :], qd / np.outer(SCALE, SCALE)
    s = np.linalg.solve(np.eye(25) - np.kron(a_s, a_s), q_s.ravel()).reshape(5, 5)
    s = s * np.outer(SCALE, SCALE)
    m = c @ a_cl - d @ k  # z = C (A_cl x + xi) + D (-K x)
    return float(np.trace(m.T @ wdiag @ m @ s) + np.trace(c.T @ wdiag @ c @ qd))


def relative_condition(model, k, rng, delta=1e-7, samples=8):
    """Largest relative change of the cost per relative change of the model's matrices."""
    ad, bd, qd, c, d, wdiag = model
    base, worst = cost(*model, k), 0.0
    for _ in range(samples):
        pert = [x * (1.0 + delta * rng.standard_normal(x.shape)) for x in (ad, bd, qd, c)]
        worst = max(worst, abs(cost(*pert, d, wdiag, k) / base - 1.0) / delta)
    return worst


@pytest.mark.parametrize("alpha", [1.0, 0.0, 0.5], ids=["skyhook", "groundhook", "hybrid"])
@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}], ids=["lag", "ideal"])
def test_skyhook_cost_and_tuned_gain_against_an_independent_closed_loop(actuator, alpha):
    env = make(QC, actuator=actuator)
    model = hand_model(env)
    rng = np.random.default_rng(0)
    gains = np.exp(np.linspace(*np.log(GAIN_RANGE), 121))
    ours = np.array([cost(*model, law_gain(env, g, alpha)) for g in gains])
    i = int(np.argmin(ours))
    k_min = law_gain(env, gains[i], alpha)
    # sampled condition number (x3 for missed directions) times the inputs' backward error, plus
    # the Kronecker solve's: its condition number times n^2 eps
    a_cl = (model[0] - model[1] @ k_min) / SCALE[:, None] * SCALE[None, :]
    kron_cond = np.linalg.cond(np.eye(25) - np.kron(a_cl, a_cl))
    rtol = 3.0 * relative_condition(model, k_min, rng) * INPUT_ERROR + kron_cond * 25 * EPS
    assert rtol < 1e-6  # a sane estimate
    for g in gains[max(i - 3, 0) : i + 4]:  # the project's cost around the minimum
        assert _cost(env, g, alpha) == pytest.approx(ours[gains == g][0], rel=rtol)
    # the tuned gain is the brute-force scan's minimum to the scan's spacing
    gain, tuned_cost = tune_gain(env, alpha)
    step = np.log(gains[1] / gains[0])
    # tune_gain stops within xatol = 1e-4 of the minimiser in log gain: its cost exceeds the
    # minimum by at most slope x xatol at a bound (the secant over-estimates a convex slope),
    # 0.5 f'' xatol^2 inside (f'' from the scan's second difference, x2 for its error)
    xatol = 1e-4
    if alpha == 0.0:  # groundhook damps the wheel only: no gain beats passive on this cost
        assert i == 0 and np.all(np.diff(ours[np.isfinite(ours)]) > 0) and gain <= gains[1]
        excess = (ours[1] - ours[0]) / step * xatol
    else:
        assert 0 < i < gains.size - 1  # an interior minimum
        assert abs(np.log(gain / gains[i])) <= step
        excess = (ours[i + 1] - 2 * ours[i] + ours[i - 1]) / step**2 * xatol**2
    assert tuned_cost <= ours[i] * (1.0 + rtol) + excess
    assert tuned_cost == pytest.approx(cost(*model, law_gain(env, gain, alpha)), rel=rtol)
