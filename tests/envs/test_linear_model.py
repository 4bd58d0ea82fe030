"""The published linear model against the simulation it describes."""

import numpy as np
import pytest

from macpherson_gym.roads import ISO8608, Profile
from tests import _quarter_car_reference as ref
from tests.conftest import make

EPS = np.finfo(float).eps

# constant slope: ZOH of the road velocity is exact; small, so the McPherson linkage stays linear
RAMP = Profile(np.array([0.0, 2000.0]), np.array([0.0, 0.2]))
ROAD_VELOCITY = 0.001  # [m/s] at 10 m/s
ACTUATORS = [{}, {"time_constant_s": 0.0}, {"delay_steps": 2}]


def _discrete_state(env):
    u = env.unwrapped
    st = u.get_state()
    x = st["x"].copy()
    n_q = u.model.VERTICAL_SHIFT.size
    x[:n_q] -= u.model.VERTICAL_SHIFT * u.outputs(st["x"], st["step"])["road_height_m"]
    return np.concatenate([x, st["delay_buffer"]])


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_discrete_model_predicts_the_step_and_the_observation(env_id, actuator):
    # fine substeps, so that RK4's own error (~1e-5 relative at 4 substeps) stays below the check
    env = make(env_id, road=RAMP, speed=10.0, actuator=actuator, substeps=40)
    env.reset(seed=0)
    lm = env.unwrapped.linear_model()
    rng = np.random.default_rng(0)
    x = _discrete_state(env)
    n_q = env.unwrapped.model.VERTICAL_SHIFT.size
    scale = np.concatenate(
        [np.full(n_q, 1e-3), np.full(n_q, 1e-2), [10.0], np.full(x.size - 2 * n_q - 1, 1e-3)]
    )
    # the quarter car is linear (RK4 error only); McPherson's linkage adds second-order terms,
    # whose share of the response scales with its amplitude (checked: 4x per doubling)
    tol = 1e-8 if "QuarterCar" in env_id else 1e-4
    for _ in range(60):
        u = rng.uniform(-0.0005, 0.0005)
        obs, *_ = env.step(np.array([u]))
        x_pred = lm.ad @ x + lm.bd[:, 0] * u + lm.ed[:, 0] * ROAD_VELOCITY
        x = _discrete_state(env)
        np.testing.assert_allclose(x / scale, x_pred / scale, rtol=0, atol=tol)
        # camber's curvature (~3 per metre of travel, relative) is the largest second-order term
        np.testing.assert_allclose(obs, lm.c_obs @ x, rtol=1e-3 if tol > 1e-8 else 1e-5, atol=1e-7)


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_cost_matrices_reproduce_the_reward(env_id, actuator):
    env = make(env_id, road=RAMP, speed=10.0, actuator=actuator)
    env.reset(seed=0)
    lm = env.unwrapped.linear_model()
    q, r, n = lm.cost_matrices()
    rng = np.random.default_rng(1)
    rtol = (
        1e-9 if "QuarterCar" in env_id else 3e-3
    )  # McPherson: second-order terms (checked: error halves with the amplitude)
    for _ in range(40):
        u = np.array([rng.uniform(-0.01, 0.01)])
        _, reward, *_ = env.step(u)
        x = _discrete_state(env)
        cost = x @ q @ x + u @ r @ u + 2 * x @ n @ u
        # the road velocity's feedthrough (tyre damping reaching the body) is not in (Q, R, N)
        for name, (c, d_u, d_w) in lm.terms.items():
            base, extra = c @ x + d_u @ u, d_w * ROAD_VELOCITY
            cost += getattr(lm.weights, name) * (2 * base * extra + extra**2)
        assert -reward == pytest.approx(cost, rel=rtol, abs=1e-14)


def _state_scales(names):
    """Scales [m, rad, m/s, rad/s, N] for comparing entries of mixed units: 1 mm of travel
    (theta: 1 mm at the McPherson arm's ~0.3 m), 1 cm/s, 10 N of force, 1e-3 of a delayed
    action."""
    table = {"theta": 3e-3, "omega": 3e-2, "v_s": 1e-2, "v_u": 1e-2, "actuator_force_n": 10.0}
    return np.array(
        [table.get(n, 1e-3 if n.startswith(("z_", "delayed")) else np.nan) for n in names]
    )


def _zoh_with_delay(lm, delay):
    """``(ad, bd, ed, block)`` over the discrete state from ``lm.a, lm.b, lm.e``: one ``expm``
    of the augmented ``block = [[a, b, e], [0, 0, 0]] dt`` computed here, then an ideal
    actuator's force row (``F[k+1] = F_max u_applied[k]``) and the delay buffer as the
    docstring lays it out (oldest first: the oldest acts in the step, the new action enters
    last)."""
    from scipy.linalg import expm

    n_c = lm.a.shape[0]
    block = np.zeros((n_c + 2, n_c + 2))
    block[:n_c, :n_c], block[:n_c, n_c], block[:n_c, n_c + 1] = lm.a, lm.b[:, 0], lm.e[:, 0]
    block *= lm.dt
    phi = expm(block)
    n0 = n_c if "actuator_force_n" in lm.state_names else n_c + 1
    ad0, bd0, ed0 = np.zeros((n0, n0)), np.zeros(n0), np.zeros(n0)
    ad0[:n_c, :n_c], bd0[:n_c], ed0[:n_c] = phi[:n_c, :n_c], phi[:n_c, n_c], phi[:n_c, n_c + 1]
    if n0 > n_c:
        bd0[n_c] = lm.force_limit_n
    n = n0 + delay
    ad, bd, ed = np.zeros((n, n)), np.zeros(n), np.zeros(n)
    ad[:n0, :n0], ed[:n0] = ad0, ed0
    if delay:
        ad[:n0, n0] = bd0  # the oldest buffered action acts in this step
        ad[n0 : n - 1, n0 + 1 :] = np.eye(delay - 1)  # the buffer shifts by one
        bd[n - 1] = 1.0  # the new action enters last
    else:
        bd[:n0] = bd0
    return ad, bd, ed, block


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_continuous_model_is_stable_and_matches_discrete(env_id, actuator):
    """``ad, bd, ed`` against a zero-order hold of ``a, b, e`` computed in the test, with the
    ideal actuator's force row and the delay buffer written from the docstring's layout.
    (``a, b, e`` themselves are checked against physics elsewhere: the quarter car's against
    its equations of motion below, McPherson's against finite differences of the nonlinear
    derivatives.)"""
    from scipy.linalg import expm_cond

    env = make(env_id, actuator=actuator)
    lm = env.unwrapped.linear_model()
    assert np.all(np.linalg.eigvals(lm.a).real < 0)
    ad, bd, ed, block = _zoh_with_delay(lm, env.unwrapped.actuator.delay_steps)
    # normwise on scaled states (action scaled to 10 N of force, road velocity to 1 cm/s):
    # forward error <= expm's relative condition number x its backward error (a small
    # multiple of n eps for scaling and squaring; 1e3 eps covers both codes' assembly)
    d = _state_scales(lm.discrete_state_names)
    d_in = np.concatenate([_state_scales(lm.state_names), [10.0 / lm.force_limit_n, 1e-2]])
    tol = expm_cond(block / d_in[:, None] * d_in[None, :]) * 1e3 * EPS
    assert tol < 1e-9  # a sane condition number
    norm = np.linalg.norm(ad / d[:, None] * d[None, :])
    assert np.linalg.norm((lm.ad - ad) / d[:, None] * d[None, :]) <= tol * norm
    assert np.linalg.norm((lm.bd[:, 0] - bd) / d * d_in[-2]) <= tol * norm
    assert np.linalg.norm((lm.ed[:, 0] - ed) / d * d_in[-1]) <= tol * norm


#: Scales [m, rad, m/s, rad/s, N, m/s] of (z_s - z_r, theta, v_s, omega, F, w) over which
#: McPherson's derivatives change by their own size (the linkage's ~0.3 m arm, a strut force
#: of the order of the preload): the third derivatives are ~ |f'| / s^2.
FD_SCALES = np.array([0.1, 0.3, 1.0, 1.0, 1000.0, 1.0])
ROAD_HEIGHT_M = 0.02  # a raised road under a raised car: still the equilibrium (shift-invariant)


def _mcpherson_relative_rate(env):
    """``dx/dt`` of the road-relative state ``(z_s - z_r, theta, v_s, omega)`` from the
    compiled nonlinear derivatives, as a function of ``(x, F, w)`` stacked, shape (6,)."""
    from macpherson_gym.models import mcpherson

    params = env.unwrapped.params
    lift = np.array([ROAD_HEIGHT_M, 0.0, 0.0, 0.0])

    def rate(v):
        x, force, w = v[:4], v[4], v[5]
        dx = mcpherson.derivatives(x + lift, force, ROAD_HEIGHT_M, w, params)
        return dx - np.array([w, 0.0, 0.0, 0.0])  # d(z_s - z_r)/dt = v_s - w

    return rate


@pytest.mark.parametrize("preset", ["ride", "hurel2013"])
@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}], ids=["lag", "ideal"])
def test_mcpherson_model_equals_finite_differences_of_the_nonlinear_model(preset, actuator):
    """``a, b, e`` of McPherson-v0 against central differences of the nonlinear derivatives
    about the equilibrium, the lag row written here (``dF/dt = (F_max u - F) / tau``).

    Step and tolerance from the method: a central difference ``D(h)`` of ``f`` has truncation
    error ``h^2 f''' / 6`` and round-off ``rho / h`` (``rho`` the round-off of one evaluation of
    ``f``); with ``f''' ~ f' / s^3`` the two balance near ``h = eps^(1/3) s``. The truncation
    part is bounded by Richardson's estimate: ``D(2h) - D(h) = 3 h^2 f''' / 6 + O(h^4)``, three
    times the error of ``D(h)``. ``rho`` is measured: the residual of ``f`` from its linear
    prediction over displacements of 1e-9 s (where the second-order terms are ~1e-18 of
    ``f``) is the round-off of two evaluations; four times its maximum over 16 samples covers
    the maximum of one. The analytic side adds a few hundred roundings of its row's largest
    entry (64 eps of it).
    """
    env = make("macpherson_gym/McPherson-v0", preset=preset, actuator=actuator)
    lm = env.unwrapped.linear_model()
    rate = _mcpherson_relative_rate(env)
    h = np.cbrt(EPS) * FD_SCALES

    def central(steps):
        unit = np.eye(6) * steps[:, None]
        return np.array([(rate(s) - rate(-s)) / (2 * s.max()) for s in unit]).T  # (4, 6)

    jac, jac_2h = central(h), central(2 * h)
    f0 = rate(np.zeros(6))
    rng = np.random.default_rng(5)
    residuals = []
    for _ in range(16):
        dv = rng.uniform(-1.0, 1.0, 6) * 1e-9 * FD_SCALES
        residuals.append(np.abs(rate(dv) - f0 - jac @ dv))
    rho = 4.0 * np.max(residuals, axis=0)  # (4,)
    # the static equilibrium: at rest the rates vanish to round-off (gravity, the tyre's
    # static load and the strut preload cancel)
    assert np.all(np.abs(f0) <= rho), (f0, rho)

    f_lim, tau = lm.force_limit_n, env.unwrapped.actuator.time_constant_s
    if tau > 0.0:
        assert lm.state_names[4] == "actuator_force_n"
        got = np.hstack([lm.a[:4, :4], lm.a[:4, 4:], lm.e[:4]])
        np.testing.assert_array_equal(lm.a[4], [0, 0, 0, 0, -1.0 / tau])
        np.testing.assert_array_equal(lm.b[:, 0], [0, 0, 0, 0, f_lim / tau])
        assert lm.e[4, 0] == 0.0
    else:
        assert lm.a.shape == (4, 4)
        got = np.hstack([lm.a, lm.b / f_lim, lm.e])  # b is per unit action: F = F_max u
    row_max = np.abs(jac).max(axis=1, keepdims=True)
    tol = np.abs(jac_2h - jac) + rho[:, None] / h[None, :] + 64 * EPS * row_max
    assert np.all(tol <= 1e-7 * row_max)  # the check is sharp: a 1e-7 error would fail it
    assert np.all(np.abs(got - jac) <= tol), np.abs(got - jac) / tol


@pytest.mark.parametrize("preset", ["swift", "benchmark"])
@pytest.mark.parametrize("actuator", [{}, {"time_constant_s": 0.0}], ids=["lag", "ideal"])
def test_quarter_car_model_equals_the_one_written_from_its_physics(preset, actuator):
    """``a, b, e`` against the equations of motion written in the test, and ``ad, bd, ed``
    against a zero-order hold computed here (one ``expm`` of the augmented ``[a b e]``)."""
    from scipy.linalg import expm_cond

    env = make("macpherson_gym/QuarterCar-v0", preset=preset, actuator=actuator)
    lm = env.unwrapped.linear_model()
    a, b, e = ref.continuous(env)
    # each entry is a quotient or a sum of two quotients: <= 2 roundings in either code, and
    # the structural zeros are exact
    for got, want in ((lm.a, a), (lm.b, b), (lm.e, e)):
        np.testing.assert_allclose(got, want, rtol=4 * EPS, atol=0)
    ad, bd, ed, block = ref.discrete(env)
    # normwise on scaled states (action scaled to 10 N of force, road velocity to 1 cm/s):
    # forward error <= expm's relative condition number x its backward error (a small multiple
    # of n eps for scaling and squaring; 1e3 eps covers both codes and how they assemble it)
    n_c = lm.a.shape[0]
    d = np.concatenate([ref.SCALE[:n_c], [ref.SCALE[4] / lm.force_limit_n, 1e-2]])
    tol = expm_cond(block / d[:, None] * d[None, :]) * 1e3 * EPS
    assert tol < 1e-9  # a sane condition number (~1e3 here)
    d5 = ref.SCALE
    for got, want, col in ((lm.ad, ad, d5), (lm.bd, bd, d[n_c]), (lm.ed, ed, 1e-2)):
        got, want = got / d5[:, None] * col, want / d5[:, None] * col
        assert np.linalg.norm(got - want) <= tol * np.linalg.norm(ad / d5[:, None] * d5)


def _road_height(env, k):
    return env.unwrapped.batch.road_z[0, k * env.unwrapped.integrator.points_per_step]


@pytest.mark.parametrize("actuator", ACTUATORS, ids=["lag", "ideal", "delay"])
def test_discrete_model_is_exact_on_a_road_linear_within_each_step(actuator):
    """A different slope every step (kinks at the step boundaries): ZOH of the road velocity,
    ``w[k] = (z_r(t[k+1]) - z_r(t[k])) / dt``, is exact, so the prediction holds to RK4's error.

    The quarter car (no tyre damping: the road acts through its height, continuous at a kink).
    With tyre damping (McPherson) RK4's last stage of a step reads the road *rate* at the kink,
    which a profile gives from the next segment: an error ~ ``ct dw h / 6`` per kink (measured
    1e-4 of scale on this road), so McPherson is checked on the ramp only.
    """
    env_id = "macpherson_gym/QuarterCar-v0"
    speed, dt, n = 10.0, 0.01, 60
    rng = np.random.default_rng(2)
    slopes = rng.uniform(-0.002, 0.002, n + 5)  # [m/s]
    x_road = speed * dt * np.arange(n + 6)
    road = Profile(x_road, np.concatenate([[0.0], np.cumsum(slopes * dt)]))
    env = make(env_id, road=road, speed=speed, actuator=actuator, substeps=40)
    env.reset(seed=0)
    lm = env.unwrapped.linear_model()
    x = _discrete_state(env)
    n_q = env.unwrapped.model.VERTICAL_SHIFT.size
    scale = np.concatenate(
        [np.full(n_q, 1e-3), np.full(n_q, 1e-2), [10.0], np.full(x.size - 2 * n_q - 1, 1e-3)]
    )
    for k in range(n):
        u = rng.uniform(-0.0005, 0.0005)
        env.step(np.array([u]))
        w = (_road_height(env, k + 1) - _road_height(env, k)) / dt
        assert w == pytest.approx(slopes[k], rel=1e-9)  # the road really changes slope each step
        x_pred = lm.ad @ x + lm.bd[:, 0] * u + lm.ed[:, 0] * w
        x = _discrete_state(env)
        np.testing.assert_allclose(x / scale, x_pred / scale, rtol=0, atol=1e-8)


def test_one_step_error_on_an_iso_road_is_bounded_by_the_road_velocity_variation():
    """On an ISO road the velocity varies within a step, and ZOH is not exact. With ``w̄`` the
    step's mean road velocity the error is ``int_0^dt g(dt - s) (w(s) - w̄) ds``, ``g(s) = e^{As} e``
    the response to a road-velocity impulse, so ``|err_i| <= max_s |w(s) - w̄| int_0^dt |g_i|``."""
    from scipy.linalg import expm

    env = make(
        "macpherson_gym/QuarterCar-v0", road=ISO8608("C"), speed=20.0, substeps=40
    )  # the default band: 50 Hz, the control rate's Nyquist frequency
    env.reset(seed=3)
    core = env.unwrapped
    lm, pps, dt = core.linear_model(), core.integrator.points_per_step, core.integrator.dt
    s = np.linspace(0.0, dt, 401)
    g = np.array([expm(lm.a * si) @ lm.e[:, 0] for si in s])  # (401, 5), smooth over one step
    g_l1 = np.trapezoid(np.abs(g), s, axis=0)
    scale = np.array([1e-3, 1e-3, 1e-2, 1e-2, 10.0])
    rng = np.random.default_rng(4)
    x = _discrete_state(env)
    errors = []
    for k in range(200):
        u = rng.uniform(-0.0005, 0.0005)  # as above: RK4's error on the force stays < 1e-8
        env.step(np.array([u]))
        zd = core.batch.road_zd[0, k * pps : (k + 1) * pps + 1]  # the rates RK4 reads
        w_mean = (_road_height(env, k + 1) - _road_height(env, k)) / dt
        x_pred = lm.ad @ x + lm.bd[:, 0] * u + lm.ed[:, 0] * w_mean
        x = _discrete_state(env)
        err = np.abs(x - x_pred)
        # the bound, plus the model's accuracy on a piecewise-linear road (RK4) and 1e-3 for
        # the sampled maximum (81 samples a step: (2 pi 50 Hz dt / 80)^2 / 8 < 2e-4)
        bound = (1.0 + 1e-3) * np.max(np.abs(zd - w_mean)) * g_l1 + 1e-8 * scale
        assert np.all(err <= bound), (k, err, bound)
        errors.append(err)
    errors = np.array(errors)
    # and the error is real: far above the 1e-8 of a piecewise-linear road (wheel velocity ~1e-2)
    assert np.sqrt(np.mean(errors[:, 3] ** 2)) > 1e3 * 1e-8 * scale[3]
