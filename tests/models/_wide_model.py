"""A test-only model of six states: the linear quarter car with a seat (3 masses).

It satisfies ``macpherson_gym.models.contract.SuspensionModel`` completely and shows that a
model of another state width runs through the integrator and the env step kernel unedited: its
compiled side is :mod:`tests.models._wide_model_kernel`, named by :data:`KERNELS`.

State (batch-first, shape ``(..., 6)``), displacements from the static equilibrium on a flat
road, z up:

=====  ==========  =====  ==========================================
index  name        unit   meaning
=====  ==========  =====  ==========================================
0      ``z_s``     m      body (sprung mass) vertical displacement
1      ``z_u``     m      wheel (unsprung mass) vertical displacement
2      ``z_c``     m      seat (with its occupant) vertical displacement
3      ``v_s``     m/s    body vertical velocity
4      ``v_u``     m/s    wheel vertical velocity
5      ``v_c``     m/s    seat vertical velocity
=====  ==========  =====  ==========================================

The seat sits on the body on a linear spring ``kc`` and damper ``cc``; the strut (spring ``ks``,
damper ``cs``, the actuator, bump stops past ``±travel_limit_m``) and the unilateral tyre are
those of the quarter car. The body is the sprung mass ``ms`` alone; the suspension carries the
body and the seat. The outputs are the quarter car's (the body's acceleration, not the seat's).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from macpherson_gym._validation import check_range
from macpherson_gym.models.contract import N_ACTUATORS
from macpherson_gym.models.kernel_support import LINEAR_OUTPUTS, O_STRUT_RATE, OUTPUTS, G
from macpherson_gym.models.linear import modes_from_state_matrix
from macpherson_gym.models.model_kernel import evaluate_rows_with
from macpherson_gym.models.params_base import FloatArray, ParamsBase
from tests.models import _wide_model_kernel as kernel

__all__ = [
    "SeatCarParams",
    "KERNELS",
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

KERNELS = kernel.__name__  # the module of the compiled entry points
MODEL_ID = 0  # the one variant its kernels hold
STATE_NAMES = kernel.STATE
N_STATE = len(STATE_NAMES)
#: Direction in position coordinates of a rigid vertical shift of the whole car.
VERTICAL_SHIFT = np.array([1.0, 1.0, 1.0])
OUTPUT_NAMES = LINEAR_OUTPUTS
OUTPUT_KEYS = OUTPUT_NAMES + ("tyre_force_n", "bump_stop_force_n", "bump_stop_penetration_m")


@dataclass(frozen=True)
class SeatCarParams(ParamsBase):
    """Parameters of the seat car (validated on construction); floats or broadcastable arrays."""

    ms: FloatArray = 422.0  # [kg] sprung (body) mass, the seat excluded
    mu: FloatArray = 87.5  # [kg] unsprung (wheel) mass
    mc: FloatArray = 25.0  # [kg] seat and occupant (a quarter of them)
    ks: FloatArray = 28_000.0  # [N/m] suspension spring
    cs: FloatArray = 2_000.0  # [N s/m] suspension damper
    kc: FloatArray = 20_000.0  # [N/m] seat spring
    cc: FloatArray = 400.0  # [N s/m] seat damper
    kt: FloatArray = 190_000.0  # [N/m] tyre vertical stiffness
    ct: FloatArray = 0.0  # [N s/m] tyre vertical damping
    travel_limit_m: FloatArray = 0.1  # [m] bump stops engage past ±this suspension travel
    bump_stop_stiffness: FloatArray = 500_000.0  # [N/m] bump-stop spring past the limit

    def __post_init__(self) -> None:
        for name in ("ms", "mu", "mc", "ks", "kc", "kt", "bump_stop_stiffness"):
            check_range(name, getattr(self, name), 0.0, low_open=True)
        for name in ("cs", "cc", "ct"):
            check_range(name, getattr(self, name), 0.0)
        check_range("travel_limit_m", self.travel_limit_m, 0.0, 1.0, low_open=True)

    @cached_property
    def static_tyre_load_n(self) -> FloatArray:
        """Tyre load at rest on a flat road [N]: body, wheel and seat."""
        return (self.ms + self.mu + self.mc) * G

    @cached_property
    def packed(self) -> np.ndarray:
        """Parameters packed for the compiled kernels, shape (..., len(kernel.PARAMS))."""
        return kernel.pack(self)


PRESETS = {"default": SeatCarParams(), "soft_seat": SeatCarParams(kc=8_000.0, cc=250.0)}


def preset(name: str) -> SeatCarParams:
    """The named parameter preset (``"default"`` or ``"soft_seat"``)."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)!r}, got {name!r}")
    return PRESETS[name]


def _rows(state, force_n, road_z_m, road_zdot_mps, params: SeatCarParams) -> np.ndarray:
    args = (params.packed, state, force_n, road_z_m, road_zdot_mps)
    return evaluate_rows_with(kernel.evaluate_loop, N_STATE, MODEL_ID, *args)


def derivatives(state, force_n, road_z_m, road_zdot_mps, params: SeatCarParams) -> np.ndarray:
    """Time derivative of the state (shape (..., 6)) under the actuator force [N] and the road
    height [m] and rate [m/s] under the tyre."""
    rows = _rows(state, force_n, road_z_m, road_zdot_mps, params)
    return np.ascontiguousarray(rows[..., :N_STATE])


def outputs(state, force_n, road_z_m, road_zdot_mps, params: SeatCarParams) -> dict:
    """Physical outputs at one instant (:data:`OUTPUT_KEYS`), arrays of shape (...)."""
    rows = _rows(state, force_n, road_z_m, road_zdot_mps, params)
    return {key: rows[..., N_STATE + OUTPUTS.index(key)] for key in OUTPUT_KEYS}


def strut_rate(state, params: SeatCarParams) -> np.ndarray:
    """Strut extension rate [m/s], shape (...)."""
    return _rows(state, 0.0, 0.0, 0.0, params)[..., N_STATE + O_STRUT_RATE]


def valid_state(state, params: SeatCarParams) -> np.ndarray:
    """True everywhere (no geometric limit), shape (...)."""
    return np.ones(np.shape(state)[:-1], dtype=bool)


def equilibrium(params: SeatCarParams | None = None) -> np.ndarray:
    """The static equilibrium on a flat road: the zero state, shape (6,)."""
    return np.zeros(N_STATE)


def linearize(params: SeatCarParams | None = None) -> tuple[np.ndarray, ...]:
    """``(A, B, E, C, D)`` about the equilibrium (tyre in contact, bump stops free): ``B`` (6, 1)
    force [N], ``E`` (6, 2) road ``[z_r, dz_r/dt]``, ``C`` (11, 6) and ``D`` (11, 3) rows
    :data:`OUTPUT_NAMES`, ``D`` columns force, ``z_r``, ``dz_r/dt``."""
    p = params or PRESETS["default"]
    ms, mu, mc, ks, cs, kc, cc = p.ms, p.mu, p.mc, p.ks, p.cs, p.kc, p.cc
    kt, ct = p.kt, p.ct
    # columns z_s, z_u, z_c, v_s, v_u, v_c
    acc_s = np.array([-(ks + kc), ks, kc, -(cs + cc), cs, cc]) / ms
    acc_u = np.array([ks, -(ks + kt), 0.0, cs, -(cs + ct), 0.0]) / mu
    acc_c = np.array([kc, 0.0, -kc, cc, 0.0, -cc]) / mc
    a = np.vstack([np.eye(3, 6, 3), acc_s, acc_u, acc_c])
    b = np.array([[0.0], [0.0], [0.0], [1.0 / ms], [-1.0 / mu], [0.0]])
    e = np.zeros((6, 2))
    e[4] = kt / mu, ct / mu
    unit = np.eye(6)
    rows = {
        "body_disp_m": (unit[0], [0, 0, 0]),
        "body_vel_mps": (unit[3], [0, 0, 0]),
        "body_acc_mps2": (acc_s, [1.0 / ms, 0, 0]),
        "wheel_disp_m": (unit[1], [0, 0, 0]),
        "wheel_vel_mps": (unit[4], [0, 0, 0]),
        "suspension_travel_m": (unit[1] - unit[0], [0, 0, 0]),
        "travel_rate_mps": (unit[4] - unit[3], [0, 0, 0]),
        "tyre_deflection_m": (-unit[1], [0, 1, 0]),
        "dynamic_tyre_load_n": (-kt * unit[1], [0, kt, 0]),
        "camber_deg": (np.zeros(6), [0, 0, 0]),
        "track_change_m": (np.zeros(6), [0, 0, 0]),
    }
    c = np.array([rows[n][0] for n in OUTPUT_NAMES], dtype=float)
    d = np.array([rows[n][1] for n in OUTPUT_NAMES], dtype=float)
    return a, b, e, c, d


def linear_modes(params: SeatCarParams | None = None) -> dict[str, np.ndarray]:
    """Natural frequencies [Hz] and damping ratios of the passive car."""
    return modes_from_state_matrix(linearize(params)[0])
