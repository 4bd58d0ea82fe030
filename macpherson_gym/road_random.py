"""Random roads: ISO 8608 synthesis, the `Mix` training distribution and the grid-size check.

Import them from :mod:`macpherson_gym.roads`. Every random draw comes from the generator passed
to ``realize`` or ``sample`` (the env's ``np_random``).
"""

from __future__ import annotations

import bisect
import functools
from dataclasses import dataclass

import numpy as np

from ._validation import check_choice, check_range
from .road_events import EVENT_KINDS, draw_event, make_event
from .road_shapes import Bump, Concrete, Road, Sum

__all__ = [
    "ISO8608",
    "ISO8608_GD_N0",
    "iso8608_psd",
    "Mix",
    "check_grid",
    "MAX_FFT_POINTS",
    "FFT_SIZES",
    "fast_length",
]

#: Geometric-mean displacement PSD Gd(n0) of each ISO 8608 class at n0 = 0.1 cycles/m [m^3].
ISO8608_GD_N0 = {c: 16e-6 * 4**i for i, c in enumerate("ABCDEFGH")}
N0 = 0.1  # [cycles/m] reference spatial frequency
WAVINESS = 2.0  # [-] ISO 8608 exponent w

#: the longest FFT an ISO 8608 synthesis may take (256 MiB of float64 per array)
MAX_FFT_POINTS = 2**25
#: how an ISO 8608 synthesis sizes its FFT: ``"even"`` the shortest even length (the v0 envs;
#: a length with a large prime factor, e.g. 8002 = 2 * 4001, costs ~20x a fast one) or
#: ``"fast"`` the shortest even length whose prime factors are 2, 3 and 5 only (the v1 envs)
FFT_SIZES = ("even", "fast")


def fast_length(n: int) -> int:
    """The smallest even number >= ``n`` with no prime factor above 5 (a fast FFT length)."""
    lengths = _fast_lengths()
    if n <= lengths[-1]:
        return lengths[bisect.bisect_left(lengths, n)]
    best, p2 = 2 * n + 2, 2
    while p2 < best:  # 2^a (a >= 1) 3^b 5^c: walk the 3^b 5^c products for each power of 2
        p23 = p2
        while p23 < best:
            m = p23
            while m < n:
                m *= 5
            best = min(best, m)
            p23 *= 3
        p2 *= 2
    return best


@functools.cache
def _fast_lengths() -> list[int]:
    """Every even 5-smooth number up to ``2 MAX_FFT_POINTS``, sorted (asked for at every
    episode start, for lengths that change with the speed)."""
    top, out, p2 = 2 * MAX_FFT_POINTS, [], 2
    while p2 <= top:
        p23 = p2
        while p23 <= top:
            m = p23
            while m <= top:
                out.append(m)
                m *= 5
            p23 *= 3
        p2 *= 2
    return sorted(out)


def check_grid(road: Road, dx_m: float, n_points: int) -> None:
    """Raise `ValueError` if ``road`` cannot be realised on this grid within the size caps.

    Only the ISO 8608 synthesis (directly, in a :class:`Sum`, or drawn by :class:`Mix`) needs
    more than the grid itself; its FFT grows as the spacing ``dx_m`` [m] shrinks.
    """
    if isinstance(road, ISO8608):
        road.fft_points(dx_m, n_points)
    elif isinstance(road, Mix):
        ISO8608(fft_size=road.fft_size).fft_points(dx_m, n_points)  # Mix's: default n_min
    elif isinstance(road, Sum):
        for part in road.parts:
            check_grid(part, dx_m, n_points)


def iso8608_psd(n: np.ndarray, road_class: str) -> np.ndarray:
    """ISO 8608 displacement PSD ``Gd(n) = Gd(n0) (n/n0)^-2`` [m^3] at spatial frequency n [1/m]."""
    check_choice("road_class", road_class, ISO8608_GD_N0)
    return ISO8608_GD_N0[road_class] * (np.asarray(n, dtype=float) / N0) ** -WAVINESS


@dataclass(frozen=True)
class ISO8608(Concrete):
    """Random road of an ISO 8608 class, synthesised by inverse FFT with uniform random phases.

    Uses the class's *geometric-mean* ``Gd(n0)`` (A: 16e-6 m^3 ... H: 262144e-6 m^3), not the
    class upper limit that many codes use (twice as large). The harmonics sit on the FFT grid
    ``k / L`` (``L`` at least ``2 / n_min``) with amplitudes ``sqrt(2 Gd(n_k) dn)``, between
    ``n_min`` and ``min(n_max, max_frequency_hz / speed)``; the slope is the exact derivative of
    the same harmonic sum, and the mean height is zero. The phases are drawn by :meth:`realize`
    (:meth:`sample` returns the road itself). ``fft_size`` (:data:`FFT_SIZES`) sets the FFT
    length ``L / dx``: a ``"fast"`` one is up to a few per cent longer, which moves the harmonics
    onto a slightly finer grid (the same PSD; other roads for the same seed).
    """

    road_class: str = "C"  # ISO 8608 class, "A" to "H"
    n_min: float = 0.01  # [cycles/m] lowest spatial frequency synthesised
    n_max: float = 10.0  # [cycles/m] highest spatial frequency synthesised
    max_frequency_hz: float = 50.0  # [Hz] temporal band limit at the episode's speed
    length_m: float = np.inf  # [m] unbounded
    fft_size: str = "even"  # FFT length rule (FFT_SIZES): "fast" in the v1 envs

    def __post_init__(self) -> None:
        check_choice("road_class", self.road_class, ISO8608_GD_N0)
        check_choice("fft_size", self.fft_size, FFT_SIZES)
        check_range("n_min", self.n_min, 0.0, low_open=True)
        check_range("n_max", self.n_max, self.n_min, low_open=True)
        check_range("max_frequency_hz", self.max_frequency_hz, 0.0, low_open=True)

    def fft_points(self, dx_m: float, n_points: int) -> int:
        """FFT length of a synthesis on ``n_points`` points ``dx_m`` [m] apart (checked)."""
        n_fft = int(max(n_points, np.ceil(2.0 / (self.n_min * dx_m))))
        n_fft += n_fft % 2
        if self.fft_size == "fast" and n_fft <= MAX_FFT_POINTS:
            n_fft = fast_length(n_fft)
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
        # zero outside the band (the complex exponential only inside: the same transforms, bit
        # for bit, as amplitude times it everywhere, the tests' stored rollouts check)
        spectrum = np.zeros(freqs.size, dtype=complex)
        spectrum[band] = 0.5 * n_fft * amplitude[band] * np.exp(1j * phase[band])
        if x_m[0] != 0.0:
            spectrum = spectrum * np.exp(2j * np.pi * freqs * x_m[0])
        z = np.fft.irfft(spectrum, n=n_fft)[: x_m.size]
        rate = np.zeros_like(spectrum)
        rate[band] = 2j * np.pi * freqs[band] * spectrum[band]
        slope = np.fft.irfft(rate, n=n_fft)[: x_m.size]
        return z, slope


@dataclass(frozen=True)
class Mix:
    """The training distribution: a random ISO 8608 road, sometimes with one discrete event.

    Per episode (:meth:`sample`): a class drawn uniformly from ``classes``; with probability
    ``event_probability`` one event of a kind drawn uniformly from ``event_kinds`` (v0: a bump
    or a pothole; the kinds and their ranges: :mod:`macpherson_gym.road_events`), bumps and
    potholes of height/depth uniform in ``event_height_m`` and length uniform in
    ``event_length_m``, starting at a uniform place on the road (between 1 m and the end of the
    road minus the event length). Draw order: class, event yes/no, kind, size, length, start;
    the ISO phases follow when the drawn road is realised.

    ``event_ranges`` overrides the size and length ranges [m] of named kinds, as entries
    ``(kind, (size_low, size_high), (length_low, length_high))`` (a step's length is its ramp;
    default: none, every kind its :data:`~macpherson_gym.road_events.EVENT_RANGES` or, for
    bumps and potholes, ``event_height_m`` and ``event_length_m``), e.g. the harsh track's
    kerb-like steps of 10-14 cm. The draw order does not change.
    """

    classes: tuple[str, ...] = ("A", "B", "C")
    event_probability: float = 0.3  # [-]
    event_height_m: tuple[float, float] = (0.02, 0.08)  # [m]
    event_length_m: tuple[float, float] = (0.5, 2.0)  # [m]
    length_m: float = np.inf
    fft_size: str = "even"  # of the ISO 8608 roads it draws (ISO8608.fft_size)
    event_kinds: tuple[str, ...] = ("bump", "pothole")  # equally likely (road_events)
    #: ``((kind, (size lo, hi), (length lo, hi)), ...)`` [m]: ranges overriding the defaults
    event_ranges: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "event_ranges", _event_ranges(self.event_ranges))
        check_choice("fft_size", self.fft_size, FFT_SIZES)
        for name in ("classes", "event_height_m", "event_length_m", "event_kinds"):
            object.__setattr__(self, name, tuple(getattr(self, name)))  # lists would not hash
        if not self.event_kinds or len(set(self.event_kinds)) != len(self.event_kinds):
            raise ValueError(f"event_kinds must name distinct kinds, got {self.event_kinds!r}")
        for kind in self.event_kinds:
            check_choice("event_kinds", kind, EVENT_KINDS)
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
        road_class = self.classes[int(rng.integers(len(self.classes)))]
        parts: list[Road] = [ISO8608(road_class, fft_size=self.fft_size)]
        if rng.uniform() < self.event_probability:
            kind = self.event_kinds[int(rng.uniform() * len(self.event_kinds))]
            heights, lengths = self.event_height_m, self.event_length_m
            ranges = {k: (size, length) for k, size, length in self.event_ranges}
            parts.append(draw_event(rng, kind, heights, lengths, road_length_m, ranges))
        return Sum(tuple(parts))

    def realize(self, x_m, speed_mps, rng, resolution_s):
        road = self.sample(rng, float(np.asarray(x_m)[-1]))
        return road.realize(x_m, speed_mps, rng, resolution_s)


def _event_ranges(entries) -> tuple:
    """``Mix.event_ranges`` checked and as nested tuples of floats (specs give lists)."""
    out = []
    try:
        for kind, sizes, lengths in entries:
            out.append((kind, tuple(float(v) for v in sizes), tuple(float(v) for v in lengths)))
    except (TypeError, ValueError):
        raise ValueError(f"event_ranges must hold (kind, (size lo, hi), (length lo, hi)) "
                         f"entries, got {entries!r}") from None  # fmt: skip
    kinds = [entry[0] for entry in out]
    if len(set(kinds)) != len(kinds):
        raise ValueError(f"event_ranges names a kind twice: {kinds}")
    for kind, sizes, lengths in out:
        check_choice("event_ranges", kind, EVENT_KINDS)
        for name, pair in (("size", sizes), ("length", lengths)):
            if len(pair) != 2:
                raise ValueError(f"event_ranges {kind} {name} must be (low, high), got {pair}")
            check_range(f"event_ranges {kind} {name} low", pair[0], 0.0, low_open=True)
            check_range(f"event_ranges {kind} {name} high", pair[1], pair[0])
        for size in sizes:  # the ranges' ends must make valid events
            for length in lengths:
                try:
                    make_event(kind, size, length, 1.0)
                except ValueError as exc:
                    raise ValueError(
                        f"event_ranges {kind} can draw an invalid event: {exc}"
                    ) from None
    return tuple(out)
