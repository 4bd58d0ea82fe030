"""Accuracy of the RK4 substep: the simulation core against a tight ``solve_ivp`` on a bump.

``python -m benchmarks.substeps`` prints, for both models and 1, 2, 4 and 8 substeps per 10 ms
control period, the largest error in body and wheel(-centre) displacement [m] and body
acceleration [m/s^2] over 1 s: a 5 cm, 1 m long 1-cos bump at 20 m/s, lag actuator, bang-bang
force of 3 kN, against DOP853 at rtol 1e-11 on the same model (``tests/test_sim.py`` checks the
default of 4 substeps with the same rollouts).
"""

from __future__ import annotations

import argparse
from types import ModuleType

import numpy as np
from scipy.integrate import solve_ivp

from macpherson_gym import sim
from macpherson_gym.actuator import ActuatorConfig
from macpherson_gym.models import mcpherson, quarter_car
from macpherson_gym.roads import Bump

__all__ = ["bump_rollouts", "bump_errors", "CASES", "table"]

#: (name, model, params) of the accuracy table: the envs' default presets (the quarter car with
#: some tyre damping, so that the road rate enters) and the McPherson paper's preset.
CASES = (
    ("QuarterCar swift, ct 300", quarter_car, quarter_car.preset("swift").replace(ct=300.0)),
    ("McPherson ride", mcpherson, mcpherson.preset("ride")),
    ("McPherson hurel2013", mcpherson, mcpherson.preset("hurel2013")),
)
SPEED_MPS, N_STEPS = 20.0, 100  # [m/s], control periods of 10 ms


def bump_rollouts(model: ModuleType, params, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """Full states after each control period, RK4 (``sim.step``) and tight solve_ivp, (100, 5)."""
    act = ActuatorConfig()
    integ, road = sim.Integrator(substeps=substeps), Bump(0.05, 1.0, start_m=1.0)
    x_grid = np.arange(sim.road_grid_points(integ, N_STEPS)) * 0.5 * SPEED_MPS * integ.h
    z, slope = road.realize(x_grid, SPEED_MPS, None, 2 * integ.h)
    commands = 3000.0 * np.sign(np.sin(np.arange(N_STEPS) * 0.3))
    x, pps, traj = np.zeros(5), integ.points_per_step, []
    for k in range(N_STEPS):
        seg = slice(k * pps, (k + 1) * pps + 1)
        x = sim.step(model, params, act, integ, x, commands[k], z[seg], SPEED_MPS * slope[seg])
        traj.append(x)
    stretched = Bump(0.05, max(1.0, 2 * integ.h * SPEED_MPS), start_m=1.0)

    def rhs(t, y, u):
        zz, ss = stretched.realize(np.array([t * SPEED_MPS]), SPEED_MPS, None, 0.0)
        return sim.full_derivatives(model, params, act, y, u, zz[0], SPEED_MPS * ss[0])

    y, ref = np.zeros(5), []
    for k in range(N_STEPS):
        sol = solve_ivp(
            rhs,
            (k * 0.01, (k + 1) * 0.01),
            y,
            args=(commands[k],),
            rtol=1e-11,
            atol=1e-13,
            method="DOP853",
        )
        y = sol.y[:, -1]
        ref.append(y)
    return np.array(traj), np.array(ref)


def bump_errors(model: ModuleType, params, substeps: int) -> dict[str, float]:
    """Largest errors of :func:`bump_rollouts` in physical outputs (and the peak travel [m])."""
    traj, ref = bump_rollouts(model, params, substeps)
    zero = np.zeros(len(traj))
    got, want = (model.outputs(x[:, :4], zero, zero, zero, params) for x in (traj, ref))
    keys = ("body_disp_m", "wheel_disp_m", "body_acc_mps2")
    out = {key: float(np.abs(got[key] - want[key]).max()) for key in keys}
    out["peak_travel_m"] = float(np.abs(want["suspension_travel_m"]).max())
    return out


def table(substeps=(1, 2, 4, 8)) -> list[dict]:
    """Rows ``{case, substeps, errors...}`` for every case of :data:`CASES`."""
    return [
        {"case": name, "substeps": s, **bump_errors(model, params, s)}
        for name, model, params in CASES
        for s in substeps
    ]


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    print(f"{'case':28s} substeps  body disp [m]  wheel disp [m]  body acc [m/s^2]")
    for row in table():
        print(
            f"{row['case']:28s} {row['substeps']:8d}  {row['body_disp_m']:13.2e}  "
            f"{row['wheel_disp_m']:14.2e}  {row['body_acc_mps2']:16.2e}"
        )


if __name__ == "__main__":
    main()
