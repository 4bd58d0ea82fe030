"""Support for the compiled scalar kernels: the ``jit`` decorator, its cache guard, broadcasting.

Every compiled function of the package is decorated with :func:`jit` (numba ``njit`` with
``cache=True``, so a fresh process loads the machine code from ``__pycache__`` instead of
compiling it, and ``error_model="numpy"``, so a division by zero gives inf/nan as numpy does) and
lives in a file whose name contains ``kernel``. numba invalidates a cached function only when
*its own* file changes, not when a function it calls (and inlined) changes in another file; so
at import :func:`guard_cache` hashes every kernel file and, when any of them changed since the
caches were written, touches them all, which invalidates every cached kernel at once.

:func:`broadcast_rows` is the numpy side of the kernels' batch loops: it broadcasts the
arguments of a numpy-API call (``derivatives(state, force, z, zd, params)`` and friends) to one
batch shape and flattens them to C-contiguous rows for a compiled loop.
"""

from __future__ import annotations

import hashlib
import os
import pathlib

import numba
import numpy as np

__all__ = [
    "jit",
    "guard_cache",
    "broadcast_rows",
    "relu",
    "past_limits",
    "semi_active_force",
    "write_row",
    "G",
    "KERNEL_FILES",
    "COMMON_PARAMS",
    "OUTPUTS",
]

_PACKAGE = pathlib.Path(__file__).resolve().parents[1]
#: Source files holding compiled code (the naming convention the cache guard relies on).
KERNEL_FILES = tuple(sorted(_PACKAGE.rglob("*kernel*.py")))
_STAMP = _PACKAGE / "models" / "__pycache__" / "kernel_sources.sha1"


G = 9.81  # [m/s^2] gravity

#: Leading entries of every model's packed parameter vector (the env kernels read these).
COMMON_PARAMS = (
    "travel_limit_m",  # [m]
    "static_tyre_load_n",  # [N]
    "static_tyre_deflection_m",  # [m]
    "bump_stop_stiffness",  # [N/m]
    "ms",  # [kg]
    "mu",  # [kg]
    "kt",  # [N/m]
    "ct",  # [N s/m]
)
P_TRAVEL_LIMIT, P_STATIC_LOAD, P_STATIC_DEFLECTION, P_BUMP_STIFFNESS, P_MS, P_MU, P_KT, P_CT = range(8)

#: Layout of the kernels' output rows: the models' ``OUTPUT_NAMES`` first, then the extras.
OUTPUTS = (
    "body_disp_m",
    "body_vel_mps",
    "body_acc_mps2",
    "wheel_disp_m",
    "wheel_vel_mps",
    "suspension_travel_m",
    "travel_rate_mps",
    "tyre_deflection_m",
    "dynamic_tyre_load_n",
    "camber_deg",
    "track_change_m",
    "tyre_force_n",
    "bump_stop_force_n",
    "bump_stop_penetration_m",
    "lateral_tyre_force_n",
    "strut_length_change_m",
    "actuator_force_n",  # force acting on the car (after the semi-active rule) [N]
    "strut_rate_mps",
)
N_LINEAR_OUTPUTS = 11  # the first entries, rows of the linearisations' C and D
(O_BODY_DISP, O_BODY_VEL, O_BODY_ACC, O_WHEEL_DISP, O_WHEEL_VEL, O_TRAVEL, O_TRAVEL_RATE,
 O_TYRE_DEFLECTION, O_DYNAMIC_LOAD, O_CAMBER, O_TRACK, O_TYRE_FORCE, O_BUMP_FORCE,
 O_BUMP_PENETRATION, O_LATERAL_FORCE, O_STRUT_CHANGE, O_ACTUATOR_FORCE, O_STRUT_RATE,
 ) = range(len(OUTPUTS))  # fmt: skip


def jit(function):
    """Compile ``function`` lazily with numba (nopython, cached, numpy error model)."""
    return numba.njit(cache=True, error_model="numpy")(function)


@jit
def relu(value):
    """``max(value, 0)`` with numpy's NaN propagation."""
    return 0.0 if value <= 0.0 else value


@jit
def past_limits(travel_m, limit_m):
    """Signed travel beyond ``±limit_m`` [m] (zero inside)."""
    return relu(travel_m - limit_m) - relu(-limit_m - travel_m)


@jit
def semi_active_force(force_n, strut_rate_mps):
    """Force a controllable damper gives [N]: ``force_n`` while it opposes the strut rate, else 0."""
    return force_n if force_n * strut_rate_mps <= 0.0 else 0.0


@jit
def write_row(out, values):
    """Write a tuple of floats into the 1-D array ``out``."""
    for i, value in enumerate(values):
        out[i] = value


def guard_cache() -> bool:
    """Touch every kernel file if any changed since the last import; True if it did.

    Best effort: on a read-only installation nothing is written and nothing can change.
    """
    digest = hashlib.sha1()
    for path in KERNEL_FILES:
        digest.update(path.name.encode() + path.read_bytes())
    stamp = digest.hexdigest()
    try:
        if _STAMP.exists() and _STAMP.read_text() == stamp:
            return False
        for path in KERNEL_FILES:
            os.utime(path)
        _STAMP.parent.mkdir(exist_ok=True)
        _STAMP.write_text(stamp)
    except OSError:
        return False
    return True


def broadcast_rows(state, scalars, packed: np.ndarray):
    """Broadcast a numpy-API call to one batch shape and flatten it to rows.

    Parameters
    ----------
    state : array_like, shape (..., n)
        Model states.
    scalars : sequence of array_like, each shape (...)
        Per-element inputs (force [N], road height [m], road rate [m/s], ...).
    packed : ndarray, shape (..., n_params)
        Packed parameters (one row per element, or one row for all).

    Returns
    -------
    shape : tuple
        The broadcast batch shape.
    state_rows : ndarray, shape (m, n)
    scalar_rows : ndarray, shape (len(scalars), m)
    packed_rows : ndarray, shape (m, n_params)
    """
    state = np.asarray(state, dtype=float)
    scalars = [np.asarray(s, dtype=float) for s in scalars]
    shape = np.broadcast_shapes(state.shape[:-1], packed.shape[:-1], *(s.shape for s in scalars))
    m = int(np.prod(shape, dtype=np.int64))
    state_rows = np.ascontiguousarray(np.broadcast_to(state, shape + state.shape[-1:]).reshape(m, -1))
    scalar_rows = np.empty((len(scalars), m))
    for row, value in zip(scalar_rows, scalars):
        row[:] = np.broadcast_to(value, shape).reshape(m)
    packed_rows = np.ascontiguousarray(np.broadcast_to(packed, shape + packed.shape[-1:]).reshape(m, -1))
    return shape, state_rows, scalar_rows, packed_rows


guard_cache()
