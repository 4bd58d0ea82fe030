"""Compiled RK4 of a model plus actuator (the integrator every path runs; see :mod:`.sim`).

The full state is a tuple of ``full_width(model) = model.N_STATE + 1`` floats: the model's
states (positions, then their rates) and the actuator force, which follows
``dF/dt = (F_cmd - F) / tau`` (``tau = 0``: ideal, ``F = F_cmd``). The bodies here
(:func:`full_derivative`, :func:`rk4`, :func:`derivative_body`, :func:`step_body`) are generic:
they take the model's compiled ``derivative`` (``model_kernel``'s module docs) and a zero tuple
of the full width as arguments, so the width comes from the model, and they are inlined into each
model's cached entry points :func:`derivative_rows` and :func:`step_rows`, which take arrays only.
Those of this module serve the two shipped models (``model_kernel``'s dispatch, selected by
``MODEL_ID``, :data:`N_FULL` floats); :func:`row_kernels` finds a model's own.
"""

from __future__ import annotations

from numba.cpython.unsafe.tuple import tuple_setitem

from .models import model_kernel
from .models.contract import N_ACTUATORS
from .models.kernel_support import jit
from .models.model_kernel import N_STATE, derivative, load_tuple

__all__ = [
    "FULL_STATE",
    "N_FULL",
    "I_FORCE",
    "FULL_ZEROS",
    "full_width",
    "row_kernels",
    "full_derivative",
    "load_state",
    "rk4",
    "derivative_body",
    "step_body",
    "derivative_rows",
    "step_rows",
]

#: Entries of the shipped models' full state: their state (own names), then the actuator force.
FULL_STATE = tuple(f"q{j}" for j in range(N_STATE)) + ("actuator_force_n",)
N_FULL = len(FULL_STATE)
I_FORCE = FULL_STATE.index("actuator_force_n")  # the force is last, whatever the width
#: A full-state tuple of the shipped models to fill (``tuple_setitem``).
FULL_ZEROS = (0.0,) * N_FULL


def full_width(model) -> int:
    """Width of a model's full state: its ``N_STATE`` states and the actuator force."""
    return int(model.N_STATE) + N_ACTUATORS


def row_kernels(model):
    """A model's compiled ``(derivative_rows, step_rows)`` (signatures as those of this module).

    The shipped models share this module's; a model with ``KERNELS`` has its own there.
    """
    module = model_kernel.kernel_module(model)
    if module is None:
        return derivative_rows, step_rows
    return module.derivative_rows, module.step_rows


@jit(inline=True)
def load_state(a, row, zeros):
    """The full state stored in ``a[row, :len(zeros)]`` as a tuple (2-D indexing: no view made)."""
    return load_tuple(a, row, zeros)


@jit(inline=True)
def full_derivative(derivative, model, p, semi_active, tau, x, command_n, road_z_m, road_zdot_mps):
    """Derivative of the full state ``x`` (a tuple, the force last) under the command [N].

    ``derivative`` is the model's compiled derivative, ``model`` its variant id, ``p`` its packed
    parameters, ``tau`` [s] is the actuator's time constant (0: ideal) and the road height [m]
    and rate [m/s] are those under the tyre.
    """
    rates = derivative(model, p, x, x[-1], semi_active, road_z_m, road_zdot_mps)
    force_rate = (command_n - x[-1]) / tau if tau > 0.0 else 0.0
    return rates + (force_rate,)


@jit(inline=True)
def _shifted(x, a, k):
    """``x + a * k`` for full-state tuples."""
    y = x
    for j in range(len(x)):
        y = tuple_setitem(y, j, x[j] + a * k[j])
    return y


@jit(inline=True)
def rk4(derivative, model, p, semi_active, tau, h, substeps, x, command_n, road, row, start):
    """Advance the full state ``x`` (a tuple, the force last) by ``substeps`` RK4 steps of ``h``.

    The command is held (zero-order hold). ``road[row, 0]`` [m] and ``road[row, 1]`` [m/s] are
    the road height and rate on the half-substep grid; this period's points start at ``start``.
    ``derivative``, ``model`` and ``p`` as in :func:`full_derivative`.
    """
    if not tau > 0.0:
        x = tuple_setitem(x, len(x) - 1, command_n)
    half, sixth = 0.5 * h, h / 6.0
    for j in range(substeps):
        i = start + 2 * j
        z0, z1, z2 = road[row, 0, i], road[row, 0, i + 1], road[row, 0, i + 2]
        d0, d1, d2 = road[row, 1, i], road[row, 1, i + 1], road[row, 1, i + 2]
        f, c = derivative, command_n
        k1 = full_derivative(f, model, p, semi_active, tau, x, c, z0, d0)
        k2 = full_derivative(f, model, p, semi_active, tau, _shifted(x, half, k1), c, z1, d1)
        k3 = full_derivative(f, model, p, semi_active, tau, _shifted(x, half, k2), c, z1, d1)
        k4 = full_derivative(f, model, p, semi_active, tau, _shifted(x, h, k3), c, z2, d2)
        y = x
        for n in range(len(x)):
            y = tuple_setitem(y, n, x[n] + sixth * (k1[n] + 2.0 * k2[n] + 2.0 * k3[n] + k4[n]))
        x = y
    return x


@jit(inline=True)
def derivative_body(
    derivative, zeros, model, packed, state, commands, road_z, road_zd, semi_active, tau, out
):
    """:func:`full_derivative` over rows (``state`` (m, len(zeros)), the rest (m,)) into
    ``out``; ``zeros`` is a full-state tuple of the model's width."""
    for i in range(state.shape[0]):
        x = load_state(state, i, zeros)
        p, command = packed[i], commands[i]
        d = full_derivative(
            derivative, model, p, semi_active, tau, x, command, road_z[i], road_zd[i]
        )
        for j in range(len(zeros)):
            out[i, j] = d[j]


@jit(inline=True)
def step_body(
    derivative, zeros, model, packed, state, commands, road, semi_active, tau, h, substeps, out
):
    """:func:`rk4` over rows (``road`` (m, 2, 2 substeps + 1): height, rate) into ``out``."""
    for i in range(state.shape[0]):
        x = load_state(state, i, zeros)
        p = packed[i]
        x = rk4(derivative, model, p, semi_active, tau, h, substeps, x, commands[i], road, i, 0)
        for j in range(len(zeros)):
            out[i, j] = x[j]


@jit
def derivative_rows(model, packed, state, commands, road_z, road_zd, semi_active, tau, out):
    """:func:`derivative_body` of the shipped models (``model``: their ``MODEL_ID``)."""
    zeros, z, zd, semi = FULL_ZEROS, road_z, road_zd, semi_active
    derivative_body(derivative, zeros, model, packed, state, commands, z, zd, semi, tau, out)


@jit
def step_rows(model, packed, state, commands, road, semi_active, tau, h, substeps, out):
    """:func:`step_body` of the shipped models (``model``: their ``MODEL_ID``)."""
    zeros, semi, n = FULL_ZEROS, semi_active, substeps
    step_body(derivative, zeros, model, packed, state, commands, road, semi, tau, h, n, out)
