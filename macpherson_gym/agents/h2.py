"""Expected cost of linear feedback on the published linear model, under white road velocity.

On an ISO 8608 road (waviness 2) at constant speed ``v`` the road *velocity* is white, with the
two-sided power spectral density ``W = 2 pi^2 Gd(n0) n0^2 v`` [m^2/s] (one-sided
``(2 pi n0)^2 Gd(n0) v``). With ``u[k] = -K x[k]`` on ``x[k+1] = Ad x[k] + Bd u[k] + xi[k]``,
the white road gives ``xi`` the covariance ``Qd = int_0^dt e^(a t) e W e' e^(a' t) dt`` (Van Loan),
the stationary state covariance solves ``S = Acl S Acl' + Qd`` and the expected stage cost on
``(x[k+1], u[k])`` follows in closed form (:func:`expected_cost`).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm, matrix_balance, solve_discrete_lyapunov

from macpherson_gym.envs.linear_model import LinearModel
from macpherson_gym.roads import ISO8608_GD_N0, N0

__all__ = [
    "road_velocity_psd",
    "discrete_noise_covariance",
    "stationary_covariance",
    "expected_cost",
    "step_cost_matrices",
]


def road_velocity_psd(road_class: str, speed_mps: float) -> float:
    """Two-sided PSD [m^2/s] of the road velocity on an ISO 8608 road at constant speed."""
    return 2.0 * np.pi**2 * ISO8608_GD_N0[road_class] * N0**2 * speed_mps


def discrete_noise_covariance(lm: LinearModel, intensity: float) -> np.ndarray:
    """Covariance over one period of the white road velocity's effect on the discrete state."""
    n_c, n_d = lm.a.shape[0], lm.ad.shape[0]
    block = np.zeros((2 * n_c, 2 * n_c))
    block[:n_c, :n_c] = -lm.a
    block[:n_c, n_c:] = intensity * (lm.e @ lm.e.T)
    block[n_c:, n_c:] = lm.a.T
    phi = expm(block * lm.dt)
    qd_c = phi[n_c:, n_c:].T @ phi[:n_c, n_c:]
    qd = np.zeros((n_d, n_d))
    qd[:n_c, :n_c] = 0.5 * (qd_c + qd_c.T)
    return qd


def step_cost_matrices(lm: LinearModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Q, R, N)`` of the stage cost on ``(x[k], u[k])``, the cost being on ``x[k+1]``.

    With ``x[k+1] = Ad x + Bd u`` (+ noise, which adds a constant), ``Q = Ad'Q1 Ad``,
    ``N = Ad'(Q1 Bd + N1)``, ``R = Bd'Q1 Bd + R1 + Bd'N1 + N1'Bd``, where ``(Q1, R1, N1)`` are
    :meth:`LinearModel.cost_matrices`.
    """
    q1, r1, n1 = lm.cost_matrices()
    a, b = lm.ad, lm.bd
    q = a.T @ q1 @ a
    n = a.T @ (q1 @ b + n1)
    r = b.T @ q1 @ b + r1 + b.T @ n1 + n1.T @ b
    return 0.5 * (q + q.T), 0.5 * (r + r.T), n


def stationary_covariance(a_cl: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Solve ``S = a_cl S a_cl' + qd`` after balancing (the states mix metres and newtons)."""
    _, (scale, _) = matrix_balance(a_cl, permute=False, separate=True)
    a_b = a_cl * scale[None, :] / scale[:, None]
    q_b = qd / np.outer(scale, scale)
    return solve_discrete_lyapunov(a_b, q_b) * np.outer(scale, scale)


def expected_cost(lm: LinearModel, gain: np.ndarray, intensity: float) -> float:
    """Stationary expected stage cost (mean ``-reward``) of ``u = -gain x`` [-].

    Returns ``inf`` for an unstable closed loop. Feedthrough of the road velocity into a cost
    term (tyre damping reaching the body) is white and is left out; it is absent from the
    quarter car's body acceleration and from the spring-part tyre load.
    """
    k = np.atleast_2d(gain)
    a_cl = lm.ad - lm.bd @ k
    if np.max(np.abs(np.linalg.eigvals(a_cl))) >= 1.0:
        return float("inf")
    qd = discrete_noise_covariance(lm, intensity)
    s = stationary_covariance(a_cl, qd)
    q1, r1, n1 = lm.cost_matrices()
    cost = np.trace(q1 @ s) + np.trace(r1 @ k @ s @ k.T) - 2.0 * np.trace(n1 @ k @ s @ a_cl.T)
    return float(cost)
