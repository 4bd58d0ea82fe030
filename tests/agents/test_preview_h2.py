"""Preview LQR and its H2 values against computations that share no code with them.

- The closed-form full-knowledge gains (``h2.preview_feedforward``, from Bellman's equation)
  against python-control's ``dlqr`` on the shift-register model (``preview_lqr_gains``).
- ``h2.preview_cost`` (a Lyapunov solve on the augmented state) against the closed form
  ``bound + M (W/dt) sum_{i >= H} F_i^2`` and, for coarse samples, against the completion of
  squares ``+ M (W/dt) k_w'(I - P) k_w`` (``P`` the block average).
- ``h2.preview_cost`` against the frequency-domain integral of the sampled-data loop driven by
  a road-velocity harmonic (as ``test_h2_simulation`` does for LQR): the preview law sees the
  harmonic's step means ``e^{jw dt k} (e^{jw dt} - 1) / (jw dt)`` ahead.
- The simulated cost of ``lqr_preview`` on an ISO road (ideal and lagged actuator, heights and
  velocities, spacing 1 and 2) against the same response summed over the road's harmonics.
- The height and velocity forms give the same actions on the same road at spacing 1.
"""

import dataclasses

import control
import numpy as np
import pytest
from scipy import stats
from scipy.linalg import expm, solve_discrete_lyapunov

from macpherson_gym import agents
from macpherson_gym.agents.h2 import (
    discrete_noise_covariance,
    expected_cost,
    preview_bound,
    preview_cost,
    preview_feedforward,
    road_velocity_psd,
    step_cost_matrices,
)
from macpherson_gym.agents.lqr import lqr_gain, preview_lqr_gains
from macpherson_gym.roads import ISO8608
from tests.conftest import make

QC, MP = "macpherson_gym/QuarterCar-v1", "macpherson_gym/McPherson-v1"
IDEAL, LAG = {"time_constant_s": 0.0}, {}
ROAD_CLASS, SPEED, DURATION, N_SEEDS = "B", 20.0, 40.0, 10
INTEGRATION_ERROR = 1e-3  # RK4 at h = 2.5 ms on the 50 Hz road (test_h2_simulation)


def _lm(env_id=QC, actuator=LAG):
    return make(env_id, actuator=actuator).unwrapped.linear_model()


@pytest.mark.parametrize(
    "env_id, actuator", [(QC, LAG), (QC, IDEAL), (QC, {"delay_steps": 2}), (MP, LAG)]
)
def test_closed_form_feedforward_equals_dlqr_on_the_shift_register(env_id, actuator):
    lm = _lm(env_id, actuator)
    k_x, k_w = preview_lqr_gains(lm, 40)
    f, _, m = preview_feedforward(lm, 40)
    np.testing.assert_allclose(k_w[0], f, rtol=1e-9, atol=1e-10 * np.abs(f).max())
    np.testing.assert_allclose(k_x, lqr_gain(lm), rtol=1e-9)
    q, r, n = step_cost_matrices(lm)
    _, p, _ = control.dlqr(lm.ad, lm.bd, q, r, n)
    assert m == pytest.approx((r + lm.bd.T @ p @ lm.bd)[0, 0], rel=1e-10)
    # the gains decay at the closed loop's spectral radius
    rho = np.max(np.abs(np.linalg.eigvals(lm.ad - lm.bd @ k_x)))
    long, _, _ = preview_feedforward(lm, 400)
    assert np.abs(long[300:]).max() <= np.abs(long).max() * rho**250


@pytest.mark.parametrize("actuator", [LAG, IDEAL])
def test_preview_cost_equals_the_bound_plus_the_closed_form_tail(actuator):
    lm = _lm(actuator=actuator)
    w = road_velocity_psd("C", 20.0)
    bound, lqr = preview_bound(lm, w), expected_cost(lm, lqr_gain(lm), w)
    costs = []
    for horizon in (1, 5, 20, 50):
        _, tail, m = preview_feedforward(lm, horizon)
        costs.append(preview_cost(lm, preview_lqr_gains(lm, horizon), w))
        assert costs[-1] == pytest.approx(bound + m * w / lm.dt * tail, rel=1e-9)
    assert lqr > costs[0] > costs[1] > costs[2] > costs[3] > bound
    # the closed-form bound is the long-horizon limit: 200 steps leave rho^400 ~ 2.6e-7
    assert preview_cost(lm, preview_lqr_gains(lm, 200), w) == pytest.approx(bound, rel=1e-6)


@pytest.mark.parametrize("spacing", [2, 5])
def test_coarse_samples_cost_the_completed_square_of_the_lost_detail(spacing):
    lm = _lm()
    w, horizon = road_velocity_psd("B", 15.0), 50
    gains = preview_lqr_gains(lm, horizon)
    _, _, m = preview_feedforward(lm, 1)
    k_w = gains[1][0]
    blocks = k_w.reshape(-1, spacing)
    lost = np.sum(k_w**2) - np.sum(blocks.sum(axis=1) ** 2) / spacing  # k_w'(I - P)k_w
    fine, coarse = preview_cost(lm, gains, w), preview_cost(lm, gains, w, spacing)
    assert coarse - fine == pytest.approx(m * w / lm.dt * lost, rel=1e-7)
    with pytest.raises(ValueError, match="multiple"):
        preview_cost(lm, gains, w, 3)


def _cost_response(lm, k_x, g, f_hz):
    """``sum_i weight_i |z_i(f)|^2`` per unit road-velocity harmonic at ``f_hz``, for the law
    ``u[k] = -k_x x[k] - sum_i g_i wbar[k+i]`` (``wbar`` the step means)."""
    n_c, n = lm.a.shape[0], lm.ad.shape[0]
    omega = 2.0 * np.pi * f_hz
    z = np.exp(1j * omega * lm.dt)
    eye = np.eye(n_c)
    f_c = np.linalg.solve(
        1j * omega[:, None, None] * eye - lm.a,
        ((z[:, None, None] * eye - expm(lm.a * lm.dt)) @ lm.e[:, 0])[..., None],
    )[..., 0]
    f_d = np.zeros((f_hz.size, n), complex)
    f_d[:, :n_c] = f_c  # the states past the continuous ones (force, delay) see no road
    mean = (z - 1.0) / (1j * omega * lm.dt)
    phi = (z[:, None] ** np.arange(g.size)) @ g * mean  # the law's preview term per harmonic
    rhs = f_d - phi[:, None] * lm.bd[:, 0]
    x = np.linalg.solve(z[:, None, None] * np.eye(n) - (lm.ad - lm.bd @ k_x), rhs[..., None])
    x = x[..., 0]
    u = -(x @ k_x[0]) - phi
    total = np.zeros(f_hz.shape)
    for name, (c, d_u, _) in lm.terms.items():
        total += getattr(lm.weights, name) * np.abs(z * (x @ c) + u * d_u[0]) ** 2
    return total


def _effective(gains, spacing):
    k_x, k_w = gains
    h = k_w.shape[1]
    blocks = np.kron(np.eye(h // spacing), np.full((spacing, spacing), 1.0 / spacing))
    return k_x, (k_w @ blocks)[0]


@pytest.mark.parametrize("actuator, spacing", [(LAG, 1), (IDEAL, 1), (LAG, 2)])
def test_preview_cost_equals_the_frequency_domain_integral(actuator, spacing):
    lm = _lm(actuator=actuator)
    gains = preview_lqr_gains(lm, 50)
    k_x, g = _effective(gains, spacing)
    f = np.concatenate([np.linspace(1e-9, 60.0, 24001), np.linspace(60.0, 2000.0, 38801)[1:]])
    resp = _cost_response(lm, k_x, g, f)
    tail = 2000.0 * resp[f > 1900.0].mean()
    value = 2.0 * (np.trapezoid(resp, f) + tail)
    assert value == pytest.approx(preview_cost(lm, gains, 1.0, spacing), rel=1e-3)


def _transient_share(lm, k_x, g, w, n_steps):
    """Cost missing from an episode that starts at rest with the road ahead known (``x = 0``,
    the preview register stationary), as a share of the stationary cost."""
    n, h = lm.ad.shape[0], g.size
    a = np.zeros((n + h, n + h))
    a[:n, :n], a[:n, n] = lm.ad, lm.ed[:, 0]
    a[n:, n:] = np.eye(h, k=1)
    gain = np.concatenate([k_x[0], g])[None, :]
    a_cl = a - np.vstack([lm.bd, np.zeros((h, 1))]) @ gain
    noise = np.zeros_like(a)
    noise[:n, :n] = discrete_noise_covariance(lm, w) - w / lm.dt * lm.ed @ lm.ed.T
    noise[-1, -1] = w / lm.dt
    s = solve_discrete_lyapunov(a_cl, noise)
    start = s.copy()
    start[:n, :] = start[:, :n] = 0.0  # at rest; the preview register as in the stationary
    deficit_x = solve_discrete_lyapunov(a_cl, s - start)
    deficit, stationary = 0.0, 0.0
    for name, (c, d_u, _) in lm.terms.items():
        row = np.concatenate([c, np.zeros(h)]) @ a_cl - d_u[0] * gain[0]
        deficit += getattr(lm.weights, name) * row @ deficit_x @ row
        stationary += getattr(lm.weights, name) * (row @ s @ row + c @ noise[:n, :n] @ c)
    return deficit / n_steps / stationary


@pytest.mark.parametrize(
    "actuator, signal, spacing", [(LAG, "height", 1), (IDEAL, "velocity", 1), (LAG, "velocity", 2)]
)
def test_lqr_preview_cost_on_the_iso_road_equals_the_h2_response(actuator, signal, spacing):
    road = ISO8608(ROAD_CLASS)  # n_min 0.01 cycles/m, 50 Hz band limit
    preview = 50 // spacing
    env = make(
        QC, road=road, speed=SPEED, duration_s=DURATION, actuator=actuator, preview=preview,
        preview_signal=signal, preview_spacing=spacing,
    )  # fmt: skip
    agent = agents.make("lqr_preview", env)
    lm, n_steps = env.unwrapped.linear_model(), int(round(DURATION / 0.01))
    k_x, g = _effective((agent.k_state, agent.k_preview), spacing)
    w = road_velocity_psd(ROAD_CLASS, SPEED)
    # the road is synthesised over the episode and the horizon, on an FFT of the grid's length
    integ = env.unwrapped.integrator
    n_points = (n_steps + 50) * integ.points_per_step + 1
    dx = 0.5 * SPEED * integ.h
    length = road.fft_points(dx, n_points) * dx
    n_top = min(road.n_max, road.max_frequency_hz / SPEED)
    i = np.arange(np.ceil(road.n_min * length), np.floor(n_top * length) + 1)
    band = 2.0 * w * (SPEED / length) * _cost_response(lm, k_x, g, i / length * SPEED).sum()
    expected = band * (1.0 - _transient_share(lm, k_x, g, w, n_steps))
    costs = []
    for seed in range(N_SEEDS):
        obs, _ = env.reset(seed=200 + seed)
        total = 0.0
        for _ in range(n_steps):
            action = agent.predict(obs)[0]
            obs, reward, term, trunc, info = env.step(action)
            total -= reward
            assert abs(action[0]) < 1.0 and info["tyre_force_n"] > 0.0 and not term
        costs.append(total / n_steps)
    # the seeds' spread (~0.6 % per seed, measured; 0.2 % for LQR) comes from the episode
    # covering only the first 4000 of the road period's 4050 steps (the horizon's road is
    # synthesised too), so the random phases' cross terms do not cancel; it halves per doubling
    # of the duration. Measured agreement: 0.1 %
    mean = float(np.mean(costs))
    stat = stats.t.ppf(0.9995, N_SEEDS - 1) * np.std(costs, ddof=1) / np.sqrt(N_SEEDS) / mean
    assert mean == pytest.approx(expected, rel=stat + INTEGRATION_ERROR)
    # and the H2 value of the white road, less the band-limit bias: -5.4 % to -6.6 % here
    # (-2.6 % for LQR): preview removes the low-frequency cost, so a larger share of what is
    # left lies above the road's 50 Hz band
    h2 = preview_cost(lm, (agent.k_state, agent.k_preview), w, spacing)
    assert -0.08 < mean / h2 - 1 < -0.03


@pytest.mark.parametrize("actuator", [LAG, IDEAL])
def test_height_and_velocity_forms_act_alike(actuator):
    actions = {}
    for signal in ("height", "velocity"):
        env = make(QC, road=ISO8608("C"), speed=25.0, preview=50, preview_signal=signal,
                   actuator=actuator)  # fmt: skip
        agent = agents.make("lqr_preview", env)
        obs, _ = env.reset(seed=5)
        out = []
        for _ in range(200):
            action = agent.predict(obs)[0]
            out.append(action[0])
            obs, *_ = env.step(action)
        actions[signal] = np.array(out)
    # float32 observations: heights ~0.1 of scale differenced over 50 samples and velocities
    # ~0.3 of scale move the action by a few float32 ulps of the preview term
    np.testing.assert_allclose(actions["height"], actions["velocity"], rtol=0, atol=2e-6)


def test_the_audits_preview_figures_on_mcpherson_v0():
    """ "0.5 s within 0.3 % of infinite preview"; "25 samples at 20 ms cost 2.7 % on the default
    design and 1.1 % on the comfort design" (designed for a quarter of the handling weight,
    scored on the reward, as ``benchmarks.compare``'s ``lqr_preview_comfort``)."""
    lm = _lm("macpherson_gym/McPherson-v0")
    comfort = dataclasses.replace(
        lm, weights=dataclasses.replace(lm.weights, handling=0.25 * lm.weights.handling)
    )
    w = road_velocity_psd("C", 20.0)  # the ratios hold for every ISO cell (costs scale with W)
    for design in (lm, comfort):
        gains = preview_lqr_gains(design, 50)
        assert preview_cost(design, gains, w) / preview_bound(design, w) - 1 < 0.003
    loss = [preview_cost(lm, g, w, 2) / preview_cost(lm, g, w) - 1
            for g in (preview_lqr_gains(lm, 50), preview_lqr_gains(comfort, 50))]  # fmt: skip
    assert loss == pytest.approx([0.027, 0.011], abs=5e-4)
