"""The model contract: what a model module gives the simulator, the envs and the linear model.

A model is a module (:mod:`.quarter_car`, :mod:`.mcpherson`) that satisfies
:class:`SuspensionModel`; the envs, :mod:`macpherson_gym.sim` and
:mod:`macpherson_gym.envs.linear_model` use it only through these names (mypy checks the two
models against the protocol wherever they are assigned to it).

State. ``STATE_NAMES`` (``N_STATE`` entries): the generalised positions first, then their rates
in the same order, all zero at the static equilibrium on a flat road; the simulator appends the
actuator force (``sim_kernel.FULL_STATE``). The compiled kernels take the width from the model
kernels' ``STATE`` tuples (``model_kernel.N_STATE``); today the two models share one compiled
dispatch (by ``MODEL_ID``), so both have four states, a model of another width needs its own
compiled entry points (see the note at the end).

Outputs. Every model writes the whole output row ``kernel_support.OUTPUTS`` (zeros where an
output does not apply, e.g. camber on the quarter car); ``OUTPUT_NAMES`` =
``kernel_support.LINEAR_OUTPUTS`` are the rows of ``C`` and ``D`` of :meth:`linearize`, and
``OUTPUT_KEYS`` the keys of :meth:`outputs`.

Parameters. A frozen dataclass (``PRESETS`` values, :meth:`preset`) with ``replace(**changes)``,
``packed`` (the kernels' vector, which starts with ``kernel_support.COMMON_PARAMS``: the env
kernels read the travel limit, the static tyre load and the masses there) and the fields the
reward's scales name (``rewards.TERM_TABLE``).

Actuators. ``N_ACTUATORS = 1``: one force along the strut (between the masses), one action.
With two actuators, ``B`` of :meth:`linearize` gets one column per actuator, the force input of
the kernels becomes a tuple, the full state appends one force per actuator (and the lag acts on
each), the action space, the delay buffer and the ``effort`` reward term become per actuator
(``action_space`` of shape (N_ACTUATORS,)), and :class:`.envs.linear_model.LinearModel`'s ``b``,
``bd`` and ``R`` widen to match; nothing of that is written yet.

Note (a model of another state width). numba caches a kernel only when its argument types are
stable across processes, which a jitted function passed as an argument is not; a kernel that
calls a generic, inlined body with a model's jitted functions as arguments from a cached entry
point taking arrays only is (checked with numba 0.68). The generic integrator and step body
would take the model's ``evaluate`` functions so, and each model would own one cached entry
point; that is the next step, not taken yet.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["SuspensionModel", "MODEL_API", "N_ACTUATORS"]

N_ACTUATORS = 1  # actuators of every model (one force along the strut)

#: Names every model module exports (``__all__`` adds its parameter class and any extras).
MODEL_API = (
    "PRESETS",
    "preset",
    "MODEL_ID",
    "STATE_NAMES",
    "N_STATE",
    "N_ACTUATORS",
    "VERTICAL_SHIFT",
    "OUTPUT_NAMES",
    "OUTPUT_KEYS",
    "derivatives",
    "outputs",
    "strut_rate",
    "valid_state",
    "equilibrium",
    "linearize",
    "linear_modes",
)


@runtime_checkable
class SuspensionModel(Protocol):
    """A model module (see the module docs). Arrays are batch-first; units SI (m, rad, N, s).

    Attributes
    ----------
    MODEL_ID : int
        Selects the model in the compiled kernels (``model_kernel.QUARTER_CAR``, ...).
    STATE_NAMES : tuple of str
        The state, positions then rates (``N_STATE`` entries).
    N_STATE : int
    N_ACTUATORS : int
        Force inputs (1).
    VERTICAL_SHIFT : ndarray, shape (N_STATE // 2,)
        Direction in position coordinates of a rigid vertical shift of the whole car [m/m].
    OUTPUT_NAMES : tuple of str
        Rows of ``C`` and ``D`` of :meth:`linearize`.
    OUTPUT_KEYS : tuple of str
        Keys of :meth:`outputs`.
    PRESETS : mapping of str to parameters
    """

    # read-only (properties): a module's tuples and dicts then match covariantly
    @property
    def __name__(self) -> str: ...
    @property
    def MODEL_ID(self) -> int: ...
    @property
    def STATE_NAMES(self) -> tuple[str, ...]: ...
    @property
    def N_STATE(self) -> int: ...
    @property
    def N_ACTUATORS(self) -> int: ...
    @property
    def VERTICAL_SHIFT(self) -> np.ndarray: ...
    @property
    def OUTPUT_NAMES(self) -> tuple[str, ...]: ...
    @property
    def OUTPUT_KEYS(self) -> tuple[str, ...]: ...
    @property
    def PRESETS(self) -> Mapping[str, Any]: ...

    def preset(self, name: str) -> Any:
        """The named parameter set."""

    def derivatives(self, state, force_n, road_z_m, road_zdot_mps, params) -> np.ndarray:
        """Time derivative of the state, shape (..., N_STATE), under the actuator force [N] and
        the road height [m] and rate [m/s] under the tyre."""

    def outputs(self, state, force_n, road_z_m, road_zdot_mps, params) -> dict:
        """Physical outputs at one instant (:data:`OUTPUT_KEYS`), arrays of shape (...)."""

    def strut_rate(self, state, params) -> np.ndarray:
        """Strut extension rate [m/s], shape (...)."""

    def valid_state(self, state, params) -> np.ndarray:
        """True where the state lies in the model's valid range, shape (...)."""

    def equilibrium(self, params=None) -> np.ndarray:
        """The static equilibrium on a flat road (the zero state), shape (N_STATE,)."""

    def linearize(self, params=None) -> tuple[np.ndarray, ...]:
        """``(A, B, E, C, D)`` about the equilibrium: ``B`` (N_STATE, N_ACTUATORS) force [N],
        ``E`` (N_STATE, 2) road ``[z_r, dz_r/dt]``, ``C``/``D`` rows :data:`OUTPUT_NAMES`
        (``D`` columns: force, ``z_r``, ``dz_r/dt``)."""

    def linear_modes(self, params=None) -> dict[str, np.ndarray]:
        """Natural frequencies [Hz] and damping ratios of the passive car."""
