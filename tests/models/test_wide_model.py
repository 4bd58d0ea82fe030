"""The test-only seat car (6 states) through the generic kernels, against independent oracles:
its compiled derivatives against A x + B u + E w written here, one RK4 period against the
degree-4 Taylor propagator and ``expm``, ``linearize()`` against finite differences, and the
env step kernel against the integrator."""

import numpy as np
import pytest
from scipy.linalg import expm

from macpherson_gym import sim, sim_kernel
from macpherson_gym.actuator import ActuatorConfig
from macpherson_gym.envs import step_kernel
from macpherson_gym.models import contract, model_kernel
from macpherson_gym.models.kernel_support import COMMON_PARAMS, OUTPUTS
from tests.models import _wide_model as wm
from tests.models import _wide_model_kernel as wk

P = wm.preset("default").replace(ct=300.0)


def _abe(p):
    """``(A, B, E)`` of the seat car from its physics, state (z_s, z_u, z_c, v_s, v_u, v_c)."""
    ms, mu, mc, ks, cs, kc, cc, kt, ct = (p.ms, p.mu, p.mc, p.ks, p.cs, p.kc, p.cc, p.kt, p.ct)
    a = np.zeros((6, 6))
    a[0, 3] = a[1, 4] = a[2, 5] = 1.0
    # ms a_s = ks (z_u - z_s) + cs (v_u - v_s) - kc (z_s - z_c) - cc (v_s - v_c) + F
    a[3] = [-ks - kc, ks, kc, -cs - cc, cs, cc] / np.float64(ms)
    # mu a_u = -ks (z_u - z_s) - cs (v_u - v_s) + kt (z_r - z_u) + ct (w - v_u) - F
    a[4] = [ks, -ks - kt, 0, cs, -cs - ct, 0] / np.float64(mu)
    # mc a_c = kc (z_s - z_c) + cc (v_s - v_c)
    a[5] = [kc, 0, -kc, cc, 0, -cc] / np.float64(mc)
    b = np.array([0, 0, 0, 1 / ms, -1 / mu, 0])
    e = np.zeros((6, 2))
    e[4] = kt / mu, ct / mu
    return a, b, e


def _small_states(n, seed=0):
    """States, forces and roads that keep the tyre in contact and the bump stops free."""
    rng = np.random.default_rng(seed)
    x = rng.normal(scale=[2e-3, 1e-3, 2e-3, 2e-2, 2e-2, 2e-2], size=(n, 6))
    return x, rng.normal(scale=300.0, size=n), rng.normal(scale=1e-3, size=n), rng.normal(size=n)


def test_the_model_has_the_contract_and_another_width():
    assert isinstance(wm, contract.SuspensionModel)
    assert set(contract.MODEL_API) <= set(wm.__all__)
    assert wm.N_STATE == 6 != model_kernel.N_STATE
    assert sim_kernel.full_width(wm) == 7 == len(wk.FULL_ZEROS)
    assert wk.PARAMS[: len(COMMON_PARAMS)] == COMMON_PARAMS
    assert P.packed[list(wk.PARAMS).index("static_tyre_load_n")] == P.static_tyre_load_n
    a, b, e, c, d = wm.linearize(P)
    assert (a.shape, b.shape, e.shape, c.shape, d.shape) == (
        (6, 6),
        (6, 1),
        (6, 2),
        (11, 6),
        (11, 3),
    )


def test_every_output_of_the_row_is_written():
    out = np.full((1, wm.N_STATE + len(OUTPUTS) + 1), np.nan)
    one = np.ones(1)
    state = np.full((1, 6), 0.01)
    wk.evaluate_loop(0, P.packed[None, :], state, 100 * one, 0.02 * one, one, False, out)
    assert np.all(np.isfinite(out))


def test_compiled_derivatives_equal_the_linear_system_written_here():
    x, force, z, zd = _small_states(50)
    a, b, e = _abe(P)
    expected = x @ a.T + force[:, None] * b + np.stack([z, zd], axis=1) @ e.T
    got = wm.derivatives(x, force, z, zd, P)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)
    assert np.abs(got).max() > 1.0  # real accelerations [m/s^2]


def test_static_equilibrium_carries_the_whole_weight():
    x0 = wm.equilibrium(P)
    np.testing.assert_allclose(wm.derivatives(x0, 0.0, 0.0, 0.0, P), 0.0, atol=1e-12)
    assert wm.outputs(x0, 0.0, 0.0, 0.0, P)["tyre_force_n"] == pytest.approx(P.static_tyre_load_n)


def _one_period(x0, force, z_r, substeps, dt=0.01):
    """``sim.step`` over one period, ideal actuator, constant force and road height."""
    integ = sim.Integrator(dt=dt, substeps=substeps)
    n = integ.points_per_step + 1
    full = np.append(x0, force)
    out = sim.step(wm, P, ActuatorConfig(), integ, full, force, np.full(n, z_r), np.zeros(n))
    return out, integ.h


def test_rk4_period_is_the_taylor_propagator_and_converges_to_expm_at_fourth_order():
    x0, force, z_r = _small_states(1, seed=3)[0][0], 250.0, 0.002
    a, b, e = _abe(P)
    u = b * force + e[:, 0] * z_r  # constant input
    aug = np.zeros((7, 7))  # [x, 1]: dx/dt = a x + u
    aug[:6, :6], aug[:6, 6] = a, u
    exact = (expm(aug * 0.01) @ np.append(x0, 1.0))[:6]
    errors = []
    for substeps in (8, 16, 32):
        got, h = _one_period(x0, force, z_r, substeps)
        assert got[6] == force  # the ideal actuator's force is the command
        m = aug * h  # RK4 on a linear system: the Taylor polynomial of degree 4 of expm(A h)
        taylor = np.eye(7) + m + m @ m / 2 + m @ m @ m / 6 + m @ m @ m @ m / 24
        y = np.append(x0, 1.0)
        for _ in range(substeps):
            y = taylor @ y
        np.testing.assert_allclose(got[:6], y[:6], rtol=1e-11, atol=1e-14)
        errors.append(np.abs(got[:6] - exact).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 14.0) & (ratios < 18.0)), ratios  # 2^4 per halving of h
    assert 1e-12 < errors[-1] < errors[0] < 1e-6


def _fd_jacobians(params, eps=1e-6):
    """Central differences of the compiled derivatives and outputs w.r.t. (x, F, z_r, zd_r)."""
    x0 = wm.equilibrium(params)
    scale = np.concatenate([np.full(6, 1e-3), [10.0, 1e-3, 1e-3]])

    def f(v):
        x, force, z, zd = v[:6], v[6], v[7], v[8]
        out = wm.outputs(x, force, z, zd, params)
        y = [out[k] for k in wm.OUTPUT_NAMES]
        return np.concatenate([wm.derivatives(x, force, z, zd, params), y])

    v0 = np.concatenate([x0, [0.0, 0.0, 0.0]])
    jac = np.empty((6 + len(wm.OUTPUT_NAMES), 9))
    for j in range(9):
        dv = np.zeros(9)
        dv[j] = eps * scale[j] / 1e-3
        jac[:, j] = (f(v0 + dv) - f(v0 - dv)) / (2 * dv[j])
    return jac[:6, :6], jac[:6, 6:7], jac[:6, 7:], jac[6:, :6], jac[6:, 6:]


@pytest.mark.parametrize("name", list(wm.PRESETS))
def test_linearize_matches_finite_differences(name):
    p = wm.preset(name).replace(ct=500.0)
    for analytic, numeric in zip(wm.linearize(p), _fd_jacobians(p), strict=True):
        np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-6)


def test_full_derivatives_append_the_actuator_lag():
    x, force, z, zd = _small_states(5)
    full = np.concatenate([x, force[:, None]], axis=1)
    act = ActuatorConfig(time_constant_s=0.02)
    got = sim.full_derivatives(wm, P, act, full, 2 * force, z, zd)
    np.testing.assert_allclose(got[:, :6], wm.derivatives(x, force, z, zd, P), rtol=1e-15)
    np.testing.assert_allclose(got[:, 6], force / 0.02, rtol=1e-12)
    with pytest.raises(ValueError, match="7"):
        sim.full_derivatives(wm, P, act, x, force, z, zd)  # the model's width, not 5


def test_kernels_for_finds_the_models_own():
    assert step_kernel.kernels_for(wm) == (wk.step_serial, wk.step_parallel)
    assert sim_kernel.row_kernels(wm) == (wk.derivative_rows, wk.step_rows)
