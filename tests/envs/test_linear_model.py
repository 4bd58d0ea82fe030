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
    x[:n_q] -= u.model.VERTICAL_SHIFT * u._outputs(st["x"], st["step"])["road_height_m"]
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


def test_continuous_model_is_stable_and_matches_discrete(env_id):
    from scipy.linalg import expm

    lm = make(env_id).unwrapped.linear_model()
    assert np.all(np.linalg.eigvals(lm.a).real < 0)
    np.testing.assert_allclose(lm.ad, expm(lm.a * lm.dt), atol=1e-12)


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
    return env.unwrapped._batch.road_z[0, k * env.unwrapped.integrator.points_per_step]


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
        zd = core._batch.road_zd[0, k * pps : (k + 1) * pps + 1]  # the rates RK4 reads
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
