"""Dispatch to the compiled model kernels by model id, and the batch loops of the numpy APIs.

The simulation kernels are compiled once for both models and choose the model at run time with
an integer id (:data:`QUARTER_CAR`, :data:`MCPHERSON`), a branch that costs nothing next to the
physics. The numpy functions ``derivatives``, ``outputs``, ``strut_rate`` and ``valid_state`` of
both models and ``linkage_pose`` call the loops below, so every path runs the same kernels.
"""

from __future__ import annotations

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


@jit
def accelerations(model, p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps):
    """Accelerations ``(d q2/dt, d q3/dt)`` of model ``model`` at one state."""
    if model == QUARTER_CAR:
        return qk.accelerations(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps)
    return mk.accelerations(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps)


@jit
def outputs(model, p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out):
    """Write the output row (layout ``kernel_support.OUTPUTS``) of one state into ``out``."""
    if model == QUARTER_CAR:
        qk.outputs(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out)
    else:
        mk.outputs(p, q0, q1, q2, q3, force_n, semi_active, road_z_m, road_zdot_mps, out)


@jit
def valid(model, p, q1):
    """True where the state lies in the model's valid range (the McPherson linkage's)."""
    return True if model == QUARTER_CAR else mk.valid(p, q1)


@jit
def _evaluate_loop(model, state, inputs, packed, semi_active, out):
    for i in range(state.shape[0]):
        s, p = state[i], packed[i]
        force, z, zd = inputs[0, i], inputs[1, i], inputs[2, i]
        outputs(model, p, s[0], s[1], s[2], s[3], force, semi_active, z, zd, out[i, 4:])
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
    shape, s, inputs, p = broadcast_rows(state, (force_n, road_z_m, road_zdot_mps), packed)
    out = np.empty((s.shape[0], 5 + len(OUTPUTS)))
    _evaluate_loop(model, s, inputs, p, bool(semi_active), out)
    return out.reshape(shape + out.shape[-1:])


@jit
def _pose_loop(theta, linkage, out):
    for i in range(theta.shape[0]):
        values = mk.pose(theta[i], linkage[i])
        for j, v in enumerate(values):
            out[i, j] = v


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
    theta = np.asarray(theta, dtype=float)
    shape, t, _, lk = broadcast_rows(theta[..., None], (), linkage)
    out = np.empty((t.shape[0], len(mk.POSE)))
    _pose_loop(np.ascontiguousarray(t[:, 0]), lk, out)
    return out.reshape(shape + out.shape[-1:])
