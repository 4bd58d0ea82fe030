"""Compiled scalar physics of the linear quarter car (the one implementation; see
:mod:`.quarter_car` for the model, its state and its conventions).

:func:`evaluate` computes, for one state, everything the dynamics and the outputs need; the
numpy API of :mod:`.quarter_car` and the simulation kernels both call it.
"""

from __future__ import annotations

import numpy as np

from .kernel_support import (
    COMMON_PARAMS,
    G,
    P_BUMP_STIFFNESS,
    P_CT,
    P_KT,
    P_MS,
    P_MU,
    P_STATIC_DEFLECTION,
    P_TRAVEL_LIMIT,
    jit,
    past_limits,
    relu,
    semi_active_force,
    write_row,
)

__all__ = ["PARAMS", "pack", "evaluate", "strut_rate"]

#: Entries of the packed parameter vector (units as in ``QuarterCarParams``).
PARAMS = COMMON_PARAMS + ("ks", "cs")
P_KS, P_CS = len(COMMON_PARAMS), len(COMMON_PARAMS) + 1


def pack(params) -> np.ndarray:
    """Packed parameter vector of a ``QuarterCarParams``, shape (..., len(PARAMS))."""
    values = [np.asarray(getattr(params, name), dtype=float) for name in PARAMS]
    shape = np.broadcast_shapes(*(v.shape for v in values))
    return np.stack([np.broadcast_to(v, shape) for v in values], axis=-1)


@jit
def strut_rate(p, v_s, v_u):
    """Strut extension rate [m/s] (the negative of the travel rate)."""
    return v_s - v_u


@jit
def evaluate(p, z_s, z_u, v_s, v_u, force_n, semi_active, road_z_m, road_zdot_mps):
    """Forces and accelerations at one state.

    Parameters
    ----------
    p : ndarray, shape (len(PARAMS),)
        Packed parameters.
    z_s, z_u, v_s, v_u : float
        State [m, m, m/s, m/s].
    force_n : float
        Actuator force [N] (extension positive); with ``semi_active`` it acts only while it
        opposes the strut rate.
    semi_active : bool
    road_z_m, road_zdot_mps : float
        Road height [m] and rate [m/s] under the tyre.

    Returns
    -------
    tuple of float
        ``(acc_s, acc_u, applied_force, travel, travel_rate, bump_over, bump_stop, tyre)``
        [m/s^2, m/s^2, N, m, m/s, m, N, N].
    """
    travel = z_u - z_s
    travel_rate = v_u - v_s
    applied = semi_active_force(force_n, v_s - v_u) if semi_active else force_n
    over = past_limits(travel, p[P_TRAVEL_LIMIT])
    bump_stop = p[P_BUMP_STIFFNESS] * over
    penetration = p[P_STATIC_DEFLECTION] + road_z_m - z_u
    tyre = 0.0
    if penetration > 0.0:
        tyre = relu(p[P_KT] * penetration + p[P_CT] * (road_zdot_mps - v_u))
    ms, mu = p[P_MS], p[P_MU]
    # force pushing body up and wheel down (preload balances the body's weight at rest)
    strut = ms * G + p[P_KS] * travel + p[P_CS] * travel_rate + bump_stop + applied
    acc_s = (strut - ms * G) / ms
    acc_u = (tyre - strut - mu * G) / mu
    return acc_s, acc_u, applied, travel, travel_rate, over, bump_stop, tyre


@jit
def accelerations(p, z_s, z_u, v_s, v_u, force_n, semi_active, road_z_m, road_zdot_mps):
    """``(acc_s, acc_u)`` [m/s^2] (arguments as :func:`evaluate`)."""
    r = evaluate(p, z_s, z_u, v_s, v_u, force_n, semi_active, road_z_m, road_zdot_mps)
    return r[0], r[1]


@jit
def outputs(p, z_s, z_u, v_s, v_u, force_n, semi_active, road_z_m, road_zdot_mps, out):
    """Write the output row (layout ``kernel_support.OUTPUTS``) into ``out``."""
    acc_s, _, applied, travel, travel_rate, over, bump_stop, tyre = evaluate(
        p, z_s, z_u, v_s, v_u, force_n, semi_active, road_z_m, road_zdot_mps
    )
    tyre_deflection = road_z_m - z_u
    values = (
        z_s, v_s, acc_s, z_u, v_u, travel, travel_rate, tyre_deflection,
        p[P_KT] * tyre_deflection, 0.0, 0.0, tyre, bump_stop, over, 0.0, 0.0, applied, v_s - v_u,
    )  # fmt: skip
    write_row(out, values)
