"""Exact position analysis of the planar McPherson linkage (chassis frame, closed form).

The linkage relative to the chassis has one degree of freedom, the rotation ``theta`` [rad] of
the control arm Q-P about Q from its design pose, positive about +X (counter-clockwise in the
front view with Y outboard and Z up), which for an arm pointing outboard raises P (jounce).

Everything follows in closed form from ``theta``:

1. Ball joint: ``P = Q + L (cos a, sin a)`` with ``a = a0 + theta`` (``L = |P0 - Q|``).
2. The strut axis passes through the top mount M and through P, and is fixed in the wheel
   assembly, so the assembly's rotation ``phi`` is the angle from the design axis direction
   ``e0 = (P0 - M) / |P0 - M|`` to ``d = P - M``:
   ``cos phi = e0.d / |d|``, ``sin phi = e0 x d / |d|`` (``x`` the planar cross product).
3. Any point X fixed on the assembly (wheel centre C, contact point T) is
   ``X = P + Rot(phi) (X0 - P0)``.
4. Strut length change ``|d| - |P0 - M|`` (the lower strut point N sits on the axis at a fixed
   distance from P, so the change does not depend on where N is).

First and second derivatives with respect to ``theta`` are returned as well (the dynamics needs
them for the Jacobians, the velocity-product terms and the linearisation): with ``' = d/dtheta``,
``P' = L (-sin a, cos a)``, ``P'' = Q - P``, ``phi' = d x P' / |d|^2``,
``phi'' = d x P'' / |d|^2 - 2 (d x P') (d . P') / |d|^4``, ``X' = P' + phi' J Rot(phi) w`` and
``X'' = P'' + phi'' J Rot(phi) w - phi'^2 Rot(phi) w`` with ``J (y, z) = (-z, y)``.

:func:`linkage_pose` evaluates these formulas with the compiled scalar kernel
:func:`.mcpherson_kernel.pose`, the same code the dynamics runs.

The inverse map, wheel travel -> ``theta``, leads (after clearing the square root) to a
degree-six polynomial in ``tan(a / 2)``, which has no closed form in radicals in general; it is
solved here by Newton's method on the exact closed-form residual, safeguarded by bisection inside
the bracket where the travel increases monotonically with ``theta`` (so the root is unique). It
is used only by :func:`arm_angle_from_travel` (kinematic sweeps), never by the dynamics.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .mcpherson_kernel import LINKAGE, POSE
from .model_kernel import pose_rows

__all__ = [
    "Linkage",
    "PointMotion",
    "LinkagePose",
    "build_linkage",
    "linkage_pose",
    "arm_angle_range",
    "arm_angle_from_travel",
    "STRUT_LOWER_POINT_FRACTION",
]

_MOTION = ("y", "z", "dy", "dz", "ddy", "ddz")
#: Place of the strut's lower point N on the line from P to M (mcpherson-model.md section 2).
STRUT_LOWER_POINT_FRACTION = 1.0 / 3.0


class Linkage(NamedTuple):
    """Design constants of the linkage in the chassis frame [m, rad] (floats or arrays)."""

    q_y: np.ndarray  # [m] arm pivot Q
    q_z: np.ndarray  # [m]
    m_y: np.ndarray  # [m] strut top mount M
    m_z: np.ndarray  # [m]
    arm_length: np.ndarray  # [m] |P0 - Q|
    arm_angle0: np.ndarray  # [rad] direction of P0 - Q
    axis0_y: np.ndarray  # [-] unit strut axis e0 = (P0 - M) / |P0 - M|
    axis0_z: np.ndarray  # [-]
    axis_length0: np.ndarray  # [m] |P0 - M|
    c_off_y: np.ndarray  # [m] C0 - P0
    c_off_z: np.ndarray  # [m]
    t_off_y: np.ndarray  # [m] T0 - P0
    t_off_z: np.ndarray  # [m]


class PointMotion(NamedTuple):
    """Position of a point of the wheel assembly and its first two theta derivatives [m, m/rad]."""

    y: np.ndarray
    z: np.ndarray
    dy: np.ndarray
    dz: np.ndarray
    ddy: np.ndarray
    ddz: np.ndarray


class LinkagePose(NamedTuple):
    """Closed-form pose of the linkage at arm angle theta, with theta derivatives."""

    phi: np.ndarray  # [rad] wheel-assembly rotation about +X from the design pose
    dphi: np.ndarray  # [rad/rad]
    ddphi: np.ndarray  # [rad/rad^2]
    strut: np.ndarray  # [m] strut length change from the design pose, positive in extension
    dstrut: np.ndarray  # [m/rad]
    ddstrut: np.ndarray  # [m/rad^2]
    centre: PointMotion  # wheel centre C (chassis frame)
    contact: PointMotion  # tyre contact point T (chassis frame)


def build_linkage(q_y, q_z, p_y, p_z, c_y, c_z, m_y, m_z, wheel_radius) -> Linkage:
    """Derive the linkage constants from the design hardpoints [m] (floats or arrays)."""
    q_y, q_z, p_y, p_z, c_y, c_z, m_y, m_z, wheel_radius = (
        np.asarray(v, dtype=float) for v in (q_y, q_z, p_y, p_z, c_y, c_z, m_y, m_z, wheel_radius)
    )
    axis_y, axis_z = p_y - m_y, p_z - m_z
    axis_length = np.hypot(axis_y, axis_z)
    return Linkage(
        q_y=q_y,
        q_z=q_z,
        m_y=m_y,
        m_z=m_z,
        arm_length=np.hypot(p_y - q_y, p_z - q_z),
        arm_angle0=np.arctan2(p_z - q_z, p_y - q_y),
        axis0_y=axis_y / axis_length,
        axis0_z=axis_z / axis_length,
        axis_length0=axis_length,
        c_off_y=c_y - p_y,
        c_off_z=c_z - p_z,
        t_off_y=c_y - p_y,
        t_off_z=c_z - wheel_radius - p_z,
    )


def linkage_pose(theta, lk: Linkage) -> LinkagePose:
    """Closed-form pose of the wheel assembly at arm rotation ``theta``.

    Parameters
    ----------
    theta : ndarray, shape (...)
        Control-arm rotation from the design pose [rad], positive about +X (jounce).
    lk : Linkage
        Design constants (floats or arrays broadcastable to ``theta``).

    Returns
    -------
    LinkagePose
        Arrays of shape (...): rotation, strut length change, wheel centre and contact point in
        the chassis frame, each with its first and second derivative with respect to ``theta``.
    """
    rows = pose_rows(theta, np.stack(np.broadcast_arrays(*(getattr(lk, n) for n in LINKAGE)), -1))
    v = dict(zip(POSE, np.moveaxis(rows, -1, 0), strict=True))
    points = (PointMotion(*(v[f"{pt}_{a}"] for a in _MOTION)) for pt in ("c", "t"))
    rotation = (v["phi"], v["dphi"], v["ddphi"], v["strut"], v["dstrut"], v["ddstrut"])
    return LinkagePose(*rotation, *points)


def _admissible(theta, lk: Linkage) -> np.ndarray:
    """True where travel still increases with theta and the strut keeps a positive length."""
    with np.errstate(divide="ignore", invalid="ignore"):  # P may reach M in odd geometries
        pose = linkage_pose(theta, lk)
    strut_length = (1.0 - STRUT_LOWER_POINT_FRACTION) * lk.axis_length0 + pose.strut
    return (pose.centre.dz > 0.0) & (strut_length > 0.0)


def _range_edge(lk: Linkage, direction: float, n_grid: int = 360, n_bisect: int = 32):
    """Arm angle where the admissible interval around theta = 0 ends, scanning one way."""
    shape = np.broadcast(*lk).shape
    grid = direction * np.linspace(0.0, 0.999 * np.pi, n_grid).reshape((-1,) + (1,) * len(shape))
    ok = _admissible(grid, lk) & np.ones(shape, dtype=bool)
    grid = np.broadcast_to(grid, ok.shape)
    first_bad = np.where(ok.all(axis=0), n_grid - 1, np.argmax(~ok, axis=0))[None]
    good = np.take_along_axis(grid, np.maximum(first_bad - 1, 0), axis=0)[0]
    bad = np.take_along_axis(grid, first_bad, axis=0)[0]
    for _ in range(n_bisect):
        mid = 0.5 * (good + bad)
        mid_ok = _admissible(mid, lk)
        good, bad = np.where(mid_ok, mid, good), np.where(mid_ok, bad, mid)
    return good


def arm_angle_range(lk: Linkage) -> tuple[np.ndarray, np.ndarray]:
    """Interval of arm angles [rad] around the design pose where the closed form is valid.

    Valid means the wheel-centre travel increases strictly with ``theta`` (the linkage has not
    reached a fold, so travel determines the pose uniquely) and the strut length stays positive.
    Returns ``(low, high)``; ``low == high == 0`` where the design pose itself is not admissible.
    """
    return _range_edge(lk, -1.0), _range_edge(lk, 1.0)


def arm_angle_from_travel(travel, lk: Linkage, bracket, tol: float = 1e-15, max_iter: int = 60):
    """Arm angle [rad] giving the wheel-centre travel ``travel`` [m] (jounce positive).

    Newton's method on the closed-form residual ``z_C(theta) - z_C0 - travel``, safeguarded by
    bisection inside ``bracket = (low, high)`` (from :func:`arm_angle_range`), on which the
    residual increases monotonically; the caller must check that ``travel`` lies in the range.
    """
    low, high = (np.asarray(b, dtype=float) + 0.0 * travel for b in bracket)
    design = linkage_pose(0.0, lk).centre
    z_c0 = design.z
    theta = np.clip(travel / design.dz, low, high)
    for _ in range(max_iter):
        pose = linkage_pose(theta, lk)
        residual = pose.centre.z - z_c0 - travel
        low = np.where(residual < 0.0, theta, low)
        high = np.where(residual > 0.0, theta, high)
        step = theta - residual / pose.centre.dz
        inside = (step > low) & (step < high)
        theta_new = np.where(inside, step, 0.5 * (low + high))
        if np.all(np.abs(theta_new - theta) <= tol * (1.0 + np.abs(theta))):
            return theta_new
        theta = theta_new
    return theta
