"""MuJoCo runs for the validation: the kinematic rig and the passive car over a road.

The MuJoCo model itself (bodies, joints, the arm as a tendon constraint, the tyre callback,
solver settings) is in :mod:`benchmarks.mujoco_car`.
"""

from __future__ import annotations

import numpy as np

from macpherson_gym.models.mcpherson import McPhersonParams

from .mujoco_car import MUJOCO_DEFAULTS, TIGHT, MuJoCoCar, RoadFunction, SolverSettings

__all__ = [
    "SolverSettings",
    "TIGHT",
    "MUJOCO_DEFAULTS",
    "MuJoCoCar",
    "DISPLACEMENTS",
    "road_lookup",
    "simulate",
    "kinematic_sweep",
]


def road_lookup(
    road,
    speed_mps: float,
    duration_s: float,
    settings: SolverSettings,
    resolution_s: float,
    seed: int = 0,
) -> RoadFunction:
    """The road realised once on MuJoCo's half-step grid (where RK4 evaluates its stages).

    Same construction as the env's: heights relative to the start, rate = speed x slope.
    """
    half = 0.5 * settings.timestep_s
    x_m = np.arange(int(np.ceil(duration_s / half)) + 3) * (speed_mps * half)
    z, slope = road.realize(x_m, speed_mps, np.random.default_rng(seed), resolution_s)
    z, zd = np.asarray(z, float) - z[0], speed_mps * np.asarray(slope, float)

    def lookup(t: float) -> tuple[float, float]:
        i = min(int(round(t / half)), z.size - 1)
        return float(z[i]), float(zd[i])

    return lookup


#: Outputs measured from the (settled) equilibrium pose.
DISPLACEMENTS = (
    "body_disp_m",
    "wheel_disp_m",
    "suspension_travel_m",
    "camber_deg",
    "track_change_m",
    "strut_length_change_m",
)


def simulate(
    params: McPhersonParams,
    road,
    speed_mps: float,
    duration_s: float,
    sample_dt: float,
    settings: SolverSettings = TIGHT,
    resolution_s: float = 0.005,
    settle_s: float = 0.0,
) -> dict[str, np.ndarray]:
    """Passive MuJoCo car over ``road`` at ``speed_mps``, from rest at the design pose.

    With ``settle_s > 0`` the car first rests that long on a flat road (a soft constraint sags
    under the static load), the clock restarts, and :data:`DISPLACEMENTS` are measured from
    the settled pose. Returns the :meth:`MuJoCoCar.sample` keys as arrays over the samples at
    ``sample_dt, 2 sample_dt, ...`` [s].
    """
    car = MuJoCoCar(params, settings)
    offsets = dict.fromkeys(DISPLACEMENTS, 0.0)
    if settle_s > 0.0:
        rest = car.run(settle_s, sample_dt)
        offsets = {k: float(rest[k][-1]) for k in DISPLACEMENTS}
        car.data.time = 0.0
    car.road = road_lookup(road, speed_mps, duration_s, settings, resolution_s)
    out = car.run(duration_s, sample_dt)
    return out | {k: out[k] - offsets[k] for k in DISPLACEMENTS}


def kinematic_sweep(
    params: McPhersonParams,
    travel_m: np.ndarray,
    settings: SolverSettings = TIGHT,
    hold_s: float = 0.1,
    rig_hz: float = 20.0,
) -> dict[str, np.ndarray]:
    """Chassis fixed, wheel centre driven to each vertical travel [m] in turn, then sampled.

    A stiff, critically damped vertical spring at C (``rig_hz`` on the unsprung mass) pulls
    the wheel centre to each target; MuJoCo's constraint solver places the rest of the linkage.
    At rest nothing else loads the rig, so the wheel centre sits at the target; the sampled
    travel is reported and used for the comparison anyway.
    """
    car = MuJoCoCar(params, settings, kinematic=True)
    stiffness = params.mu * (2.0 * np.pi * rig_hz) ** 2
    damping = 2.0 * np.sqrt(stiffness * params.mu)
    rows = []
    for i, travel in enumerate(np.asarray(travel_m, dtype=float)):
        car.driver = (float(car.design_wheel_centre[2] + travel), stiffness, damping)
        hold = 5.0 * hold_s if i == 0 else hold_s  # the first target is the farthest jump
        run = car.run(hold, hold)
        rows.append({k: float(v[-1]) for k, v in run.items()})
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}
