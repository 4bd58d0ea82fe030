"""LQR against a model and a Riccati solve the project did not compute.

The quarter car's matrices are written here from its physics (the parameters, the actuator lag,
the reward's definition in the env docstring), discretised with ``scipy.linalg.expm`` and solved
with ``scipy.linalg.solve_discrete_are``, so that a mistake shared by ``linear_model()``,
``agents.h2`` and ``agents.lqr`` (a sign, a lost term, the wrong load or limit) cannot pass.
"""

import numpy as np
import pytest
from scipy.linalg import expm, solve_discrete_are

from macpherson_gym import agents
from macpherson_gym.agents.h2 import expected_cost
from tests.conftest import make

QC = "macpherson_gym/QuarterCar-v0"
G = 9.81  # [m/s^2] the env's gravity (static tyre load = (ms + mu) g)
EPS = np.finfo(float).eps
#: relative backward error allowed on every input of the Riccati solve: expm (scaling and
#: squaring, a few squarings here) and the two Schur solvers are backward stable to a small
#: multiple of n eps; a thousand ulps covers both codes and both ways of assembling the matrices
INPUT_ERROR = 1e3 * EPS


def hand_model(env):
    """``(ad, bd, Qd_unit, C, D, W)`` rebuilt from the physics.

    State ``[z_s - z_r, z_u - z_r, v_s, v_u, F]`` (positions relative to the road, the force
    last, as the published model orders them); input the action ``u`` (force ``u * F_max``);
    road velocity ``w``. The stage cost after a step is ``z' W z`` with ``z = C x[k+1] + D u``:
    comfort = body acceleration (with the force after the step), handling = dynamic tyre load /
    static load, travel = travel / limit, effort = u.
    """
    core = env.unwrapped
    p, act, dt = core.params, core.actuator, core.integrator.dt
    ms, mu, ks, cs, kt, ct = p.ms, p.mu, p.ks, p.cs, p.kt, p.ct
    f_max, tau = act.force_limit_n, act.time_constant_s
    acc_s = [-ks / ms, ks / ms, -cs / ms, cs / ms, 1.0 / ms]  # ms dv_s/dt = -ks(zs-zu) ... + F
    acc_u = [ks / mu, -(ks + kt) / mu, cs / mu, -(cs + ct) / mu, -1.0 / mu]
    e = np.array([-1.0, -1.0, 0.0, ct / mu, 0.0])  # d(z - z_r)/dt = v - w; tyre damper ct (v_u - w)
    if tau > 0.0:  # dF/dt = (F_max u - F) / tau
        a = np.array([[0, 0, 1, 0, 0], [0, 0, 0, 1, 0], acc_s, acc_u, [0, 0, 0, 0, -1 / tau]])
        b = np.array([0.0, 0.0, 0.0, 0.0, f_max / tau])
        n_c = 5
    else:  # ideal: the force is the input; after the step F[k+1] = F_max u[k]
        a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], acc_s[:4], acc_u[:4]])
        b = np.array([0.0, 0.0, 1.0 / ms, -1.0 / mu]) * f_max
        e, n_c = e[:4], 4
    block = np.zeros((n_c + 1, n_c + 1))
    block[:n_c, :n_c], block[:n_c, n_c] = a, b
    phi = expm(block * dt)
    ad, bd = np.zeros((5, 5)), np.zeros((5, 1))
    ad[:n_c, :n_c], bd[:n_c, 0] = phi[:n_c, :n_c], phi[:n_c, n_c]
    if n_c == 4:
        bd[4, 0] = f_max
    # Van Loan: covariance over one step of the unit-intensity white road velocity's effect
    vl = np.zeros((2 * n_c, 2 * n_c))
    vl[:n_c, :n_c], vl[:n_c, n_c:], vl[n_c:, n_c:] = -a, np.outer(e, e), a.T
    ph = expm(vl * dt)
    qd = np.zeros((5, 5))
    qd[:n_c, :n_c] = ph[n_c:, n_c:].T @ ph[:n_c, n_c:]
    static = (ms + mu) * G
    c = np.array([
        acc_s,  # comfort: body acceleration [m/s^2] with the force after the step
        [0.0, -kt / static, 0.0, 0.0, 0.0],  # handling: kt (z_r - z_u) / static load
        [-1.0 / p.travel_limit_m, 1.0 / p.travel_limit_m, 0.0, 0.0, 0.0],  # travel z_u - z_s
        [0.0] * 5,  # effort
    ])  # fmt: skip
    d = np.array([[0.0], [0.0], [0.0], [1.0]])
    w = core.weights
    wdiag = np.diag([w.comfort, w.handling, w.travel, w.effort])
    return ad, bd, 0.5 * (qd + qd.T), c, d, wdiag


def dare_gain(ad, bd, c, d, wdiag):
    """Riccati solution and gain of the stage cost on ``(x[k+1], u[k])`` expanded to ``x[k]``."""
    cx, du = c @ ad, c @ bd + d
    q, r, n = cx.T @ wdiag @ cx, du.T @ wdiag @ du, cx.T @ wdiag @ du
    p = solve_discrete_are(ad, bd, 0.5 * (q + q.T), r, s=n)
    return p, np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad + n.T)


def relative_condition(ad, bd, c, d, wdiag, k, rng, delta=1e-7, samples=8):
    """Largest elementwise relative change of the gain per relative change of the inputs.

    Over the gain's nonzero entries (an ideal actuator's force entry is structurally zero).
    """
    worst, nz = 0.0, k != 0.0
    for _ in range(samples):
        pert = [m * (1.0 + delta * rng.standard_normal(m.shape)) for m in (ad, bd, c)]
        _, k2 = dare_gain(*pert, d, wdiag * (1.0 + delta * rng.standard_normal()))
        worst = max(worst, float(np.max(np.abs(k2[nz] / k[nz] - 1.0))) / delta)
    return worst


@pytest.mark.parametrize("preset", ["swift", "benchmark"])
@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}], ids=["lag", "ideal"])
def test_lqr_gain_equals_an_independent_riccati_solve(preset, actuator):
    env = make(QC, preset=preset, actuator=actuator)
    ad, bd, _, c, d, wdiag = hand_model(env)
    _, k = dare_gain(ad, bd, c, d, wdiag)
    # tolerance from the problem's conditioning: sampled relative condition number (x3 for the
    # directions the samples miss) times the inputs' backward error
    kappa = relative_condition(ad, bd, c, d, wdiag, k, np.random.default_rng(0))
    assert 1.0 < kappa < 1e6  # a sane estimate (~260 for swift with lag)
    k_agent = agents.make("lqr", env).k_state
    if not actuator:
        np.testing.assert_allclose(k_agent, k, rtol=3.0 * kappa * INPUT_ERROR, atol=0)
    else:  # ideal: the force state does not act (F[k] is overwritten), its gain is zero
        np.testing.assert_allclose(k_agent[:, :4], k[:, :4], rtol=3.0 * kappa * INPUT_ERROR)
        assert k[0, 4] == 0.0 and abs(k_agent[0, 4]) * env.unwrapped.actuator.force_limit_n < 1e-9


@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}], ids=["lag", "ideal"])
def test_h2_cost_of_the_lqr_gain_equals_the_riccati_value(actuator):
    """The optimal average cost under white road velocity is ``tr(P Qd) + tr(C'WC Qd)``.

    ``P`` is the Riccati solution above; the second term is the noise of the step itself seen by
    the cost (the cost is on ``x[k+1]``). Both come from the hand-built model, so this checks
    ``agents.h2.expected_cost`` (Van Loan, Lyapunov, trace formula) against an independent value.
    """
    env = make(QC, actuator=actuator)
    ad, bd, qd, c, d, wdiag = hand_model(env)
    p, k = dare_gain(ad, bd, c, d, wdiag)
    optimum = np.trace(p @ qd) + np.trace(c.T @ wdiag @ c @ qd)
    lm = env.unwrapped.linear_model()
    # the Lyapunov solve's relative error is its conditioning (1 / (1 - rho^2) ~ 10 here) times
    # ~n eps after balancing; 1e-9 leaves room for the trace of unbalanced (m and N) entries
    assert expected_cost(lm, agents.make("lqr", env).k_state, 1.0) == pytest.approx(
        optimum, rel=1e-9
    )
