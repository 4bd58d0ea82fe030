"""ISO 2631-1 comfort: the frequency weighting Wk (vertical, seated) and the measures built on it.

The analogue weighting is the product of four sections, with ``s = 2 pi j f``:

==========  ========================================================  ===========================
section     transfer function                                         constants
==========  ========================================================  ===========================
``Hh``      ``s^2 / (s^2 + s w1/Q1 + w1^2)`` (high-pass)              f1 = 0.4 Hz, Q1 = 1/sqrt 2
``Hl``      ``w2^2 / (s^2 + s w2/Q2 + w2^2)`` (low-pass)              f2 = 100 Hz, Q2 = 1/sqrt 2
``Ht``      ``(1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)`` (a-v trans.)  f3 = f4 = 12.5 Hz, Q4 = 0.63
``Hs``      ``(s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2)``        f5 = 2.37 Hz, f6 = 3.35 Hz,
                                                                      Q5 = Q6 = 0.91
==========  ========================================================  ===========================

with ``w_i = 2 pi f_i`` and overall gain K = 1 (no extra factor on ``Hs``); this reproduces the
standard's table (0.482 at 1 Hz, 0.967 at 4 Hz, 1.054 at 6.3 Hz, 0.902 at 12.5 Hz).

Examples
--------
>>> from macpherson_gym.wk_filter import wk_analogue
>>> round(float(abs(wk_analogue(6.3))), 3)
1.054
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy import fft as sp_fft

from ._signals import Metric, as_metric, as_signal
from ._validation import check_range

__all__ = [
    "wk_analogue",
    "wk_weight",
    "weighted_rms_acceleration",
    "vdv",
    "comfort_band",
    "COMFORT_BANDS",
    "WK_TAIL_S",
]


_F1, _Q1 = 0.4, 1.0 / math.sqrt(2.0)  # [Hz], [-] high-pass
_F2, _Q2 = 100.0, 1.0 / math.sqrt(2.0)  # [Hz], [-] low-pass
_F3, _F4, _Q4 = 12.5, 12.5, 0.63  # [Hz], [Hz], [-] acceleration-velocity transition
_F5, _Q5, _F6, _Q6 = 2.37, 0.91, 3.35, 0.91  # [Hz], [-], [Hz], [-] upward step

#: Zero-padding added after the record by :func:`wk_weight` [s]. The slowest pole of Wk is the
#: high-pass pair, decaying as ``exp(-2 pi f1 t / (2 Q1)) = exp(-1.78 t)``; after 10 s the
#: impulse response is below 2e-8 of its start, so circular wrap-around is negligible.
WK_TAIL_S = 10.0


def _second_order(s: np.ndarray, num: tuple[float, float, float], f0: float, q: float):
    """``(n2 s^2 + n1 s + n0) / (s^2 + s w0/q + w0^2)`` with ``w0 = 2 pi f0``."""
    w0 = 2.0 * np.pi * f0
    return (num[0] * s**2 + num[1] * s + num[2]) / (s**2 + s * w0 / q + w0**2)


def wk_analogue(f_hz: ArrayLike) -> np.ndarray:
    """Complex frequency response of the analogue ISO 2631-1 Wk weighting.

    Parameters
    ----------
    f_hz : array_like, shape (...)
        Frequencies [Hz]; negative frequencies give the complex conjugate.

    Returns
    -------
    ndarray of complex, shape (...)
        ``Wk(2 pi j f) = Hh Hl Ht Hs`` [-] (dimensionless; K = 1). ``Wk(0) = 0``.

    Examples
    --------
    >>> import numpy as np
    >>> np.round(np.abs(wk_analogue([1.0, 4.0, 12.5])), 3)
    array([0.482, 0.967, 0.902])
    """
    f = np.asarray(f_hz, dtype=float)
    check_range("f_hz", f)
    s = 2j * np.pi * f
    w2, w3, w4 = (2.0 * np.pi * fi for fi in (_F2, _F3, _F4))
    w5 = 2.0 * np.pi * _F5
    hh = _second_order(s, (1.0, 0.0, 0.0), _F1, _Q1)
    hl = _second_order(s, (0.0, 0.0, w2**2), _F2, _Q2)
    # (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2) = (w4^2/w3) (s + w3) / (s^2 + s w4/Q4 + w4^2)
    ht = _second_order(s, (0.0, w4**2 / w3, w4**2), _F4, _Q4)
    hs = _second_order(s, (1.0, w5 / _Q5, w5**2), _F6, _Q6)
    return hh * hl * ht * hs


def wk_weight(signal: ArrayLike, dt: float, *, remove_mean: bool = True) -> np.ndarray:
    """Wk-weighted acceleration, by exact weighting in the frequency domain.

    Method: the record is (optionally) made zero-mean, zero-padded at its end by
    :data:`WK_TAIL_S` seconds (to a fast FFT length), transformed with a real FFT, multiplied bin
    by bin by the analogue response :func:`wk_analogue` (magnitude *and* phase), transformed back,
    and cut to the original length.

    Why not a recursive digital filter: at the usual ``dt = 0.01 s`` the low-pass corner
    f2 = 100 Hz lies above Nyquist (50 Hz), where no bilinear transform can place it, and an
    unwarped bilinear transform moves the 12.5 Hz corner by about 5 %. Weighting the DFT bins
    with the analogue response is exact at every bin frequency up to Nyquist for any ``dt``,
    needs no design step and keeps the analogue phase, so VDV and crest factor see the same
    waveform a correct analogue meter would (for a signal band-limited below Nyquist).

    Edge effects: the zero-padding makes the circular convolution equal to the linear one, i.e.
    the output is that of the (causal) analogue filter started from rest at the first sample,
    with the record assumed zero before it (true for an episode that starts at equilibrium); the
    end of the record does not wrap onto its start. The filter's start-up transient is therefore
    kept, as in a real vibration meter. Removing the mean first (``Wk(0) = 0`` removes it anyway
    in steady state) stops a constant offset, e.g. gravity left in the signal, from producing a
    spurious start transient. The response above Nyquist is, necessarily, ignored; because Wk
    is not zero at Nyquist (0.25 at 50 Hz), the digital response is slightly non-causal and the
    last few samples of a record that stops abruptly carry a small pre-echo (about 1 % of the
    signal at the last sample, decaying as 1/distance from the end).

    Parameters
    ----------
    signal : array_like, shape (..., n_samples)
        Acceleration [m/s^2] (any unit; the output has the same unit), sampled every ``dt``,
        time along the last axis. ``n_samples >= 1``.
    dt : float
        Sample period [s], > 0.
    remove_mean : bool, optional
        Subtract each record's mean before weighting (default True).

    Returns
    -------
    ndarray, shape (..., n_samples)
        The weighted signal ``a_w(t)``, same unit as ``signal``.

    Raises
    ------
    ValueError
        If ``dt`` is not a positive finite number or ``signal`` has no samples.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(3000) * 0.01
    >>> a_w = wk_weight(np.sin(2 * np.pi * 4.0 * t), dt=0.01)
    >>> round(float(np.sqrt(np.mean(a_w[1000:] ** 2)) * np.sqrt(2)), 3)  # |Wk(4 Hz)| = 0.967
    0.967
    """
    x = as_signal("signal", signal)
    check_range("dt", dt, 0.0, low_open=True)
    n = x.shape[-1]
    if remove_mean:
        x = x - x.mean(axis=-1, keepdims=True)
    n_fft = sp_fft.next_fast_len(n + math.ceil(WK_TAIL_S / dt), real=True)
    spectrum = sp_fft.rfft(x, n=n_fft, axis=-1)
    weights = wk_analogue(sp_fft.rfftfreq(n_fft, d=dt))
    return sp_fft.irfft(spectrum * weights, n=n_fft, axis=-1)[..., :n]


#: ISO 2631-1 comfort reactions: ``(low, high, label)`` with ``low <= a_w < high`` [m/s^2].
#: The standard's ranges overlap; :func:`comfort_band` reports both labels there.
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


def weighted_rms_acceleration(acc: ArrayLike, dt: float) -> Metric:
    """ISO 2631-1 weighted RMS acceleration ``a_w = rms(Wk * acc)`` [m/s^2].

    Parameters
    ----------
    acc : array_like, shape (..., n_samples)
        Vertical acceleration [m/s^2] sampled every ``dt``.
    dt : float
        Sample period [s], > 0.

    Returns
    -------
    float or ndarray, shape (...)
        ``a_w`` [m/s^2], with the weighting of :func:`wk_weight` (start-up transient included).
    """
    a_w = wk_weight(as_signal("acc", acc), dt)
    return as_metric(np.sqrt(np.mean(a_w**2, axis=-1)))


def vdv(acc: ArrayLike, dt: float, *, weighted: bool = True) -> Metric:
    """Vibration dose value ``(integral of a_w^4 dt)^(1/4)`` [m/s^1.75].

    The integral is the sum of ``a_w^4 dt`` over the samples (exact for a sine sampled over
    whole periods).

    Parameters
    ----------
    acc : array_like, shape (..., n_samples)
        Vertical acceleration [m/s^2] sampled every ``dt``.
    dt : float
        Sample period [s], > 0.
    weighted : bool, optional
        Apply the Wk weighting first (default True, the ISO 2631-1 VDV); False gives the dose of
        the raw signal.

    Returns
    -------
    float or ndarray, shape (...)
        VDV [m/s^1.75].
    """
    arr = as_signal("acc", acc)
    check_range("dt", dt, 0.0, low_open=True)
    if weighted:
        arr = wk_weight(arr, dt)
    return as_metric((np.sum(arr**4, axis=-1) * dt) ** 0.25)


def comfort_band(a_w: float) -> str:
    """ISO 2631-1 comfort reaction for a weighted RMS acceleration.

    Parameters
    ----------
    a_w : float
        Weighted RMS acceleration [m/s^2], >= 0.

    Returns
    -------
    str
        The label of :data:`COMFORT_BANDS` containing ``a_w`` (``low <= a_w < high``). Where the
        standard's ranges overlap both are given, e.g. ``"a little uncomfortable to fairly
        uncomfortable"`` for 0.5 <= a_w < 0.63.

    Examples
    --------
    >>> comfort_band(0.55)
    'a little uncomfortable to fairly uncomfortable'
    """
    value = float(np.asarray(a_w, dtype=float))
    check_range("a_w", value, 0.0)
    return " to ".join(label for low, high, label in COMFORT_BANDS if low <= value < high)
