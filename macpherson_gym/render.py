"""Drawings of the two cars that move with the state (matplotlib, Agg canvas, offscreen).

:func:`render_frame` is a pure function of (model name, parameters, state, road) returning an
RGB ``uint8`` array: for ``"mcpherson"`` a front view, to scale, of the chassis, control arm,
strut (tube, rod and spring), wheel assembly, tyre and road; for ``"quarter_car"`` the two masses
with spring, damper and tyre spring. An optional road profile (the road ahead of the tyre, as the
car meets it) is drawn as a side-view strip underneath. :class:`Renderer` keeps one figure for
many frames (an env's ``render()``, animations); :class:`Viewer` shows frames in a window for
``render_mode="human"``. matplotlib is imported only here, never by the physics.

Examples
--------
>>> import numpy as np
>>> from macpherson_gym.models import mcpherson
>>> rgb = render_frame("mcpherson", mcpherson.preset("ride"), np.zeros(4), width=240, height=240)
>>> rgb.shape, rgb.dtype.name
((240, 240, 3), 'uint8')
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon, Rectangle

from .models.mcpherson_kinematics import STRUT_LOWER_POINT_FRACTION, linkage_pose

__all__ = ["MODELS", "Renderer", "Viewer", "render_frame", "road_window"]

MODELS = ("mcpherson", "quarter_car")
TYRE_WIDTH_M = 0.205  # [m] drawn tyre section width
RIM_RADIUS_M = 0.2  # [m] drawn rim radius
STEEL, CHASSIS, TYRE, SPRING = "#4a6d8c", "#9aa5b1", "#2b2b2b", "#c0392b"
GROUND = "#8d7b68"
Profile = tuple[np.ndarray, np.ndarray]  # (distance from the contact point [m], height [m])
NOTE_STYLE: dict[str, Any] = {"va": "top", "ha": "right", "fontsize": 8, "family": "monospace"}
#: Chassis outline [m]: corners around Q (first three, then the last two) and around M.
CHASSIS_AT_Q = np.array([[-0.32, -0.07], [0.02, -0.07], [0.02, 0.07], [-0.32, 0.07]])
CHASSIS_AT_M = np.array([[-0.05, -0.09], [0.06, -0.02], [0.06, 0.05], [-0.42, 0.05]])
#: Drawing limits (lateral or horizontal, vertical) [m] per model.
LIMITS = {"mcpherson": ((-0.45, 0.8), (-0.42, 0.82)), "quarter_car": ((-0.5, 0.5), (-0.1, 1.15))}


def road_window(
    road_z: np.ndarray,
    spacing_m: float,
    index: int,
    behind_m: float = 1.0,
    ahead_m: float = 4.0,
    max_points: int = 400,
) -> Profile:
    """Part of a road realised on a uniform grid around grid point ``index`` (the tyre).

    Returns distances relative to the contact point [m] and heights [m] (every k-th grid point,
    at most about ``max_points``), for ``road_profile``.
    """
    lo = max(0, index - int(behind_m / spacing_m))
    hi = min(len(road_z), index + int(ahead_m / spacing_m) + 1)
    stride = max(1, (hi - lo) // max_points)
    points = np.arange(lo, hi, stride)
    return (points - index) * spacing_m, np.asarray(road_z, dtype=float)[points]


def _zigzag(start, end, turns: int = 7, width: float = 0.035) -> np.ndarray:
    """Points of a coil spring drawn as a zigzag from ``start`` to ``end`` (2-vectors)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    normal = np.array([-axis[1], axis[0]]) / max(np.hypot(*axis), 1e-9)
    s = np.linspace(0.0, 1.0, 2 * turns + 3)
    offset = np.zeros_like(s)
    offset[1:-1:2], offset[2:-1:2] = width, -width
    offset[-2] = 0.0
    return start + s[:, None] * axis + offset[:, None] * normal


def _segment(ax: Any, a, b, **style: Any) -> None:
    """A straight line from point ``a`` to point ``b`` (2-vectors)."""
    ax.plot([a[0], b[0]], [a[1], b[1]], **style)


def _rotated_box(centre, half_w: float, half_h: float, angle: float) -> np.ndarray:
    corners = np.array([[-half_w, -half_h], [half_w, -half_h], [half_w, half_h], [-half_w, half_h]])
    c, s = np.cos(angle), np.sin(angle)
    return np.asarray(centre) + corners @ np.array([[c, s], [-s, c]])


class Renderer:
    """One reusable figure drawing frames of one model.

    Parameters
    ----------
    model : str
        ``"mcpherson"`` or ``"quarter_car"`` (the module name of the env's model).
    width, height : int
        Frame size [pixels].
    profile_range_m : (float, float), optional
        Fixed height range [m] of the road strip (default: fitted to each frame's profile; fix it
        for animations, so that the strip does not rescale from frame to frame).
    """

    def __init__(
        self,
        model: str,
        width: int = 480,
        height: int = 480,
        profile_range_m: tuple[float, float] | None = None,
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"model must be one of {MODELS!r}, got {model!r}")
        self.model = model
        self.profile_range_m = profile_range_m
        dpi = 100
        self.figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.figure)
        self.ax = self.figure.add_axes((0.0, 0.2, 1.0, 0.8))
        self.ax.set_axis_off()
        self.ax.set_aspect("equal")
        limits = LIMITS[model]
        self.ax.set_xlim(*limits[0])
        self.ax.set_ylim(*limits[1])
        self.strip = self.figure.add_axes((0.08, 0.07, 0.88, 0.11))
        self.strip.tick_params(labelsize=6)
        self.strip.set_xlabel("road, side view: distance from the tyre [m]", fontsize=6, labelpad=1)

    def frame(
        self,
        params: Any,
        state,
        road_height_m: float = 0.0,
        road_profile: Profile | None = None,
        time_s: float | None = None,
    ) -> np.ndarray:
        """Draw one state and return the RGB image, shape (height, width, 3), ``uint8``.

        Parameters
        ----------
        params : McPhersonParams or QuarterCarParams
            Scalar parameters of the model.
        state : array_like, shape (4,) or (5,)
            The model state (as in :mod:`macpherson_gym.models`), optionally with the actuator
            force [N] appended (the env's full state), which is then printed.
        road_height_m : float
            Road height under the tyre [m].
        road_profile : (ndarray, ndarray), optional
            Road around the tyre (see :func:`road_window`), drawn as a side-view strip.
        time_s : float, optional
            Printed in the corner.
        """
        state = np.asarray(state, dtype=float).reshape(-1)
        _clear(self.ax)
        draw = self._mcpherson if self.model == "mcpherson" else self._quarter_car
        notes = draw(params, state, float(road_height_m))
        if state.size > 4:
            notes.append(f"actuator {state[4]:+6.0f} N")
        if time_s is not None:
            notes.insert(0, f"t = {time_s:.2f} s")
        self.ax.text(0.98, 0.98, "\n".join(notes), transform=self.ax.transAxes, **NOTE_STYLE)
        self._profile(road_profile)
        self.ax.set_position((0.0, 0.2, 1.0, 0.8) if road_profile is not None else (0, 0, 1, 1))
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def _ground(self, z_top: float, y_lo: float, y_hi: float) -> None:
        self.ax.add_patch(
            Rectangle((y_lo, z_top - 0.12), y_hi - y_lo, 0.12, color=GROUND, zorder=5)
        )
        self.ax.plot([y_lo, y_hi], [z_top, z_top], color="k", lw=1.2, zorder=6)

    def _mcpherson(self, p: Any, state: np.ndarray, road_z: float) -> list[str]:
        ax, lk = self.ax, p.linkage
        z_s, theta = float(state[0]), float(state[1])
        pose, design = linkage_pose(np.asarray(theta), lk), p.design_pose
        lift = np.array([0.0, z_s])
        angle = float(lk.arm_angle0) + theta
        q, m = np.array([p.q_y, p.q_z]) + lift, np.array([p.m_y, p.m_z]) + lift
        pt = q + float(lk.arm_length) * np.array([np.cos(angle), np.sin(angle)])
        axis = (pt - m) / np.hypot(*(pt - m))
        n = pt - STRUT_LOWER_POINT_FRACTION * float(lk.axis_length0) * axis
        c = np.array([float(pose.centre.y), float(pose.centre.z)]) + lift
        t = np.array([float(pose.contact.y), float(pose.contact.z)]) + lift
        phi = float(pose.phi)
        # chassis: an inboard member carrying Q and a tower carrying M
        outline = np.vstack([q + CHASSIS_AT_Q[:3], m + CHASSIS_AT_M, q + CHASSIS_AT_Q[3:]])
        ax.add_patch(Polygon(outline, closed=True, color=CHASSIS, zorder=1))
        # wheel: tyre and rim turned by phi about C; knuckle joining N, P and C
        ax.add_patch(
            Polygon(_rotated_box(c, TYRE_WIDTH_M / 2, p.wheel_radius, phi), color=TYRE, zorder=2)
        )
        ax.add_patch(Polygon(_rotated_box(c, 0.085, RIM_RADIUS_M, phi), color="#cfd6dc", zorder=3))
        ax.add_patch(Polygon([n, pt, c], closed=True, color="#7f8c8d", zorder=4))
        # strut: tube from M, rod from N, coil spring between seats near M and N
        s0 = float(p.design_strut_length_m)
        _segment(
            ax, m, m + 0.55 * s0 * axis, color="#34495e", lw=9, solid_capstyle="butt", zorder=6
        )
        _segment(ax, n, n - 0.7 * s0 * axis, color="#bdc3c7", lw=3.5, zorder=5)
        normal = np.array([-axis[1], axis[0]])
        for seat in (m + 0.04 * axis, n - 0.04 * axis):
            _segment(ax, seat - 0.055 * normal, seat + 0.055 * normal, color="k", lw=2, zorder=8)
        coil = _zigzag(m + 0.04 * axis, n - 0.04 * axis, turns=8, width=0.045)
        ax.plot(coil[:, 0], coil[:, 1], color=SPRING, lw=1.6, zorder=8)
        _segment(ax, q, pt, color=STEEL, lw=6, solid_capstyle="round", zorder=7)
        for point in (q, m, pt):
            ax.add_patch(Circle(point, 0.014, color="w", ec="k", lw=1, zorder=9))
        ax.add_patch(Circle(c, 0.02, color="k", zorder=9))
        ground = float(design.contact.z + p.static_tyre_deflection_m) + road_z
        self._ground(ground, -0.45, 0.8)
        ax.plot(*t, "o", color="#f1c40f", ms=4, zorder=10)
        travel = float(pose.centre.z - design.centre.z)
        return [
            f"body {1e3 * z_s:+6.1f} mm",
            f"travel {1e3 * travel:+6.1f} mm",
            f"camber {-np.degrees(phi):+5.2f} deg",
            f"track {1e3 * float(pose.contact.y - design.contact.y):+5.1f} mm",
        ]

    def _quarter_car(self, p: Any, state: np.ndarray, road_z: float) -> list[str]:
        ax = self.ax
        z_s, z_u = float(state[0]), float(state[1])
        wheel, body = 0.30 + z_u, 0.85 + z_s  # [m] drawn centres of the masses
        ground = 0.12 - float(p.static_tyre_deflection_m) + road_z
        ax.add_patch(Rectangle((-0.15, wheel - 0.06), 0.3, 0.12, color=STEEL, zorder=3))
        ax.add_patch(Rectangle((-0.3, body - 0.12), 0.6, 0.24, color=CHASSIS, zorder=3))
        coil = _zigzag((-0.09, wheel + 0.06), (-0.09, body - 0.12), width=0.04)
        ax.plot(coil[:, 0], coil[:, 1], color=SPRING, lw=1.6)
        ax.add_patch(Rectangle((0.06, wheel + 0.06), 0.06, 0.17, fc="w", ec="k", zorder=2))
        ax.plot([0.09, 0.09], [wheel + 0.16, body - 0.12], color="k", lw=2)
        tyre = _zigzag((0.0, ground), (0.0, wheel - 0.06), turns=4, width=0.04)
        ax.plot(tyre[:, 0], tyre[:, 1], color=TYRE, lw=1.6)
        ax.text(0, body, "ms", ha="center", va="center", zorder=4)
        ax.text(0, wheel, "mu", ha="center", va="center", color="w", zorder=4)
        self._ground(ground, -0.5, 0.5)
        return [
            f"body {1e3 * z_s:+6.1f} mm",
            f"wheel {1e3 * z_u:+6.1f} mm",
            f"travel {1e3 * (z_u - z_s):+6.1f} mm",
        ]

    def _profile(self, profile: Profile | None) -> None:
        strip = self.strip
        _clear(strip)
        strip.set_visible(profile is not None)
        if profile is None:
            return
        x, z = profile
        low, high = self.profile_range_m or (float(np.min(z)), float(np.max(z)))
        strip.fill_between(x, z, low - 0.05, color=GROUND)
        strip.plot(x, z, "k", lw=1)
        strip.axvline(0.0, color="#f1c40f", lw=1.5)
        strip.set_xlim(x[0], x[-1])
        strip.set_ylim(low - 0.02, max(high, low + 0.02) + 0.02)


def _clear(ax: Any) -> None:
    """Remove what the last frame drew (faster than ``cla``, which rebuilds the ticks)."""
    for artist in [*ax.lines, *ax.patches, *ax.texts, *ax.collections]:
        artist.remove()


def render_frame(
    model: str,
    params: Any,
    state,
    road_height_m: float = 0.0,
    road_profile: Profile | None = None,
    *,
    width: int = 480,
    height: int = 480,
) -> np.ndarray:
    """One drawing of ``model`` at ``state`` (see :meth:`Renderer.frame`), RGB ``uint8``."""
    return Renderer(model, width, height).frame(params, state, road_height_m, road_profile)


class Viewer:
    """A window showing frames (``render_mode="human"``); needs an interactive backend."""

    def __init__(self, fps: float = 50.0) -> None:
        self.fps = fps
        self._image: Any = None

    def show(self, rgb: np.ndarray) -> None:
        """Display one frame (opens the window on the first call)."""
        import matplotlib.pyplot as plt

        if self._image is None:
            fig = plt.figure("macpherson-gym")
            ax = fig.add_axes((0, 0, 1, 1))
            ax.set_axis_off()
            self._image = ax.imshow(rgb)
        else:
            self._image.set_data(rgb)
        plt.pause(1.0 / self.fps)

    def close(self) -> None:
        """Close the window."""
        if self._image is not None:
            import matplotlib.pyplot as plt

            plt.close(self._image.figure)
            self._image = None
