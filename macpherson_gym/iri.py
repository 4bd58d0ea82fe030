"""International Roughness Index (IRI) of a longitudinal road profile, by ASTM E1926.

The IRI is the average rectified suspension rate ``|z_s' - z_u'|`` of the *Golden Car*, a
quarter car of fixed ratios (Sayers, World Bank Technical Papers 45/46, 1986; Sayers, "On the
Calculation of International Roughness Index from Longitudinal Road Profile", TRR 1501, 1995;
standardised as ASTM E1926), driven over the profile at 80 km/h, divided by the speed: a slope,
reported in m/km (= mm/m). The algorithm, as standardised:

* **Golden Car** (per unit sprung mass): tyre ``k1 = kt/ms = 653 s^-2``, suspension spring
  ``k2 = ks/ms = 63.3 s^-2``, damper ``c = cs/ms = 6.0 s^-1``, mass ratio ``mu = mu/ms = 0.15``;
  speed 80 km/h.
* **Smoothing**: the profile's slope over a 250 mm base (a 250 mm moving average of the
  profile), ``k = max(1, round(0.25 / dx))`` samples, so samples 250 mm apart or more are used
  as they are.
* **Initialisation**: the car starts in the steady state of the profile's mean slope over the
  first 11 m (body and wheel move along that slope), which stops the start from counting.
* **Integration**: exact (zero-order-hold) discretisation of the linear model over each
  sample interval, as Sayers' state-transition matrices ``ST`` and ``PR``; the IRI is the mean
  of ``|Z1 - Z3|`` over the steps, times 1000 for m/km.

Examples
--------
>>> import numpy as np
>>> from macpherson_gym.metrics import iri
>>> iri(np.zeros(2000), 0.05)
0.0
>>> x = np.arange(0.0, 500.0, 0.05)
>>> round(iri(0.002 * np.sin(2 * np.pi * x / 10.0), 0.05), 2)  # 10 m waves, 2 mm amplitude
1.01
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy import linalg, signal

from ._signals import Metric, as_metric, as_signal
from ._validation import check_range

__all__ = [
    "GOLDEN_CAR",
    "IRI_SPEED_MPS",
    "IRI_BASE_M",
    "IRI_INIT_M",
    "golden_car",
    "iri",
    "iri_segments",
    "IRI_BANDS_FHWA",
    "iri_band",
    "rectified_slope",
    "transition",
]

#: Golden Car ratios: k1 = kt/ms [1/s^2], k2 = ks/ms [1/s^2], c = cs/ms [1/s], mu = mu/ms [-]
GOLDEN_CAR = {"k1": 653.0, "k2": 63.3, "c": 6.0, "mu": 0.15}
IRI_SPEED_MPS = 80.0 / 3.6  # [m/s] 80 km/h
IRI_BASE_M = 0.25  # [m] base length of the moving average
IRI_INIT_M = 11.0  # [m] length whose mean slope sets the initial state
_IN_PER_MI = 0.0254 / 1.609344  # [m/km] per in/mi
#: US federal pavement condition by IRI (23 CFR 490.313(b)(1)): good below 95 in/mi
#: (1.50 m/km), fair 95 to 170 in/mi (2.68 m/km), poor above; upper limits [m/km]
IRI_BANDS_FHWA = {"good": 95 * _IN_PER_MI, "fair": 170 * _IN_PER_MI, "poor": np.inf}


def golden_car() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The Golden Car's continuous state-space model with the profile *slope* as input.

    Returns
    -------
    A : ndarray, shape (4, 4)
        State matrix [1/s], state ``(Z1, Z2, Z3, Z4)`` = body, body rate, wheel, wheel rate,
        each in slope units (a displacement response to a slope input, i.e. displacement rate
        divided by the speed).
    B : ndarray, shape (4,)
        Input vector (profile slope [m/m]).
    C : ndarray, shape (4,)
        Output ``Z1 - Z3`` (suspension rate over speed [m/m]).
    """
    k1, k2, c, mu = (GOLDEN_CAR[k] for k in ("k1", "k2", "c", "mu"))
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-k2, -c, k2, c],
            [0.0, 0.0, 0.0, 1.0],
            [k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu],
        ]
    )
    return a, np.array([0.0, 0.0, 0.0, k1 / mu]), np.array([1.0, 0.0, -1.0, 0.0])


def transition(spacing_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Sayers' ``ST`` (4, 4) and ``PR`` (4,) for samples ``spacing_m`` [m] apart at 80 km/h."""
    a, b, _ = golden_car()
    st = linalg.expm(a * spacing_m / IRI_SPEED_MPS)
    return st, np.linalg.solve(a, (st - np.eye(4)) @ b)


def rectified_slope(elevation_m: ArrayLike, spacing_m: float) -> np.ndarray:
    """The Golden Car's rectified slope ``|Z1 - Z3|`` [m/m] after each step of the profile.

    Parameters
    ----------
    elevation_m : array_like, shape (..., n_samples)
        Profile elevation [m] at uniform distances ``spacing_m`` apart, at least 11 m long.
    spacing_m : float
        Sample interval [m] (ASTM E1926 asks for 0.3 m or less; 0.25 m or less for accuracy).

    Returns
    -------
    ndarray, shape (..., n_samples - k)
        Step ``i`` covers the smoothed slope between samples ``i`` and ``i + k`` (``k`` the
        moving average's samples).
    """
    check_range("spacing_m", spacing_m, 0.0, 10.0, low_open=True)
    y = as_signal("elevation_m", elevation_m)
    k = max(1, int(IRI_BASE_M / spacing_m + 0.5))
    i11 = int(IRI_INIT_M / spacing_m + 0.5)
    if y.shape[-1] <= max(k, i11):
        raise ValueError(
            f"elevation_m must cover at least {IRI_INIT_M} m (the initialisation length): "
            f"{y.shape[-1]} samples {spacing_m} m apart"
        )
    slope = (y[..., k:] - y[..., :-k]) / (k * spacing_m)  # 250 mm moving average of the slope
    start = (y[..., i11] - y[..., 0]) / (i11 * spacing_m)
    # The initial state is the steady state of the constant slope `start`, whose output is 0:
    # by linearity the response is the zero-state response to (slope - start).
    st, pr = transition(spacing_m)
    _, _, c = golden_car()
    sos = signal.zpk2sos(*signal.ss2zpk(st, pr[:, None], (c @ st)[None, :], [[c @ pr]]))
    return np.abs(signal.sosfilt(sos, slope - start[..., None], axis=-1))


def iri(elevation_m: ArrayLike, spacing_m: float) -> Metric:
    """International Roughness Index [m/km] of a profile (ASTM E1926, see the module docs).

    Parameters
    ----------
    elevation_m : array_like, shape (..., n_samples)
        Profile elevation [m] at uniform distances ``spacing_m`` [m] apart, at least 11 m long.
    spacing_m : float
        Sample interval [m].

    Returns
    -------
    float or ndarray, shape (...)
        IRI [m/km]: the mean rectified slope over the whole profile, times 1000.
    """
    return as_metric(1e3 * np.mean(rectified_slope(elevation_m, spacing_m), axis=-1))


def iri_band(iri_m_per_km: float) -> str:
    """The condition band (good / fair / poor, :data:`IRI_BANDS_FHWA`) of an IRI [m/km].

    >>> iri_band(1.2), iri_band(2.0), iri_band(8.7)
    ('good', 'fair', 'poor')
    """
    return next(band for band, top in IRI_BANDS_FHWA.items() if iri_m_per_km < top)


def iri_segments(elevation_m: ArrayLike, spacing_m: float, segment_m: float = 100.0) -> np.ndarray:
    """IRI [m/km] of consecutive segments (e.g. every 100 m), as road agencies report it.

    The Golden Car runs over the whole profile once (initialised on its first 11 m only, so a
    segment's value does not depend on where a new simulation would start); each segment's
    IRI is the mean rectified slope of its steps. A last, incomplete segment is left out.

    Parameters
    ----------
    elevation_m : array_like, shape (..., n_samples)
        Profile elevation [m], uniform samples ``spacing_m`` [m] apart.
    spacing_m : float
        Sample interval [m].
    segment_m : float
        Segment length [m], rounded to a whole number of samples.

    Returns
    -------
    ndarray, shape (..., n_segments)
    """
    check_range("segment_m", segment_m, spacing_m, low_open=False)
    rs = rectified_slope(elevation_m, spacing_m)
    n = int(round(segment_m / spacing_m))
    count = rs.shape[-1] // n
    if count == 0:
        raise ValueError(f"the profile is shorter than one segment of {segment_m} m")
    rs = rs[..., : count * n].reshape(*rs.shape[:-1], count, n)
    return 1e3 * rs.mean(axis=-1)
