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
from scipy.linalg import expm, matrix_balance, solve_discrete_are, solve_discrete_lyapunov

from macpherson_gym.envs.linear_model import LinearModel
from macpherson_gym.roads import ISO8608_GD_N0, N0

__all__ = [
    "road_velocity_psd",
    "discrete_noise_covariance",
    "stationary_covariance",
    "expected_cost",
    "step_cost_matrices",
    "preview_feedforward",
    "preview_cost",
    "preview_bound",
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


# ---------------------------------------------------------------- road preview
# A law that knows the coming road velocities ``w[k], ..., w[k+H-1]`` (``w[k]`` the mean road
# velocity over step ``k``, the preview's height difference over ``dt``) on the exact noise:
# over a step the state's noise ``nu`` and ``w[k]`` are jointly Gaussian with
# ``cov(nu, w) = (W/dt) ed`` and ``var(w) = W/dt``, so ``nu = ed w[k] + r`` with ``r``
# independent, ``cov(r) = Qd - (W/dt) ed ed'``.


def _preview_riccati(lm: LinearModel):
    """``(K, M, L, Acl, h)`` of :func:`preview_feedforward`'s derivation."""
    q1, _, n1 = lm.cost_matrices()
    q, r, n = step_cost_matrices(lm)
    a, b, e = lm.ad, lm.bd, lm.ed
    g = q1 + solve_discrete_are(a, b, q, r, s=n)  # Q1 + P
    m = r + b.T @ (g - q1) @ b
    ell = np.linalg.solve(m, b.T @ g + n1.T)
    k = ell @ a
    h = a.T @ (g - (g @ b + n1) @ ell) @ e
    return k, m, ell, a - b @ k, h


def preview_feedforward(lm: LinearModel, horizon: int) -> tuple[np.ndarray, float, float]:
    """The full-knowledge law's gains on ``w[k], ..., w[k+horizon-1]``, in closed form.

    With ``P`` the DARE solution of :func:`step_cost_matrices`, ``G = Q1 + P``,
    ``M = R + Bd'P Bd`` and ``L = M^-1 (Bd'G + N1')`` (so ``K = L Ad``), Bellman's equation
    with the value ``x'Px + 2x'sigma[k]`` gives ``u = -K x - L ed w[k] - M^-1 Bd' sigma[k+1]``,
    ``sigma[k] = Acl' sigma[k+1] + h w[k]``, ``h = Ad'(G - (G Bd + N1) L) ed``: the gain on
    ``w[k+i]`` is ``F_0 = L ed`` and ``F_i = M^-1 Bd' Acl'^(i-1) h`` (independent of the
    horizon: a finite preview's optimal gains are the first ones). They decay as
    ``|F_i| <= c rho^i``, ``rho`` the closed loop's spectral radius.

    Parameters
    ----------
    lm : LinearModel
        The env's linear model.
    horizon : int
        Number of gains (>= 1).

    Returns
    -------
    gains : ndarray, shape (horizon,)
        ``F_0 .. F_{horizon-1}`` [1/(m/s)].
    tail : float
        ``sum_{i >= horizon} F_i^2`` in closed form (a Lyapunov solve) [1/(m/s)^2].
    m : float
        ``M``, the stage cost's curvature in the action [-].
    """
    if horizon < 1:
        raise ValueError(f"horizon must be >= 1, got {horizon!r}")
    _, m, ell, a_cl, h = _preview_riccati(lm)
    row = np.linalg.solve(m, lm.bd.T)  # M^-1 Bd'
    gains, v = [float((ell @ lm.ed)[0, 0])], h
    for _ in range(1, horizon):
        gains.append(float((row @ v)[0, 0]))
        v = a_cl.T @ v  # now Acl'^(i) h
    tail = row @ stationary_covariance(a_cl.T, v @ v.T) @ row.T
    return np.array(gains), float(tail[0, 0]), float(m[0, 0])


def preview_cost(
    lm: LinearModel, gains: tuple[np.ndarray, np.ndarray], intensity: float, spacing: int = 1
) -> float:
    """Stationary expected stage cost [-] of ``u = -k_x x - k_w w_hat`` with road preview.

    Parameters
    ----------
    lm : LinearModel
        The env's linear model.
    gains : (ndarray, ndarray)
        ``(k_x, k_w)``: the state gain, shape (1, n), and the gains on ``w[k..k+H-1]``,
        shape (1, H) (as :func:`~macpherson_gym.agents.lqr.preview_lqr_gains` returns them).
    intensity : float
        Two-sided PSD ``W`` of the white road velocity [m^2/s] (:func:`road_velocity_psd`).
    spacing : int
        Control steps per preview sample (``H`` a multiple of it). The law sees each
        segment's mean velocity and holds it over the segment: ``w_hat`` is ``w`` averaged
        over blocks of ``spacing`` steps (the conditional mean of white ``w`` given the
        samples, so the optimal law on them with the fine gains).
    """
    k_x, k_w = (np.atleast_2d(g) for g in gains)
    n, horizon = lm.ad.shape[0], k_w.shape[1]
    if horizon < 1 or horizon % spacing:
        raise ValueError(f"the horizon {horizon} must be a positive multiple of {spacing}")
    blocks = np.kron(np.eye(horizon // spacing), np.full((spacing, spacing), 1.0 / spacing))
    gain = np.hstack([k_x, k_w @ blocks])
    a = np.zeros((n + horizon, n + horizon))
    a[:n, :n], a[:n, n] = lm.ad, lm.ed[:, 0]
    a[n:, n:] = np.eye(horizon, k=1)
    b = np.vstack([lm.bd, np.zeros((horizon, 1))])
    a_cl = a - b @ gain
    if np.max(np.abs(np.linalg.eigvals(lm.ad - lm.bd @ k_x))) >= 1.0:
        return float("inf")
    var_w = intensity / lm.dt
    noise = np.zeros_like(a)
    noise[:n, :n] = discrete_noise_covariance(lm, intensity) - var_w * (lm.ed @ lm.ed.T)
    noise[-1, -1] = var_w
    s = stationary_covariance(a_cl, noise)
    q1, r1, n1 = lm.cost_matrices()
    c = np.eye(n, n + horizon)  # x[k+1] from the augmented state
    cost = np.trace(q1 @ c @ s @ c.T) + np.trace(r1 @ gain @ s @ gain.T)
    return float(cost - 2.0 * np.trace(n1 @ gain @ s @ a_cl.T @ c.T))


def preview_bound(lm: LinearModel, intensity: float) -> float:
    """Expected stage cost [-] of the best law that knows the whole future road velocity.

    Closed form: by completing the square, any law costs the full-knowledge optimum plus
    ``M E[(u - u*)^2]``; LQR's deviation is ``sum_i F_i w[k+i]``
    (:func:`preview_feedforward`), so the bound is LQR's :func:`expected_cost` less
    ``M (W/dt) sum_i F_i^2``. A preview of ``H`` steps with the optimal gains costs the bound
    plus ``M (W/dt) sum_{i >= H} F_i^2`` (the ``tail`` there). ``W`` [m^2/s]: ``intensity``.
    """
    f, tail, m = preview_feedforward(lm, 1)
    k = _preview_riccati(lm)[0]
    return expected_cost(lm, k, intensity) - m * intensity / lm.dt * (f[0] ** 2 + tail)
