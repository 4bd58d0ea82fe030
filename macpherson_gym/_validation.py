"""Small helpers that turn bad configuration into a `ValueError` naming the field."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

__all__ = ["check_range", "check_integer", "check_choice", "reject_unknown"]


def check_range(
    name: str,
    value: Any,
    low: float = -np.inf,
    high: float = np.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise `ValueError` unless every element of ``value`` is a finite real number in the range.

    Strings (even numeric ones), booleans, complex numbers and other objects are refused: a
    value that passes is stored as given, so it must already be a number.

    Parameters
    ----------
    name : str
        Field name used in the message.
    value : float or array_like
        Value to check (arrays are checked elementwise, for per-env parameters).
    low, high : float
        Bounds of the allowed range.
    low_open, high_open : bool
        Exclude the bound itself.
    """
    if isinstance(value, float) and math.isfinite(value):  # the common case, checked at once
        if (value > low if low_open else value >= low) and (
            value < high if high_open else value <= high
        ):
            return
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    allowed = f"{lo}{low:g}, {high:g}{hi}"
    raw = np.asarray(value) if not isinstance(value, str) else None
    if raw is None or raw.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a real number in {allowed}, got {value!r}")
    arr = raw.astype(float, copy=False)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite and in {allowed}, got {value!r}")
    ok_low = arr > low if low_open else arr >= low
    ok_high = arr < high if high_open else arr <= high
    if not (np.all(ok_low) and np.all(ok_high)):
        raise ValueError(f"{name} must be in {allowed}, got {value!r}")


def check_integer(name: str, value: Any, low: int, high: int) -> None:
    """Raise `ValueError` unless ``value`` is an integer (not a bool) in ``[low, high]``."""
    if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    check_range(name, value, low, high)


def check_choice(name: str, value: Any, allowed: Iterable[Any]) -> None:
    """Raise `ValueError` unless ``value`` is one of ``allowed``."""
    options = tuple(allowed)
    if value not in options:
        raise ValueError(f"{name} must be one of {options!r}, got {value!r}")


def reject_unknown(what: str, given: Mapping[str, Any], known: Iterable[str]) -> None:
    """Raise `ValueError` for keys of ``given`` that are not in ``known``."""
    known = tuple(known)
    unknown = sorted(set(given) - set(known))
    if unknown:
        raise ValueError(f"unknown {what} {unknown!r}; allowed: {sorted(known)!r}")
