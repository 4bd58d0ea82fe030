"""Compiled RK4 of a model plus actuator (the integrator every path runs; see :mod:`.sim`).

The full state is a tuple of :data:`N_FULL` floats, :data:`FULL_STATE`: the model's
``model_kernel.N_STATE`` states (positions, then their rates) and the actuator force, which
follows ``dF/dt = (F_cmd - F) / tau`` (``tau = 0``: ideal, ``F = F_cmd``).
"""

from __future__ import annotations

from numba.cpython.unsafe.tuple import tuple_setitem

from .models.kernel_support import jit
from .models.model_kernel import N_POSITIONS, N_STATE, accelerations

__all__ = [
    "FULL_STATE",
    "N_FULL",
    "I_FORCE",
    "full_derivative",
    "load_state",
    "rk4",
    "derivative_rows",
    "step_rows",
]

#: Entries of the full state: the model's state (its own names), then the actuator force [N].
FULL_STATE = tuple(f"q{j}" for j in range(N_STATE)) + ("actuator_force_n",)
N_FULL = len(FULL_STATE)
I_FORCE = FULL_STATE.index("actuator_force_n")
_ZEROS = (0.0,) * N_FULL  # a full-state tuple to fill (``tuple_setitem``)


@jit(inline=True)
def load_state(a, row):
    """The full state stored in ``a[row, :N_FULL]`` as a tuple (2-D indexing: no view made)."""
    x = _ZEROS
    for j in range(N_FULL):
        x = tuple_setitem(x, j, a[row, j])
    return x


@jit(inline=True)
def full_derivative(model, p, semi_active, tau, x, command_n, road_z_m, road_zdot_mps):
    """Derivative of the full state ``x`` (an :data:`N_FULL`-tuple) under the command [N].

    ``model`` selects the model (``model_kernel`` ids), ``p`` holds its packed parameters,
    ``tau`` [s] is the actuator's time constant (0: ideal) and the road height [m] and rate
    [m/s] are those under the tyre.
    """
    acc = accelerations(model, p, x[:N_STATE], x[I_FORCE], semi_active, road_z_m, road_zdot_mps)
    force_rate = (command_n - x[I_FORCE]) / tau if tau > 0.0 else 0.0
    return x[N_POSITIONS:N_STATE] + acc + (force_rate,)


@jit(inline=True)
def _shifted(x, a, k):
    """``x + a * k`` for full-state tuples."""
    y = x
    for j in range(N_FULL):
        y = tuple_setitem(y, j, x[j] + a * k[j])
    return y


@jit(inline=True)
def rk4(model, p, semi_active, tau, h, substeps, x, command_n, road, row, start):
    """Advance the full state ``x`` (an :data:`N_FULL`-tuple) by ``substeps`` RK4 steps of ``h``.

    The command is held (zero-order hold). ``road[row, 0]`` [m] and ``road[row, 1]`` [m/s] are
    the road height and rate on the half-substep grid; this period's points start at ``start``.
    """
    if not tau > 0.0:
        x = tuple_setitem(x, I_FORCE, command_n)
    half, sixth = 0.5 * h, h / 6.0
    for j in range(substeps):
        i = start + 2 * j
        z0, z1, z2 = road[row, 0, i], road[row, 0, i + 1], road[row, 0, i + 2]
        d0, d1, d2 = road[row, 1, i], road[row, 1, i + 1], road[row, 1, i + 2]
        k1 = full_derivative(model, p, semi_active, tau, x, command_n, z0, d0)
        k2 = full_derivative(model, p, semi_active, tau, _shifted(x, half, k1), command_n, z1, d1)
        k3 = full_derivative(model, p, semi_active, tau, _shifted(x, half, k2), command_n, z1, d1)
        k4 = full_derivative(model, p, semi_active, tau, _shifted(x, h, k3), command_n, z2, d2)
        y = x
        for n in range(N_FULL):
            y = tuple_setitem(y, n, x[n] + sixth * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]))
        x = y
    return x


@jit
def derivative_rows(model, packed, state, commands, road_z, road_zd, semi_active, tau, out):
    """:func:`full_derivative` over rows (``state`` (m, N_FULL), the rest (m,)) into ``out``."""
    for i in range(state.shape[0]):
        x = load_state(state, i)
        d = full_derivative(
            model, packed[i], semi_active, tau, x, commands[i], road_z[i], road_zd[i]
        )
        for j in range(N_FULL):
            out[i, j] = d[j]


@jit
def step_rows(model, packed, state, commands, road, semi_active, tau, h, substeps, out):
    """:func:`rk4` over rows (``road`` (m, 2, 2 substeps + 1): height, rate) into ``out``."""
    for i in range(state.shape[0]):
        x = load_state(state, i)
        x = rk4(model, packed[i], semi_active, tau, h, substeps, x, commands[i], road, i, 0)
        for j in range(N_FULL):
            out[i, j] = x[j]
