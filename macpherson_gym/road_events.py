"""Discrete road events drawn per episode: the round-top speed hump and the event distribution.

:class:`Hump` is the round-top (circular-arc) road hump; :func:`draw_event` draws one event of
a named kind (:data:`EVENT_KINDS`) for :class:`~macpherson_gym.roads.Mix`. Import the classes
from :mod:`macpherson_gym.roads`.

The kinds and their ranges (:data:`EVENT_RANGES`; bumps and potholes take theirs from the
``Mix``, which keeps the v0 envs' draws):

=============  ===========================  ==========================  ======================
kind           size [m]                     length [m]                  shape
=============  ===========================  ==========================  ======================
``bump``       ``Mix.event_height_m``       ``Mix.event_length_m``      1-cos
``pothole``    ``Mix.event_height_m`` deep  ``Mix.event_length_m``      1-cos, down
``step_up``    0.02-0.06                    ramp 0.01-0.05              half-cosine ramp
``step_down``  0.02-0.06                    ramp 0.01-0.05              half-cosine ramp, down
``hump``       0.05-0.10                    3.0-4.0                     circular arc
=============  ===========================  ==========================  ======================

The steps are the edges a wheel meets on patched or broken pavement and at raised crossings
(a few cm; kerbs of 10-15 cm are harsher than a ride task); the humps span the round-top
humps of traffic calming: the TRRL "Watts" profile is a 3.7 m circular arc 100 mm high, and UK
regulations allow humps of 25-100 mm (the Highways (Road Humps) Regulations 1999).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validation import check_range
from .road_shapes import Bump, Concrete, Pothole, Road, Step, window

__all__ = ["Hump", "EVENT_KINDS", "EVENT_RANGES", "draw_event", "make_event"]

#: the kinds of event :func:`draw_event` draws (the v0 envs draw the first two only)
EVENT_KINDS = ("bump", "pothole", "step_up", "step_down", "hump")
#: ``(size range, length range)`` [m] of the kinds whose ranges are fixed
EVENT_RANGES = {
    "step_up": ((0.02, 0.06), (0.01, 0.05)),
    "step_down": ((0.02, 0.06), (0.01, 0.05)),
    "hump": ((0.05, 0.10), (3.0, 4.0)),
}


@dataclass(frozen=True)
class Hump(Concrete):
    """Round-top road hump: a circular arc of ``height`` [m] over ``length`` [m] from
    ``start_m`` [m] (the slope jumps at its two ends, as on a real hump's edges)."""

    height: float = 0.075  # [m]
    length: float = 3.7  # [m]
    start_m: float = 1.0  # [m]
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("height", self.height, 0.0, 0.5, low_open=True)
        check_range("length", self.length, 4.0 * self.height, 100.0, low_open=True)
        check_range("start_m", self.start_m, 0.0)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        h, half = self.height, 0.5 * self.length
        radius = (half**2 + h**2) / (2.0 * h)  # the circle through both ends and the top
        u = np.asarray(x_m, dtype=float) - (self.start_m + half)
        z, slope = np.zeros(u.shape), np.zeros(u.shape)
        on = window(np.abs(u) < half)  # the hump's points (the rest of the road is flat)
        root = np.sqrt(radius**2 - u[on] ** 2)
        z[on] = root - (radius - h)
        slope[on] = -u[on] / root
        return z, slope


def draw_event(
    rng: np.random.Generator,
    kind: str,
    height_m: tuple[float, float],
    length_m: tuple[float, float],
    road_length_m: float,
    ranges: dict | None = None,
) -> Road:
    """One event of ``kind``: size, then length, then start (uniform between 1 m and the end of
    the road minus the length) from ``rng``; ``height_m`` and ``length_m`` [m] are the ranges
    of bumps and potholes (the other kinds use :data:`EVENT_RANGES`); ``ranges`` (``{kind:
    (size range, length range)}``) overrides either."""
    sizes, lengths = EVENT_RANGES.get(kind, (height_m, length_m))
    if ranges and kind in ranges:
        sizes, lengths = ranges[kind]
    size = float(rng.uniform(*sizes))
    length = float(rng.uniform(*lengths))
    start = float(rng.uniform(1.0, max(1.0, road_length_m - length)))
    return make_event(kind, size, length, start)


def make_event(kind: str, size: float, length: float, start: float) -> Road:
    """The event of ``kind`` with ``size`` [m] (height, depth or step), ``length`` [m] (a
    step's ramp) from ``start`` [m]."""
    if kind == "bump":
        return Bump(size, length, start)
    if kind == "pothole":
        return Pothole(size, length, start)
    if kind == "hump":
        return Hump(size, length, start)
    return Step(size if kind == "step_up" else -size, start, length)
