"""Analytic linearisation of the McPherson quarter car about its static equilibrium.

Built from the Lagrangian pieces at the design pose rather than by differencing
:func:`.mcpherson.derivatives` (the tests compare the two): mass matrix ``M0``, stiffness ``K`` =
Hessian of the potential (strut spring with the preload's geometric term, tyre with the static
load's geometric term, gravity, lateral tyre), damping ``Cd`` = Hessian of the Rayleigh function,
and the input matrices of the actuator and of the road. Then ``M0 q_ddot + Cd q_dot + K q =
b F + e [z_r, dz_r/dt]``. The velocity-product terms and ``dM/dq q_ddot`` vanish at rest.
"""

from __future__ import annotations

import numpy as np

from .kernel_support import LINEAR_OUTPUTS as OUTPUT_NAMES
from .kernel_support import G
from .mcpherson_params import PRESETS, McPhersonParams

__all__ = ["linearize", "second_order_matrices"]


def second_order_matrices(params: McPhersonParams | None = None) -> dict[str, np.ndarray]:
    """Matrices of ``M q_ddot + Cd q_dot + K q = b F + e [z_r, dz_r/dt]``, ``q = (z_s, theta)``.

    Returns
    -------
    dict
        ``mass``, ``damping``, ``stiffness`` (2, 2); ``force`` (2, 1) actuator [N];
        ``road`` (2, 2) for ``[z_r, dz_r/dt]``. Units follow the coordinates (m, rad).
    """
    p = params or PRESETS["ride"]
    pose = p.design_pose
    c, t = pose.centre, pose.contact
    mass = np.array(
        [
            [p.ms + p.mu, p.mu * c.dz],
            [p.mu * c.dz, p.mu * (c.dy**2 + c.dz**2) + p.Iu * pose.dphi**2],
        ]
    )
    k_arm = (
        p.ks * pose.dstrut**2
        - p.strut_preload_n * pose.ddstrut
        + p.kt * t.dz**2
        - p.static_tyre_load_n * t.ddz
        + p.mu * G * c.ddz
        + p.kl * t.dy**2
    )
    stiffness = np.array([[p.kt, p.kt * t.dz], [p.kt * t.dz, k_arm]])
    c_arm = p.cs * pose.dstrut**2 + p.ct * t.dz**2 + p.cl * t.dy**2
    damping = np.array([[p.ct, p.ct * t.dz], [p.ct * t.dz, c_arm]])
    force = np.array([[0.0], [pose.dstrut]])
    road = np.array([[p.kt, p.ct], [p.kt * t.dz, p.ct * t.dz]])
    return {"mass": mass, "damping": damping, "stiffness": stiffness, "force": force, "road": road}


def _output_rows(p: McPhersonParams, acc_s, input_s) -> tuple[np.ndarray, np.ndarray]:
    """``C`` and ``D`` rows of every output in :data:`OUTPUT_NAMES`."""
    pose = p.design_pose
    cz, ty, tz = pose.centre.dz, pose.contact.dy, pose.contact.dz
    camber = -np.degrees(pose.dphi)
    rows = {
        "body_disp_m": ([1, 0, 0, 0], [0, 0, 0]),
        "body_vel_mps": ([0, 0, 1, 0], [0, 0, 0]),
        "body_acc_mps2": (acc_s, input_s),
        "wheel_disp_m": ([1, cz, 0, 0], [0, 0, 0]),
        "wheel_vel_mps": ([0, 0, 1, cz], [0, 0, 0]),
        "suspension_travel_m": ([0, cz, 0, 0], [0, 0, 0]),
        "travel_rate_mps": ([0, 0, 0, cz], [0, 0, 0]),
        "tyre_deflection_m": ([-1, -tz, 0, 0], [0, 1, 0]),
        "dynamic_tyre_load_n": ([-p.kt, -p.kt * tz, 0, 0], [0, p.kt, 0]),
        "camber_deg": ([0, camber, 0, 0], [0, 0, 0]),
        "track_change_m": ([0, ty, 0, 0], [0, 0, 0]),
    }
    c = np.array([rows[n][0] for n in OUTPUT_NAMES], dtype=float)
    d = np.array([rows[n][1] for n in OUTPUT_NAMES], dtype=float)
    return c, d


def linearize(params: McPhersonParams | None = None):
    """State-space model about the static equilibrium (tyre in contact, bump stops free).

    Parameters
    ----------
    params : McPhersonParams, optional
        Scalar parameters (default: the ``ride`` preset).

    Returns
    -------
    A : ndarray, shape (4, 4)
        State ``[z_s, theta, v_s, omega]``.
    B : ndarray, shape (4, 1)
        Actuator force input [N].
    E : ndarray, shape (4, 2)
        Road disturbance ``[z_r, dz_r/dt]`` [m, m/s].
    C : ndarray, shape (len(OUTPUT_NAMES), 4)
    D : ndarray, shape (len(OUTPUT_NAMES), 3)
        Feedthrough of ``[force, z_r, dz_r/dt]``.
    """
    p = params or PRESETS["ride"]
    m = second_order_matrices(p)
    inv_mass = np.linalg.inv(m["mass"])
    a = np.block(
        [
            [np.zeros((2, 2)), np.eye(2)],
            [-inv_mass @ m["stiffness"], -inv_mass @ m["damping"]],
        ]
    )
    b = np.vstack([np.zeros((2, 1)), inv_mass @ m["force"]])
    e = np.vstack([np.zeros((2, 2)), inv_mass @ m["road"]])
    c, d = _output_rows(p, a[2], np.concatenate([b[2], e[2]]))
    return a, b, e, c, d
