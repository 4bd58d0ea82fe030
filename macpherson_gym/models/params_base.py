"""What the models' parameter classes share: the static tyre load and deflection, `replace`."""

from __future__ import annotations

import dataclasses
from functools import cached_property
from typing import Any, TypeVar

import numpy as np

from .._validation import reject_unknown
from .kernel_support import G

__all__ = ["ParamsBase", "FloatArray"]

FloatArray = float | np.ndarray  # a scalar parameter, or one value per batch element

_P = TypeVar("_P", bound="ParamsBase")


class ParamsBase:
    """Base of a frozen parameter dataclass with the masses ``ms``, ``mu`` and tyre ``kt``."""

    ms: FloatArray  # [kg] sprung mass
    mu: FloatArray  # [kg] unsprung mass
    kt: FloatArray  # [N/m] tyre vertical stiffness

    @cached_property
    def static_tyre_load_n(self) -> FloatArray:
        """Vertical tyre load at rest on a flat road [N]: the weight of the quarter car."""
        return (self.ms + self.mu) * G

    @cached_property
    def static_tyre_deflection_m(self) -> FloatArray:
        """Tyre compression at rest on a flat road [m]."""
        return self.static_tyre_load_n / self.kt

    def replace(self: _P, **changes: Any) -> _P:
        """Return a copy with some fields changed (validated again; unknown names raise)."""
        known = (f.name for f in dataclasses.fields(self))  # type: ignore[arg-type]
        reject_unknown(f"{type(self).__name__} field(s)", changes, known)
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]
