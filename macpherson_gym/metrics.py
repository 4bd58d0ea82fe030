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

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._validation import check_range
from .wk_filter import (
    COMFORT_BANDS,
    Metric,
    _as_signal,
    _out,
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
    "Peak",
    "peak",
    "settling_time",
    "comfort_band",
    "COMFORT_BANDS",
    "summarize",
    "TAIL_FRACTION",
]

#: Fraction of the record (after ``t0``) averaged by ``settling_time(..., final="tail")``.
TAIL_FRACTION = 0.05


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
    arr = _as_signal("x", x)
    return _out(np.sqrt(np.mean(arr**2, axis=-1)))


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
    arr = _as_signal("x", x)
    peak_abs = np.max(np.abs(arr), axis=-1)
    root_ms = np.sqrt(np.mean(arr**2, axis=-1))
    ratio = np.divide(peak_abs, root_ms, out=np.full_like(root_ms, np.nan), where=root_ms > 0)
    return _out(ratio)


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
    load = _as_signal("dynamic_tyre_load_n", dynamic_tyre_load_n)
    static = np.asarray(static_load_n, dtype=float)
    check_range("static_load_n", static, 0.0, low_open=True)
    return _out(np.sqrt(np.mean(load**2, axis=-1)) / static)


def travel_rms(travel_m: ArrayLike) -> Metric:
    """RMS suspension travel [m] of ``travel_m`` shaped ``(..., n_samples)`` [m]."""
    return rms(_as_signal("travel_m", travel_m))


def travel_peak(travel_m: ArrayLike) -> Metric:
    """Peak suspension travel ``max|travel|`` [m] of ``travel_m`` shaped ``(..., n_samples)``."""
    return _peak_abs(_as_signal("travel_m", travel_m))


def _peak_abs(x: np.ndarray) -> Metric:
    return _out(np.max(np.abs(x), axis=-1))


def force_rms(force_n: ArrayLike) -> Metric:
    """RMS actuator force [N] of ``force_n`` shaped ``(..., n_samples)`` [N]."""
    return rms(_as_signal("force_n", force_n))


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
    force = _as_signal("force_n", force_n)
    rate = _as_signal("strut_rate_mps", strut_rate_mps)
    if force.shape != rate.shape:
        raise ValueError(
            f"strut_rate_mps must have the shape of force_n {force.shape}, got {rate.shape}"
        )
    power = force * rate
    return {
        "power_mean_abs_w": _out(np.mean(np.abs(power), axis=-1)),
        "power_rms_w": _out(np.sqrt(np.mean(power**2, axis=-1))),
        "power_mean_w": _out(np.mean(power, axis=-1)),
    }


@dataclass(frozen=True)
class Peak:
    """Extremes of a record (floats for one record, arrays of shape ``(...)`` for a batch).

    Attributes
    ----------
    value : float or ndarray
        The signed sample of largest magnitude (the first one on a tie), unit of the signal.
    maximum, minimum : float or ndarray
        Largest and smallest sample, unit of the signal.
    index : int or ndarray of int
        Sample index of ``value`` (time ``index * dt``).
    """

    value: Metric
    maximum: Metric
    minimum: Metric
    index: int | np.ndarray


def peak(signal: ArrayLike) -> Peak:
    """Signed extreme of largest magnitude, maximum and minimum of a record.

    Parameters
    ----------
    signal : array_like, shape (..., n_samples)
        Signal, any unit.

    Returns
    -------
    Peak

    Examples
    --------
    >>> peak([0.5, -2.0, 1.5])
    Peak(value=-2.0, maximum=1.5, minimum=-2.0, index=1)
    """
    x = _as_signal("signal", signal)
    index = np.argmax(np.abs(x), axis=-1)
    value = np.take_along_axis(x, index[..., None], axis=-1)[..., 0]
    return Peak(
        value=_out(value),
        maximum=_out(np.max(x, axis=-1)),
        minimum=_out(np.min(x, axis=-1)),
        index=int(index) if index.ndim == 0 else index,
    )


def settling_time(
    signal: ArrayLike,
    dt: float,
    t0: float = 0.0,
    band: float = 0.02,
    final: float | ArrayLike | str | None = None,
) -> Metric:
    """Time after ``t0`` at which a response enters, for good, a band around its final value.

    The band is ``±band * max|signal - final|`` (the largest deviation over the samples at or
    after ``t0``). The settling time is the last time ``|signal - final|`` falls back inside the
    band, located to a fraction of a sample by linear interpolation between the last sample
    outside the band and the next one, and measured from ``t0`` (the start of the road input).
    Samples before ``t0`` are ignored.

    Parameters
    ----------
    signal : array_like, shape (..., n_samples)
        Response, any unit; sample ``k`` at time ``k * dt``.
    dt : float
        Sample period [s], > 0.
    t0 : float, optional
        Start of the input [s], ``0 <= t0 <= (n_samples - 1) * dt`` (default 0).
    band : float, optional
        Band half-width as a fraction of the largest deviation, in (0, 1) (default 0.02).
    final : float, array_like of shape (...), "tail" or None, optional
        Final value. None (default): 0, for events that return to rest. ``"tail"``: the mean of
        the last :data:`TAIL_FRACTION` of the samples after ``t0`` (at least one), for steps.

    Returns
    -------
    float or ndarray, shape (...)
        Settling time [s]. 0.0 if the signal never leaves the band (it equals ``final``
        throughout). NaN if it has not settled: the last sample is still outside the band.

    Examples
    --------
    >>> t = np.arange(500) * 0.01
    >>> round(settling_time(np.exp(-t), dt=0.01), 3)  # ln(50) = 3.912
    3.912
    """
    x = _as_signal("signal", signal)
    _check_dt(dt)
    check_range("band", band, 0.0, 1.0, low_open=True, high_open=True)
    n = x.shape[-1]
    check_range("t0", t0, 0.0, (n - 1) * dt)
    i0 = min(math.ceil(t0 / dt - 1e-9), n - 1)
    x = x[..., i0:]
    m = x.shape[-1]
    if isinstance(final, str):
        if final != "tail":
            raise ValueError(f"final must be a number, an array, 'tail' or None, got {final!r}")
        final_value = x[..., -max(1, math.ceil(TAIL_FRACTION * m)) :].mean(axis=-1)
    else:
        final_value = np.asarray(0.0 if final is None else final, dtype=float)
        check_range("final", final_value)
    dev = np.abs(x - final_value[..., None])
    threshold = band * dev.max(axis=-1)
    outside = dev > threshold[..., None]
    last = m - 1 - np.argmax(outside[..., ::-1], axis=-1)
    nxt = np.minimum(last + 1, m - 1)
    d_last = np.take_along_axis(dev, last[..., None], axis=-1)[..., 0]
    d_next = np.take_along_axis(dev, nxt[..., None], axis=-1)[..., 0]
    drop = d_last - d_next
    frac = np.divide(d_last - threshold, drop, out=np.zeros_like(drop), where=drop > 0)
    crossing = (i0 + last + frac) * dt - t0
    result = np.where(last == m - 1, np.nan, crossing)
    return _out(np.where(outside.any(axis=-1), result, 0.0))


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
    arrays = {k: _as_signal(k, v) for k, v in signals.items() if v is not None}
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
        "vdv": _out((np.sum(acc_w**4, axis=-1) * dt) ** 0.25),
        "acc_wk_crest": crest_factor(acc_w),
        "tyre_load_ratio_rms": dynamic_tyre_load_ratio(load, static_tyre_load_n),
        "tyre_load_ratio_peak": _out(_peak_abs(load) / np.asarray(static_tyre_load_n, float)),
        "travel_rms_m": rms(travel),
        "travel_peak_m": travel_peak(travel),
        "travel_peak_ratio": _out(_peak_abs(travel) / np.asarray(travel_limit_m, float)),
        "force_rms_n": rms(force),
        "force_peak_n": _peak_abs(force),
    }
    if "camber_deg" in arrays:
        out["camber_rms_deg"] = rms(arrays["camber_deg"])
    if "strut_rate_mps" in arrays:
        out.update(actuator_power(force, arrays["strut_rate_mps"]))
    return out
