"""Compiled side of the test-only seat car (:mod:`tests.models._wide_model`): its scalar physics
in the form the generic kernels take (``model_kernel``'s module docs) and its cached entry
points, each a call of a generic body of ``model_kernel``, ``sim_kernel`` or ``step_kernel``.

This is all a model of a new state width writes to run through the integrator and the env step
kernel: nothing of those is edited, the width (6 states, 7 with the actuator force) comes from
:data:`FULL_ZEROS` and the state tuples.
"""

from __future__ import annotations

import pathlib

import numba
import numpy as np

from macpherson_gym import sim_kernel
from macpherson_gym.envs import step_kernel
from macpherson_gym.models import kernel_support as ks
from macpherson_gym.models import model_kernel
from macpherson_gym.models.kernel_support import G, jit

__all__ = [
    "STATE",
    "PARAMS",
    "N_STATE",
    "FULL_ZEROS",
    "pack",
    "strut_forces",
    "derivative",
    "outputs",
    "valid",
    "evaluate_loop",
    "derivative_rows",
    "step_rows",
    "step_serial",
    "step_parallel",
]

_FILE = pathlib.Path(__file__)
# the entry points inline the package's generic bodies: recompile them when those change
ks.guard_cache((_FILE,), _FILE.parent / "__pycache__" / f"{_FILE.stem}.kernel_sources.sha1")

#: The state [m, m, m, m/s, m/s, m/s]: body, wheel and seat heave, then their rates.
STATE = ("z_s", "z_u", "z_c", "v_s", "v_u", "v_c")
N_STATE = len(STATE)
STATE_ZEROS = (0.0,) * N_STATE
FULL_ZEROS = (0.0,) * (N_STATE + 1)  # the full state: the model's, then the actuator force
#: Entries of the packed parameter vector (units as in ``SeatCarParams``).
PARAMS = ks.COMMON_PARAMS + ("mc", "ks", "cs", "kc", "cc")
P_MC, P_KS, P_CS = PARAMS.index("mc"), PARAMS.index("ks"), PARAMS.index("cs")
P_KC, P_CC = PARAMS.index("kc"), PARAMS.index("cc")


def pack(params) -> np.ndarray:
    """Packed parameter vector of a ``SeatCarParams``, shape (..., len(PARAMS))."""
    return ks.stack_params([getattr(params, name) for name in PARAMS])


@jit(inline=True)
def strut_forces(p, x, force_n, semi_active, road_z_m, road_zdot_mps):
    """Forces at state ``x`` (a tuple of at least :data:`N_STATE` floats).

    Returns ``(strut, seat, tyre, applied, bump_over, bump_stop)`` [N, N, N, N, m, N]: the strut
    force pushing body and wheel apart, the seat mount force pushing seat and body apart (both
    with their preloads), the tyre force and the actuator force acting (after the semi-active
    rule), the travel past the limits and the bump-stop force.
    """
    z_s, z_u, z_c, v_s, v_u, v_c = x[0], x[1], x[2], x[3], x[4], x[5]
    travel, travel_rate = z_u - z_s, v_u - v_s
    applied = ks.semi_active_force(force_n, v_s - v_u) if semi_active else force_n
    over = ks.past_limits(travel, p[ks.P_TRAVEL_LIMIT])
    bump_stop = p[ks.P_BUMP_STIFFNESS] * over
    penetration = p[ks.P_STATIC_DEFLECTION] + road_z_m - z_u
    tyre = 0.0
    if penetration > 0.0:
        tyre = ks.relu(p[ks.P_KT] * penetration + p[ks.P_CT] * (road_zdot_mps - v_u))
    mc = p[P_MC]
    seat = mc * G + p[P_KC] * (z_s - z_c) + p[P_CC] * (v_s - v_c)
    strut = (p[ks.P_MS] + mc) * G + p[P_KS] * travel + p[P_CS] * travel_rate + bump_stop + applied
    return strut, seat, tyre, applied, over, bump_stop


@jit(inline=True)
def derivative(model, p, x, force_n, semi_active, road_z_m, road_zdot_mps):
    """Time derivative of state ``x`` (``model``: ignored, one variant)."""
    strut, seat, tyre, _, _, _ = strut_forces(p, x, force_n, semi_active, road_z_m, road_zdot_mps)
    ms, mu, mc = p[ks.P_MS], p[ks.P_MU], p[P_MC]
    acc_s = (strut - seat - ms * G) / ms
    acc_u = (tyre - strut - mu * G) / mu
    acc_c = (seat - mc * G) / mc
    return x[3], x[4], x[5], acc_s, acc_u, acc_c


@jit(inline=True)
def outputs(model, p, x, force_n, semi_active, road_z_m, road_zdot_mps, out, row, start):
    """Write the output row (``kernel_support.OUTPUTS``) of state ``x`` into
    ``out[row, start:]``; the body is the sprung mass, the seat has no output of its own."""
    strut, seat, tyre, applied, over, bump_stop = strut_forces(
        p, x, force_n, semi_active, road_z_m, road_zdot_mps
    )
    z_s, z_u, v_s, v_u = x[0], x[1], x[3], x[4]
    tyre_deflection = road_z_m - z_u
    out[row, start + ks.O_BODY_DISP] = z_s
    out[row, start + ks.O_BODY_VEL] = v_s
    out[row, start + ks.O_BODY_ACC] = (strut - seat - p[ks.P_MS] * G) / p[ks.P_MS]
    out[row, start + ks.O_WHEEL_DISP] = z_u
    out[row, start + ks.O_WHEEL_VEL] = v_u
    out[row, start + ks.O_TRAVEL] = z_u - z_s
    out[row, start + ks.O_TRAVEL_RATE] = v_u - v_s
    out[row, start + ks.O_TYRE_DEFLECTION] = tyre_deflection
    out[row, start + ks.O_DYNAMIC_LOAD] = p[ks.P_KT] * tyre_deflection
    out[row, start + ks.O_CAMBER] = 0.0
    out[row, start + ks.O_TRACK] = 0.0
    out[row, start + ks.O_TYRE_FORCE] = tyre
    out[row, start + ks.O_BUMP_FORCE] = bump_stop
    out[row, start + ks.O_BUMP_PENETRATION] = over
    out[row, start + ks.O_LATERAL_FORCE] = 0.0
    out[row, start + ks.O_STRUT_CHANGE] = 0.0
    out[row, start + ks.O_ACTUATOR_FORCE] = applied
    out[row, start + ks.O_STRUT_RATE] = v_s - v_u


@jit(inline=True)
def valid(model, p, x):
    """True everywhere: the linear car has no geometric limit."""
    return True


# ---------------------------------------------------------------- entry points (arrays only)
@jit
def evaluate_loop(model, packed, state, forces, road_z, road_zd, semi_active, out):
    """``model_kernel.evaluate_body`` of this model (the numpy API's loop)."""
    z, zd, semi = road_z, road_zd, semi_active
    model_kernel.evaluate_body(
        derivative, outputs, valid, STATE_ZEROS, model, packed, state, forces, z, zd, semi, out
    )


@jit
def derivative_rows(model, packed, state, commands, road_z, road_zd, semi_active, tau, out):
    """``sim_kernel.derivative_body`` of this model."""
    z, zd, semi = road_z, road_zd, semi_active
    sim_kernel.derivative_body(
        derivative, FULL_ZEROS, model, packed, state, commands, z, zd, semi, tau, out
    )


@jit
def step_rows(model, packed, state, commands, road, semi_active, tau, h, substeps, out):
    """``sim_kernel.step_body`` of this model."""
    semi, n = semi_active, substeps
    sim_kernel.step_body(
        derivative, FULL_ZEROS, model, packed, state, commands, road, semi, tau, h, n, out
    )


@jit
def step_serial(config, floats, ints, road):
    """``step_kernel.step_env_of`` of this model for every env of the batch, in one thread."""
    for i in range(floats.shape[0]):
        step_kernel.step_env_of(
            i, config, floats, ints, road, derivative, outputs, valid, FULL_ZEROS
        )


@numba.njit(cache=True, error_model="numpy", parallel=True)
def step_parallel(config, floats, ints, road):
    """``step_kernel.step_env_of`` of this model for every env of the batch, on all threads."""
    for i in numba.prange(floats.shape[0]):
        step_kernel.step_env_of(
            i, config, floats, ints, road, derivative, outputs, valid, FULL_ZEROS
        )
