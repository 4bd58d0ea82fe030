"""Compiled RK4 of a model plus actuator (the integrator every path runs; see :mod:`.sim`).

The full state ``(x0, x1, x2, x3, force)`` is a tuple of floats: the model's four states and the
actuator force, which follows ``dF/dt = (F_cmd - F) / tau`` (``tau = 0``: ideal, ``F = F_cmd``).
"""

from __future__ import annotations

from .models.kernel_support import jit
from .models.model_kernel import accelerations

__all__ = ["full_derivative", "rk4", "derivative_rows", "step_rows"]


@jit(inline=True)
def full_derivative(model, p, semi_active, tau, x, command_n, road_z_m, road_zdot_mps):
    """Derivative of the full state ``x`` (5-tuple) under the force command ``command_n`` [N].

    ``model`` selects the model (``model_kernel`` ids), ``p`` holds its packed parameters,
    ``tau`` [s] is the actuator's time constant (0: ideal) and the road height [m] and rate
    [m/s] are those under the tyre.
    """
    acc_a, acc_b = accelerations(
        model, p, x[0], x[1], x[2], x[3], x[4], semi_active, road_z_m, road_zdot_mps
    )
    force_rate = (command_n - x[4]) / tau if tau > 0.0 else 0.0
    return x[2], x[3], acc_a, acc_b, force_rate


@jit(inline=True)
def _shifted(x, a, k):
    """``x + a * k`` for 5-tuples."""
    return x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3], x[4] + a * k[4]


@jit(inline=True)
def rk4(model, p, semi_active, tau, h, substeps, x, command_n, road, row, start):
    """Advance the full state ``x`` (5-tuple) by ``substeps`` RK4 steps of ``h`` [s].

    The command is held (zero-order hold). ``road[row, 0]`` [m] and ``road[row, 1]`` [m/s] are
    the road height and rate on the half-substep grid; this period's points start at ``start``.
    """
    if not tau > 0.0:
        x = (x[0], x[1], x[2], x[3], command_n)
    half, sixth = 0.5 * h, h / 6.0
    for j in range(substeps):
        i = start + 2 * j
        z0, z1, z2 = road[row, 0, i], road[row, 0, i + 1], road[row, 0, i + 2]
        d0, d1, d2 = road[row, 1, i], road[row, 1, i + 1], road[row, 1, i + 2]
        k1 = full_derivative(model, p, semi_active, tau, x, command_n, z0, d0)
        k2 = full_derivative(model, p, semi_active, tau, _shifted(x, half, k1), command_n, z1, d1)
        k3 = full_derivative(model, p, semi_active, tau, _shifted(x, half, k2), command_n, z1, d1)
        k4 = full_derivative(model, p, semi_active, tau, _shifted(x, h, k3), command_n, z2, d2)
        x = (
            x[0] + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            x[2] + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
            x[3] + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
            x[4] + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        )
    return x


@jit
def derivative_rows(model, packed, state, commands, road_z, road_zd, semi_active, tau, out):
    """:func:`full_derivative` over rows (``state`` (m, 5), the rest (m,)) into ``out`` (m, 5)."""
    for i in range(state.shape[0]):
        s = state[i]
        d = full_derivative(
            model, packed[i], semi_active, tau, (s[0], s[1], s[2], s[3], s[4]), commands[i],
            road_z[i], road_zd[i],
        )  # fmt: skip
        for j in range(5):
            out[i, j] = d[j]


@jit
def step_rows(model, packed, state, commands, road, semi_active, tau, h, substeps, out):
    """:func:`rk4` over rows (``road`` (m, 2, 2 substeps + 1): height, rate) into ``out`` (m, 5)."""
    for i in range(state.shape[0]):
        s = state[i]
        x = rk4(
            model, packed[i], semi_active, tau, h, substeps, (s[0], s[1], s[2], s[3], s[4]),
            commands[i], road, i, 0,
        )  # fmt: skip
        for j in range(5):
            out[i, j] = x[j]
