"""The `Road` protocol and the deterministic roads: events, harmonic inputs, profiles and sums.

Import them from :mod:`macpherson_gym.roads`, which also holds the random roads
(:mod:`.road_random`) and describes the resolution rules the events follow.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, TypeVar, runtime_checkable

import numpy as np

from . import road_resample as resample
from ._validation import check_choice, check_range

__all__ = ["Road", "Bump", "Pothole", "Step", "Sine", "Chirp", "Profile", "Flat", "Sum"]

_R = TypeVar("_R")


@runtime_checkable
class Road(Protocol):
    """What an env needs from a road."""

    @property
    def length_m(self) -> float:
        """[m] available road length (inf for unbounded roads)."""
        ...

    def sample(self, rng: np.random.Generator, road_length_m: float) -> Road:
        """This episode's concrete road on ``road_length_m`` [m] of road (a distribution draws
        it from ``rng``; a concrete road returns itself and draws nothing)."""
        ...

    def realize(
        self, x_m: np.ndarray, speed_mps: float, rng: np.random.Generator, resolution_s: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Height [m] and slope [m/m] at the uniform, increasing distances ``x_m`` [m]."""
        ...


def window(inside: np.ndarray) -> slice:
    """The slice of the points where ``inside`` (one contiguous run on a monotone grid) holds:
    an event's shape is evaluated there only, the same numbers as over the whole grid."""
    where = np.flatnonzero(inside)
    return slice(int(where[0]), int(where[-1]) + 1) if where.size else slice(0, 0)


class Concrete:
    """A road that is its own episode's road: :meth:`sample` returns it and draws nothing."""

    def sample(self: _R, rng: np.random.Generator, road_length_m: float) -> _R:
        """This road itself (``rng`` is not used)."""
        return self


class _CosineEvent(Concrete):
    """A 1-cos event of a positive size (the field ``_size``), raised (sign +1) or sunk (-1).

    At least ``resolution_s * speed`` long (see :mod:`macpherson_gym.roads`).
    """

    _size: ClassVar[str]  # name of the size field [m]
    _sign: ClassVar[float]  # +1.0 up (bump), -1.0 down (pothole)
    length: float
    start_m: float

    def __post_init__(self) -> None:
        check_range(self._size, getattr(self, self._size), 0.0, 1.0, low_open=True)
        check_range("length", self.length, 0.0, 100.0, low_open=True)
        check_range("start_m", self.start_m, 0.0)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        height = self._sign * getattr(self, self._size)
        length = max(self.length, resolution_s * speed_mps)
        s = (x_m - self.start_m) / length
        z, slope = np.zeros(s.shape), np.zeros(s.shape)
        on = window((s > 0.0) & (s < 1.0))  # the event's points (the rest of the road is flat)
        z[on] = 0.5 * height * (1.0 - np.cos(2.0 * np.pi * s[on]))
        slope[on] = np.pi * height / length * np.sin(2.0 * np.pi * s[on])
        return z, slope


@dataclass(frozen=True)
class Bump(_CosineEvent):
    """1-cos bump of ``height`` [m] and ``length`` [m], starting ``start_m`` [m] into the road."""

    _size, _sign = "height", 1.0
    height: float = 0.05  # [m]
    length: float = 1.0  # [m]
    start_m: float = 1.0  # [m]
    length_m: float = np.inf


@dataclass(frozen=True)
class Pothole(_CosineEvent):
    """1-cos pothole of ``depth`` [m] (positive) and ``length`` [m], from ``start_m`` [m]."""

    _size, _sign = "depth", -1.0
    depth: float = 0.05  # [m]
    length: float = 1.0  # [m]
    start_m: float = 1.0  # [m]
    length_m: float = np.inf


@dataclass(frozen=True)
class Step(Concrete):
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
class Sine(Concrete):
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
class Chirp(Concrete):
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
class Profile(Concrete):
    """Measured or user-made profile: heights ``z`` [m] at increasing distances ``x`` [m].

    By default linear between samples (the slope is that of the segment, so height and rate
    agree); the road ends at ``x[-1]`` and an env truncates its episode there. The arrays are
    read-only float copies; two profiles are equal when every field is, and hash by ``x``, ``z``.

    A profile read from a file (:meth:`from_file`, or the spec ``{"type": "Profile", "path":
    ...}``; see :mod:`macpherson_gym.profile_files`) holds the data it read (grade removed, on
    a uniform grid), the file's absolute ``path`` and ``sha256`` (provenance: the file is never
    read again), and by default ``end="error"`` and ``max_frequency_hz=50``.

    ``end``: ``"truncate"`` (the episode ends with the road), ``"error"`` (a `ValueError` at
    reset when the episode needs more road than the profile has) or ``"loop"`` (the profile
    repeats, its seam cross-faded over 5 m, see :func:`~macpherson_gym.road_resample.seamed`).
    A finite ``max_frequency_hz`` [Hz] resamples band-limited: the profile is low-passed to
    ``max_frequency_hz / speed`` cycles/m (as :class:`~macpherson_gym.roads.ISO8608`) and
    interpolated by cubic Hermite polynomials with its spectral slope
    (:func:`~macpherson_gym.road_resample.bandlimited`); it needs uniform ``x`` (else the
    profile is first put on a uniform grid at the median spacing, linearly).
    """

    x: np.ndarray  # [m] strictly increasing, starting at or below 0
    z: np.ndarray  # [m]
    end: str = "truncate"  # "truncate", "error" or "loop"
    max_frequency_hz: float = np.inf  # [Hz] band limit at the speed; inf: linear, no limit
    path: str = ""  # absolute path of the file the data came from ("" for user data)
    sha256: str = ""  # hex SHA-256 of that file's bytes
    lateral_offset_m: float = 0.0  # [m] lateral position of a CRG track (provenance)
    highpass_n: float = 0.0  # [cycles/m] grade high-pass applied when read (0: none)
    length_m: float = field(init=False)

    def __post_init__(self) -> None:
        x = np.array(self.x, dtype=float)
        z = np.array(self.z, dtype=float)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ValueError("x and z must be 1-D arrays of the same length (at least 2 points)")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise ValueError("x and z must be finite")
        if np.any(np.diff(x) <= 0.0):
            raise ValueError("x must be strictly increasing")
        if x[0] > 0.0:
            raise ValueError(f"x must start at or before 0 m, got x[0] = {x[0]}")
        check_choice("end", self.end, ("truncate", "error", "loop"))
        if self.max_frequency_hz != np.inf:  # inf: no band limit
            check_range("max_frequency_hz", self.max_frequency_hz, 0.0, low_open=True)
        check_range("highpass_n", self.highpass_n, 0.0)
        x.flags.writeable = z.flags.writeable = False  # the hash must not change
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "length_m", float(x[-1]) if self.end == "truncate" else np.inf)

    @classmethod
    def from_file(cls, path: str, **options: Any) -> Profile:
        """The profile of a CSV or OpenCRG file: see
        :func:`~macpherson_gym.profile_files.read_profile`."""
        from .profile_files import read_profile

        return read_profile(path, **options)

    def _meta(self) -> tuple:
        return tuple(getattr(self, f) for f in ("end", "max_frequency_hz", "path", "sha256",
                                                  "lateral_offset_m", "highpass_n"))  # fmt: skip

    def __eq__(self, other: Any) -> bool:
        if not isinstance(other, Profile):
            return NotImplemented
        same = np.array_equal(self.x, other.x) and np.array_equal(self.z, other.z)
        return same and self._meta() == other._meta()

    def __hash__(self) -> int:
        return hash((tuple(self.x.tolist()), tuple(self.z.tolist())))  # -0.0 hashes as 0.0

    def sample(self, rng: np.random.Generator, road_length_m: float) -> Profile:
        """This profile (``rng`` unused); with ``end="error"`` a `ValueError` if the episode
        needs more than its ``x[-1]`` [m] of road."""
        if self.end == "error" and road_length_m > self.x[-1]:
            where = f" ({self.path})" if self.path else ""
            raise ValueError(
                f"road profile{where} is {self.x[-1]:.6g} m long, the episode needs "
                f"{road_length_m:.6g} m at its speed: shorten duration_s, lower the speed or "
                "give the profile end='loop' (or 'truncate')"
            )
        return self

    def realize(self, x_m, speed_mps, rng, resolution_s):
        if self.end == "loop" or np.isfinite(self.max_frequency_hz):
            z, dx = resample.uniform(self.x, self.z)
            periodic = self.end == "loop"
            if periodic:
                z = resample.seamed(z, dx)
            cutoff = self.max_frequency_hz / speed_mps  # inf: up to the data's Nyquist
            return resample.bandlimited(z, dx, cutoff, x_m, float(self.x[0]), periodic)
        x_m = np.clip(x_m, self.x[0], self.x[-1])
        seg = np.clip(np.searchsorted(self.x, x_m, side="right") - 1, 0, self.x.size - 2)
        slope = (self.z[seg + 1] - self.z[seg]) / (self.x[seg + 1] - self.x[seg])
        return self.z[seg] + slope * (x_m - self.x[seg]), slope


@dataclass(frozen=True)
class Flat(Concrete):
    """A flat road (zero height)."""

    length_m: float = np.inf

    def realize(self, x_m, speed_mps, rng, resolution_s):
        return np.zeros_like(x_m, dtype=float), np.zeros_like(x_m, dtype=float)


@dataclass(frozen=True)
class Sum(Concrete):
    """Several roads added together, e.g. ``Sum((ISO8608("B"), Bump(0.05, 1.0, 20.0)))``.

    :meth:`sample` returns the sum itself: a distribution among the parts (a
    :class:`~macpherson_gym.roads.Mix`) draws when the sum is realised, after the parts before it.
    """

    parts: tuple[Road, ...]

    def __post_init__(self) -> None:
        parts = tuple(self.parts) if isinstance(self.parts, (tuple, list)) else ()
        # the package's roads first (a protocol's isinstance is slow; a sum is made per episode)
        if not parts or not all(isinstance(r, Concrete) or isinstance(r, Road) for r in parts):
            raise ValueError("parts must be a non-empty tuple of roads")
        object.__setattr__(self, "parts", parts)  # a list would not hash

    @property
    def length_m(self) -> float:  # type: ignore[override]
        return min(r.length_m for r in self.parts)

    def realize(self, x_m, speed_mps, rng, resolution_s):
        z = np.zeros(np.shape(x_m))
        slope = np.zeros(np.shape(x_m))
        for road in self.parts:
            zi, si = road.realize(x_m, speed_mps, rng, resolution_s)
            z += zi  # in place: the same sums, no new arrays
            slope += si
        return z, slope
