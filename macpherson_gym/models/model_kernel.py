"""Dispatch to the compiled model kernels by model id, and the batch loops of the numpy APIs.

The simulation kernels are compiled once for both models and choose the model at run time with
an integer id (:data:`QUARTER_CAR`, :data:`MCPHERSON`), a branch that costs nothing next to the
physics. The numpy functions ``derivatives``, ``outputs``, ``strut_rate`` and ``valid_state`` of
both models and ``linkage_pose`` call the loops below, so every path runs the same kernels.
"""

from __future__ import annotations

import math

import numpy as np

from . import mcpherson_kernel as mk
from . import quarter_car_kernel as qk
from .kernel_support import OUTPUTS, broadcast_rows, jit

__all__ = [
    "QUARTER_CAR",
    "MCPHERSON",
    "accelerations",
    "outputs",
    "valid",
    "evaluate_rows",
    "pose_rows",
]

QUARTER_CAR, MCPHERSON = 0, 1


@jit(inline=True)
def accelerations(model, p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps):
    """Accelerations ``(d q2/dt, d q3/dt)`` of model ``model`` at one state."""
    if model == QUARTER_CAR:
        r = qk.evaluate(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps)
        return r[0], r[1]
    m = mk.evaluate(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps)
    return m[0], m[1]


@jit(inline=True)
def outputs(model, p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out, row,
            start):  # fmt: skip
    """Write the output row (``kernel_support.OUTPUTS``) of one state into ``out[row, start:]``."""
    if model == QUARTER_CAR:
        qk.outputs(
            p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out, row, start
        )
    else:
        mk.outputs(
            p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out, row, start
        )


@jit(inline=True)
def valid(model, p, q1):
    """True where the state lies in the model's valid range (the McPherson linkage's)."""
    return True if model == QUARTER_CAR else mk.valid(p, q1)


@jit
def _evaluate_loop(model, packed, state, forces, road_z, road_zd, semi_active, out):
    for i in range(state.shape[0]):
        s, p = state[i], packed[i]
        force, z, zd = forces[i], road_z[i], road_zd[i]
        outputs(model, p, s[0], s[1], s[2], s[3], force, semi_active, z, zd, out, i, 4)
        out[i, 0], out[i, 1] = s[2], s[3]
        out[i, 2], out[i, 3] = accelerations(
            model, p, s[0], s[1], s[2], s[3], force, semi_active, z, zd
        )
        out[i, 4 + len(OUTPUTS)] = 1.0 if valid(model, p, s[1]) else 0.0


def evaluate_rows(model: int, packed, state, force_n, road_z_m, road_zdot_mps, semi_active=False):
    """Derivatives, outputs and validity over a broadcast batch.

    Parameters
    ----------
    model : int
        :data:`QUARTER_CAR` or :data:`MCPHERSON`.
    packed : ndarray, shape (..., n_params)
        Packed parameters (``quarter_car_kernel.pack`` or ``mcpherson_kernel.pack``).
    state : array_like, shape (..., 4)
    force_n, road_z_m, road_zdot_mps : array_like, shape (...)
        Actuator force [N], road height [m] and rate [m/s].
    semi_active : bool
        Apply the semi-active rule to ``force_n``.

    Returns
    -------
    ndarray, shape (..., 4 + len(OUTPUTS) + 1)
        The state derivative, the output row and 1.0 where the state is valid.
    """
    args = (packed, state, force_n, road_z_m, road_zdot_mps)
    shape, rows = broadcast_rows(args, (True, True, False, False, False))
    out = np.empty((rows[0].shape[0], 5 + len(OUTPUTS)))
    _evaluate_loop(model, *rows, bool(semi_active), out)
    return out.reshape(shape + out.shape[-1:])


@jit
def _pose_loop(theta, linkage, out):
    for i in range(theta.shape[0]):
        values = mk.pose(theta[i], linkage[i])
        out[i, 0] = math.atan2(values[1], values[0])
        for j in range(1, len(mk.POSE)):
            out[i, j] = values[j + 1]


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
