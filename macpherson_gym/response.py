"""Event responses: the signed peak and the 2 % settling time (mcpherson-model.md §4)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._signals import Metric, as_metric, as_signal
from ._validation import check_range

__all__ = ["Peak", "peak", "settling_time", "TAIL_FRACTION"]

#: Fraction of the record (after ``t0``) averaged by ``settling_time(..., final="tail")``.
TAIL_FRACTION = 0.05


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
    x = as_signal("signal", signal)
    index = np.argmax(np.abs(x), axis=-1)
    value = np.take_along_axis(x, index[..., None], axis=-1)[..., 0]
    return Peak(
        value=as_metric(value),
        maximum=as_metric(np.max(x, axis=-1)),
        minimum=as_metric(np.min(x, axis=-1)),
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
    x = as_signal("signal", signal)
    check_range("dt", dt, 0.0, low_open=True)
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
    return as_metric(np.where(outside.any(axis=-1), result, 0.0))
