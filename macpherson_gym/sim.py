"""The one simulation core: fixed-step RK4 of a model plus actuator, over a realised road.

The full state is the model's state with the actuator force appended, shape ``(..., n + 1)``.
Roads are realised once per episode on a grid of half substeps (distance ``speed * h / 2``,
``h = dt / substeps``), so the RK4 stages of every substep read the road at grid points, with no
interpolation. Every function here is batch-first and pure; the envs, the LQR design and the
benchmarks all step through :func:`step`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import ModuleType

import numpy as np

from ._validation import check_range
from .actuator import ActuatorConfig, applied_force

__all__ = ["Integrator", "full_derivatives", "step", "road_grid_points"]


@dataclass(frozen=True)
class Integrator:
    """Control period and RK4 substeps."""

    dt: float = 0.01  # [s] control period
    substeps: int = 4  # [-] RK4 steps per control period

    def __post_init__(self) -> None:
        check_range("dt", self.dt, 0.0, 1.0, low_open=True)
        if not isinstance(self.substeps, (int, np.integer)) or isinstance(self.substeps, bool):
            raise ValueError(f"substeps must be an integer in [1, 1000], got {self.substeps!r}")
        check_range("substeps", self.substeps, 1, 1000)

    @property
    def h(self) -> float:
        """RK4 step [s]."""
        return self.dt / self.substeps

    @property
    def points_per_step(self) -> int:
        """Road grid points per control period (half substeps)."""
        return 2 * self.substeps


def road_grid_points(integrator: Integrator, n_steps: int, preview: int = 0) -> int:
    """Road grid size for ``n_steps`` control periods plus ``preview`` periods of look-ahead."""
    return (n_steps + preview) * integrator.points_per_step + 1


def full_derivatives(model: ModuleType, params, actuator: ActuatorConfig, x, command_n, z, zd):
    """Derivative of the full state ``[model state, actuator force]``, shape ``(..., n + 1)``.

    Parameters
    ----------
    model : module
        ``macpherson_gym.models.quarter_car`` or ``macpherson_gym.models.mcpherson``.
    params : the model's parameter dataclass
    actuator : ActuatorConfig
    x : ndarray, shape (..., n + 1)
    command_n : ndarray, shape (...)
        Force command reaching the lag (after any delay) [N].
    z, zd : ndarray, shape (...)
        Road height [m] and rate [m/s] under the tyre.
    """
    q = x[..., :-1]
    force = applied_force(x[..., -1], model.strut_rate(q, params), actuator.mode == "semi_active")
    dq = model.derivatives(q, force, z, zd, params)
    if actuator.has_lag:
        df = (command_n - x[..., -1]) / actuator.time_constant_s
    else:
        df = np.zeros_like(x[..., -1])
    return np.concatenate([dq, df[..., None]], axis=-1)


def step(
    model: ModuleType,
    params,
    actuator: ActuatorConfig,
    integrator: Integrator,
    x,
    command_n,
    road_z,
    road_zd,
):
    """Advance the full state by one control period.

    Parameters
    ----------
    x : ndarray, shape (..., n + 1)
    command_n : ndarray, shape (...)
        Force command [N], held over the period (zero-order hold).
    road_z, road_zd : ndarray, shape (..., 2 * substeps + 1)
        Road height [m] and rate [m/s] at the half-substep grid points of this period.

    Returns
    -------
    ndarray, shape (..., n + 1)
    """
    h = integrator.h
    if not actuator.has_lag:
        x = np.concatenate([x[..., :-1], np.asarray(command_n, dtype=float)[..., None]], axis=-1)
    for j in range(integrator.substeps):
        i = 2 * j
        z0, z1, z2 = road_z[..., i], road_z[..., i + 1], road_z[..., i + 2]
        d0, d1, d2 = road_zd[..., i], road_zd[..., i + 1], road_zd[..., i + 2]
        k1 = full_derivatives(model, params, actuator, x, command_n, z0, d0)
        k2 = full_derivatives(model, params, actuator, x + 0.5 * h * k1, command_n, z1, d1)
        k3 = full_derivatives(model, params, actuator, x + 0.5 * h * k2, command_n, z1, d1)
        k4 = full_derivatives(model, params, actuator, x + h * k3, command_n, z2, d2)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x
