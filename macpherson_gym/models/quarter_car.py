"""The classic linear 2-DOF quarter car with a force actuator between the masses.

State (batch-first, shape ``(..., 4)``), displacements measured from the static equilibrium on a
flat road, z up:

====  ==========  =====  ===========================================
index name        unit   meaning
====  ==========  =====  ===========================================
0     ``z_s``     m      body (sprung mass) vertical displacement
1     ``z_u``     m      wheel (unsprung mass) vertical displacement
2     ``v_s``     m/s    body vertical velocity
3     ``v_u``     m/s    wheel vertical velocity
====  ==========  =====  ===========================================

Suspension travel is ``z_u - z_s`` (positive in jounce), the actuator force pushes the masses
apart (positive in extension), the tyre is a unilateral spring-damper on its penetration below
the road and bump stops are stiff linear springs past ``±travel_limit_m``. Gravity and the
spring preload are modelled explicitly, so lift-off happens at the right load.

Examples
--------
>>> from macpherson_gym.models import quarter_car
>>> modes = quarter_car.linear_modes()
>>> [round(float(f), 2) for f in modes["frequency_hz"]]
[1.23, 7.81]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validation import check_range
from . import quarter_car_kernel
from .contract import N_ACTUATORS

# G stays importable from here (benchmarks.runs and .validation_linear, tests/test_sweep.py)
from .kernel_support import LINEAR_OUTPUTS, O_STRUT_RATE, OUTPUTS
from .linear import modes_from_state_matrix
from .model_kernel import QUARTER_CAR, ROW_OUTPUTS, evaluate_rows
from .params_base import ParamsBase

#: The contract's names (``contract.MODEL_API``; literal, so that mypy checks the module
#: against ``contract.SuspensionModel``) and the parameter class.
__all__ = [
    "QuarterCarParams",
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
]

MODEL_ID = QUARTER_CAR  # selects this model in the compiled kernels
STATE_NAMES = quarter_car_kernel.STATE
N_STATE = len(STATE_NAMES)
#: Direction in position coordinates of a rigid vertical shift of the whole car.
VERTICAL_SHIFT = np.array([1.0, 1.0])
#: Rows of ``C`` and ``D`` from :func:`linearize` (and keys of :func:`outputs`).
OUTPUT_NAMES = LINEAR_OUTPUTS
#: Keys of :func:`outputs`.
OUTPUT_KEYS = OUTPUT_NAMES + ("tyre_force_n", "bump_stop_force_n", "bump_stop_penetration_m")


@dataclass(frozen=True)
class QuarterCarParams(ParamsBase):
    """Parameters of the linear quarter car (validated on construction).

    Fields may be floats or arrays broadcastable to a batch (per-env domain randomisation).
    """

    ms: float = 422.0  # [kg] sprung (body) mass
    mu: float = 87.5  # [kg] unsprung (wheel) mass
    ks: float = 28_000.0  # [N/m] suspension spring
    cs: float = 2_000.0  # [N s/m] suspension damper
    kt: float = 190_000.0  # [N/m] tyre vertical stiffness
    ct: float = 0.0  # [N s/m] tyre vertical damping
    travel_limit_m: float = 0.1  # [m] bump stops engage past ±this suspension travel
    bump_stop_stiffness: float = 500_000.0  # [N/m] bump-stop spring past the limit

    def __post_init__(self) -> None:
        for name in ("ms", "mu", "ks", "kt", "travel_limit_m", "bump_stop_stiffness"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        for name in ("cs", "ct"):
            check_range(name, getattr(self, name), 0.0)
        check_range("travel_limit_m", self.travel_limit_m, 0.0, 1.0, low_open=True)

    @cached_property
    def packed(self) -> np.ndarray:
        """Parameters packed for the compiled kernels, shape (..., len(PARAMS)) (see
        :mod:`.quarter_car_kernel`)."""
        return quarter_car_kernel.pack(self)


PRESETS = {
    # masses from the quarter-car source paper; ks, cs, kt assumed (the paper gives none)
    "swift": QuarterCarParams(),
    # the parameter set most active-suspension papers use
    "benchmark": QuarterCarParams(ms=300.0, mu=60.0, ks=16_000.0, cs=1_000.0, kt=190_000.0),
}


def preset(name: str) -> QuarterCarParams:
    """Return the named parameter preset (``"swift"``, the default, or ``"benchmark"``)."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)!r}, got {name!r}")
    return PRESETS[name]


def derivatives(state, force_n, road_z_m, road_zdot_mps, params: QuarterCarParams):
    """Time derivative of the state.

    Parameters
    ----------
    state : ndarray, shape (..., 4)
        ``[z_s, z_u, v_s, v_u]`` [m, m, m/s, m/s].
    force_n : ndarray, shape (...)
        Actuator force applied between the masses [N], positive in extension.
    road_z_m, road_zdot_mps : ndarray, shape (...)
        Road height [m] and its time rate [m/s] under the tyre.
    params : QuarterCarParams

    Returns
    -------
    ndarray, shape (..., 4)
    """
    rows = evaluate_rows(QUARTER_CAR, params.packed, state, force_n, road_z_m, road_zdot_mps)
    return np.ascontiguousarray(rows[..., :ROW_OUTPUTS])


def strut_rate(state, params: QuarterCarParams):
    """Rate of strut extension [m/s] (the negative of the travel rate), shape (...)."""
    rows = evaluate_rows(QUARTER_CAR, params.packed, state, 0.0, 0.0, 0.0)
    return rows[..., ROW_OUTPUTS + O_STRUT_RATE]


def outputs(state, force_n, road_z_m, road_zdot_mps, params: QuarterCarParams) -> dict:
    """Physical outputs at one instant, each an array of shape (...).

    Keys: :data:`OUTPUT_NAMES` plus ``tyre_force_n`` (total vertical tyre force, unilateral),
    ``bump_stop_force_n`` and ``bump_stop_penetration_m`` (past the travel limit, signed).
    """
    rows = evaluate_rows(QUARTER_CAR, params.packed, state, force_n, road_z_m, road_zdot_mps)
    return {key: rows[..., ROW_OUTPUTS + OUTPUTS.index(key)] for key in OUTPUT_KEYS}


def valid_state(state, params: QuarterCarParams):
    """True everywhere: the linear model has no geometric limit (shape (...))."""
    return np.ones(np.shape(state)[:-1], dtype=bool)


def equilibrium(params: QuarterCarParams | None = None) -> np.ndarray:
    """Static equilibrium on a flat road: the zero state (displacements are measured from it)."""
    return np.zeros(4)


def linearize(params: QuarterCarParams | None = None):
    """State-space model about the static equilibrium (tyre in contact, bump stops free).

    Returns
    -------
    A : ndarray, shape (4, 4)
    B : ndarray, shape (4, 1)
        Actuator force input [N].
    E : ndarray, shape (4, 2)
        Road disturbance ``[z_r, dz_r/dt]`` [m, m/s].
    C : ndarray, shape (len(OUTPUT_NAMES), 4)
    D : ndarray, shape (len(OUTPUT_NAMES), 3)
        Feedthrough of ``[force, z_r, dz_r/dt]``.
    """
    p = params or PRESETS["swift"]
    ms, mu, ks, cs, kt, ct = p.ms, p.mu, p.ks, p.cs, p.kt, p.ct
    acc_s = np.array([-ks, ks, -cs, cs]) / ms
    acc_u = np.array([ks, -(ks + kt), cs, -(cs + ct)]) / mu
    a = np.vstack([[0, 0, 1, 0], [0, 0, 0, 1], acc_s, acc_u])
    b = np.array([[0.0], [0.0], [1.0 / ms], [-1.0 / mu]])
    e = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [kt / mu, ct / mu]])
    rows = {
        "body_disp_m": ([1, 0, 0, 0], [0, 0, 0]),
        "body_vel_mps": ([0, 0, 1, 0], [0, 0, 0]),
        "body_acc_mps2": (acc_s, [1.0 / ms, 0, 0]),
        "wheel_disp_m": ([0, 1, 0, 0], [0, 0, 0]),
        "wheel_vel_mps": ([0, 0, 0, 1], [0, 0, 0]),
        "suspension_travel_m": ([-1, 1, 0, 0], [0, 0, 0]),
        "travel_rate_mps": ([0, 0, -1, 1], [0, 0, 0]),
        "tyre_deflection_m": ([0, -1, 0, 0], [0, 1, 0]),
        "dynamic_tyre_load_n": ([0, -kt, 0, 0], [0, kt, 0]),
        "camber_deg": ([0, 0, 0, 0], [0, 0, 0]),
        "track_change_m": ([0, 0, 0, 0], [0, 0, 0]),
    }
    c = np.array([rows[n][0] for n in OUTPUT_NAMES], dtype=float)
    d = np.array([rows[n][1] for n in OUTPUT_NAMES], dtype=float)
    return a, b, e, c, d


def linear_modes(params: QuarterCarParams | None = None) -> dict[str, np.ndarray]:
    """Natural frequencies [Hz] and damping ratios of the passive car, body mode first."""
    return modes_from_state_matrix(linearize(params)[0])
