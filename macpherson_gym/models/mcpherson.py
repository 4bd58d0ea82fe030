"""The planar nonlinear McPherson quarter car (definition: ``mcpherson-model.md``).

Front view, Y lateral (outboard positive), Z up, X = Y x Z longitudinal. The chassis (``ms``)
heaves; the massless control arm Q-P turns about Q on the chassis; the strut tube pivots at the
top mount M, its rod is rigid with the wheel assembly (``mu``, ``Iu`` at the wheel centre C) and
its axis passes through the ball joint P, so the assembly is placed by the arm angle alone
(closed form: :mod:`.mcpherson_kinematics`). Spring, damper and actuator act along the strut; the
tyre is a unilateral vertical spring-damper and a lateral spring-damper at the contact point T.

State (batch-first, shape ``(..., 4)``), zero at the static equilibrium on a flat road:

====  ===========  =====  =====================================================================
index name         unit   meaning
====  ===========  =====  =====================================================================
0     ``z_s``      m      chassis vertical displacement
1     ``theta``    rad    control-arm rotation about +X from the design pose (positive: jounce)
2     ``v_s``      m/s    chassis vertical velocity
3     ``omega``    rad/s  control-arm rotation rate
====  ===========  =====  =====================================================================

Derivation (Lagrange, generalised coordinates ``q = (z_s, theta)``). With ``'`` = d/dtheta, the
wheel centre moves with ``v_C = (y_C' omega, v_s + z_C' omega)`` and the assembly turns at
``phi' omega``, so the kinetic energy ``T = 1/2 q_dot^T M(theta) q_dot`` has

``M = [[ms + mu, mu z_C'], [mu z_C', mu (y_C'^2 + z_C'^2) + Iu phi'^2]]``

and Lagrange's equations read ``M q_ddot + h = Q`` with the velocity-product terms
``h = (mu z_C'' omega^2, (mu (y_C' y_C'' + z_C' z_C'') + Iu phi' phi'') omega^2)``. The
generalised forces ``Q`` come from virtual work: gravity ``-(ms + mu) g`` on ``z_s`` and
``-mu g z_C'`` on ``theta``; the strut force ``F_s = F0 - ks (s - s0) - cs s_dot + F_a``
(positive in extension, ``F0`` the preload) times ``s'``; the vertical tyre force
``F_t = max(kt p + ct p_dot, 0)`` (zero when the penetration ``p <= 0``) on ``(1, z_T')``; the
lateral tyre force ``F_l = -(kl dy_T + cl y_T' omega)`` (zero while lifted) times ``y_T'``; and the
bump stops, a stiff spring on the travel beyond ``±travel_limit_m`` applied as a generalised force
on the travel coordinate (virtual work ``-F_b dz_C``, i.e. between chassis and wheel centre,
vertically). The strut length does not depend on ``z_s``, so the actuator reaches the chassis only
through the coupling term ``mu z_C'`` of ``M``. ``F0`` and the static tyre deflection make the
design pose the equilibrium (:class:`McPhersonParams`).

Outputs follow SPEC section 3: displacements from equilibrium, z up; travel = vertical wheel-centre
displacement relative to the chassis, positive in jounce; camber SAE (``-degrees(phi)``); track
change = lateral displacement of T, outboard positive; strut length change positive in extension.

Examples
--------
>>> from macpherson_gym.models import mcpherson
>>> [round(float(f), 2) for f in mcpherson.linear_modes()["frequency_hz"]]
[1.09, 8.37]
>>> round(float(mcpherson.kinematics(0.1)["camber_deg"]), 3)
-2.553
"""

from __future__ import annotations

import numpy as np

from . import mcpherson_kernel
from .contract import N_ACTUATORS
from .kernel_support import LINEAR_OUTPUTS, O_STRUT_RATE, OUTPUTS, G  # noqa: F401 (G re-exported)
from .linear import modes_from_state_matrix
from .mcpherson_kinematics import arm_angle_from_travel, linkage_pose
from .mcpherson_linear import linearize
from .mcpherson_params import PRESETS, McPhersonParams, preset  # noqa: F401 (the contract)
from .model_kernel import MCPHERSON, ROW_OUTPUTS, ROW_VALID, evaluate_rows

#: The contract's names (``contract.MODEL_API``; literal, so that mypy checks the module
#: against ``contract.SuspensionModel``) and the parameter class.
__all__ = [
    "McPhersonParams",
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
    "kinematics",
]

MODEL_ID = MCPHERSON  # selects this model in the compiled kernels
STATE_NAMES = mcpherson_kernel.STATE
N_STATE = len(STATE_NAMES)
#: Rows of ``C`` and ``D`` from :func:`linearize` (and keys of :func:`outputs`).
OUTPUT_NAMES = LINEAR_OUTPUTS
#: Direction in position coordinates of a rigid vertical shift of the whole car.
VERTICAL_SHIFT = np.array([1.0, 0.0])
#: Keys of :func:`outputs`.
OUTPUT_KEYS = OUTPUT_NAMES + (
    "tyre_force_n",
    "lateral_tyre_force_n",
    "bump_stop_force_n",
    "bump_stop_penetration_m",
    "strut_length_change_m",
)


def _rows(state, force_n, road_z_m, road_zdot_mps, params: McPhersonParams) -> np.ndarray:
    """Derivatives, output row and validity from the compiled kernel (``model_kernel``)."""
    return evaluate_rows(MCPHERSON, params.packed, state, force_n, road_z_m, road_zdot_mps)


def derivatives(state, force_n, road_z_m, road_zdot_mps, params: McPhersonParams):
    """Time derivative of the state.

    Parameters
    ----------
    state : ndarray, shape (..., 4)
        ``[z_s, theta, v_s, omega]`` [m, rad, m/s, rad/s].
    force_n : ndarray, shape (...)
        Actuator force along the strut [N], positive in extension.
    road_z_m, road_zdot_mps : ndarray, shape (...)
        Road height [m] and its time rate [m/s] under the tyre.
    params : McPhersonParams

    Returns
    -------
    ndarray, shape (..., 4)
    """
    rows = _rows(state, force_n, road_z_m, road_zdot_mps, params)
    return np.ascontiguousarray(rows[..., :ROW_OUTPUTS])


def strut_rate(state, params: McPhersonParams):
    """Rate of strut extension [m/s], shape (...)."""
    return _rows(state, 0.0, 0.0, 0.0, params)[..., ROW_OUTPUTS + O_STRUT_RATE]


def outputs(state, force_n, road_z_m, road_zdot_mps, params: McPhersonParams) -> dict:
    """Physical outputs at one instant, each an array of shape (...).

    Keys: :data:`OUTPUT_NAMES` plus ``tyre_force_n`` (total vertical tyre force, unilateral),
    ``lateral_tyre_force_n`` (on the wheel, outboard positive), ``bump_stop_force_n`` (positive
    pushing towards rebound) and ``bump_stop_penetration_m`` (travel past the limit, signed), and
    ``strut_length_change_m`` (positive in extension). Arguments as for :func:`derivatives`.
    """
    rows = _rows(state, force_n, road_z_m, road_zdot_mps, params)
    return {key: rows[..., ROW_OUTPUTS + OUTPUTS.index(key)] for key in OUTPUT_KEYS}


def valid_state(state, params: McPhersonParams):
    """True where the arm angle lies inside the linkage's valid (unfolded) range, shape (...)."""
    return _rows(state, 0.0, 0.0, 0.0, params)[..., ROW_VALID] > 0.5


def equilibrium(params: McPhersonParams | None = None) -> np.ndarray:
    """Static equilibrium on a flat road: the zero state (displacements are measured from it)."""
    return np.zeros(4)


def linear_modes(params: McPhersonParams | None = None) -> dict[str, np.ndarray]:
    """Natural frequencies [Hz] and damping ratios of the passive car, body mode first."""
    return modes_from_state_matrix(linearize(params)[0])


def kinematics(travel_m, params: McPhersonParams | None = None) -> dict[str, np.ndarray]:
    """Exact kinematics with the chassis fixed, as functions of wheel travel.

    Parameters
    ----------
    travel_m : array_like, shape (...)
        Vertical wheel-centre travel relative to the chassis [m], positive in jounce; must lie in
        ``params.travel_range_m`` (where the linkage is unfolded), else `ValueError`.
    params : McPhersonParams, optional
        Default: the ``ride`` preset.

    Returns
    -------
    dict
        Arrays of shape (...): ``camber_deg`` (SAE), ``track_change_m`` (contact point T, lateral,
        outboard positive), ``wheel_center_lateral_m``, ``strut_length_change_m`` (positive in
        extension) and ``arm_angle_rad`` (the state coordinate ``theta`` giving this travel).
    """
    p = params or PRESETS["ride"]
    travel = np.asarray(travel_m, dtype=float)
    low, high = p.travel_range_m
    if not np.all(np.isfinite(travel) & (travel >= low) & (travel <= high)):
        raise ValueError(
            f"travel_m must be in [{np.max(low):.4g}, {np.min(high):.4g}] m (the linkage's valid"
            f" range), got {travel_m!r}"
        )
    theta = arm_angle_from_travel(travel, p.linkage, p.arm_angle_range_rad)
    pose, design = linkage_pose(theta, p.linkage), p.design_pose
    return {
        "camber_deg": 0.0 - np.degrees(pose.phi),
        "track_change_m": pose.contact.y - design.contact.y,
        "wheel_center_lateral_m": pose.centre.y - design.centre.y,
        "strut_length_change_m": pose.strut - design.strut,
        "arm_angle_rad": theta,
    }
