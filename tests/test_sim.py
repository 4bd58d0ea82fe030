"""The RK4 core against independent solvers: python-control and a tight scipy solve."""

import control
import numpy as np
import pytest

from benchmarks.substeps import bump_errors, bump_rollouts
from macpherson_gym.models import mcpherson as mc
from macpherson_gym.models import quarter_car as qc
from macpherson_gym.roads import Step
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
    p = qc.preset("swift").replace(ct=300.0)
    traj, ref = bump_rollouts(qc, p, substeps)
    err = np.abs(np.array(traj) - np.array(ref))[:, :2].max()
    assert err < tol, err


@pytest.mark.parametrize("substeps, tol", [(4, 1e-6), (10, 1e-7)])
def test_default_substep_against_tight_solve_ivp_mcpherson(substeps, tol):
    """The same check on the McPherson car (env preset ``ride``): body and wheel-centre
    displacement [m] within ``tol`` (measured: 1.8e-7 m at 4 substeps, 1.1e-8 m at 8)."""
    err = bump_errors(mc, mc.preset("ride"), substeps)
    assert err["peak_travel_m"] > 0.03  # a real response
    assert max(err["body_disp_m"], err["wheel_disp_m"]) < tol, err
