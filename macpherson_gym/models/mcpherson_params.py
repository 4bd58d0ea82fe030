"""Parameters and presets of the planar McPherson quarter car (see :mod:`.mcpherson`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validation import check_range
from . import mcpherson_kernel
from .kernel_support import G
from .mcpherson_kinematics import (
    STRUT_LOWER_POINT_FRACTION,
    Linkage,
    LinkagePose,
    arm_angle_range,
    build_linkage,
    linkage_pose,
)
from .params_base import FloatArray, ParamsBase

__all__ = [
    "McPhersonParams",
    "PRESETS",
    "preset",
    "MIN_LINK_LENGTH_M",
    "MIN_STRUT_ARM_SINE",
    "TRAVEL_RANGE_MARGIN",
]

MIN_LINK_LENGTH_M = 1e-3  # [m] shortest control arm |P - Q| and strut axis |P - M| accepted
MIN_STRUT_ARM_SINE = 0.05  # [-] smallest |sin| of the angle between arm Q-P and strut axis P-M
#: The closed form must stay valid to this multiple of the travel limit (bump-stop penetration).
TRAVEL_RANGE_MARGIN = 1.5

_POSITIVE = ("ms", "mu", "ks", "kt", "wheel_radius", "travel_limit_m", "bump_stop_stiffness")
_NON_NEGATIVE = ("Iu", "kl", "cs", "ct", "cl")
_HARDPOINTS = ("q_y", "q_z", "p_y", "p_z", "c_y", "c_z", "m_y", "m_z")


@dataclass(frozen=True)
class McPhersonParams(ParamsBase):
    """Parameters of the planar McPherson quarter car (validated on construction).

    Hardpoints are design-pose coordinates in the front view (Y lateral, outboard positive; Z
    up), in the chassis frame. Fields may be floats or arrays broadcastable to a batch (per-env
    domain randomisation). The defaults are the ``ride`` preset. Derived constants (static tyre
    load and deflection, strut preload and free length, design kinematics) are cached properties.
    """

    q_y: float = 0.0  # [m] control-arm pivot Q on the chassis
    q_z: float = 0.0  # [m]
    p_y: float = 0.2490  # [m] ball joint P (outer end of the arm)
    p_z: float = -0.0608  # [m]
    c_y: float = 0.3721  # [m] wheel centre C (centre of mass of the wheel assembly)
    c_z: float = 0.0275  # [m]
    m_y: float = 0.1074  # [m] strut top mount M on the chassis
    m_z: float = 0.5825  # [m]
    wheel_radius: float = 0.29  # [m] loaded radius: contact point T is this far below C
    ms: float = 453.0  # [kg] sprung mass (quarter of the body)
    mu: float = 71.0  # [kg] unsprung mass (wheel assembly)
    Iu: float = 0.021  # [kg m^2] wheel-assembly inertia about the longitudinal axis through C
    ks: float = 17_658.0  # [N/m] spring along the strut
    cs: float = 1_950.0  # [N s/m] damper along the strut
    kt: float = 183_887.0  # [N/m] tyre vertical stiffness
    ct: float = 300.0  # [N s/m] tyre vertical damping (ride preset; hurel2013 has 2 500)
    kl: float = 50_000.0  # [N/m] tyre lateral stiffness (0 switches it off)
    cl: float = 2_500.0  # [N s/m] tyre lateral damping
    travel_limit_m: float = 0.1  # [m] bump stops engage past ±this wheel-centre travel
    bump_stop_stiffness: float = 500_000.0  # [N/m] bump-stop spring on travel past the limit

    def __post_init__(self) -> None:
        for name in _POSITIVE:
            check_range(name, getattr(self, name), 0.0, low_open=True)
        for name in _NON_NEGATIVE:
            check_range(name, getattr(self, name), 0.0)
        for name in _HARDPOINTS:
            check_range(name, getattr(self, name))
        self._check_geometry()

    def _check_geometry(self) -> None:
        """Raise `ValueError` naming the hardpoints or travel limit if the linkage cannot work."""
        arm_y, arm_z = self.p_y - self.q_y, self.p_z - self.q_z
        axis_y, axis_z = self.p_y - self.m_y, self.p_z - self.m_z
        arm, axis = np.hypot(arm_y, arm_z), np.hypot(axis_y, axis_z)
        check_range("p_y, p_z (control-arm length |P - Q|)", arm, MIN_LINK_LENGTH_M)
        check_range("m_y, m_z (strut axis length |P - M|)", axis, MIN_LINK_LENGTH_M)
        sine = (arm_y * axis_z - arm_z * axis_y) / (arm * axis)
        check_range(
            "m_y, m_z (|sin| of the angle between arm Q-P and strut axis P-M)",
            np.abs(sine),
            MIN_STRUT_ARM_SINE,
        )
        check_range(
            "p_y, p_z (wheel-centre rise per arm rotation dz_C/dtheta, arm must point outboard)",
            self.design_pose.centre.dz,
            0.0,
            low_open=True,
        )
        low, high = self.travel_range_m
        check_range(
            "travel_limit_m",
            self.travel_limit_m,
            0.0,
            float(np.min(np.minimum(-low, high))) / TRAVEL_RANGE_MARGIN,
            low_open=True,
        )

    @cached_property
    def linkage(self) -> Linkage:
        """Design constants of the linkage (see :mod:`.mcpherson_kinematics`)."""
        hardpoints = {name: getattr(self, name) for name in _HARDPOINTS}
        return build_linkage(**hardpoints, wheel_radius=self.wheel_radius)

    @cached_property
    def design_pose(self) -> LinkagePose:
        """Kinematics at the design pose (arm angle 0), with its theta derivatives."""
        return linkage_pose(np.zeros(()), self.linkage)

    @cached_property
    def arm_angle_range_rad(self) -> tuple[np.ndarray, np.ndarray]:
        """Arm angles ``(low, high)`` [rad] bounding the valid closed-form range."""
        return arm_angle_range(self.linkage)

    @cached_property
    def travel_range_m(self) -> tuple[np.ndarray, np.ndarray]:
        """Wheel travel ``(low, high)`` [m] (jounce positive) where the closed form is valid."""
        z_c0 = self.design_pose.centre.z
        low, high = self.arm_angle_range_rad
        return (
            linkage_pose(low, self.linkage).centre.z - z_c0,
            linkage_pose(high, self.linkage).centre.z - z_c0,
        )

    @cached_property
    def strut_preload_n(self) -> FloatArray:
        """Strut spring force at the design pose [N], positive in compression (pushing apart).

        From the arm-rotation equilibrium ``-mu g z_C' + F0 s' + W z_T' = 0`` (W the static tyre
        load, ``'`` = d/dtheta); the lateral tyre is relaxed at the design pose.
        """
        pose = self.design_pose
        weight_moment = self.mu * G * pose.centre.dz - self.static_tyre_load_n * pose.contact.dz
        return weight_moment / pose.dstrut

    @cached_property
    def design_strut_length_m(self) -> FloatArray:
        """Strut length |M - N| at the design pose [m]."""
        return (1.0 - STRUT_LOWER_POINT_FRACTION) * self.linkage.axis_length0

    @cached_property
    def strut_free_length_m(self) -> FloatArray:
        """Free length of the strut spring [m] that makes the design pose the equilibrium."""
        return self.design_strut_length_m + self.strut_preload_n / self.ks

    @cached_property
    def packed(self) -> np.ndarray:
        """Parameters packed for the compiled kernels, shape (..., len(PARAMS)) (see
        :mod:`.mcpherson_kernel`)."""
        return mcpherson_kernel.pack(self)


PRESETS = {
    # mcpherson-model.md section 2, exactly (values attributed to Hurel et al. 2013)
    "hurel2013": McPhersonParams(ct=2_500.0),
    # the env default: identical except a passenger-car tyre damping
    "ride": McPhersonParams(),
}


def preset(name: str) -> McPhersonParams:
    """Return the named parameter preset (``"ride"``, the default, or ``"hurel2013"``)."""
    if name not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)!r}, got {name!r}")
    return PRESETS[name]
