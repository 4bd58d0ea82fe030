"""Signal-shape helpers shared by the metric modules."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Metric", "as_signal", "as_metric"]

Metric = float | np.ndarray  # a float for one record, an array of shape (...) for a batch


def as_signal(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a float array with time on its last axis, or `ValueError` naming ``name``.

    Parameters
    ----------
    name : str
        Argument name used in the message.
    value : array_like, shape (..., n_samples)
        The signal; it must have at least one dimension and one sample.

    Returns
    -------
    ndarray of float, shape (..., n_samples)
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] == 0 or arr.size == 0:
        raise ValueError(
            f"{name} must be an array of shape (..., n_samples) with n_samples >= 1, "
            f"got shape {arr.shape}"
        )
    return arr


def as_metric(value: np.ndarray) -> Metric:
    """A 0-d result as ``float``, a batch result as an array."""
    arr = np.asarray(value)
    return float(arr) if arr.ndim == 0 else arr
