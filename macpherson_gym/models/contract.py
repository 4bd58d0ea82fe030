"""The model contract: what a model module gives the simulator, the envs and the linear model.

A model is a module (:mod:`.quarter_car`, :mod:`.mcpherson`) that satisfies
:class:`SuspensionModel`; the envs, :mod:`macpherson_gym.sim` and
:mod:`macpherson_gym.envs.linear_model` use it only through these names (mypy checks the two
models against the protocol wherever they are assigned to it).

State. ``STATE_NAMES`` (``N_STATE`` entries): the generalised positions first, then their rates
in the same order, all zero at the static equilibrium on a flat road; the simulator appends the
actuator force (a full state of ``sim_kernel.full_width(model) = N_STATE + 1`` floats). The
integrator (``sim_kernel``) and the env step kernel (``envs.step_kernel``) take the width, and
the physics, from the model: their bodies are generic over the model's compiled functions.

Kernels. A model's compiled side is three scalar functions of one signature each over the state
as a tuple, ``derivative``, ``outputs`` and ``valid`` (``model_kernel``'s module docs), and the
cached entry points that call the generic bodies with them (numba caches a kernel only when its
argument types are stable across processes, which a jitted function passed as an argument is
not; an entry point taking arrays only, which calls a generic, inlined body with the model's
functions, is): ``evaluate_loop`` (``model_kernel.evaluate_body``, the numpy API's loop),
``derivative_rows`` and ``step_rows`` (``sim_kernel.derivative_body``, ``step_body``),
``step_serial`` and ``step_parallel`` (``step_kernel.step_env_of``), with the signatures of the
shipped ones, each a call of one line; ``passive_serial`` and ``passive_parallel``
(``envs.passive_kernel.passive_cost_of``) only for ``reward_normalization="passive"``. The two
shipped models share one set (``model_kernel``'s dispatch by ``MODEL_ID``, so both have four
states; their entry points are those of ``model_kernel``, ``sim_kernel``, ``step_kernel`` and
``passive_kernel``, found when the model has no ``KERNELS``).
A new model names the module of its entry points in ``KERNELS`` (a dotted module name, imported
when first asked for: ``step_kernel.kernels_for``, ``sim_kernel.row_kernels``,
``model_kernel.kernel_module``), sets ``MODEL_ID`` to the variant its kernels are compiled for (0
for one) and, outside the package, guards its cache with ``kernel_support.guard_cache``. The
test-only seat car ``tests/models/_wide_model.py`` (six states) is the worked example.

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
        Selects the model among the variants its compiled kernels hold
        (``model_kernel.QUARTER_CAR``, ``model_kernel.MCPHERSON``; 0 for a model of its own).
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
