"""Episode metrics: comfort (ISO 2631-1), road holding, working space, effort, event responses.

Every signal is an array shaped ``(..., n_samples)``, time along the last axis, sample ``k`` at
time ``k * dt``; a metric reduces the last axis and returns a ``float`` for a single record or an
array of shape ``(...)`` for a batch. The ISO 2631-1 Wk weighting and the comfort measures built
on it (``wk_analogue``, ``wk_weight``, ``weighted_rms_acceleration``, ``vdv``, ``comfort_band``)
live in :mod:`macpherson_gym.wk_filter` and are re-exported here.

Examples
--------
>>> import numpy as np
>>> from macpherson_gym import metrics
>>> t = np.arange(1000) * 0.01
>>> round(metrics.rms(2.0 * np.sin(2 * np.pi * t)), 4)
1.4142
>>> metrics.comfort_band(0.4)
'a little uncomfortable'
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._signals import Metric, as_metric, as_signal
from ._validation import check_range
from .iri import iri, iri_segments
from .response import TAIL_FRACTION, Peak, peak, settling_time
from .wk_filter import (
    COMFORT_BANDS,
    comfort_band,
    vdv,
    weighted_rms_acceleration,
    wk_analogue,
    wk_weight,
)

__all__ = [
    "wk_analogue",
    "wk_weight",
    "rms",
    "crest_factor",
    "weighted_rms_acceleration",
    "vdv",
    "dynamic_tyre_load_ratio",
    "travel_rms",
    "travel_peak",
    "force_rms",
    "actuator_power",
    "actuator_energy",
    "Peak",
    "peak",
    "settling_time",
    "comfort_band",
    "COMFORT_BANDS",
    "summarize",
    "iri",
    "iri_segments",
    "TAIL_FRACTION",
]


def _check_dt(dt: float) -> None:
    check_range("dt", dt, 0.0, low_open=True)


def rms(x: ArrayLike) -> Metric:
    """Root mean square along the last axis, ``sqrt(mean(x^2))``.

    Parameters
    ----------
    x : array_like, shape (..., n_samples)
        Signal, any unit.

    Returns
    -------
    float or ndarray, shape (...)
        RMS, same unit as ``x``.
    """
    arr = as_signal("x", x)
    return as_metric(np.sqrt(np.mean(arr**2, axis=-1)))


def crest_factor(x: ArrayLike) -> Metric:
    """Crest factor ``max|x| / rms(x)`` [-]; NaN for an all-zero record (undefined).

    ISO 2631-1 recommends VDV over the weighted RMS when the crest factor of the weighted
    acceleration exceeds 9. A sine has ``sqrt(2)``.

    Parameters
    ----------
    x : array_like, shape (..., n_samples)
        Signal, any unit.

    Returns
    -------
    float or ndarray, shape (...)
    """
    arr = as_signal("x", x)
    peak_abs = np.max(np.abs(arr), axis=-1)
    root_ms = np.sqrt(np.mean(arr**2, axis=-1))
    ratio = np.divide(peak_abs, root_ms, out=np.full_like(root_ms, np.nan), where=root_ms > 0)
    return as_metric(ratio)


def dynamic_tyre_load_ratio(dynamic_tyre_load_n: ArrayLike, static_load_n: ArrayLike) -> Metric:
    """RMS dynamic tyre load over static tyre load [-].

    Parameters
    ----------
    dynamic_tyre_load_n : array_like, shape (..., n_samples)
        Tyre load minus its static value [N] (the spring part, see SPEC §8).
    static_load_n : float or array_like, shape (...)
        Static tyre load [N], > 0.

    Returns
    -------
    float or ndarray, shape (...)
        ``rms(dynamic) / static``; below about 1/3 lift-off is rare.
    """
    load = as_signal("dynamic_tyre_load_n", dynamic_tyre_load_n)
    static = np.asarray(static_load_n, dtype=float)
    check_range("static_load_n", static, 0.0, low_open=True)
    return as_metric(np.sqrt(np.mean(load**2, axis=-1)) / static)


def travel_rms(travel_m: ArrayLike) -> Metric:
    """RMS suspension travel [m] of ``travel_m`` shaped ``(..., n_samples)`` [m]."""
    return rms(as_signal("travel_m", travel_m))


def travel_peak(travel_m: ArrayLike) -> Metric:
    """Peak suspension travel ``max|travel|`` [m] of ``travel_m`` shaped ``(..., n_samples)``."""
    return _peak_abs(as_signal("travel_m", travel_m))


def _peak_abs(x: np.ndarray) -> Metric:
    return as_metric(np.max(np.abs(x), axis=-1))


def force_rms(force_n: ArrayLike) -> Metric:
    """RMS actuator force [N] of ``force_n`` shaped ``(..., n_samples)`` [N]."""
    return rms(as_signal("force_n", force_n))


def actuator_power(force_n: ArrayLike, strut_rate_mps: ArrayLike) -> dict[str, Metric]:
    """Mechanical power of the actuator, ``P(t) = force * strut extension rate`` [W].

    With the force positive in extension and the rate positive when the strut lengthens,
    ``P > 0`` while the actuator delivers energy to the suspension and ``P < 0`` while it absorbs
    it (acts as a damper).

    Parameters
    ----------
    force_n : array_like, shape (..., n_samples)
        Actuator force along the strut [N], positive in extension.
    strut_rate_mps : array_like, shape (..., n_samples)
        Strut extension rate [m/s] (the negative of the travel rate on the quarter car).

    Returns
    -------
    dict
        ``power_mean_abs_w``: mean of ``|P|`` [W] (energy throughput per second, the usual
        effort figure); ``power_rms_w``: RMS of ``P`` [W]; ``power_mean_w``: mean of ``P`` [W]
        (net power delivered; negative for a dissipative actuator).
    """
    force = as_signal("force_n", force_n)
    rate = as_signal("strut_rate_mps", strut_rate_mps)
    if force.shape != rate.shape:
        raise ValueError(
            f"strut_rate_mps must have the shape of force_n {force.shape}, got {rate.shape}"
        )
    power = force * rate
    return {
        "power_mean_abs_w": as_metric(np.mean(np.abs(power), axis=-1)),
        "power_rms_w": as_metric(np.sqrt(np.mean(power**2, axis=-1))),
        "power_mean_w": as_metric(np.mean(power, axis=-1)),
    }


def actuator_energy(force_n: ArrayLike, strut_rate_mps: ArrayLike, dt: float) -> dict[str, Metric]:
    """Energy of the actuator over an episode, from ``P(t) = force * strut extension rate``.

    Parameters
    ----------
    force_n, strut_rate_mps : array_like, shape (..., n_samples)
        Actuator force [N] (positive in extension) and strut extension rate [m/s].
    dt : float
        Sample period [s], > 0.

    Returns
    -------
    dict
        ``energy_abs_j``: ``sum |P| dt`` [J] (energy throughput, what a hydraulic supply
        handles); ``energy_positive_j``: ``sum max(P, 0) dt`` [J] (the work delivered to the
        suspension, what an ideal regenerative actuator draws).
    """
    _check_dt(dt)
    power = as_signal("force_n", force_n) * as_signal("strut_rate_mps", strut_rate_mps)
    return {
        "energy_abs_j": as_metric(np.sum(np.abs(power), axis=-1) * dt),
        "energy_positive_j": as_metric(np.sum(np.maximum(power, 0.0), axis=-1) * dt),
    }


def summarize(
    *,
    body_acc_mps2: ArrayLike,
    dynamic_tyre_load_n: ArrayLike,
    suspension_travel_m: ArrayLike,
    actuator_force_n: ArrayLike,
    dt: float,
    static_tyre_load_n: float | ArrayLike,
    travel_limit_m: float | ArrayLike,
    strut_rate_mps: ArrayLike | None = None,
    camber_deg: ArrayLike | None = None,
) -> dict[str, Metric]:
    """All metrics of an episode (or a batch of episodes of equal length).

    Parameters
    ----------
    body_acc_mps2, dynamic_tyre_load_n, suspension_travel_m, actuator_force_n : array_like
        The env's ``info`` signals of the same name [m/s^2, N, m, N], each shaped
        ``(..., n_samples)``, sampled every ``dt``.
    dt : float
        Sample (control) period [s], > 0.
    static_tyre_load_n : float or array_like, shape (...)
        Static tyre load [N], > 0.
    travel_limit_m : float or array_like, shape (...)
        Suspension travel limit (rattle space) [m], > 0.
    strut_rate_mps : array_like, shape (..., n_samples), optional
        Strut extension rate [m/s]; adds the power keys.
    camber_deg : array_like, shape (..., n_samples), optional
        Camber change [deg]; adds ``camber_rms_deg``.

    Returns
    -------
    dict
        Floats (arrays of shape ``(...)`` for a batch) under these keys:

        ========================  ========  =======================================================
        key                       unit      meaning
        ========================  ========  =======================================================
        ``acc_rms``               m/s^2     RMS body acceleration (unweighted)
        ``acc_peak``              m/s^2     max ``|body acceleration|``
        ``acc_wk_rms``            m/s^2     Wk-weighted RMS ``a_w`` (see :func:`comfort_band`)
        ``vdv``                   m/s^1.75  vibration dose value of the weighted acceleration
        ``acc_wk_crest``          -         crest factor of the weighted acceleration
        ``tyre_load_ratio_rms``   -         RMS dynamic tyre load / static tyre load
        ``tyre_load_ratio_peak``  -         max ``|dynamic tyre load|`` / static (>= 1: lift-off)
        ``travel_rms_m``          m         RMS suspension travel
        ``travel_peak_m``         m         max ``|suspension travel|``
        ``travel_peak_ratio``     -         ``travel_peak_m / travel_limit_m``
        ``force_rms_n``           N         RMS actuator force
        ``force_peak_n``          N         max ``|actuator force|``
        ``camber_rms_deg``        deg       RMS camber change (only with ``camber_deg``)
        ``power_mean_abs_w``      W         mean ``|force * strut rate|`` (with ``strut_rate_mps``)
        ``power_rms_w``           W         RMS of ``force * strut rate`` (with ``strut_rate_mps``)
        ``power_mean_w``          W         mean ``force * strut rate`` (with ``strut_rate_mps``)
        ========================  ========  =======================================================
    """
    signals = {
        "body_acc_mps2": body_acc_mps2,
        "dynamic_tyre_load_n": dynamic_tyre_load_n,
        "suspension_travel_m": suspension_travel_m,
        "actuator_force_n": actuator_force_n,
        "strut_rate_mps": strut_rate_mps,
        "camber_deg": camber_deg,
    }
    arrays = {k: as_signal(k, v) for k, v in signals.items() if v is not None}
    shape = arrays["body_acc_mps2"].shape
    for name, arr in arrays.items():
        if arr.shape != shape:
            raise ValueError(
                f"{name} must have the shape of body_acc_mps2 {shape}, got {arr.shape}"
            )
    check_range("travel_limit_m", travel_limit_m, 0.0, low_open=True)
    _check_dt(dt)
    acc, load = arrays["body_acc_mps2"], arrays["dynamic_tyre_load_n"]
    travel, force = arrays["suspension_travel_m"], arrays["actuator_force_n"]
    acc_w = wk_weight(acc, dt)
    out: dict[str, Metric] = {
        "acc_rms": rms(acc),
        "acc_peak": _peak_abs(acc),
        "acc_wk_rms": rms(acc_w),
        "vdv": as_metric((np.sum(acc_w**4, axis=-1) * dt) ** 0.25),
        "acc_wk_crest": crest_factor(acc_w),
        "tyre_load_ratio_rms": dynamic_tyre_load_ratio(load, static_tyre_load_n),
        "tyre_load_ratio_peak": as_metric(_peak_abs(load) / np.asarray(static_tyre_load_n, float)),
        "travel_rms_m": rms(travel),
        "travel_peak_m": travel_peak(travel),
        "travel_peak_ratio": as_metric(_peak_abs(travel) / np.asarray(travel_limit_m, float)),
        "force_rms_n": rms(force),
        "force_peak_n": _peak_abs(force),
    }
    if "camber_deg" in arrays:
        out["camber_rms_deg"] = rms(arrays["camber_deg"])
    if "strut_rate_mps" in arrays:
        out.update(actuator_power(force, arrays["strut_rate_mps"]))
    return out
