"""Observation channels and their scales, shared by both envs."""

from __future__ import annotations

import numpy as np

__all__ = ["PREVIEW_SCALE_M", "channels", "observation_names"]

PREVIEW_SCALE_M = 0.05  # [m] scale of the preview road heights


def channels(mode: str, has_camber: bool, params, force_limit_n: float):
    """Observation channels ``(output name, scale)`` of a mode, before delay buffer and preview.

    Scales use the nominal parameters, so the observation's meaning is fixed for an env instance.
    """
    if mode == "state":
        chans = [
            ("suspension_travel_m", params.travel_limit_m),
            ("body_vel_mps", 1.0),
            ("wheel_vel_mps", 1.0),
            ("tyre_deflection_m", float(np.mean(params.static_tyre_deflection_m))),
            ("actuator_force_n", force_limit_n),
        ]
        if has_camber:
            chans.append(("camber_deg", 1.0))
        return tuple(chans)
    return (
        ("body_acc_mps2", 1.0),
        ("suspension_travel_m", params.travel_limit_m),
        ("travel_rate_mps", 1.0),
    )


def observation_names(chans, delay_steps: int, preview: int) -> tuple[str, ...]:
    """Names of every observation element, in order."""
    names = [name for name, _ in chans]
    names += [f"delayed_action_{i}" for i in range(delay_steps)]
    names += [f"preview_{k}" for k in range(1, preview + 1)]
    return tuple(names)
