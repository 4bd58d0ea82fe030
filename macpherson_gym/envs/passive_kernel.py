"""Compiled passive pass: the passive car's mean cost on the episode an env has just started.

``reward_normalization="passive"`` divides every reward of an episode by the cost (``-reward``
per step, the failure penalty included) that the passive car, zero actuator command from the
first step to the last, has on the same episode: the same road, speed and car, from the same
start. :func:`passive_cost_of` plays that episode in a work copy of the env's rows of the step
kernel's arrays (:mod:`.step_kernel`), with the same step body, so it is the cost a copy of the
env stepped with zero actions would have, to the last bit
(:func:`macpherson_gym.wrappers.passive_episode_cost` computes it that way, and the tests
compare the two). The sum runs step by step in the order the wrapper adds, so the floating-point
result is the same.

The entry points take the step kernel's four arrays, the work arrays (same shapes as ``floats``
and ``ints``), the env indices to compute and the output vector (one cost per env, written at
the env's index). :func:`passive_serial` and :func:`passive_parallel` (one env per thread) serve
the shipped models; a model with ``KERNELS`` (``models.contract``) adds its pair there, each a
call of :func:`passive_cost_of` with its own functions.
"""

from __future__ import annotations

import numba

from ..models import model_kernel
from ..models.kernel_support import jit
from ..models.model_kernel import derivative, outputs, valid
from ..sim_kernel import FULL_ZEROS
from .step_kernel import (
    C_ACTION,
    C_INFO,
    C_W_FAILURE,
    I_FAILURE,
    I_MODE,
    I_TRUNCATED,
    INFO_REWARD,
    STEP,
    step_env_of,
)

__all__ = [
    "passive_cost_of",
    "passive_env",
    "passive_serial",
    "passive_parallel",
    "passive_kernels_for",
]


@jit(inline=True)
def passive_cost_of(i, config, floats, ints, road, work_f, work_i, derivative, outputs, valid,
                    zeros):  # fmt: skip
    """Mean cost of env ``i``'s episode under zero command, from its current (first) step.

    Env ``i``'s rows are copied into ``work_f`` and ``work_i`` and stepped there to the end of
    the episode (truncation) or to a failure, whose step costs the failure weight; the env's
    own rows are untouched. Model functions and ``zeros`` as for
    :func:`.step_kernel.step_env_of`.
    """
    for j in range(floats.shape[1]):
        work_f[i, j] = floats[i, j]
    for j in range(ints.shape[1]):
        work_i[i, j] = ints[i, j]
    work_f[i, int(config[C_ACTION])] = 0.0
    work_i[i, I_MODE] = STEP
    reward_column = int(config[C_INFO]) + INFO_REWARD
    total, n = 0.0, 0
    while True:
        step_env_of(i, config, work_f, work_i, road, derivative, outputs, valid, zeros)
        n += 1
        if work_i[i, I_FAILURE]:
            return (total - (-config[C_W_FAILURE])) / n
        total = total - work_f[i, reward_column]
        if work_i[i, I_TRUNCATED]:
            return total / n


@jit
def passive_env(i, config, floats, ints, road, work_f, work_i):
    """:func:`passive_cost_of` of the shipped models (a call, not inlined: numba's parallel
    analysis does not take the episode's loop inside a ``prange``)."""
    return passive_cost_of(
        i, config, floats, ints, road, work_f, work_i, derivative, outputs, valid, FULL_ZEROS
    )


@jit
def passive_serial(config, floats, ints, road, work_f, work_i, envs, out):
    """:func:`passive_env` for the envs ``envs``, in one thread."""
    for k in range(envs.shape[0]):
        out[envs[k]] = passive_env(envs[k], config, floats, ints, road, work_f, work_i)


@numba.njit(cache=True, error_model="numpy", parallel=True)
def passive_parallel(config, floats, ints, road, work_f, work_i, envs, out):
    """:func:`passive_env` for the envs ``envs``, on all threads."""
    for k in numba.prange(envs.shape[0]):
        out[envs[k]] = passive_env(envs[k], config, floats, ints, road, work_f, work_i)


def passive_kernels_for(model):
    """A model's compiled ``(passive_serial, passive_parallel)``, or None where its ``KERNELS``
    module has none (the shipped models share this module's)."""
    module = model_kernel.kernel_module(model)
    if module is None:
        return passive_serial, passive_parallel
    pair = getattr(module, "passive_serial", None), getattr(module, "passive_parallel", None)
    return None if None in pair else pair
