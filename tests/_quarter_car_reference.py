"""The quarter car's linear model written from its physics, for tests that must not share code
with ``linear_model()``.

State ``[z_s - z_r, z_u - z_r, v_s, v_u, F]`` (positions relative to the road, the actuator
force last and only with a lag), input the action ``u`` (force ``u * F_max``), disturbance the
road velocity ``w``: ``dx/dt = a x + b u + e w``.
"""

import numpy as np
from scipy.linalg import expm

#: state scales [m, m, m/s, m/s, N] for comparing entries of mixed units
SCALE = np.array([1e-3, 1e-3, 1e-2, 1e-2, 10.0])


def continuous(env):
    """``(a, b, e)`` from ms, mu, ks, cs, kt, ct, the force limit and the lag."""
    core = env.unwrapped
    p, act = core.params, core.actuator
    ms, mu, ks, cs, kt, ct = p.ms, p.mu, p.ks, p.cs, p.kt, p.ct
    f_max, tau = act.force_limit_n, act.time_constant_s
    # ms dv_s/dt = -ks (z_s - z_u) - cs (v_s - v_u) + F
    acc_s = [-ks / ms, ks / ms, -cs / ms, cs / ms, 1.0 / ms]
    # mu dv_u/dt = ks (z_s - z_u) + cs (v_s - v_u) - kt (z_u - z_r) - ct (v_u - w) - F
    acc_u = [ks / mu, -(ks + kt) / mu, cs / mu, -(cs + ct) / mu, -1.0 / mu]
    e = np.array([-1.0, -1.0, 0.0, ct / mu, 0.0])  # d(z - z_r)/dt = v - w
    if tau > 0.0:  # dF/dt = (F_max u - F) / tau
        a = np.array([[0, 0, 1, 0, 0], [0, 0, 0, 1, 0], acc_s, acc_u, [0, 0, 0, 0, -1 / tau]])
        b = np.array([0.0, 0.0, 0.0, 0.0, f_max / tau])
        return a, b[:, None], e[:, None]
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], acc_s[:4], acc_u[:4]], dtype=float)
    b = np.array([0.0, 0.0, 1.0 / ms, -1.0 / mu]) * f_max  # the force is the input
    return a, b[:, None], e[:4, None]


def discrete(env):
    """``(ad, bd, ed, block)``: zero-order hold of ``u`` and ``w`` over one step (5 states).

    ``block`` is the exponentiated ``[[a, b, e], [0, 0, 0]] dt``. An ideal actuator's force
    state is ``F[k+1] = F_max u[k]``, not acting on the rest (``F`` is the input itself).
    """
    a, b, e = continuous(env)
    n_c, dt = a.shape[0], env.unwrapped.integrator.dt
    block = np.zeros((n_c + 2, n_c + 2))
    block[:n_c, :n_c], block[:n_c, n_c], block[:n_c, n_c + 1] = a, b[:, 0], e[:, 0]
    phi = expm(block * dt)
    ad, bd, ed = np.zeros((5, 5)), np.zeros((5, 1)), np.zeros((5, 1))
    ad[:n_c, :n_c], bd[:n_c, 0], ed[:n_c, 0] = phi[:n_c, :n_c], phi[:n_c, n_c], phi[:n_c, n_c + 1]
    if n_c == 4:
        bd[4, 0] = env.unwrapped.actuator.force_limit_n
    return ad, bd, ed, block * dt
