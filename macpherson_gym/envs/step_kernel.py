"""Compiled env step over a batch: actuator delay, RK4, outputs, failure, observation, reward.

One call advances every env of a batch by one control period, or, as its ``mode`` says, starts
its episode (the state is set to the equilibrium and the first observation computed) or leaves
it alone. The single env calls :func:`step_serial` with a batch of one, the vector env calls
:func:`step_parallel` (the same body, :func:`step_env`, in a ``prange`` loop), so both run the
same machine code on the same numbers.

Four arguments (few, because numba's dispatch costs ~0.2 us per argument, which the single env
pays every step); row ``i`` is env ``i``:

=============  =============  ================================================================
array          shape          content
=============  =============  ================================================================
``config``     (C,)           settings shared by the batch (:data:`CONFIG`), then each
                              observation channel's scale, then its output-row index
``floats``     (N, F)         columns (offsets in ``config``): model state and actuator force
                              (5) and delay buffer (D actions, oldest first); packed model
                              parameters; the clipped action; the observation before sensor
                              noise (kept on a failure); ``info``: reward, the 6 negated reward
                              terms, the output row (``kernel_support.OUTPUTS``), road height [m]
``ints``       (N, 5)         int64: control steps taken, steps in the episode, failure code
                              (:data:`FAILURES`), truncated, mode (:data:`STEP`, :data:`START`,
                              :data:`SKIP`)
``road``       (N, 2, G)      road height [m] and rate [m/s] on the half-substep grid
                              (float64, or float32 to save memory)
=============  =============  ================================================================
"""

from __future__ import annotations

import math

import numba

from ..models.kernel_support import (
    O_BODY_ACC,
    O_BUMP_PENETRATION,
    O_CAMBER,
    O_DYNAMIC_LOAD,
    O_TRAVEL,
    OUTPUTS,
    P_STATIC_LOAD,
    P_TRAVEL_LIMIT,
    jit,
)
from ..models.model_kernel import outputs, valid
from ..sim_kernel import rk4

__all__ = [
    "CONFIG",
    "I_STEP",
    "I_N_STEPS",
    "I_FAILURE",
    "I_TRUNCATED",
    "I_MODE",
    "N_CONFIG",
    "FAILURES",
    "PAST_END",
    "INFO_OFFSET",
    "N_INFO",
    "STEP",
    "START",
    "SKIP",
    "step_env",
    "step_serial",
    "step_parallel",
]

STEP, START, SKIP = 0, 1, 2  # what the kernel does with an env (``mode``)

#: Entries of the ``config`` vector (``col_*``: column offsets in ``floats``).
CONFIG = (
    "model", "h", "substeps", "time_constant_s", "force_limit_n", "semi_active", "delay_steps",
    "preview", "points_per_step", "n_channels", "w_comfort", "w_handling", "w_camber",
    "w_travel", "w_effort", "w_bump_stop", "w_failure", "failure_travel_factor",
    "failure_acc_mps2", "bump_stop_scale_m", "preview_scale_m", "col_params", "col_action",
    "col_obs", "col_info",
)  # fmt: skip
(C_MODEL, C_H, C_SUBSTEPS, C_TAU, C_FORCE_LIMIT, C_SEMI, C_DELAY, C_PREVIEW, C_PPS, C_CHANNELS,
 C_W, C_W_FAILURE, C_TRAVEL_FACTOR, C_ACC_LIMIT, C_BUMP_SCALE, C_PREVIEW_SCALE, C_PARAMS,
 C_ACTION, C_OBS, C_INFO,
 ) = (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 16, 17, 18, 19, 20, 21, 22, 23, 24)  # fmt: skip
N_CONFIG = len(CONFIG)  # the channels' scales and output indices follow
I_STEP, I_N_STEPS, I_FAILURE, I_TRUNCATED, I_MODE = range(5)  # columns of ``ints``
#: Failure codes (index) and their reasons.
FAILURES = (
    "",
    "non-finite state, or state outside the model's valid range",
    "non-finite output",
    "suspension travel beyond {limit:g} m",
    "body acceleration beyond {acc:g} m/s^2",
)
PAST_END = len(FAILURES)  # failure code of a step asked for after the episode's last one
INFO_OFFSET = 7  # the output row starts here in ``info`` (after reward and terms)
N_INFO = INFO_OFFSET + len(OUTPUTS) + 1  # ... and the road height ends it


@jit(inline=True)
def _observe(config, floats, i, road, grid):
    """Observation of env ``i`` at road grid index ``grid`` (from its output row)."""
    n_ch, delay, preview = int(config[C_CHANNELS]), int(config[C_DELAY]), int(config[C_PREVIEW])
    obs, out = int(config[C_OBS]), int(config[C_INFO]) + INFO_OFFSET
    for j in range(n_ch):
        channel = int(config[N_CONFIG + n_ch + j])
        floats[i, obs + j] = floats[i, out + channel] / config[N_CONFIG + j]
    for j in range(delay):
        floats[i, obs + n_ch + j] = floats[i, 5 + j]
    here, pps, scale = road[i, 0, grid], int(config[C_PPS]), config[C_PREVIEW_SCALE]
    for j in range(preview):
        floats[i, obs + n_ch + delay + j] = (road[i, 0, grid + (j + 1) * pps] - here) / scale


@jit(inline=True)
def _failure(config, floats, i, out, travel_limit):
    """Failure code of env ``i``'s output row, which starts at column ``out``."""
    for j in range(len(OUTPUTS)):
        if not math.isfinite(floats[i, out + j]):
            return 2
    if abs(floats[i, out + O_TRAVEL]) > config[C_TRAVEL_FACTOR] * travel_limit:
        return 3
    if abs(floats[i, out + O_BODY_ACC]) > config[C_ACC_LIMIT]:
        return 4
    return 0


@jit(inline=True)
def _reward(config, p, action, floats, i):
    """Write env ``i``'s negated weighted reward terms and their sum into its ``info``."""
    info = int(config[C_INFO])
    out = info + INFO_OFFSET
    acc, camber = floats[i, out + O_BODY_ACC], floats[i, out + O_CAMBER]
    load_ratio = floats[i, out + O_DYNAMIC_LOAD] / p[P_STATIC_LOAD]
    travel_ratio = floats[i, out + O_TRAVEL] / p[P_TRAVEL_LIMIT]
    bump_ratio = floats[i, out + O_BUMP_PENETRATION] / config[C_BUMP_SCALE]
    squares = (acc * acc, load_ratio * load_ratio, camber * camber, travel_ratio * travel_ratio,
               action * action, bump_ratio * bump_ratio)  # fmt: skip
    total = 0.0
    for j, square in enumerate(squares):
        term = -(config[C_W + j] * square)
        floats[i, info + 1 + j] = term
        total = total + term
    floats[i, info] = total


@jit(inline=True)
def _start(config, floats, ints, road, i, model, p):
    """Begin the episode of env ``i`` (its road and step count limit are already set)."""
    for j in range(int(config[C_PARAMS])):
        floats[i, j] = 0.0  # the equilibrium, at rest, no force, empty delay buffer
    ints[i, I_STEP] = ints[i, I_FAILURE] = ints[i, I_TRUNCATED] = 0
    info = int(config[C_INFO])
    for j in range(INFO_OFFSET):
        floats[i, info + j] = 0.0
    z, zd = road[i, 0, 0], road[i, 1, 0]
    outputs(model, p, 0.0, 0.0, 0.0, 0.0, 0.0, False, z, zd, floats, i, info + INFO_OFFSET)
    floats[i, info + INFO_OFFSET + len(OUTPUTS)] = z
    _observe(config, floats, i, road, 0)


@jit
def step_env(i, config, floats, ints, road):
    """Advance env ``i`` by one control period, or start its episode; see the module docs.

    Rows are indexed in place (``floats[i, j]``), not sliced, but for the parameters: each array
    view costs an atomic reference-count update, which threads sharing the arrays contend for.
    """
    model, mode = int(config[C_MODEL]), ints[i, I_MODE]
    p = floats[i, int(config[C_PARAMS]) : int(config[C_ACTION])]
    if mode == START:
        _start(config, floats, ints, road, i, model, p)
        return
    if mode == SKIP:
        return
    k = ints[i, I_STEP]
    if k >= ints[i, I_N_STEPS]:  # past the end of the episode (and of its road): do nothing
        ints[i, I_FAILURE], ints[i, I_TRUNCATED] = PAST_END, 1
        return
    semi, delay, pps = config[C_SEMI] > 0.0, int(config[C_DELAY]), int(config[C_PPS])
    action, force_limit = floats[i, int(config[C_ACTION])], config[C_FORCE_LIMIT]
    if delay:
        command = floats[i, 5] * force_limit
        for j in range(delay - 1):
            floats[i, 5 + j] = floats[i, 6 + j]
        floats[i, 4 + delay] = action
    else:
        command = action * force_limit
    state = (floats[i, 0], floats[i, 1], floats[i, 2], floats[i, 3], floats[i, 4])
    x = rk4(model, p, semi, config[C_TAU], config[C_H], int(config[C_SUBSTEPS]), state, command,
            road, i, k * pps)  # fmt: skip
    ints[i, I_STEP] = k + 1
    ints[i, I_TRUNCATED] = 1 if k + 1 >= ints[i, I_N_STEPS] else 0
    finite = True
    for value in x:
        finite = finite and math.isfinite(value)
    if not (finite and valid(model, p, x[1])):
        ints[i, I_FAILURE] = 1
        return
    grid = (k + 1) * pps
    out = int(config[C_INFO]) + INFO_OFFSET
    z, zd = road[i, 0, grid], road[i, 1, grid]
    outputs(model, p, x[0], x[1], x[2], x[3], x[4], semi, z, zd, floats, i, out)
    floats[i, out + len(OUTPUTS)] = z
    ints[i, I_FAILURE] = _failure(config, floats, i, out, p[P_TRAVEL_LIMIT])
    if ints[i, I_FAILURE]:
        return
    for j in range(5):
        floats[i, j] = x[j]
    _reward(config, p, action, floats, i)
    _observe(config, floats, i, road, grid)


@jit
def step_serial(config, floats, ints, road):
    """:func:`step_env` for every env of the batch, in one thread (arguments: module docs)."""
    for i in range(floats.shape[0]):
        step_env(i, config, floats, ints, road)


@numba.njit(cache=True, error_model="numpy", parallel=True)
def step_parallel(config, floats, ints, road):
    """:func:`step_env` for every env of the batch, on all threads (arguments: module docs)."""
    for i in numba.prange(floats.shape[0]):
        step_env(i, config, floats, ints, road)
