"""The RK4 core against independent solvers: python-control and a tight scipy solve."""

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from macpherson_gym import sim
from macpherson_gym.actuator import ActuatorConfig
from macpherson_gym.models import quarter_car as qc
from macpherson_gym.roads import Bump, Step
from tests.conftest import make


def _run_zero_action(env, n):
    env.reset(seed=0)
    rows = []
    for _ in range(n):
        info = env.step(np.zeros(1))[4]
        rows.append([info["body_disp_m"], info["wheel_disp_m"], info["body_acc_mps2"]])
    return np.array(rows)


def test_step_response_equals_control_forced_response():
    """Zero action on a smooth step: env vs python-control on the linearised model, to 1e-6."""
    speed, road = 10.0, Step(height=0.01, start_m=0.5, rise_m=0.2)
    env = make("macpherson_gym/QuarterCar-v0", road=road, speed=speed, substeps=20, duration_s=3.0)
    got = _run_zero_action(env, 300)
    a, b, e, c, d = qc.linearize(qc.preset("swift"))
    rows = [qc.OUTPUT_NAMES.index(k) for k in ("body_disp_m", "wheel_disp_m", "body_acc_mps2")]
    sys = control.ss(a, e, c[rows], d[rows, 1:])
    t = np.arange(0, 3.0 + 1e-9, 2.5e-4)
    z, slope = road.realize(t * speed, speed, np.random.default_rng(), 0.0)
    resp = control.forced_response(sys, T=t, U=np.vstack([z, speed * slope]))
    ref = resp.outputs[:, ::40][:, 1:].T
    np.testing.assert_allclose(got[:, :2], ref[:, :2], atol=1e-6)
    np.testing.assert_allclose(got[:, 2], ref[:, 2], atol=1e-4)  # [m/s^2], peak ~ 1 m/s^2
    assert np.abs(got[:, 0]).max() > 5e-3  # the test sees a real response


@pytest.mark.parametrize("substeps, tol", [(4, 1e-6), (10, 1e-7)])
def test_default_substep_against_tight_solve_ivp(substeps, tol):
    """RK4 on a 5 cm bump at 20 m/s (lag actuator, bang-bang force) vs solve_ivp at 1e-11."""
    p, act = qc.preset("swift").replace(ct=300.0), ActuatorConfig()
    integ, speed, road = sim.Integrator(substeps=substeps), 20.0, Bump(0.05, 1.0, start_m=1.0)
    n = 100
    x_grid = np.arange(sim.road_grid_points(integ, n)) * 0.5 * speed * integ.h
    z, slope = road.realize(x_grid, speed, None, 2 * integ.h)
    commands = 3000.0 * np.sign(np.sin(np.arange(n) * 0.3))
    x = np.zeros(5)
    pps = integ.points_per_step
    traj = []
    for k in range(n):
        seg = slice(k * pps, (k + 1) * pps + 1)
        x = sim.step(qc, p, act, integ, x, commands[k], z[seg], speed * slope[seg])
        traj.append(x)
    stretched = Bump(0.05, max(1.0, 2 * integ.h * speed), start_m=1.0)

    def rhs(t, y, u):
        zz, ss = stretched.realize(np.array([t * speed]), speed, None, 0.0)
        return sim.full_derivatives(qc, p, act, y, u, zz[0], speed * ss[0])

    y = np.zeros(5)
    ref = []
    for k in range(n):
        sol = solve_ivp(rhs, (k * 0.01, (k + 1) * 0.01), y, args=(commands[k],), rtol=1e-11,
                        atol=1e-13, method="DOP853")
        y = sol.y[:, -1]
        ref.append(y)
    err = np.abs(np.array(traj) - np.array(ref))[:, :2].max()
    assert err < tol, err
