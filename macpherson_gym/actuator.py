"""The force actuator along the strut: limit, first-order lag, pure delay, semi-active mode."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ._validation import check_choice, check_integer, check_range, reject_unknown
from .models.kernel_support import broadcast_rows, semi_active_rows

__all__ = ["ActuatorConfig", "make_actuator", "applied_force"]

MODES = ("active", "semi_active")


@dataclass(frozen=True)
class ActuatorConfig:
    """Actuator settings.

    The action ``a`` in [-1, 1] (clipped) commands the force ``a * force_limit_n``; after
    ``delay_steps`` control periods the command drives a first-order lag
    ``dF/dt = (F_cmd - F) / time_constant_s`` (``time_constant_s = 0``: ideal, ``F = F_cmd``).
    In ``"semi_active"`` mode the force acts only while it opposes the strut's extension rate (what
    a controllable damper can give), and is zero otherwise.
    """

    force_limit_n: float = 3000.0  # [N] force at |action| = 1
    time_constant_s: float = 0.01  # [s] first-order lag (0 = ideal)
    delay_steps: int = 0  # [control periods] pure delay of the command
    mode: str = "active"  # "active" or "semi_active"

    def __post_init__(self) -> None:
        check_range("force_limit_n", self.force_limit_n, 0.0, 1e6, low_open=True)
        check_range("time_constant_s", self.time_constant_s, 0.0, 1.0)
        check_integer("delay_steps", self.delay_steps, 0, 100)
        check_choice("mode", self.mode, MODES)

    @property
    def has_lag(self) -> bool:
        """True when the force is a state of its own (time constant > 0)."""
        return self.time_constant_s > 0.0


def make_actuator(spec: ActuatorConfig | Mapping[str, Any] | str | None) -> ActuatorConfig:
    """Build an :class:`ActuatorConfig` from a config, a dict of its fields, or a mode name."""
    if spec is None:
        return ActuatorConfig()
    if isinstance(spec, ActuatorConfig):
        return spec
    if isinstance(spec, str):
        check_choice("actuator", spec, MODES)
        return ActuatorConfig(mode=spec)
    if isinstance(spec, Mapping):
        reject_unknown("actuator option", spec, (f.name for f in fields(ActuatorConfig)))
        return ActuatorConfig(**spec)
    raise ValueError(f"actuator must be an ActuatorConfig, a dict or one of {MODES}, got {spec!r}")


def applied_force(force_n, strut_rate_mps, semi_active: bool):
    """Force that acts on the car [N]: in semi-active mode only while it opposes the strut rate."""
    if not semi_active:
        return force_n
    shape, (force, rate) = broadcast_rows((force_n, strut_rate_mps), (False, False))
    out = np.empty(force.shape)
    semi_active_rows(force, rate, out)  # the compiled rule the simulation applies
    return out.reshape(shape)
