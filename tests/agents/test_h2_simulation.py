"""The H2 expected cost against simulation on the suite's road: ISO 8608 with its 50 Hz band
limit, the default lagged actuator, the default integrator.

``agents.h2`` assumes white road velocity. The ISO road's velocity is white only between
``n_min * v`` and its 50 Hz band limit, so the simulated cost sits below the H2 value by the
share of the H2 cost outside the band (the *band-limit bias*). The bias is computed here in the
frequency domain, independently of ``agents.h2``: a road-velocity harmonic ``e^{j w t}`` drives
the sampled-data loop through ``F(w) = (jwI - A)^-1 (e^{jw dt} I - e^{A dt}) E`` (the exact
response over one step of the continuous model), then ``x = (e^{jw dt} I - Acl)^-1 F`` and the
cost terms ``z = C e^{jw dt} x - D K x``. Integrated over all frequencies this is the white-road
value (checked against ``agents.h2`` first); summed over the road's own harmonics it is the
expected cost of the simulated road.
"""

import numpy as np
import pytest
from scipy import stats
from scipy.linalg import expm, solve_discrete_lyapunov

from macpherson_gym import agents
from macpherson_gym.agents.h2 import (
    discrete_noise_covariance,
    expected_cost,
    road_velocity_psd,
    stationary_covariance,
)
from macpherson_gym.roads import ISO8608
from tests.conftest import make

QC = "macpherson_gym/QuarterCar-v0"
ROAD_CLASS, SPEED, DURATION, N_SEEDS = "B", 20.0, 20.0, 8
#: RK4 at the default h = 2.5 ms: its Simpson-like quadrature of the road over a substep errs by
#: (w h)^4 / 2880 <= 1.3e-4 at 50 Hz, its error on the closed-loop modes (<= 16 Hz, the lag)
#: ~(lambda h)^5 / 120 < 1e-5; 1e-3 of the cost bounds both
INTEGRATION_ERROR = 1e-3


def _cost_response(lm, k, f_hz):
    """``sum_i weight_i |z_i(f)|^2`` per unit road-velocity harmonic at ``f_hz`` (vectorised)."""
    a, e, dt, n = lm.a, lm.e[:, 0], lm.dt, lm.a.shape[0]
    assert lm.ad.shape[0] == n  # lag actuator: continuous and discrete states coincide
    eye, e_adt = np.eye(n), expm(a * dt)
    w = 2.0 * np.pi * f_hz
    z = np.exp(1j * w * dt)[:, None, None]
    f = np.linalg.solve(1j * w[:, None, None] * eye - a, ((z * eye - e_adt) @ e)[..., None])
    x = np.linalg.solve(z * eye - (lm.ad - lm.bd @ k), f)[..., 0]
    total = np.zeros(f_hz.shape)
    for name, (c, d_u, _) in lm.terms.items():
        zz = z[:, 0, 0] * (x @ c) - (x @ k[0]) * d_u[0]
        total += getattr(lm.weights, name) * np.abs(zz) ** 2
    return total


def _white_road_value(lm, k, intensity):
    """``2 W int_0^inf``: fine grid over the modes, coarser above, ``c/f^2`` tail past 2 kHz."""
    f = np.concatenate([np.linspace(1e-9, 60.0, 12001), np.linspace(60.0, 2000.0, 38801)[1:]])
    g = _cost_response(lm, k, f)
    tail = 2000.0 * g[f > 1900.0].mean()  # int_fmax^inf c/f^2 = fmax g(fmax), g averaged
    return 2.0 * intensity * (np.trapezoid(g, f) + tail)


def _road_harmonics_value(lm, k, intensity, road, speed, length_m):
    """Expected cost of the simulated road: its harmonics sit at ``i / L`` [cycles/m] inside
    ``[n_min, max_frequency_hz / speed]``, each with the power ``2 W df`` of the white velocity."""
    n_top = min(road.n_max, road.max_frequency_hz / speed)
    i = np.arange(np.ceil(road.n_min * length_m), np.floor(n_top * length_m) + 1)
    f_hz = i / length_m * speed
    return 2.0 * intensity * (speed / length_m) * _cost_response(lm, k, f_hz).sum()


def _transient_share(lm, k, intensity, n_steps):
    """Expected cost missing from an episode that starts at rest, as a share of the stationary.

    Starting from zero the state covariance is ``S - Acl^j S Acl'^j``; summed over the steps the
    deficit is ``tr(M' W M X)`` with ``X = dlyap(Acl, S)`` and ``z = M x[j] + (noise)``.
    """
    acl = lm.ad - lm.bd @ k
    s = stationary_covariance(acl, discrete_noise_covariance(lm, intensity))
    scale = np.sqrt(np.diag(s))  # balance (metres and newtons) before the second solve
    x = solve_discrete_lyapunov(acl / scale[:, None] * scale[None, :], s / np.outer(scale, scale))
    x *= np.outer(scale, scale)
    deficit = 0.0
    for name, (c, d_u, _) in lm.terms.items():
        m = c @ acl - d_u[0] * k[0]
        deficit += getattr(lm.weights, name) * m @ x @ m
    return deficit / n_steps / expected_cost(lm, k, intensity)


def test_h2_value_equals_the_frequency_domain_integral_with_the_lag_actuator():
    env = make(QC)
    lm, k = env.unwrapped.linear_model(), agents.make("lqr", env).k_state
    # trapezoid error at 0.005 Hz over modes >= 0.5 Hz wide and the tail's c/f^2 form: < 1e-4
    assert _white_road_value(lm, k, 1.0) == pytest.approx(expected_cost(lm, k, 1.0), rel=1e-3)


def test_lqr_cost_on_the_band_limited_iso_road_with_lag_equals_h2_less_the_band_bias():
    road = ISO8608(ROAD_CLASS)  # the suite's road: n_min 0.01 cycles/m, 50 Hz band limit
    env = make(QC, road=road, speed=SPEED, duration_s=DURATION)  # default lag, 4 RK4 substeps
    agent = agents.make("lqr", env)
    lm, k = env.unwrapped.linear_model(), agent.k_state
    w = road_velocity_psd(ROAD_CLASS, SPEED)
    h2 = expected_cost(lm, k, w)
    n_steps = int(round(DURATION / lm.dt))
    # one period of the road's harmonics per episode (the road is synthesised on L = v T)
    band = _road_harmonics_value(lm, k, w, road, SPEED, SPEED * DURATION)
    transient = _transient_share(lm, k, w, n_steps)
    expected = band * (1.0 - transient)
    costs = []
    for seed in range(N_SEEDS):
        obs, _ = env.reset(seed=100 + seed)
        total, peak, tyre = 0.0, 0.0, np.inf
        for _ in range(n_steps):
            action = agent.predict(obs)[0]
            obs, reward, term, trunc, info = env.step(action)
            total, peak = total - reward, max(peak, abs(float(action[0])))
            tyre = min(tyre, info["tyre_force_n"])
            assert not term
        assert trunc and peak < 1.0 and tyre > 0.0  # linear: no saturation, tyre on the ground
        costs.append(total / n_steps)
    # statistical error of the mean over seeds: Student t (99.9 %, two-sided) on the seeds'
    # spread. Over one full road period the random phases cancel in the mean, so the spread is
    # small (~0.2 % per seed); it still counts every seed-dependent effect (the start, the ends)
    mean = float(np.mean(costs))
    stat = stats.t.ppf(0.9995, N_SEEDS - 1) * np.std(costs, ddof=1) / np.sqrt(N_SEEDS) / mean
    tol = stat + INTEGRATION_ERROR
    assert mean == pytest.approx(expected, rel=tol)
    # against the project's H2 value: off by the band-limit bias (~ -2.6 %, the share of the
    # frequency-domain white-road value outside the band) and the start (~ -0.2 %)
    bias = band / _white_road_value(lm, k, w) - 1.0
    assert -0.05 < bias < -0.01 and 0.0 < transient < 0.01
    quadrature = 1e-3  # of the white-road integral (see the test above)
    assert mean == pytest.approx(h2 * (1.0 + bias) * (1.0 - transient), rel=tol + quadrature)
