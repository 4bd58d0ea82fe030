"""Signal helpers of measured profiles: uniform grid, grade high-pass, loop seam, band-limited
resampling onto an env's grid. Used by :class:`~macpherson_gym.roads.Profile` and the file
readers (:mod:`macpherson_gym.profile_files`); numpy only.

Filters act in the frequency domain on the profile extended at both ends by its point
reflection (``2 z[0] - z[k]`` before the start, likewise after the end: height and slope stay
continuous, as scipy's ``filtfilt`` pads with ``padtype="odd"``), one profile length each
side, so the ends neither meet as a step nor ring; a looped profile is periodic already and is
filtered as it is.
"""

from __future__ import annotations

import numpy as np

__all__ = ["uniform", "highpass", "seamed", "bandlimited", "SEAM_M", "TAPER"]

SEAM_M = 5.0  # [m] cross-fade length of a looped profile's seam (at most a quarter of it)
TAPER = 0.8  # the band-limit's cosine taper starts at TAPER * cut-off


def uniform(x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, float]:
    """``z`` on a uniform grid from ``x[0]`` at the median spacing (linear interpolation where
    the spacing varies by more than 1e-6 of it); returns (heights [m], spacing [m])."""
    dx = float(np.median(np.diff(x)))
    if np.allclose(np.diff(x), dx, rtol=1e-6, atol=0.0):
        return z, dx
    n = int(np.floor((x[-1] - x[0]) / dx + 1e-9)) + 1
    return np.interp(x[0] + dx * np.arange(n), x, z), dx


def _spectrum(z: np.ndarray, periodic: bool) -> tuple[np.ndarray, int, int]:
    """Spectrum of the (extended) profile, its length and where the profile starts in it."""
    if periodic:
        return np.fft.rfft(z), z.size, 0
    before, after = 2.0 * z[0] - z[:0:-1], 2.0 * z[-1] - z[-2::-1]  # odd reflections
    return np.fft.rfft(np.concatenate([before, z, after])), 3 * z.size - 2, z.size - 1


def highpass(z: np.ndarray, dx: float, cutoff_n: float) -> np.ndarray:
    """Remove the grade: the least-squares line, then a zero-phase high-pass of gain
    ``r^4 / (1 + r^4)``, ``r = n / cutoff_n`` (a 2nd-order Butterworth run forward and back:
    -6 dB at ``cutoff_n`` [cycles/m], -24 dB a decade below, +-0.05 dB from 5x above)."""
    t = np.arange(z.size) * dx
    z = z - np.polyval(np.polyfit(t, z, 1), t)
    spec, n, start = _spectrum(z, periodic=False)
    r4 = (np.fft.rfftfreq(n, dx) / cutoff_n) ** 4
    return np.fft.irfft(spec * (r4 / (1.0 + r4)), n)[start : start + z.size]


def seamed(z: np.ndarray, dx: float) -> np.ndarray:
    """One period of the profile looped with a smooth seam.

    The last ``m`` samples (``SEAM_M``, at most a quarter of the profile) are cross-faded into
    the first ``m`` with raised-cosine weights, so the period (``z.size - m`` samples) joins its
    own start with continuous height and slope.
    """
    m = min(int(round(SEAM_M / dx)), z.size // 4)
    if m < 1:
        return z.copy()
    period = z[: z.size - m].copy()
    w = 0.5 - 0.5 * np.cos(np.pi * np.arange(m) / m)  # 0 -> 1, zero slope at both ends
    period[:m] = w * z[:m] + (1.0 - w) * z[z.size - m :]
    return period


def bandlimited(
    z: np.ndarray,
    dx: float,
    cutoff_n: float,
    x_m: np.ndarray,
    x0: float = 0.0,
    periodic: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Height [m] and slope [m/m] of a uniform profile, low-passed to ``cutoff_n``, at ``x_m``.

    The profile (heights ``z`` from ``x0`` [m], ``dx`` [m] apart) is low-passed in the
    frequency domain (unit gain to ``TAPER * cutoff_n``, a cosine taper to zero at
    ``cutoff_n`` [cycles/m], capped at the data's Nyquist frequency), its slope is the exact
    derivative of the same spectrum, and both are interpolated to ``x_m`` by cubic Hermite
    polynomials (height and slope continuous, the slope the derivative of the height).
    ``periodic``: ``z`` is one period (a looped profile); otherwise beyond the ends the height
    is held and the slope is zero.
    """
    spec, n, start = _spectrum(z, periodic)
    freqs = np.fft.rfftfreq(n, dx)
    top = min(cutoff_n, 0.5 / dx)
    s = np.clip((freqs - TAPER * top) / ((1.0 - TAPER) * top), 0.0, 1.0)
    spec = spec * (0.5 + 0.5 * np.cos(np.pi * s))
    zf = np.fft.irfft(spec, n)
    sf = np.fft.irfft(2j * np.pi * freqs * spec, n)
    size = z.size
    zf, sf = zf[start : start + size], sf[start : start + size]
    t = (np.asarray(x_m, dtype=float) - x0) / dx
    if periodic:
        t = np.mod(t, size)
        zf, sf = np.append(zf, zf[0]), np.append(sf, sf[0])
    else:
        outside = (t < 0.0) | (t > size - 1)
        t = np.clip(t, 0.0, size - 1)
    i = np.minimum(np.floor(t).astype(int), zf.size - 2)
    u = t - i
    z0, z1, m0, m1 = zf[i], zf[i + 1], sf[i] * dx, sf[i + 1] * dx
    h = (2 * u**3 - 3 * u**2 + 1) * z0 + (u**3 - 2 * u**2 + u) * m0
    h += (-2 * u**3 + 3 * u**2) * z1 + (u**3 - u**2) * m1
    dh = (6 * u**2 - 6 * u) * z0 + (3 * u**2 - 4 * u + 1) * m0
    dh += (-6 * u**2 + 6 * u) * z1 + (3 * u**2 - 2 * u) * m1
    slope = dh / dx
    if not periodic:
        slope = np.where(outside, 0.0, slope)
    return h, slope
