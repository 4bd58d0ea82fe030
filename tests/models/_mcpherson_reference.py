"""Independent reference formulation of the McPherson quarter car, for the tests only.

Absolute coordinates ``x = (z_s, y_C, z_C, phi)`` (chassis heave, wheel-centre position in the
chassis-fixed design frame, assembly rotation) with the two joint constraints written raw:

- ``c1 = |P - Q|^2 - L^2``: the ball joint P stays on the arm's circle about Q;
- ``c2 = (M - P) . n``: the strut axis, fixed in the assembly with normal ``n``, passes through
  the top mount M.

Dynamics: ``diag(ms, mu, mu, Iu) x_ddot = f + G^T lambda`` with ``G = dc/dx`` and the
constraints imposed at acceleration level with Baumgarte stabilisation (an index-1 DAE). Forces
are written from the physical elements (strut between M and N, tyre at T, gravity), not from the
main module's generalised forces. The positions come from root-finding on the constraints, not
from the main module's closed form.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, least_squares

G = 9.81
BAUMGARTE = 40.0  # [1/s] constraint stabilisation rate (critically damped)


def rot(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def perp(v):
    """Rotate a planar vector by +90 degrees (d/dphi of Rot(phi) v is perp(Rot(phi) v))."""
    return np.array([-v[1], v[0]])


class Reference:
    """Geometry and dynamics built directly from the hardpoints of a ``McPhersonParams``."""

    def __init__(self, params):
        self.p = params
        self.q = np.array([params.q_y, params.q_z])
        self.m = np.array([params.m_y, params.m_z])
        self.p0 = np.array([params.p_y, params.p_z])
        self.c0 = np.array([params.c_y, params.c_z])
        self.t0 = self.c0 - np.array([0.0, params.wheel_radius])
        self.n0 = self.p0 + (self.m - self.p0) / 3.0
        self.arm = np.linalg.norm(self.p0 - self.q)
        axis = (self.p0 - self.m) / np.linalg.norm(self.p0 - self.m)
        self.normal0 = perp(axis)
        # body-fixed offsets from the wheel centre
        self.w_p, self.w_n, self.w_t = self.p0 - self.c0, self.n0 - self.c0, self.t0 - self.c0

    # ----- positions -------------------------------------------------------------------------
    def points(self, x):
        """Absolute P, N, T, Q, M and the axis normal for ``x = (z_s, y_C, z_C, phi)``."""
        z_s, c, phi = x[0], np.array([x[1], x[2]]), x[3]
        r = rot(phi)
        lift = np.array([0.0, z_s])
        return {
            "P": c + r @ self.w_p,
            "N": c + r @ self.w_n,
            "T": c + r @ self.w_t,
            "Q": self.q + lift,
            "M": self.m + lift,
            "normal": r @ self.normal0,
        }

    def constraints(self, x):
        pts = self.points(x)
        return np.array(
            [
                np.sum((pts["P"] - pts["Q"]) ** 2) - self.arm**2,
                (pts["M"] - pts["P"]) @ pts["normal"],
            ]
        )

    def loop_closure(self, travel, guess=(0.0, 0.0)):
        """Solve the constraints for ``(y_C, phi)`` with the chassis at rest and z_C given."""
        z_c = self.c0[1] + travel

        def residual(u):
            return self.constraints(np.array([0.0, u[0], z_c, u[1]]))

        sol = least_squares(
            residual, [self.c0[0] + guess[0], guess[1]], xtol=1e-15, ftol=1e-15, gtol=1e-15
        )
        return np.array([0.0, sol.x[0], z_c, sol.x[1]])

    def pose_from_arm_angle(self, z_s, theta):
        """Absolute position x for chassis height z_s and arm rotation theta (root-finding)."""
        p = self.q + rot(theta) @ (self.p0 - self.q)

        def axis_miss(phi):
            return (self.m - p) @ (rot(phi) @ self.normal0)

        phi = brentq(axis_miss, -1.0, 1.0, xtol=1e-16, rtol=4 * np.finfo(float).eps)
        c = p - rot(phi) @ self.w_p
        return np.array([z_s, c[0], c[1] + z_s, phi])

    def absolute_state(self, state):
        """Map a main-model state ``(z_s, theta, v_s, omega)`` to ``(x, x_dot)``."""
        z_s, theta, v_s, omega = state
        x = self.pose_from_arm_angle(z_s, theta)
        pts = self.points(x)
        rwp = rot(x[3]) @ self.w_p
        # P moves on its circle at omega: dP_rel = omega perp(P - Q) = dC_rel + phi_dot perp(R w_p)
        # and the axis keeps passing through M: d/dt c2 = 0. Unknowns (dy_C, dz_C_rel, phi_dot).
        dp_rel = omega * perp(pts["P"] - pts["Q"])
        jac = self.constraint_jacobian(x)[1]
        arm = perp(rwp)
        a = np.array([[1.0, 0.0, arm[0]], [0.0, 1.0, arm[1]], jac[1:]])
        b = np.array([dp_rel[0], dp_rel[1], -(jac[0] + jac[2]) * v_s])
        dy_c, dz_c_rel, dphi = np.linalg.solve(a, b)
        return x, np.array([v_s, dy_c, dz_c_rel + v_s, dphi])

    # ----- dynamics --------------------------------------------------------------------------
    def constraint_jacobian(self, x):
        pts = self.points(x)
        rwp = rot(x[3]) @ self.w_p
        u, v, n = pts["P"] - pts["Q"], pts["M"] - pts["P"], pts["normal"]
        return np.array(
            [
                2.0 * np.array([-u[1], u[0], u[1], u @ perp(rwp)]),
                np.array([n[1], -n[0], -n[1], -perp(rwp) @ n + v @ perp(n)]),
            ]
        )

    def _constraint_velocity_terms(self, x, xd):
        """Parts of the constraints' second time derivatives that do not involve x_ddot."""
        pts = self.points(x)
        phid = xd[3]
        rwp = rot(x[3]) @ self.w_p
        u, v, n = pts["P"] - pts["Q"], pts["M"] - pts["P"], pts["normal"]
        ud = np.array([xd[1], xd[2] - xd[0]]) + phid * perp(rwp)
        vd = -ud
        return np.array(
            [
                2.0 * ud @ ud - 2.0 * phid**2 * (u @ rwp),
                phid**2 * (rwp @ n) + 2.0 * phid * (vd @ perp(n)) - phid**2 * (v @ n),
            ]
        )

    def element_forces(self, x, xd, force_n, road_z, road_zdot, preload_free_length=None):
        """Generalised forces on x from gravity, strut, tyre and bump stops (4,)."""
        p = self.p
        pts = self.points(x)
        r = rot(x[3])
        f = np.array([-p.ms * G, 0.0, -p.mu * G, 0.0])
        # strut between M (chassis) and N (assembly)
        strut = pts["N"] - pts["M"]
        length = np.linalg.norm(strut)
        axis = strut / length
        n_dot = np.array([xd[1], xd[2]]) + xd[3] * perp(r @ self.w_n)
        length_rate = axis @ (n_dot - np.array([0.0, xd[0]]))
        free = p.strut_free_length_m if preload_free_length is None else preload_free_length
        f_strut = -p.ks * (length - free) - p.cs * length_rate + force_n
        f += f_strut * np.array([-axis[1], axis[0], axis[1], axis @ perp(r @ self.w_n)])
        # tyre at T
        t_arm = perp(r @ self.w_t)
        t_dot = np.array([xd[1], xd[2]]) + xd[3] * t_arm
        pen = p.static_tyre_deflection_m + road_z - (pts["T"][1] - self.t0[1])
        if pen > 0.0:
            f_tyre = max(p.kt * pen + p.ct * (road_zdot - t_dot[1]), 0.0)
            f_lat = -p.kl * (pts["T"][0] - self.t0[0]) - p.cl * t_dot[0]
            f += f_tyre * np.array([0.0, 0.0, 1.0, t_arm[1]])
            f += f_lat * np.array([0.0, 1.0, 0.0, t_arm[0]])
        # bump stops on the vertical travel of C relative to the chassis
        travel = x[2] - x[0] - self.c0[1]
        over = max(travel - p.travel_limit_m, 0.0) + min(travel + p.travel_limit_m, 0.0)
        f += p.bump_stop_stiffness * over * np.array([1.0, 0.0, -1.0, 0.0])
        return f

    def rhs(self, t, y, road, force_n=0.0):
        """First-order DAE right-hand side, ``y = (x, x_dot)``; ``road(t) -> (z, z_dot)``."""
        x, xd = y[:4], y[4:]
        p = self.p
        jac = self.constraint_jacobian(x)
        c, cd = self.constraints(x), jac @ xd
        f = self.element_forces(x, xd, force_n, *road(t))
        kkt = np.zeros((6, 6))
        kkt[:4, :4] = np.diag([p.ms, p.mu, p.mu, p.Iu])
        kkt[:4, 4:] = -jac.T
        kkt[4:, :4] = jac
        accel_rhs = -self._constraint_velocity_terms(x, xd) - 2 * BAUMGARTE * cd - BAUMGARTE**2 * c
        sol = np.linalg.solve(kkt, np.concatenate([f, accel_rhs]))
        return np.concatenate([xd, sol[:4]])

    def energy(self, x, xd):
        """Kinetic + gravity + strut spring + tyre potentials [J] (tyre assumed in contact)."""
        p = self.p
        pts = self.points(x)
        kinetic = 0.5 * (p.ms * xd[0] ** 2 + p.mu * (xd[1] ** 2 + xd[2] ** 2) + p.Iu * xd[3] ** 2)
        gravity = G * (p.ms * x[0] + p.mu * (x[2] - self.c0[1]))
        strut = 0.5 * p.ks * (np.linalg.norm(pts["N"] - pts["M"]) - p.strut_free_length_m) ** 2
        pen = p.static_tyre_deflection_m - (pts["T"][1] - self.t0[1])
        tyre = 0.5 * p.kt * pen**2 + 0.5 * p.kl * (pts["T"][0] - self.t0[0]) ** 2
        return kinetic + gravity + strut + tyre
