"""Component loads of the McPherson quarter car from the free-body balance of the wheel assembly.

The wheel assembly (``mu``, ``Iu`` at the wheel centre C) is held by two massless members:

* the **control arm** Q-P, pinned at both ends, so it carries only an axial force along Q-P;
* the **strut**: its tube pivots on the chassis at the top mount M and its rod is rigid with the
  assembly. Across the sliding joint the strut passes its axial force (spring, damper, actuator:
  a constitutive law) and a side force; the tube, pinned at M and massless, cannot pass a moment
  about M, so the strut's whole action on the assembly is a force whose line passes through M.

With the assembly's accelerations from :func:`.mcpherson.derivatives` and the tyre, gravity and
bump-stop forces from :func:`.mcpherson.outputs`, Newton-Euler for the assembly gives three
equations in two unknowns (arm force, strut side force): moments about M give the arm force,
the force balance normal to the strut axis gives the side force, and the balance along the axis
must reproduce the strut's constitutive force (:func:`free_body_residual_n` returns the
mismatch, zero to rounding; the tests check it).

Sign conventions (front view, Y outboard, Z up, X = Y x Z):

==========================  =====  ==========================================================
key                         unit   meaning
==========================  =====  ==========================================================
``arm_force_n``             N      control-arm axial force, positive in tension (pulls P to Q)
``strut_force_n``           N      strut axial force, positive in compression (pushes M and N
                                   apart: the sign of the spring preload and of an extending
                                   actuator force)
``strut_side_force_n``      N      strut force on the assembly normal to its axis, along the
                                   axis direction M->P turned +90 deg about X (outboard at the
                                   design pose)
``strut_moment_nm``         N m    moment about X that the strut exerts on the assembly about N,
                                   the lower strut point (rod-to-knuckle joint):
                                   ``-|M - N| * strut_side_force_n``
==========================  =====  ==========================================================

All functions are batch-first and pure, with the arguments of :func:`.mcpherson.derivatives`.

Examples
--------
>>> import numpy as np
>>> from macpherson_gym.models import mcpherson, mcpherson_loads
>>> loads = mcpherson_loads.component_loads(np.zeros(4), 0.0, 0.0, 0.0,
...                                         mcpherson.preset("hurel2013"))
>>> {k: round(float(v)) for k, v in loads.items()}
{'arm_force_n': 1989, 'strut_force_n': 5216, 'strut_side_force_n': 830, 'strut_moment_nm': -365}
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import mcpherson
from .kernel_support import G
from .mcpherson_kinematics import STRUT_LOWER_POINT_FRACTION, linkage_pose
from .mcpherson_params import McPhersonParams

__all__ = ["LOAD_NAMES", "component_loads", "env_loads", "free_body_residual_n"]

#: Keys of :func:`component_loads` (and of the env's ``info`` with ``info_loads=True``).
LOAD_NAMES = ("arm_force_n", "strut_force_n", "strut_side_force_n", "strut_moment_nm")


class _Balance(NamedTuple):
    arm: np.ndarray  # [N] tension
    axial: np.ndarray  # [N] constitutive strut force, compression positive
    side: np.ndarray  # [N]
    moment: np.ndarray  # [N m]
    residual: np.ndarray  # [N] free-body axial force minus the constitutive one


def _cross(ay, az, by, bz):
    """Planar cross product (the X component of a x b)."""
    return ay * bz - az * by


def _balance(state, force_n, road_z_m, road_zdot_mps, p: McPhersonParams) -> _Balance:
    theta, omega = state[..., 1], state[..., 3]
    acc = mcpherson.derivatives(state, force_n, road_z_m, road_zdot_mps, p)
    out = mcpherson.outputs(state, force_n, road_z_m, road_zdot_mps, p)
    acc_s, acc_theta = acc[..., 2], acc[..., 3]
    lk, pose = p.linkage, linkage_pose(theta, p.linkage)
    c, t = pose.centre, pose.contact
    omega2 = omega * omega
    # inertial terms of the assembly (chassis frame; the chassis only heaves)
    mass_acc_y = p.mu * (c.dy * acc_theta + c.ddy * omega2)
    mass_acc_z = p.mu * (acc_s + c.dz * acc_theta + c.ddz * omega2)
    spin = p.Iu * (pose.dphi * acc_theta + pose.ddphi * omega2)
    # points and directions
    angle = lk.arm_angle0 + theta
    p_y = lk.q_y + lk.arm_length * np.cos(angle)
    p_z = lk.q_z + lk.arm_length * np.sin(angle)
    axis_y, axis_z = p_y - lk.m_y, p_z - lk.m_z  # M -> P, the strut axis
    axis = np.hypot(axis_y, axis_z)
    e_y, e_z = axis_y / axis, axis_z / axis
    u_y, u_z = -np.cos(angle), -np.sin(angle)  # P -> Q, the arm's pull on the assembly
    # external forces: tyre at T; gravity and bump stop at C
    tyre_y, tyre_z = out["lateral_tyre_force_n"], out["tyre_force_n"]
    weight_z = -p.mu * G - out["bump_stop_force_n"]
    cm_y, cm_z = c.y - lk.m_y, c.z - lk.m_z
    tm_y, tm_z = t.y - lk.m_y, t.z - lk.m_z
    # moments about M: the strut's force passes through M
    moment_m = (
        spin
        + _cross(cm_y, cm_z, mass_acc_y, mass_acc_z)
        - _cross(tm_y, tm_z, tyre_y, tyre_z)
        - cm_y * weight_z
    )
    arm = moment_m / _cross(axis_y, axis_z, u_y, u_z)
    rest_y = mass_acc_y - arm * u_y - tyre_y
    rest_z = mass_acc_z - arm * u_z - tyre_z - weight_z
    side = -e_z * rest_y + e_y * rest_z  # along n = (-e_z, e_y)
    strut_length = axis - STRUT_LOWER_POINT_FRACTION * lk.axis_length0  # |M - N|
    design = p.design_pose
    strut_rate = pose.dstrut * omega
    axial = p.strut_preload_n - p.ks * (pose.strut - design.strut) - p.cs * strut_rate + force_n
    return _Balance(
        arm=arm,
        axial=axial + 0.0 * arm,
        side=side,
        moment=-strut_length * side,
        residual=e_y * rest_y + e_z * rest_z - axial,
    )


def component_loads(
    state, force_n, road_z_m, road_zdot_mps, params: McPhersonParams
) -> dict[str, np.ndarray]:
    """Control-arm, strut axial and strut side loads on the wheel assembly at one instant.

    Parameters
    ----------
    state : ndarray, shape (..., 4)
        ``[z_s, theta, v_s, omega]`` [m, rad, m/s, rad/s].
    force_n : ndarray, shape (...)
        Actuator force along the strut actually applied [N], positive in extension.
    road_z_m, road_zdot_mps : ndarray, shape (...)
        Road height [m] and its time rate [m/s] under the tyre.
    params : McPhersonParams

    Returns
    -------
    dict
        Arrays of shape (...) under :data:`LOAD_NAMES` (units and signs: module docstring).
    """
    state = np.asarray(state, dtype=float)
    b = _balance(state, force_n, road_z_m, road_zdot_mps, params)
    return dict(zip(LOAD_NAMES, (b.arm, b.axial, b.side, b.moment), strict=True))


def free_body_residual_n(state, force_n, road_z_m, road_zdot_mps, params: McPhersonParams):
    """Axial force along the strut from the free-body balance minus the constitutive one [N].

    The third Newton-Euler equation of the assembly, not used to find the loads: zero (to
    rounding) when the accelerations of :func:`.mcpherson.derivatives` are consistent with the
    forces. Arguments as for :func:`component_loads`; returns an array of shape (...).
    """
    state = np.asarray(state, dtype=float)
    return _balance(state, force_n, road_z_m, road_zdot_mps, params).residual


def env_loads(env) -> dict[str, float]:
    """Component loads [N] of a McPherson env's linkage now, as its info dict has them with
    ``info_loads=True`` (``env``: the unwrapped ``McPhersonEnv``, inside an episode)."""
    x = env.get_state()["x"]
    k = int(env.batch.counters[0, 0])
    out = env.outputs(x, k)
    zd = float(env.batch.road_zd[0, k * env.integrator.points_per_step])
    loads = component_loads(x[:-1], out["actuator_force_n"], out["road_height_m"], zd, env.params)
    return {name: float(v) for name, v in loads.items()}
