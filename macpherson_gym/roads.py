"""Road profiles: height and slope under the tyre as a function of distance travelled.

Each road is a small frozen dataclass. An env *realises* it once per episode onto a uniform grid
of distances (:meth:`realize`), so random roads are synthesised once, never summed harmonic by
harmonic during integration. The time rate of the road height at speed ``v`` is ``v * slope``.

Two resolution rules keep the input within what the fixed-step integrator resolves:

* ``ISO8608`` is band-limited to ``min(n_max, max_frequency_hz / speed)`` cycles/m.
* Discrete events (bump, pothole, step) never change faster than ``resolution_s``: a ramp or
  bump shorter than ``resolution_s * speed`` is stretched to that length (see the env docs for the
  value; at the default integrator it is 5 ms, so 0.15 m at 30 m/s). A real tyre envelops steps
  over its contact patch (~0.1-0.2 m) anyway.

Every random draw comes from the generator passed to :meth:`realize` (the env's ``np_random``).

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

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from ._validation import check_choice, check_range

__all__ = [
    "Road",
    "ISO8608",
    "ISO8608_GD_N0",
    "iso8608_psd",
    "Bump",
    "Pothole",
    "Step",
    "Sine",
    "Chirp",
    "Profile",
    "Flat",
    "Mix",
    "Sum",
]

#: Geometric-mean displacement PSD Gd(n0) of each ISO 8608 class at n0 = 0.1 cycles/m [m^3].
ISO8608_GD_N0 = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
N0 = 0.1  # [cycles/m] reference spatial frequency
WAVINESS = 2.0  # [-] ISO 8608 exponent w


@runtime_checkable
class Road(Protocol):
    """What an env needs from a road."""

    @property
    def length_m(self) -> float:
        """[m] available road length (inf for unbounded roads)."""
        ...

    def realize(
        self, x_m: np.ndarray, speed_mps: float, rng: np.random.Generator, resolution_s: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Height [m] and slope [m/m] at the uniform, increasing distances ``x_m`` [m]."""
        ...


#: the longest FFT an ISO 8608 synthesis may take (256 MiB of float64 per array)
MAX_FFT_POINTS = 2**25


def check_grid(road: Road, dx_m: float, n_points: int) -> None:
    """Raise `ValueError` if ``road`` cannot be realised on this grid within the size caps.

    Only the ISO 8608 synthesis (directly, in a :class:`Sum`, or drawn by :class:`Mix`) needs
    more than the grid itself; its FFT grows as the spacing ``dx_m`` [m] shrinks.
    """
    if isinstance(road, ISO8608):
        road.fft_points(dx_m, n_points)
    elif isinstance(road, Mix):
        ISO8608().fft_points(dx_m, n_points)  # Mix draws ISO8608 roads of default n_min
    elif isinstance(road, Sum):
        for part in road.parts:
            check_grid(part, dx_m, n_points)


def iso8608_psd(n: np.ndarray, road_class: str) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n) = Gd(n0) (n/n0)^-2`` [m^3] at spatial frequency n [1/m]."""
    check_choice("road_class", road_class, ISO8608_GD_N0)
    return ISO8608_GD_N0[road_class] * (np.asarray(n, dtype=float) / N0) ** -WAVINESS


@dataclass(frozen=True)
class ISO8608:
    """Random road of an ISO 8608 class, synthesised by inverse FFT with uniform random phases.

    Uses the class's *geometric-mean* ``Gd(n0)`` (A: 16e-6 m^3 ... H: 262144e-6 m^3), not the
    class upper limit that many codes use (twice as large). The harmonics sit on the FFT grid
    ``k / L`` (``L`` at least ``2 / n_min``) with amplitudes ``sqrt(2 Gd(n_k) dn)``, between
    ``n_min`` and ``min(n_max, max_frequency_hz / speed)``; the slope is the exact derivative of
    the same harmonic sum, and the mean height is zero.
    """

    road_class: str = "C"  # ISO 8608 class, "A" to "H"
    n_min: float = 0.01  # [cycles/m] lowest spatial frequency synthesised
    n_max: float = 10.0  # [cycles/m] highest spatial frequency synthesised
    max_frequency_hz: float = 50.0  # [Hz] temporal band limit at the episode's speed
    length_m: float = np.inf  # [m] unbounded

    def __post_init__(self) -> None:
        check_choice("road_class", self.road_class, ISO8608_GD_N0)
        check_range("n_min", self.n_min, 0.0, low_open=True)
        check_range("n_max", self.n_max, self.n_min, low_open=True)
        check_range("max_frequency_hz", self.max_frequency_hz, 0.0, low_open=True)

    def fft_points(self, dx_m: float, n_points: int) -> int:
        """FFT length of a synthesis on ``n_points`` points ``dx_m`` [m] apart (checked)."""
        n_fft = int(max(n_points, np.ceil(2.0 / (self.n_min * dx_m))))
        n_fft += n_fft % 2
        if n_fft > MAX_FFT_POINTS:
            raise ValueError(
                f"n_min = {self.n_min} cycles/m on a road grid of {n_points} points {dx_m:.3g} m "
                f"apart needs an FFT of {n_fft} points, more than the {MAX_FFT_POINTS} allowed "
                "(raise n_min, the speed or dt, or shorten the episode)"
            )
        return n_fft

    def realize(self, x_m, speed_mps, rng, resolution_s):
        x_m = np.asarray(x_m, dtype=float)
        dx = x_m[1] - x_m[0]
        n_fft = self.fft_points(dx, x_m.size)
        freqs = np.fft.rfftfreq(n_fft, d=dx)  # [cycles/m]
        n_top = min(self.n_max, self.max_frequency_hz / speed_mps, 0.5 / dx)
        band = (freqs >= self.n_min) & (freqs <= n_top)
        amplitude = np.zeros_like(freqs)
        amplitude[band] = np.sqrt(2.0 * iso8608_psd(freqs[band], self.road_class) / (n_fft * dx))
        phase = rng.uniform(0.0, 2.0 * np.pi, size=freqs.size)
        spectrum = 0.5 * n_fft * amplitude * np.exp(1j * phase)
        if x_m[0] != 0.0:
            spectrum = spectrum * np.exp(2j * np.pi * freqs * x_m[0])
        z = np.fft.irfft(spectrum, n=n_fft)[: x_m.size]
        slope = np.fft.irfft(2j * np.pi * freqs * spectrum, n=n_fft)[: x_m.size]
        return z, slope


def _cosine_event(x, start, length, height, speed_mps, resolution_s):
    """1-cos bump of ``height`` over ``length`` (at least ``resolution_s * speed`` long)."""
    length = max(length, resolution_s * speed_mps)
    s = (x - start) / length
    inside = (s > 0.0) & (s < 1.0)
    z = np.where(inside, 0.5 * height * (1.0 - np.cos(2.0 * np.pi * s)), 0.0)
    slope = np.where(inside, np.pi * height / length * np.sin(2.0 * np.pi * s), 0.0)
    return z, slope


@dataclass(frozen=True)
class Bump:
    """1-cos bump of ``height`` [m] and ``length`` [m], starting ``start_m`` [m] into the road."""

    height: float = 0.05  # [m]
    length: float = 1.0  # [m]
    start_m: float = 1.0  # [m]
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("height", self.height, 0.0, 1.0, low_open=True)
        check_range("length", self.length, 0.0, 100.0, low_open=True)
        check_range("start_m", self.start_m, 0.0)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        return _cosine_event(x_m, self.start_m, self.length, self.height, speed_mps, resolution_s)


@dataclass(frozen=True)
class Pothole:
    """1-cos pothole of ``depth`` [m] (positive) and ``length`` [m], from ``start_m`` [m]."""

    depth: float = 0.05  # [m]
    length: float = 1.0  # [m]
    start_m: float = 1.0  # [m]
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("depth", self.depth, 0.0, 1.0, low_open=True)
        check_range("length", self.length, 0.0, 100.0, low_open=True)
        check_range("start_m", self.start_m, 0.0)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        return _cosine_event(x_m, self.start_m, self.length, -self.depth, speed_mps, resolution_s)


@dataclass(frozen=True)
class Step:
    """Smooth step of ``height`` [m] (negative: step down), a half-cosine ramp over ``rise_m``."""

    height: float = 0.05  # [m]
    start_m: float = 1.0  # [m]
    rise_m: float = 0.01  # [m] ramp length (at least resolution_s * speed, see module docs)
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("height", self.height, -1.0, 1.0)
        check_range("start_m", self.start_m, 0.0)
        check_range("rise_m", self.rise_m, 0.0, 10.0, low_open=True)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        rise = max(self.rise_m, resolution_s * speed_mps)
        s = np.clip((np.asarray(x_m) - self.start_m) / rise, 0.0, 1.0)
        z = 0.5 * self.height * (1.0 - np.cos(np.pi * s))
        inside = (s > 0.0) & (s < 1.0)
        slope = np.where(inside, 0.5 * np.pi * self.height / rise * np.sin(np.pi * s), 0.0)
        return z, slope


@dataclass(frozen=True)
class Sine:
    """Sinusoidal road ``amplitude sin(2 pi frequency t)``: ``frequency`` [Hz] at the speed."""

    amplitude: float = 0.01  # [m]
    frequency: float = 1.0  # [Hz] temporal frequency at the episode's speed
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("amplitude", self.amplitude, 0.0, 1.0)
        check_range("frequency", self.frequency, 0.0, 200.0, low_open=True)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        k = 2.0 * np.pi * self.frequency / speed_mps  # [rad/m]
        return self.amplitude * np.sin(k * x_m), self.amplitude * k * np.cos(k * x_m)


@dataclass(frozen=True)
class Chirp:
    """Linear chirp in time: frequency sweeps ``f_start_hz`` to ``f_end_hz`` over ``duration_s``.

    Past ``duration_s`` the road holds ``f_end_hz`` (phase continuous).
    """

    amplitude: float = 0.01  # [m]
    f_start_hz: float = 0.5  # [Hz]
    f_end_hz: float = 20.0  # [Hz]
    duration_s: float = 10.0  # [s]
    length_m: float = np.inf

    def __post_init__(self) -> None:
        check_range("amplitude", self.amplitude, 0.0, 1.0)
        check_range("f_start_hz", self.f_start_hz, 0.0, 200.0, low_open=True)
        check_range("f_end_hz", self.f_end_hz, 0.0, 200.0, low_open=True)
        check_range("duration_s", self.duration_s, 0.0, low_open=True)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        t = np.asarray(x_m) / speed_mps
        rate = (self.f_end_hz - self.f_start_hz) / self.duration_s  # [Hz/s]
        tc = np.minimum(t, self.duration_s)
        phase = 2 * np.pi * (self.f_start_hz * tc + 0.5 * rate * tc**2)
        phase = phase + 2 * np.pi * self.f_end_hz * (t - tc)
        freq = self.f_start_hz + rate * tc
        z = self.amplitude * np.sin(phase)
        slope = self.amplitude * 2 * np.pi * freq * np.cos(phase) / speed_mps
        return z, slope


@dataclass(frozen=True, eq=False)
class Profile:
    """Measured or user-made profile: heights ``z`` [m] at increasing distances ``x`` [m].

    Linear between samples (the slope is that of the segment, so height and rate agree); the
    road ends at ``x[-1]`` and an env truncates its episode there.
    """

    x: np.ndarray  # [m] strictly increasing, starting at or below 0
    z: np.ndarray  # [m]
    length_m: float = field(init=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        z = np.asarray(self.z, dtype=float)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ValueError("x and z must be 1-D arrays of the same length (at least 2 points)")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise ValueError("x and z must be finite")
        if np.any(np.diff(x) <= 0.0):
            raise ValueError("x must be strictly increasing")
        if x[0] > 0.0:
            raise ValueError(f"x must start at or before 0 m, got x[0] = {x[0]}")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "length_m", float(x[-1]))

    def realize(self, x_m, speed_mps, rng, resolution_s):
        x_m = np.clip(x_m, self.x[0], self.x[-1])
        seg = np.clip(np.searchsorted(self.x, x_m, side="right") - 1, 0, self.x.size - 2)
        slope = (self.z[seg + 1] - self.z[seg]) / (self.x[seg + 1] - self.x[seg])
        return self.z[seg] + slope * (x_m - self.x[seg]), slope


@dataclass(frozen=True)
class Flat:
    """A flat road (zero height)."""

    length_m: float = np.inf

    def realize(self, x_m, speed_mps, rng, resolution_s):
        return np.zeros_like(x_m, dtype=float), np.zeros_like(x_m, dtype=float)


@dataclass(frozen=True)
class Mix:
    """The training distribution: a random ISO 8608 road, sometimes with one bump or pothole.

    Per episode: a class drawn uniformly from ``classes``; with probability ``event_probability``
    one event, a bump or a pothole (equally likely), of height/depth uniform in ``event_height_m``
    and length uniform in ``event_length_m``, starting at a uniform place on the road (between
    1 m and the end of the realised grid minus the event length). Draw order: class, ISO phases,
    event yes/no, kind, height, length, start.
    """

    classes: tuple[str, ...] = ("A", "B", "C")
    event_probability: float = 0.3  # [-]
    event_height_m: tuple[float, float] = (0.02, 0.08)  # [m]
    event_length_m: tuple[float, float] = (0.5, 2.0)  # [m]
    length_m: float = np.inf

    def __post_init__(self) -> None:
        if not self.classes:
            raise ValueError("classes must name at least one ISO 8608 class")
        for c in self.classes:
            check_choice("classes", c, ISO8608_GD_N0)
        check_range("event_probability", self.event_probability, 0.0, 1.0)
        for name in ("event_height_m", "event_length_m"):
            lo, hi = getattr(self, name)
            check_range(name, lo, 0.0, low_open=True)
            check_range(name, hi, lo)
        for height in self.event_height_m:  # the ranges' ends must make valid events
            for length in self.event_length_m:
                try:
                    Bump(height, length)
                except ValueError as exc:
                    raise ValueError(f"event_height_m and event_length_m ranges can draw an "
                                     f"invalid event: {exc}") from None  # fmt: skip

    def sample(self, rng: np.random.Generator, road_length_m: float) -> Sum:
        """Draw this episode's concrete road (an ISO 8608 road plus an optional event)."""
        parts: list[Road] = [ISO8608(self.classes[int(rng.integers(len(self.classes)))])]
        if rng.uniform() < self.event_probability:
            is_bump = rng.uniform() < 0.5
            height = float(rng.uniform(*self.event_height_m))
            length = float(rng.uniform(*self.event_length_m))
            start = float(rng.uniform(1.0, max(1.0, road_length_m - length)))
            event = Bump(height, length, start) if is_bump else Pothole(height, length, start)
            parts.append(event)
        return Sum(tuple(parts))

    def realize(self, x_m, speed_mps, rng, resolution_s):
        road = self.sample(rng, float(np.asarray(x_m)[-1]))
        return road.realize(x_m, speed_mps, rng, resolution_s)


@dataclass(frozen=True)
class Sum:
    """Several roads added together, e.g. ``Sum((ISO8608("B"), Bump(0.05, 1.0, 20.0)))``."""

    parts: tuple

    def __post_init__(self) -> None:
        if not self.parts or not all(isinstance(r, Road) for r in self.parts):
            raise ValueError("parts must be a non-empty tuple of roads")

    @property
    def length_m(self) -> float:  # type: ignore[override]
        return min(r.length_m for r in self.parts)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        z = np.zeros(np.shape(x_m))
        slope = np.zeros(np.shape(x_m))
        for road in self.parts:
            zi, si = road.realize(x_m, speed_mps, rng, resolution_s)
            z, slope = z + zi, slope + si
        return z, slope
