"""Road profiles: height and slope under the tyre as a function of distance travelled.

The public import path of every road (the classes live in :mod:`.road_shapes`, the protocol
and the deterministic roads, and :mod:`.road_random`, the random ones). Each road is a small
frozen dataclass. An env draws its episode's concrete road with :meth:`Road.sample` (a
distribution such as :class:`Mix` draws one; every other road returns itself) and *realises*
it once per episode onto a uniform grid of distances (:meth:`Road.realize`), so random roads
are synthesised once, never summed harmonic by harmonic during integration. The time rate of
the road height at speed ``v`` is ``v * slope``.

Two resolution rules keep the input within what the fixed-step integrator resolves:

* ``ISO8608`` is band-limited to ``min(n_max, max_frequency_hz / speed)`` cycles/m.
* Discrete events (bump, pothole, step; the hump is long) never change faster than
  ``resolution_s``: a ramp or bump shorter than ``resolution_s * speed`` is stretched to that
  length (see the env docs for the value; at the default integrator it is 5 ms, so 0.15 m at
  30 m/s). A real tyre envelops steps over its contact patch (~0.1-0.2 m) anyway.

Every random draw comes from the generator passed to :meth:`Road.sample` and
:meth:`Road.realize` (the env's ``np_random``).

Examples
--------
>>> import numpy as np
>>> from macpherson_gym.roads import Bump
>>> z, slope = Bump(height=0.05, length=1.0).realize(np.arange(0.0, 3.0, 0.5), 10.0,
...                                                np.random.default_rng(0), 0.005)
>>> np.round(z, 3).tolist()
[0.0, 0.0, 0.0, 0.05, 0.0, 0.0]
"""

from __future__ import annotations

from .road_events import Hump
from .road_random import (
    ISO8608,
    ISO8608_GD_N0,
    MAX_FFT_POINTS,
    N0,
    WAVINESS,
    Mix,
    check_grid,
    iso8608_psd,
)
from .road_shapes import Bump, Chirp, Flat, Pothole, Profile, Road, Sine, Step, Sum

__all__ = [
    "Road",
    "ISO8608",
    "ISO8608_GD_N0",
    "iso8608_psd",
    "Bump",
    "Pothole",
    "Step",
    "Hump",
    "Sine",
    "Chirp",
    "Profile",
    "Flat",
    "Mix",
    "Sum",
    "check_grid",
    "MAX_FFT_POINTS",
    "N0",
    "WAVINESS",
]
