"""Observation channels and their scales, shared by both envs."""

from __future__ import annotations

import numpy as np

from .._validation import check_integer

__all__ = [
    "PREVIEW_SCALE_M",
    "PREVIEW_SIGNALS",
    "PREVIEW_VELOCITY_SCALE_MPS",
    "channels",
    "check_preview",
    "observation_names",
    "preview_divisor_m",
]

PREVIEW_SCALE_M = 0.05  # [m] scale of the preview road heights
#: [m/s] scale of the preview road velocities (on ISO 8608 A-D at 10-30 m/s their RMS over a
#: 10 ms segment is 0.1-0.8 m/s; they are white, so every entry has the same spread)
PREVIEW_VELOCITY_SCALE_MPS = 1.0
#: what a preview entry is: ``"height"`` the road height ``k`` control steps of travel ahead
#: minus the height under the tyre (``/ PREVIEW_SCALE_M``); ``"velocity"`` the road's mean
#: vertical velocity over the segment between consecutive preview points, their height
#: difference over the segment's time (``/ PREVIEW_VELOCITY_SCALE_MPS``)
PREVIEW_SIGNALS = ("height", "velocity")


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


def observation_names(
    chans, delay_steps: int, preview: int, signal: str = "height", spacing: int = 1
) -> tuple[str, ...]:
    """Names of every observation element, in order.

    Preview heights are ``preview_<n>`` (``n`` control steps ahead), preview velocities
    ``preview_velocity_<m>_<n>`` (the mean over the segment from ``m`` to ``n`` steps ahead).
    """
    names = [name for name, _ in chans]
    names += [f"delayed_action_{i}" for i in range(delay_steps)]
    ahead = [k * spacing for k in range(1, preview + 1)]
    if signal == "velocity":
        names += [f"preview_velocity_{n - spacing}_{n}" for n in ahead]
    else:
        names += [f"preview_{n}" for n in ahead]
    return tuple(names)


def check_preview(preview: object, signal: object, spacing: object) -> None:
    """Raise ``ValueError`` naming the option for an invalid preview setting."""
    check_integer("preview", preview, 0, 1000)
    check_integer("preview_spacing", spacing, 1, 100)
    if signal not in PREVIEW_SIGNALS:
        raise ValueError(f"preview_signal must be one of {PREVIEW_SIGNALS}, got {signal!r}")
    if preview == 0 and (signal != "height" or spacing != 1):
        raise ValueError("preview_signal and preview_spacing need preview=K (K >= 1)")


def preview_divisor_m(signal: str, spacing: int, dt: float) -> float:
    """[m] what the kernel divides a preview entry's height difference by: the height scale,
    or for velocities the segment's time times the velocity scale."""
    if signal == "velocity":
        return spacing * dt * PREVIEW_VELOCITY_SCALE_MPS
    return PREVIEW_SCALE_M
