"""Dispatch to the compiled model kernels by model id, and the batch loops of the numpy APIs.

The simulation kernels are compiled once for both models and choose the model at run time with
an integer id (:data:`QUARTER_CAR`, :data:`MCPHERSON`), a branch that costs nothing next to the
physics. The numpy functions ``derivatives``, ``outputs``, ``strut_rate`` and ``valid_state`` of
both models and ``linkage_pose`` call the loops below, so every path runs the same kernels.
"""

from __future__ import annotations

import math

import numpy as np
from numba.cpython.unsafe.tuple import tuple_setitem

from . import mcpherson_kernel as mk
from . import quarter_car_kernel as qk
from .kernel_support import OUTPUTS, broadcast_rows, jit

__all__ = [
    "QUARTER_CAR",
    "MCPHERSON",
    "N_STATE",
    "ROW_OUTPUTS",
    "ROW_VALID",
    "ROW_WIDTH",
    "accelerations",
    "outputs",
    "valid",
    "evaluate_rows",
    "pose_rows",
]

QUARTER_CAR, MCPHERSON = 0, 1
#: Width of the models' state (one compiled dispatch: every model has the same).
N_STATE = len(qk.STATE)
assert len(mk.STATE) == N_STATE
N_POSITIONS = N_STATE // 2  # positions first, then their rates
_ZEROS = (0.0,) * N_STATE  # a state tuple to fill (``tuple_setitem``)
#: Layout of the rows of :func:`evaluate_rows`: state derivative, output row, validity flag.
ROW_OUTPUTS = N_STATE
ROW_VALID = ROW_OUTPUTS + len(OUTPUTS)
ROW_WIDTH = ROW_VALID + 1


@jit(inline=True)
def accelerations(model, p, q, force_n, semi_active, road_z_m, road_zdot_mps):
    """Accelerations (rates of the velocities ``q[N_POSITIONS:]``) of model ``model`` at state
    ``q`` (a tuple of :data:`N_STATE` floats)."""
    if model == QUARTER_CAR:
        r = qk.evaluate(p, q[0], q[1], q[2], q[3], force_n, semi_active, road_z_m, road_zdot_mps)
        return r[0], r[1]
    m = mk.evaluate(p, q[0], q[1], q[2], q[3], force_n, semi_active, road_z_m, road_zdot_mps)
    return m[0], m[1]


@jit(inline=True)
def outputs(model, p, q, force_n, semi_active, road_z_m, road_zdot_mps, out, row, start):
    """Write the output row (``kernel_support.OUTPUTS``) of state ``q`` into ``out[row, start:]``
    (``q``: a tuple of :data:`N_STATE` floats)."""
    z, zd = road_z_m, road_zdot_mps
    if model == QUARTER_CAR:
        qk.outputs(p, q[0], q[1], q[2], q[3], force_n, semi_active, z, zd, out, row, start)
    else:
        mk.outputs(p, q[0], q[1], q[2], q[3], force_n, semi_active, z, zd, out, row, start)


@jit(inline=True)
def valid(model, p, q):
    """True where state ``q`` lies in the model's valid range (the McPherson linkage's)."""
    return True if model == QUARTER_CAR else mk.valid(p, q[1])


@jit
def _evaluate_loop(model, packed, state, forces, road_z, road_zd, semi_active, out):
    for i in range(state.shape[0]):
        p = packed[i]
        force, z, zd = forces[i], road_z[i], road_zd[i]
        q = _ZEROS
        for j in range(N_STATE):
            q = tuple_setitem(q, j, state[i, j])
        outputs(model, p, q, force, semi_active, z, zd, out, i, ROW_OUTPUTS)
        for j in range(N_POSITIONS):
            out[i, j] = q[N_POSITIONS + j]
        acc = accelerations(model, p, q, force, semi_active, z, zd)
        for j in range(N_POSITIONS):
            out[i, N_POSITIONS + j] = acc[j]
        out[i, ROW_VALID] = 1.0 if valid(model, p, q) else 0.0


def evaluate_rows(model: int, packed, state, force_n, road_z_m, road_zdot_mps, semi_active=False):
    """Derivatives, outputs and validity over a broadcast batch.

    Parameters
    ----------
    model : int
        :data:`QUARTER_CAR` or :data:`MCPHERSON`.
    packed : ndarray, shape (..., n_params)
        Packed parameters (``quarter_car_kernel.pack`` or ``mcpherson_kernel.pack``).
    state : array_like, shape (..., N_STATE)
    force_n, road_z_m, road_zdot_mps : array_like, shape (...)
        Actuator force [N], road height [m] and rate [m/s].
    semi_active : bool
        Apply the semi-active rule to ``force_n``.

    Returns
    -------
    ndarray, shape (..., ROW_WIDTH)
        The state derivative (columns ``:ROW_OUTPUTS``), the output row (``kernel_support.OUTPUTS``)
        and 1.0 where the state is valid (column ``ROW_VALID``).
    """
    args = (packed, state, force_n, road_z_m, road_zdot_mps)
    shape, rows = broadcast_rows(args, (True, True, False, False, False))
    out = np.empty((rows[0].shape[0], ROW_WIDTH))
    _evaluate_loop(model, *rows, bool(semi_active), out)
    return out.reshape(shape + out.shape[-1:])


_PHI = mk.POSE.index("phi")
#: Where :func:`.mcpherson_kernel.pose`'s tuple holds each entry of ``POSE`` but phi.
_POSE_COPIED = tuple((j, mk.POSE_TUPLE.index(name)) for j, name in enumerate(mk.POSE) if j != _PHI)


@jit
def _pose_loop(theta, linkage, out):
    for i in range(theta.shape[0]):
        values = mk.pose(theta[i], linkage[i])
        out[i, _PHI] = math.atan2(values[mk.X_SIN_PHI], values[mk.X_COS_PHI])
        for j, k in _POSE_COPIED:
            out[i, j] = values[k]


def pose_rows(theta, linkage) -> np.ndarray:
    """:func:`.mcpherson_kernel.pose` over a broadcast batch.

    Parameters
    ----------
    theta : array_like, shape (...)
        Arm angle [rad].
    linkage : ndarray, shape (..., len(mcpherson_kernel.LINKAGE))
        Linkage constants.

    Returns
    -------
    ndarray, shape (..., len(mcpherson_kernel.POSE))
    """
    shape, (t, lk) = broadcast_rows((theta, linkage), (False, True))
    out = np.empty((t.shape[0], len(mk.POSE)))
    _pose_loop(t, lk, out)
    return out.reshape(shape + out.shape[-1:])
